// libFuzzer target for the IMU codecs (docs/imu-codecs.md): the input is (1) parsed as a layout
// file, (2) pushed through the serial framer of the shipped MMQ-G layout and of a big-endian CRC-32
// layout in chunks whose sizes come from the input, with every emitted frame decoded, and (3) taken
// as an ADIS16488 imu_raw data part when it has that length. Aborts if a framer's byte accounting
// is wrong; ASan/UBSan catch the rest.
#include <cstdio>
#include <cstdlib>
#include <span>
#include <string_view>

#include "dgkit/common/adis16488.hpp"
#include "dgkit/common/serial_imu_frame.hpp"
#include "test_paths.hpp"

namespace {

using namespace dgkit;

constexpr std::string_view kCrcLayout = R"({
  "format": "dgkit-serial-imu-layout", "version": 1, "name": "fuzz-crc32-big",
  "status": "synthetic", "frame_length": 24, "sync": ["0x7E"], "byte_order": "big",
  "fields": [
    {"name": "n", "offset": 1, "type": "u24", "quantity": "counter"},
    {"name": "x", "offset": 4, "type": "f32", "unit": "deg/s", "quantity": "gyro_rate_x"},
    {"name": "y", "offset": 8, "type": "i32", "scale": 1e-6, "unit": "deg/s", "quantity": "gyro_rate_y"},
    {"name": "z", "offset": 12, "type": "i16", "unit": "deg/h", "quantity": "gyro_rate_z"},
    {"name": "t", "offset": 14, "type": "i8", "unit": "degC", "quantity": "temperature"},
    {"name": "aux", "offset": 15, "type": "u8", "quantity": "other"}
  ],
  "checksum": {"kind": "crc32", "start": 0, "end": 20, "offset": 20}
})";

const serial_imu::Layout& Layout(int which) {
  static const serial_imu::Layout mmq = [] {
    auto l = serial_imu::LoadLayout(DGKIT_SOURCE_DIR + "/common/layouts/mmq-g.assumed.json");
    if (!l.ok()) {
      std::fprintf(stderr, "%s\n", l.message().c_str());
      std::abort();
    }
    return *l;
  }();
  static const serial_imu::Layout crc = [] {
    auto l = serial_imu::ParseLayout(kCrcLayout, "fuzz-crc32-big");
    if (!l.ok()) {
      std::fprintf(stderr, "%s\n", l.message().c_str());
      std::abort();
    }
    return *l;
  }();
  return which == 0 ? mmq : crc;
}

void RunFramer(const serial_imu::Layout& layout, std::span<const uint8_t> data) {
  serial_imu::Framer framer(layout);
  size_t pos = 0;
  size_t i = 0;
  while (pos < data.size()) {
    const size_t len = std::min<size_t>(1 + data[i++ % data.size()] % 64, data.size() - pos);
    framer.Push(data.subspan(pos, len), [&](const serial_imu::FrameView& fv) {
      if (fv.bytes.size() != layout.frame_length) std::abort();
      (void)serial_imu::DecodeFrame(layout, fv.bytes);
    });
    pos += len;
  }
  framer.Finish();
  const auto& k = framer.counters();
  if (k.bytes != data.size() ||
      k.frames * layout.frame_length + k.garbage_bytes + k.truncated_tail_bytes != k.bytes) {
    std::abort();
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::span<const uint8_t> in(data, size);
  (void)serial_imu::ParseLayout(std::string_view(reinterpret_cast<const char*>(data), size),
                                "fuzz.json");
  RunFramer(Layout(0), in);
  RunFramer(Layout(1), in);
  if (size == adis16488::kSampleByteCount) {
    auto w = adis16488::SampleWordsFromBytes(in);
    if (!w.ok()) std::abort();
    if (adis16488::EncodeSample(adis16488::DecodeSample(*w)) != *w) std::abort();
  }
  return 0;
}
