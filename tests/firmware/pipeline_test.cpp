// dglogd's pipeline (firmware/include/dgkit/firmware/pipeline.hpp): rings → one writer → log,
// on a virtual clock, read back with the log reader.
#include "dgkit/firmware/pipeline.hpp"

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <thread>

#include "dgkit/common/log_reader.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::firmware {
namespace {

namespace fs = std::filesystem;

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("dgkit_pipeline_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    fs::remove_all(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string str() const { return path_.string(); }

 private:
  static inline int counter_ = 0;
  fs::path path_;
};

struct ReadBack {
  std::vector<log::RecordType> types;
  std::vector<uint16_t> sources;
  std::vector<int64_t> captures;
  std::vector<std::vector<uint8_t>> payloads;
  std::vector<log::StatusRecord> statuses;
  std::vector<std::string> notes;
  size_t damage = 0;
};

ReadBack Read(const std::string& dir) {
  ReadBack out;
  auto r = log::LogReader::Open({dir});
  EXPECT_TRUE(r.ok()) << r.status().message();
  if (!r.ok()) return out;
  log::Record rec;
  while (r->Next(&rec)) {
    out.types.push_back(rec.type);
    out.sources.push_back(rec.source);
    out.captures.push_back(rec.capture.ns);
    out.payloads.emplace_back(rec.payload.begin(), rec.payload.end());
    if (rec.type == log::RecordType::kStatus) {
      auto s = log::StatusRecord::Decode(rec.payload);
      EXPECT_TRUE(s.ok());
      if (s.ok()) out.statuses.push_back(*s);
    }
    if (rec.type == log::RecordType::kNote) {
      auto n = log::Note::Decode(rec.payload);
      EXPECT_TRUE(n.ok());
      if (n.ok()) out.notes.emplace_back(n->text);
    }
  }
  out.damage = r->damage().size();
  return out;
}

PipelineOptions ReplayOptions(const std::string& dir) {
  PipelineOptions o;
  o.writer.directory = dir;
  o.writer.sync = false;
  o.writer.start_mono = MonoTime{1'000'000'000};
  o.writer_idle_ns = 50'000'000;
  o.min_free_bytes = 0;
  o.capture_watermark = true;
  return o;
}

// A producer that emits `n` records every `period_ns` from `t0`, with a counter payload.
void Produce(hal::VirtualClock* clock, Channel* ch, int64_t t0, int64_t period_ns, int n,
             size_t payload_bytes) {
  std::vector<uint8_t> payload(payload_bytes);
  for (int k = 0; k < n; ++k) {
    const MonoTime t{t0 + k * period_ns};
    clock->SleepUntil(t);
    for (size_t i = 0; i < payload.size(); ++i) payload[i] = static_cast<uint8_t>(k + i);
    ch->Emit(log::RecordType::kImuRaw, 0, t, payload);
  }
}

TEST(Pipeline, MergesSourcesInCaptureOrderAndCountsEveryRecord) {
  TempDir dir;
  hal::VirtualClock clock(MonoTime{1'000'000'000});
  auto p = Pipeline::Create(ReplayOptions(dir.str()), &clock);
  ASSERT_TRUE(p.ok()) << p.status().message();
  Channel* imu = (*p)->AddChannel(1, false, 1024);
  Channel* gnss = (*p)->AddChannel(2, true, 64);
  clock.AddParticipant();  // the producers, counted before any thread runs
  clock.AddParticipant();
  (*p)->Start();
  std::thread a([&] {
    Produce(&clock, imu, 1'000'000'000, 406'504, 20'000, 56);  // ADIS at 2460 Hz, 8.1 s
    clock.RemoveParticipant();
  });
  std::thread b([&] {
    Produce(&clock, gnss, 1'000'100'000, 100'000'000, 80, 3000);  // 3 kB frames at 10 Hz
    clock.RemoveParticipant();
  });
  (*p)->Note(MonoTime{3'000'000'000}, "hello");
  a.join();
  b.join();
  ASSERT_TRUE((*p)->StopAndJoin().ok());

  const ReadBack rb = Read(dir.str());
  EXPECT_EQ(rb.damage, 0u);
  size_t n_imu = 0, n_gnss = 0;
  for (size_t i = 0; i < rb.types.size(); ++i) {
    if (i > 0) {
      EXPECT_LE(rb.captures[i - 1], rb.captures[i]) << "record " << i;
    }
    if (rb.sources[i] == 1) {
      EXPECT_EQ(rb.payloads[i].size(), 56u);
      EXPECT_EQ(rb.payloads[i][0], static_cast<uint8_t>(n_imu));
      EXPECT_EQ(rb.captures[i], 1'000'000'000 + static_cast<int64_t>(n_imu) * 406'504);
      ++n_imu;
    }
    if (rb.sources[i] == 2) {
      EXPECT_EQ(rb.payloads[i].size(), 3000u);
      ++n_gnss;
    }
  }
  EXPECT_EQ(n_imu, 20'000u);
  EXPECT_EQ(n_gnss, 80u);
  ASSERT_EQ(rb.notes.size(), 1u);
  EXPECT_EQ(rb.notes[0], "hello");
  // A status record about every second of capture time (8 s), and the last one counts all.
  EXPECT_GE(rb.statuses.size(), 8u);
  const log::StatusRecord& last = rb.statuses.back();
  ASSERT_EQ(last.sources.size(), 2u);
  EXPECT_EQ(last.sources[0].records, 20'000u);
  EXPECT_EQ(last.sources[1].records, 80u);
  EXPECT_EQ(last.sources[0].ring_overflows, 0u);
  EXPECT_EQ(last.sources[0].drops, 0u);
}

TEST(Pipeline, ReplayGivesTheSameRecordStreamEveryTime) {
  std::vector<std::vector<uint8_t>> first;
  for (int run = 0; run < 3; ++run) {
    TempDir dir;
    hal::VirtualClock clock(MonoTime{1'000'000'000});
    auto p = Pipeline::Create(ReplayOptions(dir.str()), &clock);
    ASSERT_TRUE(p.ok());
    Channel* c1 = (*p)->AddChannel(1, false, 4096);
    Channel* c2 = (*p)->AddChannel(2, false, 4096);
    clock.AddParticipant();
    clock.AddParticipant();
    (*p)->Start();
    // Equal capture times across sources: the tie order must not depend on thread timing.
    std::thread a([&] {
      Produce(&clock, c1, 1'000'000'000, 1'000'000, 3000, 16);
      clock.RemoveParticipant();
    });
    std::thread b([&] {
      Produce(&clock, c2, 1'000'000'000, 2'000'000, 1500, 8);
      clock.RemoveParticipant();
    });
    a.join();
    b.join();
    ASSERT_TRUE((*p)->StopAndJoin().ok());
    const ReadBack rb = Read(dir.str());
    std::vector<uint8_t> flat;
    for (size_t i = 0; i < rb.types.size(); ++i) {
      if (rb.types[i] == log::RecordType::kStatus) continue;  // holds the free disk space
      flat.push_back(static_cast<uint8_t>(rb.sources[i]));
      for (int s = 0; s < 8; ++s) flat.push_back(static_cast<uint8_t>(rb.captures[i] >> (8 * s)));
      flat.insert(flat.end(), rb.payloads[i].begin(), rb.payloads[i].end());
    }
    EXPECT_EQ(rb.types.size() - rb.statuses.size(), 4500u);
    if (run == 0) {
      first = {flat};
    } else {
      EXPECT_TRUE(flat == first[0]) << "run " << run << " differs";
    }
  }
}

TEST(Pipeline, FullRingAndOversizedPayloadAreCountedNeverSilent) {
  TempDir dir;
  hal::VirtualClock clock(MonoTime{1'000'000'000});
  auto p = Pipeline::Create(ReplayOptions(dir.str()), &clock);
  ASSERT_TRUE(p.ok());
  Channel* c = (*p)->AddChannel(1, false, 16);
  // Not started: nothing drains, the 17th record overflows.
  std::vector<uint8_t> pl(8, 1);
  int accepted = 0;
  for (int k = 0; k < 20; ++k) {
    accepted += c->Emit(log::RecordType::kImuRaw, 0, MonoTime{1'000'000'000 + k}, pl) ? 1 : 0;
  }
  std::vector<uint8_t> big(kSmallPayloadBytes + 1);
  EXPECT_FALSE(c->Emit(log::RecordType::kImuRaw, 0, MonoTime{1'000'000'100}, big));
  EXPECT_EQ(accepted, 16);
  EXPECT_EQ(c->stats().ring_overflows.load(), 4u);
  EXPECT_EQ(c->stats().drops.load(), 1u);
  (*p)->Start();
  ASSERT_TRUE((*p)->StopAndJoin().ok());
  const ReadBack rb = Read(dir.str());
  ASSERT_FALSE(rb.statuses.empty());
  EXPECT_EQ(rb.statuses.back().sources[0].records, 16u);
  EXPECT_EQ(rb.statuses.back().sources[0].ring_overflows, 4u);
  EXPECT_EQ(rb.statuses.back().sources[0].drops, 1u);
}

TEST(Pipeline, LowDiskGuardStopsWritingKeepsTheFileValidAndReportsTheError) {
  TempDir dir;
  hal::VirtualClock clock(MonoTime{1'000'000'000});
  PipelineOptions o = ReplayOptions(dir.str());
  o.min_free_bytes = UINT64_MAX;  // no disk has that much free: the guard trips at once
  auto p = Pipeline::Create(o, &clock);
  ASSERT_TRUE(p.ok());
  Channel* c = (*p)->AddChannel(1, false, 1024);
  clock.AddParticipant();
  (*p)->Start();
  std::thread a([&] {
    Produce(&clock, c, 1'000'000'000, 1'000'000, 500, 16);
    clock.RemoveParticipant();
  });
  a.join();
  const Status st = (*p)->StopAndJoin();
  EXPECT_FALSE(st.ok());
  EXPECT_NE(st.message().find("guard"), std::string::npos) << st.message();
  const PipelineStatus ps = (*p)->status();
  EXPECT_FALSE(ps.writing);
  EXPECT_NE(ps.error.find("free disk space"), std::string::npos);
  EXPECT_EQ(ps.records_dropped_after_stop, 500u) << "every record after the stop is counted";
  // What was written (the header) stays a valid, readable log.
  const ReadBack rb = Read(dir.str());
  EXPECT_EQ(rb.damage, 0u);
  EXPECT_EQ(std::count(rb.sources.begin(), rb.sources.end(), 1), 0);
}

}  // namespace
}  // namespace dgkit::firmware
