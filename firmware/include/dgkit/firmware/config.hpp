// dglogd's configuration: one TOML file (docs/dglogd.md, "Configuration"), validated completely
// on load with file, line, column and key for every rejected key or value, before any device
// is touched.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/common/error.hpp"

namespace dgkit::firmware {

struct LoggerConfig {
  std::string output_dir;
  std::string host;  // default: gethostname()
  int64_t sync_interval_ms = 200;
  int64_t segment_max_mb = 256;
  int64_t segment_max_s = 600;
  int64_t min_free_mb = 200;
  int64_t warn_free_mb = 1024;  // a note when the free space falls below this (0: never)
  std::string status_socket = "/run/dglogd/status.sock";
  bool check_devices = true;
};

enum class ImuModel { kAdis16488, kSerial };

struct ImuConfig {
  ImuModel model = ImuModel::kAdis16488;
  uint16_t source = 1;
  std::string spi_device;
  int64_t spi_speed_hz = 1'000'000;
  int64_t spi_stall_us = 10;
  int64_t dec_rate = 0;
  int64_t dr_pin = 2;
  std::string dr_chip;
  int64_t dr_line = -1;
  std::string serial_device;
  int64_t serial_baud = 460'800;
  std::string layout;
};

enum class GnssModel { kUblox6, kUblox8, kUblox9 };
// The receiver port the logger is wired to (values: the CFG-PRT port ids).
enum class GnssPort : uint8_t { kUart1 = 1, kUart2 = 2, kUsb = 3 };

struct GnssConfig {
  GnssModel model = GnssModel::kUblox8;
  uint16_t source = 2;
  std::string device;
  int64_t baud = 115'200;
  int64_t rate_hz = 10;
  bool configure = true;
  GnssPort port = GnssPort::kUart1;  // default: usb for /dev/ttyACM*, else uart1
  int64_t initial_baud = 9'600;      // the receiver's speed before dglogd sets `baud`
  int64_t ack_timeout_ms = 1'000;
};

enum class GpioRole { kPps, kTrigger, kHotshoe, kOther };
enum class EdgeSelect { kRising, kFalling, kBoth };

struct GpioConfig {
  std::string name;
  GpioRole role = GpioRole::kOther;
  uint16_t source = 0;
  std::string chip;
  int64_t line = -1;
  EdgeSelect edge = EdgeSelect::kRising;
  bool active_low = false;
};

struct TriggerOutputConfig {
  std::string chip;
  int64_t line = -1;
  int64_t interval_ms = 500;
  int64_t pulse_ms = 10;
  uint16_t source = 0;
};

struct CanConfig {
  std::string interface;
  uint16_t source = 0;
};

struct DaemonConfig {
  std::string path;  // the file it came from
  LoggerConfig logger;
  std::optional<ImuConfig> imu;
  std::optional<GnssConfig> gnss;
  std::vector<GpioConfig> gpio;
  std::optional<TriggerOutputConfig> trigger_output;
  std::optional<CanConfig> can;
  std::string resolved_json;  // the whole configuration after defaults, for the log header
};

// Loads and validates. The error is one line "FILE:LINE:COLUMN: key 'a.b': reason"
// (or "FILE: reason" when the file cannot be read or parsed at all).
Result<DaemonConfig> LoadConfig(const std::string& path);
Result<DaemonConfig> ParseConfig(const std::string& text, const std::string& path);
// The whole configuration as one JSON object (what resolved_json holds), for configurations built
// in code (replay).
std::string ConfigToJson(const DaemonConfig& config);

}  // namespace dgkit::firmware
