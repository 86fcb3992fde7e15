// libFuzzer target for the POS and IMU imports and the payload file (docs/robustness.md,
// "Fuzzing"), each through the function `dgkit pos` / `calibrate` / `georef` / `report` call, on
// a file. The first byte picks the reader:
//   '0' RTKLIB .pos (gnss::ReadPos, `dgkit pos --lc`)
//   '1' 7-column increment text (ins::ReadIncrementText, `--imu`)
//   '2' raw-rate text (ins::ReadRateText, `--imu-format rates`)
//   '3' dgkit POS CSV (pos::ReadCsv)
//   '4' a POS by its content, binary or CSV (report::ReadPosAuto; pos::ReadBinary)
//   '5' the payload TOML (pos::ReadPayload) and an --imu-preset table (pos::ReadImuTable)
//   '6' the map frame TOML (pos::ReadMapFrame) and an --origin text (pos::ParseMapOrigin)
//   '7' SBET (pos::ReadSbet)
// Checks: no crash or UB; refusals are one line naming the file; a trajectory read has
// increasing times.
#include <cstdint>
#include <span>
#include <string_view>

#include "dgkit/gnss/solution_io.hpp"
#include "dgkit/ins/imu_text.hpp"
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/pos/payload.hpp"
#include "dgkit/pos/pos_io.hpp"
#include "dgkit/report/report.hpp"
#include "fuzz_util.hpp"

using dgkit::fuzz::CheckRefusal;
using dgkit::fuzz::WriteTemp;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = dgkit::fuzz::Kind(data[0], 8);
  const std::span<const uint8_t> rest(data + 1, size - 1);
  switch (kind) {
    case 0: {
      const std::string path = WriteTemp("fuzz.pos", rest);
      CheckRefusal(dgkit::gnss::ReadPos(path), path);
      break;
    }
    case 1: {
      const std::string path = WriteTemp("imu.txt", rest);
      CheckRefusal(dgkit::ins::ReadIncrementText(path), path);
      break;
    }
    case 2: {
      const std::string path = WriteTemp("rates.txt", rest);
      CheckRefusal(dgkit::ins::ReadRateText(path), path);
      break;
    }
    case 3: {
      const std::string path = WriteTemp("pos.csv", rest);
      CheckRefusal(dgkit::pos::ReadCsv(path), path);
      break;
    }
    case 4: {
      const std::string path = WriteTemp("pos.bin", rest);
      CheckRefusal(dgkit::report::ReadPosAuto(path), path);
      CheckRefusal(dgkit::pos::ReadBinary(path), path);
      break;
    }
    case 5: {
      const std::string path = WriteTemp("payload.toml", rest);
      CheckRefusal(dgkit::pos::ReadPayload(path), path);
      CheckRefusal(dgkit::pos::ReadImuTable(path), path);
      break;
    }
    case 6: {
      const std::string path = WriteTemp("frame.toml", rest);
      CheckRefusal(dgkit::pos::ReadMapFrame(path), path);
      (void)dgkit::pos::ParseMapOrigin(
          std::string(reinterpret_cast<const char*>(rest.data()), rest.size()));
      break;
    }
    default: {
      const std::string path = WriteTemp("fuzz.sbet", rest);
      CheckRefusal(dgkit::pos::ReadSbet(path, 2400), path);
      break;
    }
  }
  return 0;
}
