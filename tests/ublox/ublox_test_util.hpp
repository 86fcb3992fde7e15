// Helpers of the u-blox emulator and driver tests: temp dirs, framing what the emulator sent,
// synthetic measurement streams, reading a log back.
#pragma once

#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "dgkit/common/log_format.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/ubx.hpp"
#include "dgkit/hal/ublox_emulator.hpp"

namespace dgkit::ublox_testing {

class TempDir {
 public:
  explicit TempDir(const std::string& tag = "ublox") {
    path_ = std::filesystem::temp_directory_path() /
            ("dgkit_" + tag + "_" + std::to_string(getpid()) + "_" + std::to_string(counter_++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::string str() const { return path_.string(); }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }

 private:
  static inline int counter_ = 0;
  std::filesystem::path path_;
};

struct Msg {
  uint8_t cls = 0, id = 0;
  std::vector<uint8_t> payload;
  std::vector<uint8_t> bytes;
};

// Every good frame in `data`, in order.
inline std::vector<Msg> Frames(std::span<const uint8_t> data) {
  std::vector<Msg> out;
  ubx::Framer framer;
  framer.Push(data, [&](const ubx::Frame& f) {
    out.push_back(
        {f.cls, f.id, {f.payload.begin(), f.payload.end()}, {f.bytes.begin(), f.bytes.end()}});
  });
  return out;
}

// A synthetic measurement frame: class/id with `n` payload bytes carrying the counter k.
inline std::vector<uint8_t> CountedFrame(uint8_t cls, uint8_t id, size_t n, uint32_t k) {
  std::vector<uint8_t> payload(n);
  for (size_t i = 0; i < n; ++i) payload[i] = static_cast<uint8_t>((k >> (8 * (i % 4))) + i / 4);
  return *ubx::EncodeFrame(cls, id, payload);
}

// `count` RXM-RAWX-sized frames (16 + 32*8 bytes of payload), one chunk each, the first
// arriving at `first`, then one every `period_ns`.
inline hal::UbxRecording FrameStream(int count, MonoTime first, int64_t period_ns) {
  hal::UbxRecording rec;
  for (int k = 0; k < count; ++k) {
    const std::vector<uint8_t> f = CountedFrame(0x02, 0x15, 16 + 32 * 8, static_cast<uint32_t>(k));
    rec.pieces.push_back({rec.bytes.size(), f.size(), first + k * period_ns});
    rec.bytes.insert(rec.bytes.end(), f.begin(), f.end());
  }
  return rec;
}

struct LogRecord {
  log::RecordType type{};
  uint8_t flags = 0;
  uint16_t source = 0;
  int64_t capture = 0;
  std::vector<uint8_t> payload;
};

struct ReadBack {
  std::vector<LogRecord> records;
  std::vector<LogRecord> gnss;  // gnss_raw records only
  std::vector<std::pair<int64_t, std::string>> notes;
  std::vector<log::StatusRecord> statuses;
  size_t damage = 0;
  bool ok = false;
};

inline ReadBack ReadLog(const std::string& dir) {
  ReadBack out;
  auto r = log::LogReader::Open({dir});
  if (!r.ok()) return out;
  log::Record rec;
  while (r->Next(&rec)) {
    LogRecord lr{rec.type, rec.flags, rec.source, rec.capture.ns,
                 std::vector<uint8_t>(rec.payload.begin(), rec.payload.end())};
    if (rec.type == log::RecordType::kGnssRaw) out.gnss.push_back(lr);
    if (rec.type == log::RecordType::kNote) {
      auto n = log::Note::Decode(rec.payload);
      if (n.ok()) out.notes.emplace_back(rec.capture.ns, std::string(n->text));
    }
    if (rec.type == log::RecordType::kStatus) {
      auto s = log::StatusRecord::Decode(rec.payload);
      if (s.ok()) out.statuses.push_back(*s);
    }
    out.records.push_back(std::move(lr));
  }
  out.damage = r->damage().size();
  out.ok = true;
  return out;
}

}  // namespace dgkit::ublox_testing
