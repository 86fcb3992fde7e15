// dglogd's configuration: every rejected key or value is one line with file, line, column and
// key, before any device is touched (issue 4, must-show 6).
#include "dgkit/firmware/config.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace dgkit::firmware {
namespace {

const char* kValid = R"(# a complete payload configuration
[logger]
output_dir = "/var/lib/dglogd/runs"
host = "payload-01"
sync_interval_ms = 100
check_devices = false

[imu]
model = "ADIS16488"
source = 1
spi_device = "/dev/spidev0.0"
dec_rate = 0
dr_chip = "gpiochip0"
dr_line = 17

[gnss]
model = "ublox6"
source = 2
device = "/dev/ttyS1"
baud = 115200
rate_hz = 10

[[gpio]]
name = "pps"
role = "pps"
source = 3
chip = "gpiochip0"
line = 18

[[gpio]]
name = "trigger"
role = "trigger"
source = 4
chip = "gpiochip0"
line = 19
edge = "falling"

[can]
interface = "can0"
source = 10
)";

// kValid with `from` replaced by `to` (which must occur once).
std::string Edit(const std::string& from, const std::string& to) {
  std::string s = kValid;
  const size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) s.replace(at, from.size(), to);
  return s;
}

std::string ErrorOf(const std::string& text) {
  auto c = ParseConfig(text, "dglogd.toml");
  EXPECT_FALSE(c.ok());
  return c.ok() ? "" : c.message();
}

// Found by config_fuzz (docs/robustness.md): toml++'s description quotes what it saw, newline
// included, so a message spanned two lines; it is one line now, the newline written as \n.
TEST(Config, FuzzParseErrorIsOneLine) {
  const std::string m = ErrorOf(Edit("check_devices = false", "check_devices = fals"));
  EXPECT_EQ(m.rfind("dglogd.toml:6:", 0), 0u) << m;
  EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  EXPECT_NE(m.find("\\n"), std::string::npos) << m;
  // A quoted value holding a newline (a TOML escape) is one line too.
  const std::string v = ErrorOf(Edit("model = \"ublox6\"", "model = \"ublox\\n6\""));
  EXPECT_NE(v.find("key 'gnss.model': 'ublox\\n6' is not one of"), std::string::npos) << v;
  EXPECT_EQ(v.find('\n'), std::string::npos) << v;
}

TEST(Config, ValidFileLoadsWithDefaults) {
  auto c = ParseConfig(kValid, "dglogd.toml");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c->logger.output_dir, "/var/lib/dglogd/runs");
  EXPECT_EQ(c->logger.sync_interval_ms, 100);
  EXPECT_EQ(c->logger.segment_max_mb, 256);  // default
  ASSERT_TRUE(c->imu.has_value());
  EXPECT_EQ(c->imu->dr_line, 17);
  EXPECT_EQ(c->imu->spi_stall_us, 10);
  ASSERT_TRUE(c->gnss.has_value());
  EXPECT_EQ(c->gnss->model, GnssModel::kUblox6);
  ASSERT_EQ(c->gpio.size(), 2u);
  EXPECT_EQ(c->gpio[1].edge, EdgeSelect::kFalling);
  EXPECT_EQ(c->gpio[0].edge, EdgeSelect::kRising);
  EXPECT_FALSE(c->trigger_output.has_value());
  const nlohmann::json j = nlohmann::json::parse(c->resolved_json);
  EXPECT_EQ(j["gnss"]["baud"], 115200);
  EXPECT_EQ(j["logger"]["segment_max_s"], 600);
  EXPECT_EQ(j["gpio"][1]["name"], "trigger");
}

TEST(Config, UnknownKeyNamesLineAndKey) {
  EXPECT_EQ(ErrorOf(Edit("rate_hz = 10", "rate_hz = 10\nbaudrate = 9600")),
            "dglogd.toml:22:1: key 'gnss.baudrate': unknown key");
  EXPECT_EQ(ErrorOf(Edit("[can]", "[cam]")).rfind("dglogd.toml:", 0), 0u);
  EXPECT_NE(ErrorOf(Edit("[can]", "[cam]")).find("key 'cam': unknown key"), std::string::npos);
}

TEST(Config, WrongTypeOutOfRangeAndBadChoice) {
  EXPECT_EQ(ErrorOf(Edit("baud = 115200", "baud = \"fast\"")),
            "dglogd.toml:20:8: key 'gnss.baud': expected an integer");
  EXPECT_EQ(ErrorOf(Edit("baud = 115200", "baud = 115201")),
            "dglogd.toml:20:8: key 'gnss.baud': 115201 is not a standard baud rate");
  EXPECT_EQ(ErrorOf(Edit("dec_rate = 0", "dec_rate = 4096")),
            "dglogd.toml:12:12: key 'imu.dec_rate': 4096 is out of range [0, 2048]");
  EXPECT_EQ(ErrorOf(Edit("model = \"ublox6\"", "model = \"sirf\"")),
            "dglogd.toml:17:9: key 'gnss.model': 'sirf' is not one of ublox6, ublox8, ublox9");
  EXPECT_EQ(ErrorOf(Edit("edge = \"falling\"", "edge = \"down\"")),
            "dglogd.toml:36:8: key 'gpio[1].edge': 'down' is not one of both, falling, rising");
  EXPECT_EQ(ErrorOf(Edit("check_devices = false", "check_devices = 1")),
            "dglogd.toml:6:17: key 'logger.check_devices': expected true or false");
  // The nearly-full warning must sit above the guard that stops writing.
  EXPECT_EQ(ErrorOf(Edit("check_devices = false", "check_devices = false\nwarn_free_mb = 150")),
            "dglogd.toml:7:16: key 'logger.warn_free_mb': must be 0 (off) or above min_free_mb "
            "(200)");
  auto ok = ParseConfig(Edit("check_devices = false", "check_devices = false\nwarn_free_mb = 0"),
                        "dglogd.toml");
  ASSERT_TRUE(ok.ok()) << ok.message();
  EXPECT_EQ(ok->logger.warn_free_mb, 0);
  EXPECT_EQ(nlohmann::json::parse(ok->resolved_json)["logger"]["warn_free_mb"], 0);
}

TEST(Config, MissingRequiredKeyNamesItsTable) {
  EXPECT_EQ(ErrorOf(Edit("device = \"/dev/ttyS1\"\n", "")),
            "dglogd.toml:16:1: key 'gnss.device': missing (required)");
  EXPECT_NE(ErrorOf("[gnss]\nmodel = \"ublox8\"\n").find("key 'logger': missing"),
            std::string::npos);
}

TEST(Config, DuplicateSourcesAndLinesAreRejected) {
  EXPECT_EQ(ErrorOf(Edit("source = 4", "source = 2")),
            "dglogd.toml:33:10: key 'gpio[1].source': 2 is used by another device");
  EXPECT_EQ(ErrorOf(Edit("line = 19", "line = 17")),
            "dglogd.toml:35:8: key 'gpio[1].line': gpiochip0 line 17 is already used");
  EXPECT_EQ(ErrorOf(Edit("name = \"trigger\"", "name = \"pps\"")),
            "dglogd.toml:31:8: key 'gpio[1].name': 'pps' is used twice");
}

TEST(Config, MissingDeviceIsFoundByStatOnly) {
  const std::string text = Edit("check_devices = false", "check_devices = true");
  EXPECT_EQ(ErrorOf(text),
            "dglogd.toml:11:14: key 'imu.spi_device': /dev/spidev0.0 does not exist");
}

TEST(Config, SyntaxErrorsAndUnreadableFiles) {
  const std::string e = ErrorOf("[logger\noutput_dir = 1\n");
  EXPECT_EQ(e.rfind("dglogd.toml:1:", 0), 0u) << e;
  auto missing = LoadConfig("/nonexistent/dglogd.toml");
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.message(), "/nonexistent/dglogd.toml: cannot read: no such file");
  auto dir = LoadConfig("/tmp");
  ASSERT_FALSE(dir.ok());
  EXPECT_EQ(dir.message(), "/tmp: is a directory, not a config file");
}

// [gnss] keys of the u-blox driver (docs/dglogd.md, "u-blox driver").
TEST(Config, GnssPortInitialBaudAndAckTimeout) {
  auto c = ParseConfig(kValid, "dglogd.toml");
  ASSERT_TRUE(c.ok()) << c.message();
  EXPECT_EQ(c->gnss->port, GnssPort::kUart1);
  EXPECT_EQ(c->gnss->initial_baud, 9600);
  EXPECT_EQ(c->gnss->ack_timeout_ms, 1000);
  nlohmann::json j = nlohmann::json::parse(c->resolved_json);
  EXPECT_EQ(j["gnss"]["port"], "uart1");
  EXPECT_EQ(j["gnss"]["initial_baud"], 9600);
  EXPECT_EQ(j["gnss"]["ack_timeout_ms"], 1000);
  // A CDC-ACM node is the receiver's USB port unless told otherwise.
  auto usb = ParseConfig(Edit("/dev/ttyS1", "/dev/ttyACM0"), "dglogd.toml");
  ASSERT_TRUE(usb.ok()) << usb.message();
  EXPECT_EQ(usb->gnss->port, GnssPort::kUsb);
  auto set = ParseConfig(Edit("rate_hz = 10",
                              "rate_hz = 10\nport = \"uart2\"\ninitial_baud = 38400\n"
                              "ack_timeout_ms = 250"),
                         "dglogd.toml");
  ASSERT_TRUE(set.ok()) << set.message();
  EXPECT_EQ(set->gnss->port, GnssPort::kUart2);
  EXPECT_EQ(set->gnss->initial_baud, 38400);
  EXPECT_EQ(set->gnss->ack_timeout_ms, 250);
  j = nlohmann::json::parse(set->resolved_json);
  EXPECT_EQ(j["gnss"]["port"], "uart2");
  EXPECT_EQ(ErrorOf(Edit("rate_hz = 10", "rate_hz = 10\nport = \"spi\"")),
            "dglogd.toml:22:8: key 'gnss.port': 'spi' is not one of uart1, uart2, usb");
  EXPECT_EQ(ErrorOf(Edit("rate_hz = 10", "rate_hz = 10\ninitial_baud = 14400")),
            "dglogd.toml:22:16: key 'gnss.initial_baud': 14400 is not a standard baud rate");
  EXPECT_EQ(ErrorOf(Edit("rate_hz = 10", "rate_hz = 10\nack_timeout_ms = 5")),
            "dglogd.toml:22:18: key 'gnss.ack_timeout_ms': 5 is out of range [10, 5000]");
}

}  // namespace
}  // namespace dgkit::firmware
