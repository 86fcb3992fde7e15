#include "dgkit/firmware/run.hpp"

#include <thread>

namespace dgkit::firmware {

Result<RunResult> RunLogger(LoggerRun run, hal::Clock* clock, const std::atomic<bool>& stop,
                            const OnStarted& on_started) {
  // The calling thread takes part in virtual time while it configures (a driver may wait for an
  // answer on the clock) and until the drivers' threads are counted, so that time can neither
  // stall nor run ahead meanwhile.
  clock->AddParticipant();
  struct Leave {
    hal::Clock* clock;
    bool done = false;
    void operator()() {
      if (!done) clock->RemoveParticipant();
      done = true;
    }
    ~Leave() { (*this)(); }
  } leave{clock};
  nlohmann::json sources = nlohmann::json::array();
  for (auto& d : run.drivers) {
    if (Status st = d->Configure(clock); !st.ok()) return st;
    sources.push_back(d->Metadata());
  }
  nlohmann::json meta = run.metadata.is_object() ? run.metadata : nlohmann::json::object();
  meta["sources"] = std::move(sources);
  run.pipeline.writer.metadata_json = meta.dump();

  auto pipeline = Pipeline::Create(run.pipeline, clock);
  if (!pipeline.ok()) return pipeline.status();
  Pipeline& p = **pipeline;
  std::vector<Channel*> channels;
  for (auto& d : run.drivers) {
    channels.push_back(p.AddChannel(d->source(), d->large_records(), d->ring_slots()));
  }
  // Every participant is counted before any thread runs: otherwise a virtual clock could run
  // ahead with the writer alone while the drivers' threads are being started.
  for (size_t i = 0; i < run.drivers.size(); ++i) clock->AddParticipant();
  p.Start();

  std::vector<std::thread> threads;
  std::vector<DriverContext> contexts(run.drivers.size());
  for (size_t i = 0; i < run.drivers.size(); ++i) {
    DriverContext& ctx = contexts[i];
    ctx.out = channels[i];
    ctx.clock = clock;
    ctx.stop = &stop;
    ctx.note = [&p](MonoTime t, const std::string& text) { p.Note(t, text); };
    threads.emplace_back([&ctx, d = run.drivers[i].get(), clock] {
      d->Run(ctx);
      ctx.out->Close(clock->Now());
      clock->RemoveParticipant();
    });
  }
  leave();
  if (on_started) on_started(p, channels);
  for (std::thread& t : threads) t.join();

  RunResult result;
  result.writer = p.StopAndJoin();
  result.status = p.status();
  result.run_directory = p.run_directory();
  result.drivers = std::move(run.drivers);
  return result;
}

}  // namespace dgkit::firmware
