// Writes a few small valid logs (one record of every type, a rotated run) into a directory,
// as the seed corpus of log_reader_fuzz (docs/log-format.md, section 11).
#include <cstdio>
#include <filesystem>
#include <string>

#include "dgkit/common/log_writer.hpp"

int main(int argc, char** argv) {
  using namespace dgkit::log;
  if (argc != 2) {
    std::fprintf(stderr, "usage: %s CORPUS_DIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  std::filesystem::create_directories(dir);
  WriterOptions o;
  o.directory = dir;
  o.metadata_json = R"({"host":"seed","sources":[{"source":1,"model":"ADIS16488"}]})";
  o.start_mono = dgkit::MonoTime{1'000'000'000};
  o.max_segment_bytes = 600;
  o.sync = false;
  auto w = LogWriter::Open(o);
  if (!w.ok()) {
    std::fprintf(stderr, "%s\n", w.message().c_str());
    return 1;
  }
  const uint8_t words[] = {1, 2, 3, 4};
  const uint8_t ubx[] = {0xB5, 0x62, 0x0D, 0x01, 0x00, 0x00, 0x0E, 0x37};
  const uint8_t can[] = {9, 8, 7};
  StatusRecord s;
  s.sources = {{.source = 1, .drops = 1}};
  s.extra_json = R"({"x":1})";
  const std::vector<std::pair<RecordType, std::vector<uint8_t>>> records = {
      {RecordType::kImuRaw, ImuRaw{.device_id = 1, .data = words}.Encode()},
      {RecordType::kGnssRaw, GnssRaw{.frame = ubx}.Encode()},
      {RecordType::kGpioEvent, GpioEvent{.line = 2, .edge = Edge::kFalling}.Encode()},
      {RecordType::kCanFrame, CanFrame{.can_id = 0x123, .dlc = 3, .data = can}.Encode()},
      {RecordType::kClockSync, ClockSync{.drift_ppb = 1.5}.Encode()},
      {RecordType::kStatus, s.Encode()},
      {RecordType::kNote, Note{.text = "seed"}.Encode()},
  };
  int64_t t = 1'000'000'000;
  for (int round = 0; round < 2; ++round) {
    for (const auto& [type, payload] : records) {
      if (dgkit::Status st = w->Append(type, 0, 1, dgkit::MonoTime{t += 1000}, payload); !st.ok()) {
        std::fprintf(stderr, "%s\n", st.message().c_str());
        return 1;
      }
    }
  }
  if (dgkit::Status st = w->Close(); !st.ok()) {
    std::fprintf(stderr, "%s\n", st.message().c_str());
    return 1;
  }
  std::printf("wrote %llu segments into %s\n",
              static_cast<unsigned long long>(w->counters().segments), dir.c_str());
  return 0;
}
