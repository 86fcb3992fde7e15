// libFuzzer target for dglogd's TOML configuration (docs/dglogd.md; docs/robustness.md,
// "Fuzzing"): the input is the file firmware::LoadConfig reads, what `dglogd --config` and
// `dglogd --check-config` call. Checks: no crash or UB; a refusal is one line naming the file.
// The serial IMU layout the firmware loads has its own target (tests/imu/serial_imu_fuzz.cpp).
#include <cstdint>
#include <span>

#include "dgkit/firmware/config.hpp"
#include "fuzz_util.hpp"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = dgkit::fuzz::WriteTemp("dglogd.toml", std::span(data, size));
  dgkit::fuzz::CheckRefusal(dgkit::firmware::LoadConfig(path), path);
  return 0;
}
