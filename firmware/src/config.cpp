#include "dgkit/firmware/config.hpp"
#include "dgkit/common/one_line.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <toml++/toml.h>
#include <fstream>
#include <map>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>

#include "dgkit/firmware/devices.hpp"

namespace dgkit::firmware {
namespace {

// Thrown inside the parser only, caught in ParseConfig: one rejected key or value.
struct Rejected {
  std::string message;
};

std::string Where(const std::string& file, const toml::source_region& src) {
  return file + ":" + std::to_string(src.begin.line) + ":" + std::to_string(src.begin.column);
}

// A TOML table being read: every key read is marked, and Finish() rejects the rest.
class TableReader {
 public:
  TableReader(const std::string& file, const toml::table& table, std::string prefix)
      : file_(file), table_(table), prefix_(std::move(prefix)) {}

  [[noreturn]] void Reject(const toml::node* node, const std::string& key,
                           const std::string& reason) const {
    const toml::source_region& src = node ? node->source() : table_.source();
    throw Rejected{Where(file_, src) + ": key '" + Full(key) + "': " + reason};
  }

  const toml::node* Find(const std::string& key) {
    used_.insert(key);
    return table_.get(key);
  }

  std::optional<std::string> String(const std::string& key, bool required = false) {
    const toml::node* n = Find(key);
    if (!n) {
      if (required) Reject(nullptr, key, "missing (required)");
      return std::nullopt;
    }
    const auto* s = n->as_string();
    if (!s) Reject(n, key, "expected a string");
    if (s->get().empty()) Reject(n, key, "must not be empty");
    return s->get();
  }

  std::optional<int64_t> Int(const std::string& key, int64_t lo, int64_t hi,
                             bool required = false) {
    const toml::node* n = Find(key);
    if (!n) {
      if (required) Reject(nullptr, key, "missing (required)");
      return std::nullopt;
    }
    const auto* i = n->as_integer();
    if (!i) Reject(n, key, "expected an integer");
    const int64_t v = i->get();
    if (v < lo || v > hi) {
      Reject(n, key,
             std::to_string(v) + " is out of range [" + std::to_string(lo) + ", " +
                 std::to_string(hi) + "]");
    }
    return v;
  }

  std::optional<bool> Bool(const std::string& key) {
    const toml::node* n = Find(key);
    if (!n) return std::nullopt;
    const auto* b = n->as_boolean();
    if (!b) Reject(n, key, "expected true or false");
    return b->get();
  }

  template <typename E>
  std::optional<E> Enum(const std::string& key, const std::map<std::string, E>& names,
                        bool required = false) {
    const toml::node* n = table_.get(key);
    const std::optional<std::string> s = String(key, required);
    if (!s) return std::nullopt;
    const auto it = names.find(*s);
    if (it == names.end()) {
      std::string choices;
      for (const auto& [name, value] : names) choices += (choices.empty() ? "" : ", ") + name;
      Reject(n, key, "'" + *s + "' is not one of " + choices);
    }
    return it->second;
  }

  // The device node must exist (stat(2) only: nothing is opened).
  void CheckDevice(const std::string& key, const std::string& path, bool check) const {
    if (!check) return;
    struct stat st {};
    if (::stat(path.c_str(), &st) != 0) Reject(table_.get(key), key, path + " does not exist");
  }

  void Finish() const {
    for (const auto& [key, node] : table_) {
      const std::string k(key.str());
      if (!used_.count(k)) {
        throw Rejected{Where(file_, key.source()) + ": key '" + Full(k) + "': unknown key"};
      }
    }
  }

  const toml::table& table() const { return table_; }
  std::string Full(const std::string& key) const {
    return prefix_.empty() ? key : prefix_ + "." + key;
  }

 private:
  const std::string& file_;
  const toml::table& table_;
  std::string prefix_;
  std::set<std::string> used_;
};

const toml::table* SubTable(TableReader& root, const std::string& key) {
  const toml::node* n = root.Find(key);
  if (!n) return nullptr;
  const toml::table* t = n->as_table();
  if (!t) root.Reject(n, key, "expected a table [" + key + "]");
  return t;
}

uint16_t Source(TableReader& t, std::set<int64_t>* used_sources) {
  const int64_t v = *t.Int("source", 1, 65535, true);
  if (!used_sources->insert(v).second) {
    t.Reject(t.table().get("source"), "source", std::to_string(v) + " is used by another device");
  }
  return static_cast<uint16_t>(v);
}

bool IsStandardBaud(int64_t b) {
  for (int64_t s : {9600, 19200, 38400, 57600, 115200, 230400, 460800, 921600}) {
    if (b == s) return true;
  }
  return false;
}

std::string DefaultHost() {
  char buf[256] = {};
  if (gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

DaemonConfig Parse(const toml::table& root_table, const std::string& path) {
  DaemonConfig c;
  c.path = path;
  TableReader root(path, root_table, "");
  std::set<int64_t> sources;
  std::set<std::pair<std::string, int64_t>> lines;  // (chip, line) in use
  auto claim_line = [&](TableReader& t, const std::string& chip, int64_t line, const char* key) {
    if (!lines.insert({chip, line}).second) {
      t.Reject(t.table().get(key), key,
               chip + " line " + std::to_string(line) + " is already used");
    }
  };

  const toml::table* logger = SubTable(root, "logger");
  if (!logger) root.Reject(nullptr, "logger", "missing (required table [logger])");
  {
    TableReader t(path, *logger, "logger");
    LoggerConfig& l = c.logger;
    l.output_dir = *t.String("output_dir", true);
    l.host = t.String("host").value_or(DefaultHost());
    l.sync_interval_ms = t.Int("sync_interval_ms", 1, 10'000).value_or(l.sync_interval_ms);
    l.segment_max_mb = t.Int("segment_max_mb", 1, 4096).value_or(l.segment_max_mb);
    l.segment_max_s = t.Int("segment_max_s", 0, 86'400).value_or(l.segment_max_s);
    if (l.segment_max_s != 0 && l.segment_max_s < 10) {
      t.Reject(logger->get("segment_max_s"), "segment_max_s", "must be 0 (off) or at least 10");
    }
    l.min_free_mb = t.Int("min_free_mb", 0, 1'000'000).value_or(l.min_free_mb);
    l.warn_free_mb = t.Int("warn_free_mb", 0, 1'000'000).value_or(l.warn_free_mb);
    if (l.warn_free_mb != 0 && l.warn_free_mb <= l.min_free_mb) {
      t.Reject(logger->get("warn_free_mb"), "warn_free_mb",
               "must be 0 (off) or above min_free_mb (" + std::to_string(l.min_free_mb) + ")");
    }
    l.status_socket = t.String("status_socket").value_or(l.status_socket);
    l.check_devices = t.Bool("check_devices").value_or(true);
    t.Finish();
  }
  const bool check = c.logger.check_devices;

  if (const toml::table* imu = SubTable(root, "imu")) {
    TableReader t(path, *imu, "imu");
    ImuConfig i;
    i.model = *t.Enum<ImuModel>(
        "model", {{"ADIS16488", ImuModel::kAdis16488}, {"serial", ImuModel::kSerial}}, true);
    i.source = Source(t, &sources);
    if (i.model == ImuModel::kAdis16488) {
      i.spi_device = *t.String("spi_device", true);
      t.CheckDevice("spi_device", i.spi_device, check);
      i.spi_speed_hz = t.Int("spi_speed_hz", 10'000, 15'000'000).value_or(i.spi_speed_hz);
      i.spi_stall_us = t.Int("spi_stall_us", 0, 1000).value_or(i.spi_stall_us);
      i.dec_rate = t.Int("dec_rate", 0, 2048).value_or(i.dec_rate);
      i.dr_pin = t.Int("dr_pin", 1, 4).value_or(i.dr_pin);
      i.dr_chip = *t.String("dr_chip", true);
      t.CheckDevice("dr_chip", "/dev/" + i.dr_chip,
                    check && i.dr_chip.find('/') == std::string::npos);
      i.dr_line = *t.Int("dr_line", 0, 1023, true);
      claim_line(t, i.dr_chip, i.dr_line, "dr_line");
    } else {
      i.serial_device = *t.String("serial_device", true);
      t.CheckDevice("serial_device", i.serial_device, check);
      i.serial_baud = t.Int("serial_baud", 9600, 921'600).value_or(i.serial_baud);
      if (!IsStandardBaud(i.serial_baud)) {
        t.Reject(imu->get("serial_baud"), "serial_baud",
                 std::to_string(i.serial_baud) + " is not a standard baud rate");
      }
      i.layout = *t.String("layout", true);
      t.CheckDevice("layout", i.layout, true);  // a file the daemon needs whatever the mode
    }
    t.Finish();
    c.imu = i;
  }

  if (const toml::table* gnss = SubTable(root, "gnss")) {
    TableReader t(path, *gnss, "gnss");
    GnssConfig g;
    g.model = *t.Enum<GnssModel>("model",
                                 {{"ublox6", GnssModel::kUblox6},
                                  {"ublox8", GnssModel::kUblox8},
                                  {"ublox9", GnssModel::kUblox9}},
                                 true);
    g.source = Source(t, &sources);
    g.device = *t.String("device", true);
    const bool usb = g.device.rfind("usb:", 0) == 0;
    if (usb && !ParseUsbDeviceSpec(g.device)) {
      t.Reject(gnss->get("device"), "device",
               "'" + g.device + "' is not usb:VVVV[:PPPP|*[:SERIAL]] (hexadecimal USB ids)");
    }
    if (!usb) t.CheckDevice("device", g.device, check);
    g.baud = t.Int("baud", 9600, 921'600).value_or(g.baud);
    if (!IsStandardBaud(g.baud)) {
      t.Reject(gnss->get("baud"), "baud", std::to_string(g.baud) + " is not a standard baud rate");
    }
    g.rate_hz = t.Int("rate_hz", 1, 20).value_or(g.rate_hz);
    g.configure = t.Bool("configure").value_or(true);
    const bool cdc_acm = g.device.rfind("/dev/ttyACM", 0) == 0 || usb;
    g.port = t.Enum<GnssPort>("port", {{"uart1", GnssPort::kUart1},
                                       {"uart2", GnssPort::kUart2},
                                       {"usb", GnssPort::kUsb}})
                 .value_or(cdc_acm ? GnssPort::kUsb : GnssPort::kUart1);
    g.initial_baud = t.Int("initial_baud", 9600, 921'600).value_or(g.initial_baud);
    if (!IsStandardBaud(g.initial_baud)) {
      t.Reject(gnss->get("initial_baud"), "initial_baud",
               std::to_string(g.initial_baud) + " is not a standard baud rate");
    }
    g.ack_timeout_ms = t.Int("ack_timeout_ms", 10, 5000).value_or(g.ack_timeout_ms);
    t.Finish();
    c.gnss = g;
  }

  if (const toml::node* n = root.Find("gpio")) {
    const toml::array* arr = n->as_array();
    if (!arr || !arr->is_array_of_tables()) root.Reject(n, "gpio", "expected [[gpio]] tables");
    std::set<std::string> names;
    for (size_t k = 0; k < arr->size(); ++k) {
      const toml::table& tbl = *arr->get(k)->as_table();
      TableReader t(path, tbl, "gpio[" + std::to_string(k) + "]");
      GpioConfig g;
      g.name = *t.String("name", true);
      if (!names.insert(g.name).second)
        t.Reject(tbl.get("name"), "name", "'" + g.name + "' is used twice");
      g.role = *t.Enum<GpioRole>("role",
                                 {{"pps", GpioRole::kPps},
                                  {"trigger", GpioRole::kTrigger},
                                  {"hotshoe", GpioRole::kHotshoe},
                                  {"other", GpioRole::kOther}},
                                 true);
      g.source = Source(t, &sources);
      g.chip = *t.String("chip", true);
      t.CheckDevice("chip", "/dev/" + g.chip, check && g.chip.find('/') == std::string::npos);
      g.line = *t.Int("line", 0, 1023, true);
      claim_line(t, g.chip, g.line, "line");
      g.edge = t.Enum<EdgeSelect>("edge", {{"rising", EdgeSelect::kRising},
                                           {"falling", EdgeSelect::kFalling},
                                           {"both", EdgeSelect::kBoth}})
                   .value_or(EdgeSelect::kRising);
      g.active_low = t.Bool("active_low").value_or(false);
      t.Finish();
      c.gpio.push_back(g);
    }
  }

  if (const toml::table* trig = SubTable(root, "trigger_output")) {
    TableReader t(path, *trig, "trigger_output");
    TriggerOutputConfig o;
    o.chip = *t.String("chip", true);
    t.CheckDevice("chip", "/dev/" + o.chip, check && o.chip.find('/') == std::string::npos);
    o.line = *t.Int("line", 0, 1023, true);
    claim_line(t, o.chip, o.line, "line");
    o.interval_ms = t.Int("interval_ms", 50, 60'000).value_or(o.interval_ms);
    o.pulse_ms = t.Int("pulse_ms", 1, 1000).value_or(o.pulse_ms);
    if (o.pulse_ms >= o.interval_ms) {
      t.Reject(trig->get("pulse_ms"), "pulse_ms", "must be shorter than interval_ms");
    }
    o.source = Source(t, &sources);
    t.Finish();
    c.trigger_output = o;
  }

  if (const toml::table* can = SubTable(root, "can")) {
    TableReader t(path, *can, "can");
    CanConfig cc;
    cc.interface = *t.String("interface", true);
    if (cc.interface.size() >= 16)
      t.Reject(can->get("interface"), "interface", "longer than 15 characters");
    cc.source = Source(t, &sources);
    t.Finish();
    c.can = cc;
  }
  root.Finish();
  return c;
}

}  // namespace

std::string ConfigToJson(const DaemonConfig& c) {
  nlohmann::json j;
  const LoggerConfig& l = c.logger;
  j["logger"] = {{"output_dir", l.output_dir},
                 {"host", l.host},
                 {"sync_interval_ms", l.sync_interval_ms},
                 {"segment_max_mb", l.segment_max_mb},
                 {"segment_max_s", l.segment_max_s},
                 {"min_free_mb", l.min_free_mb},
                 {"warn_free_mb", l.warn_free_mb},
                 {"status_socket", l.status_socket},
                 {"check_devices", l.check_devices}};
  if (c.imu) {
    const ImuConfig& i = *c.imu;
    if (i.model == ImuModel::kAdis16488) {
      j["imu"] = {{"model", "ADIS16488"},
                  {"source", i.source},
                  {"spi_device", i.spi_device},
                  {"spi_speed_hz", i.spi_speed_hz},
                  {"spi_stall_us", i.spi_stall_us},
                  {"dec_rate", i.dec_rate},
                  {"dr_pin", i.dr_pin},
                  {"dr_chip", i.dr_chip},
                  {"dr_line", i.dr_line}};
    } else {
      j["imu"] = {{"model", "serial"},
                  {"source", i.source},
                  {"serial_device", i.serial_device},
                  {"serial_baud", i.serial_baud},
                  {"layout", i.layout}};
    }
  }
  if (c.gnss) {
    const GnssConfig& g = *c.gnss;
    static const char* kModels[] = {"ublox6", "ublox8", "ublox9"};
    j["gnss"] = {{"model", kModels[static_cast<int>(g.model)]},
                 {"source", g.source},
                 {"device", g.device},
                 {"baud", g.baud},
                 {"rate_hz", g.rate_hz},
                 {"configure", g.configure},
                 {"port", g.port == GnssPort::kUsb     ? "usb"
                          : g.port == GnssPort::kUart2 ? "uart2"
                                                       : "uart1"},
                 {"initial_baud", g.initial_baud},
                 {"ack_timeout_ms", g.ack_timeout_ms}};
  }
  j["gpio"] = nlohmann::json::array();
  for (const GpioConfig& g : c.gpio) {
    static const char* kRoles[] = {"pps", "trigger", "hotshoe", "other"};
    static const char* kEdges[] = {"rising", "falling", "both"};
    j["gpio"].push_back({{"name", g.name},
                         {"role", kRoles[static_cast<int>(g.role)]},
                         {"source", g.source},
                         {"chip", g.chip},
                         {"line", g.line},
                         {"edge", kEdges[static_cast<int>(g.edge)]},
                         {"active_low", g.active_low}});
  }
  if (c.trigger_output) {
    const TriggerOutputConfig& o = *c.trigger_output;
    j["trigger_output"] = {{"chip", o.chip},
                           {"line", o.line},
                           {"interval_ms", o.interval_ms},
                           {"pulse_ms", o.pulse_ms},
                           {"source", o.source}};
  }
  if (c.can) j["can"] = {{"interface", c.can->interface}, {"source", c.can->source}};
  return j.dump();
}

Result<DaemonConfig> ParseConfig(const std::string& text, const std::string& path) {
  try {
    const toml::table root = toml::parse(text, path);
    DaemonConfig c = Parse(root, path);
    c.resolved_json = ConfigToJson(c);
    return c;
  } catch (const toml::parse_error& e) {
    return Status::Error(Where(path, e.source()) + ": " + OneLine(e.description()));
  } catch (const Rejected& r) {
    return Status::Error(OneLine(r.message));  // values quoted from the file may hold a newline
  }
}

Result<DaemonConfig> LoadConfig(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return Status::Error(path + ": cannot read: no such file");
  if (S_ISDIR(st.st_mode)) return Status::Error(path + ": is a directory, not a config file");
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot read");
  std::ostringstream s;
  s << in.rdbuf();
  return ParseConfig(s.str(), path);
}

}  // namespace dgkit::firmware
