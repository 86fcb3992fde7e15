// Runs dglogd's u-blox driver against the emulator on the simulated transport, as dglogd's run
// does (Configure, then a Pipeline on the virtual clock with the driver on its own thread), and
// reads the log back.
#pragma once

#include <atomic>
#include <functional>
#include <thread>

#include <nlohmann/json.hpp>

#include "dgkit/firmware/pipeline.hpp"
#include "dgkit/firmware/ublox_driver.hpp"
#include "dgkit/hal/sim.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "ublox/ublox_test_util.hpp"

namespace dgkit::ublox_testing {

struct DriverRun {
  Status configure;
  nlohmann::json metadata;
  firmware::UbloxDriver::Counters counters;
  ReadBack log;
  MonoTime configured_at;  // virtual time when Configure returned
};

inline firmware::PipelineOptions ReplayPipeline(const std::string& dir, MonoTime start) {
  firmware::PipelineOptions o;
  o.writer.directory = dir;
  o.writer.sync = false;
  o.writer.start_mono = start;
  o.writer_idle_ns = 50'000'000;
  o.min_free_bytes = 0;
  o.capture_watermark = true;
  return o;
}

// As RunLogger does: this thread is a participant of the clock while it configures the driver
// and until the driver's thread and the writer are counted; then Run on a thread until the
// simulated stream is exhausted.
inline DriverRun RunSimDriver(hal::VirtualClock& clock, hal::SimByteStream* stream,
                              const firmware::UbloxDriverOptions& options, const std::string& dir) {
  DriverRun out;
  firmware::UbloxDriver driver(options, stream);
  clock.AddParticipant();
  out.configure = driver.Configure(&clock);
  out.configured_at = clock.Now();
  out.metadata = driver.Metadata();
  auto p = firmware::Pipeline::Create(ReplayPipeline(dir, clock.Now()), &clock);
  if (!out.configure.ok() || !p.ok()) {
    if (out.configure.ok()) out.configure = p.status();
    clock.RemoveParticipant();
    return out;
  }
  firmware::Channel* ch =
      (*p)->AddChannel(driver.source(), driver.large_records(), driver.ring_slots());
  clock.AddParticipant();  // the driver's thread
  (*p)->Start();
  std::atomic<bool> stop{false};
  firmware::DriverContext ctx;
  ctx.out = ch;
  ctx.clock = &clock;
  ctx.stop = &stop;
  ctx.note = [&](MonoTime t, const std::string& s) { (*p)->Note(t, s); };
  std::thread th([&] {
    driver.Run(ctx);
    ch->Close(clock.Now());
    clock.RemoveParticipant();
  });
  clock.RemoveParticipant();  // this thread
  th.join();
  (void)(*p)->StopAndJoin();
  out.counters = driver.counters();
  out.log = ReadLog(dir);
  return out;
}

}  // namespace dgkit::ublox_testing
