// Runs dglogd drivers on the virtual clock into a real Pipeline in a temporary directory, the way
// RunLogger does (one participant thread per driver, channel closed when the driver returns), and
// reads the log back with the log reader.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <atomic>
#include <filesystem>
#include <functional>
#include <string>
#include <thread>
#include <vector>

#include "dgkit/common/log_reader.hpp"
#include "dgkit/firmware/driver.hpp"
#include "dgkit/firmware/pipeline.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::firmware::testing {

class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static int counter = 0;
    path_ = std::filesystem::temp_directory_path() /
            ("dgkit_" + tag + "_" + std::to_string(getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

struct LoggedRecord {
  log::RecordType type;
  uint8_t flags = 0;
  uint16_t source = 0;
  int64_t capture_ns = 0;
  std::vector<uint8_t> payload;
};

struct ReadBack {
  std::vector<LoggedRecord> records;
  std::vector<std::string> notes;
  std::vector<log::StatusRecord> statuses;
  nlohmann::json metadata;
  size_t damage = 0;

  std::vector<LoggedRecord> Of(uint16_t source, log::RecordType type) const {
    std::vector<LoggedRecord> out;
    for (const LoggedRecord& r : records) {
      if (r.source == source && r.type == type) out.push_back(r);
    }
    return out;
  }
  // The last status record's counters of `source`.
  log::SourceCounters Counters(uint16_t source) const {
    if (statuses.empty()) return {};
    for (const log::SourceCounters& c : statuses.back().sources) {
      if (c.source == source) return c;
    }
    return {};
  }
  bool HasNoteContaining(const std::string& text) const {
    for (const std::string& n : notes) {
      if (n.find(text) != std::string::npos) return true;
    }
    return false;
  }
};

inline ReadBack ReadLog(const std::string& dir) {
  ReadBack out;
  auto reader = log::LogReader::Open({dir});
  EXPECT_TRUE(reader.ok()) << reader.status().message();
  if (!reader.ok()) return out;
  out.metadata = nlohmann::json::parse(reader->header().metadata_json, nullptr, false);
  log::Record rec;
  while (reader->Next(&rec)) {
    out.records.push_back({rec.type, rec.flags, rec.source, rec.capture.ns,
                           std::vector<uint8_t>(rec.payload.begin(), rec.payload.end())});
    if (rec.type == log::RecordType::kNote) {
      auto n = log::Note::Decode(rec.payload);
      if (n.ok()) out.notes.emplace_back(n->text);
    }
    if (rec.type == log::RecordType::kStatus) {
      auto s = log::StatusRecord::Decode(rec.payload);
      if (s.ok()) out.statuses.push_back(*s);
    }
  }
  out.damage = reader->damage().size();
  return out;
}

inline constexpr int64_t kStartNs = 1'000'000'000;

// Configures the drivers, opens a pipeline (no fdatasync; on a virtual clock with the replay
// capture watermark) into `dir`, runs every driver on its own participant thread until all have
// returned, then drains and closes the log. `extra` (optional) runs on one more participant
// thread (e.g. to set `stop` at a virtual time).
inline void RunDrivers(hal::Clock* clock, const std::vector<Driver*>& drivers,
                       const std::string& dir, std::atomic<bool>* stop,
                       const std::function<void()>& extra = {}) {
  const bool virtual_clock = dynamic_cast<hal::VirtualClock*>(clock) != nullptr;
  nlohmann::json sources = nlohmann::json::array();
  for (Driver* d : drivers) {
    Status st = d->Configure(clock);
    ASSERT_TRUE(st.ok()) << st.message();
    sources.push_back(d->Metadata());
  }
  PipelineOptions o;
  o.writer.directory = dir;
  o.writer.sync = false;
  o.writer.start_mono = clock->Now();
  o.writer.metadata_json = nlohmann::json{{"sources", sources}}.dump();
  o.writer_idle_ns = virtual_clock ? 50'000'000 : 2'000'000;
  o.min_free_bytes = 0;
  o.capture_watermark = virtual_clock;
  auto p = Pipeline::Create(o, clock);
  ASSERT_TRUE(p.ok()) << p.status().message();
  Pipeline& pipeline = **p;
  std::vector<Channel*> channels;
  for (Driver* d : drivers) {
    channels.push_back(pipeline.AddChannel(d->source(), d->large_records(), d->ring_slots()));
  }
  // Every participant is counted before the writer starts: alone, it would run virtual time
  // ahead while the drivers' threads are being started (RunLogger does the same).
  for (size_t i = 0; i < drivers.size() + (extra ? 1 : 0); ++i) clock->AddParticipant();
  pipeline.Start();
  std::vector<DriverContext> contexts(drivers.size());
  std::vector<std::thread> threads;
  for (size_t i = 0; i < drivers.size(); ++i) {
    DriverContext& ctx = contexts[i];
    ctx.out = channels[i];
    ctx.clock = clock;
    ctx.stop = stop;
    ctx.note = [&pipeline](MonoTime t, const std::string& text) { pipeline.Note(t, text); };
    threads.emplace_back([&ctx, d = drivers[i], clock] {
      d->Run(ctx);
      ctx.out->Close(clock->Now());
      clock->RemoveParticipant();
    });
  }
  if (extra) {
    threads.emplace_back([&extra, clock] {
      extra();
      clock->RemoveParticipant();
    });
  }
  for (std::thread& t : threads) t.join();
  const Status st = pipeline.StopAndJoin();
  EXPECT_TRUE(st.ok()) << st.message();
}

}  // namespace dgkit::firmware::testing
