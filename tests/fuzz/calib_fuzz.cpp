// libFuzzer target for the calibration and event inputs (docs/robustness.md, "Fuzzing"), each
// through the function `dgkit calibrate` / `georef` / `match` / `report` call, on a file. The
// first byte picks the reader:
//   '0' the calibration TOML (calib::ReadCalibration; what it reads writes back and reads back)
//   '1' image events CSV (calib::ReadImageEvents; likewise round-tripped)
//   '2' images.csv (calib::ReadCameraImages)
//   '3' the events CSV of `dgkit events` (calib::ReadCameraEdges)
//   '4' the EOP CSV with `dgkit ba --json` (calib::ReadCalibrationEops; the bytes after a NUL are
//       the JSON)
//   '5' `dgkit calibrate --json` and `dgkit verify --json` (report::ReadCalibrate, ReadVerify)
// Checks: no crash or UB; refusals are one line naming the file.
#include <cstdint>
#include <cstring>
#include <span>

#include "dgkit/calib/calibrate.hpp"
#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/calib/image_match.hpp"
#include "dgkit/report/inputs.hpp"
#include "fuzz_util.hpp"

using dgkit::fuzz::CheckRefusal;
using dgkit::fuzz::WriteTemp;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size < 1) return 0;
  const int kind = dgkit::fuzz::Kind(data[0], 6);
  const std::span<const uint8_t> rest(data + 1, size - 1);
  switch (kind) {
    case 0: {
      const std::string path = WriteTemp("calibration.toml", rest);
      auto cal = dgkit::calib::ReadCalibration(path);
      CheckRefusal(cal, path);
      if (cal.ok()) {
        const std::string again = WriteTemp("calibration-again.toml", std::string_view());
        FUZZ_CHECK(dgkit::calib::WriteCalibration(again, *cal).ok());
        FUZZ_CHECK(dgkit::calib::ReadCalibration(again).ok());
      }
      break;
    }
    case 1: {
      const std::string path = WriteTemp("image_events.csv", rest);
      auto ev = dgkit::calib::ReadImageEvents(path);
      CheckRefusal(ev, path);
      if (ev.ok()) {
        const std::string again = WriteTemp("image_events-again.csv", std::string_view());
        FUZZ_CHECK(dgkit::calib::WriteImageEvents(again, *ev).ok());
        auto back = dgkit::calib::ReadImageEvents(again);
        FUZZ_CHECK(back.ok() && back->size() == ev->size());
      }
      break;
    }
    case 2: {
      const std::string path = WriteTemp("images.csv", rest);
      CheckRefusal(dgkit::calib::ReadCameraImages(path), path);
      break;
    }
    case 3: {
      const std::string path = WriteTemp("events.csv", rest);
      CheckRefusal(dgkit::calib::ReadCameraEdges(path), path);
      break;
    }
    case 4: {
      const uint8_t* nul = static_cast<const uint8_t*>(std::memchr(rest.data(), 0, rest.size()));
      const size_t csv_len = nul ? static_cast<size_t>(nul - rest.data()) : rest.size();
      const std::string csv = WriteTemp("eops.csv", rest.first(csv_len));
      std::string json;
      if (nul) json = WriteTemp("ba.json", rest.subspan(csv_len + 1));
      auto eops = dgkit::calib::ReadCalibrationEops(csv, json);
      if (!eops.ok()) {
        FUZZ_CHECK(eops.message().find('\n') == std::string::npos);
        FUZZ_CHECK(eops.message().find("eops.csv") != std::string::npos ||
                   eops.message().find("ba.json") != std::string::npos);
      }
      break;
    }
    default: {
      const std::string path = WriteTemp("summary.json", rest);
      CheckRefusal(dgkit::report::ReadCalibrate(path), path);
      CheckRefusal(dgkit::report::ReadVerify(path), path);
      break;
    }
  }
  return 0;
}
