#include "dgkit/firmware/replay.hpp"
#include "dgkit/common/one_line.hpp"

#include <charconv>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <toml++/toml.h>
#include <nlohmann/json.hpp>

#include "dgkit/common/adis16488.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/hal/ublox_emulator.hpp"

namespace dgkit::firmware {

namespace fs = std::filesystem;

namespace {

Result<std::string> ReadWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return Status::Error(path + ": cannot open");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return Status::Error(path + ": read error");
  return ss.str();
}

// Splits one CSV line (no quoting: dgsim's device files have none) into fields.
void SplitCsv(std::string_view line, std::vector<std::string_view>* out) {
  out->clear();
  size_t start = 0;
  for (;;) {
    const size_t comma = line.find(',', start);
    out->push_back(line.substr(start, comma == std::string_view::npos ? line.npos : comma - start));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
}

template <typename T>
bool ParseInt(std::string_view s, T* v) {
  const auto r = std::from_chars(s.data(), s.data() + s.size(), *v);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Calls fn(line_number, fields) for every data line of a CSV file whose header must be `header`.
template <typename Fn>
Status ForEachCsvRow(const std::string& path, std::string_view header, Fn fn) {
  auto text = ReadWhole(path);
  if (!text.ok()) return text.status();
  std::string_view rest(*text);
  std::vector<std::string_view> fields;
  size_t line_no = 0;
  while (!rest.empty()) {
    const size_t nl = rest.find('\n');
    std::string_view line = rest.substr(0, nl);
    rest = nl == std::string_view::npos ? std::string_view{} : rest.substr(nl + 1);
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    if (line_no == 1) {
      if (line != header) {
        return Status::Error(path + ":1: header is '" + std::string(line) + "', expected '" +
                             std::string(header) + "'");
      }
      continue;
    }
    if (line.empty()) continue;
    SplitCsv(line, &fields);
    if (Status st = fn(line_no, fields); !st.ok()) return st;
  }
  if (line_no == 0)
    return Status::Error(path + ": empty file, expected the header '" + std::string(header) + "'");
  return Status::Ok();
}

Status RowError(const std::string& path, size_t line, const std::string& field,
                const std::string& why) {
  return Status::Error(path + ":" + std::to_string(line) + ": field '" + field + "': " + why);
}

Status LoadGpioEdges(const std::string& path, ReplayInput* in) {
  // Line ids: DR is 0 (not logged as a gpio_event), the others numbered in order of appearance.
  return ForEachCsvRow(
      path, "line,seq,edge,mono_ns",
      [&](size_t ln, const std::vector<std::string_view>& f) -> Status {
        if (f.size() != 4) {
          return RowError(path, ln, "line", std::to_string(f.size()) + " fields, expected 4");
        }
        hal::EdgeEvent e;
        if (!ParseInt(f[1], &e.sequence)) {
          return RowError(path, ln, "seq", "not an integer");
        }
        if (f[2] == "rising") {
          e.edge = log::Edge::kRising;
        } else if (f[2] == "falling") {
          e.edge = log::Edge::kFalling;
        } else {
          return RowError(path, ln, "edge", "'" + std::string(f[2]) + "' is not rising/falling");
        }
        if (!ParseInt(f[3], &e.kernel_time.ns)) {
          return RowError(path, ln, "mono_ns", "not an integer");
        }
        if (f[0] == "dr") {
          if (!in->data_ready.empty() && e.kernel_time < in->data_ready.back().kernel_time) {
            return RowError(path, ln, "mono_ns", "DR edges out of order");
          }
          in->data_ready.push_back(e);
          return Status::Ok();
        }
        ReplayLine* line = nullptr;
        for (ReplayLine& l : in->lines) {
          if (l.name == f[0]) line = &l;
        }
        if (!line) {
          in->lines.push_back({});
          line = &in->lines.back();
          line->name = std::string(f[0]);
          line->role = line->name == "pps" || line->name == "trigger" || line->name == "hotshoe"
                           ? line->name
                           : "other";
          line->line_id = static_cast<uint16_t>(in->lines.size());
        }
        e.line = line->line_id;
        if (!line->events.empty() && e.kernel_time < line->events.back().kernel_time) {
          return RowError(path, ln, "mono_ns", "edges of '" + line->name + "' out of order");
        }
        line->events.push_back(e);
        return Status::Ok();
      });
}

void SetSpan(ReplayInput* in) {
  int64_t lo = INT64_MAX, hi = INT64_MIN;
  auto see = [&](MonoTime t) {
    lo = std::min(lo, t.ns);
    hi = std::max(hi, t.ns);
  };
  if (!in->data_ready.empty()) {
    see(in->data_ready.front().kernel_time);
    see(in->data_ready.back().kernel_time);
  }
  for (const ReplayLine& l : in->lines) {
    if (!l.events.empty()) {
      see(l.events.front().kernel_time);
      see(l.events.back().kernel_time);
    }
  }
  if (!in->gnss_chunks.empty()) {
    see(in->gnss_chunks.front().arrival);
    see(in->gnss_chunks.back().arrival);
  }
  if (!in->serial_imu_chunks.empty()) {
    see(in->serial_imu_chunks.front().arrival);
    see(in->serial_imu_chunks.back().arrival);
  }
  if (lo == INT64_MAX) lo = hi = 0;
  // The logger starts 3 s before the first event: time for the drivers to configure their
  // devices (the u-blox answers on the virtual clock), as dglogd starts before a flight.
  in->start = MonoTime{lo - 3'000'000'000};
  in->end = MonoTime{hi};
}

}  // namespace

Result<ReplayInput> LoadDgsimOutput(const std::string& dir) {
  ReplayInput in;
  in.path = dir;
  in.origin = "dgsim";
  const std::string scenario = dir + "/scenario.toml";
  try {
    const toml::table root = toml::parse_file(scenario);
    const std::string model = root["imu"]["model"].value_or(std::string("ADIS16488"));
    in.dec_rate = static_cast<uint16_t>(root["imu"]["dec_rate"].value_or(int64_t{0}));
    in.has_imu = model == "ADIS16488";
    in.has_serial_imu = model == "MMQ-G";
    in.serial_imu_layout = root["imu"]["serial_layout"].value_or(std::string());
    in.serial_imu_baud =
        static_cast<uint32_t>(root["imu"]["serial_baud"].value_or(int64_t{460'800}));
    const std::string rx = root["gnss"]["receiver"].value_or(std::string("ublox8"));
    in.gnss_model = (rx == "ublox6" || rx == "u-blox6" || rx == "ublox-6") ? "ublox6" : "ublox8";
  } catch (const toml::parse_error& e) {
    std::ostringstream msg;
    msg << scenario << ":" << e.source().begin.line << ":" << e.source().begin.column << ": "
        << OneLine(e.description());
    return Status::Error(msg.str());
  }
  if (Status st = LoadGpioEdges(dir + "/devices/gpio_edges.csv", &in); !st.ok()) return st;
  if (in.has_imu) {
    const std::string bin = dir + "/devices/imu_adis16488.bin";
    auto bytes = ReadWhole(bin);
    if (!bytes.ok()) return bytes.status();
    const size_t n = bytes->size() / adis16488::kSampleByteCount;
    if (bytes->size() % adis16488::kSampleByteCount != 0) {
      return Status::Error(bin + ": byte " + std::to_string(n * adis16488::kSampleByteCount) +
                           ": a partial sample record at the end");
    }
    if (n != in.data_ready.size()) {
      return Status::Error(bin + ": " + std::to_string(n) + " samples but " +
                           std::to_string(in.data_ready.size()) +
                           " DR edges in devices/gpio_edges.csv");
    }
    in.adis_samples.resize(n);
    const auto* p = reinterpret_cast<const uint8_t*>(bytes->data());
    for (size_t k = 0; k < n; ++k) {
      auto words = adis16488::SampleWordsFromBytes(
          {p + k * adis16488::kSampleByteCount, adis16488::kSampleByteCount});
      if (!words.ok()) return Status::Error(bin + ": " + words.status().message());
      in.adis_samples[k].data_ready = in.data_ready[k].kernel_time;
      in.adis_samples[k].words = *words;
    }
  } else {
    in.data_ready.clear();
  }
  if (in.has_serial_imu) {
    auto rec =
        hal::LoadUbxRecording(dir + "/devices/imu_mmqg.bin", dir + "/devices/imu_mmqg_chunks.csv");
    if (!rec.ok()) return rec.status();
    for (const hal::UbxRecording::Piece& piece : rec->pieces) {
      const auto from = rec->bytes.begin() + static_cast<ptrdiff_t>(piece.offset);
      in.serial_imu_chunks.push_back(
          {piece.arrival, std::vector<uint8_t>(from, from + static_cast<ptrdiff_t>(piece.length))});
    }
  }
  const std::string ubx = dir + "/devices/ublox.ubx", chunks = dir + "/devices/ublox_chunks.csv";
  if (fs::exists(ubx)) {
    if (!fs::exists(chunks)) {
      return Status::Error(chunks + ": missing (the arrival times of " + ubx + ")");
    }
    auto rec = hal::LoadUbxRecording(ubx, chunks);
    if (!rec.ok()) return rec.status();
    for (const hal::UbxRecording::Piece& piece : rec->pieces) {
      const auto from = rec->bytes.begin() + static_cast<ptrdiff_t>(piece.offset);
      in.gnss_chunks.push_back(
          {piece.arrival, std::vector<uint8_t>(from, from + static_cast<ptrdiff_t>(piece.length))});
    }
    in.has_gnss = true;
  }
  SetSpan(&in);
  return in;
}

Result<ReplayInput> LoadLogForReplay(const std::string& dir) {
  auto reader = log::LogReader::Open({dir});
  if (!reader.ok()) return reader.status();
  ReplayInput in;
  in.path = dir;
  in.origin = "log";
  // The sources of the header say which source is which device.
  uint16_t imu_source = 0, gnss_source = 0;
  std::map<uint16_t, size_t> line_of_source;
  nlohmann::json meta = nlohmann::json::parse(reader->header().metadata_json, nullptr, false);
  if (meta.is_discarded() || !meta.is_object()) {
    return Status::Error(dir + ": the header's metadata is not a JSON object");
  }
  for (const auto& s : meta.value("sources", nlohmann::json::array())) {
    const uint16_t src = s.value("source", uint16_t{0});
    const std::string type = s.value("type", std::string());
    if (type == "imu_raw" && s.value("model", std::string()) == "ADIS16488") {
      imu_source = src;
      in.has_imu = true;
      in.dec_rate = s.value("dec_rate", uint16_t{0});
      const auto hex = [&](const char* key) -> uint16_t {
        const std::string v = s.value(key, std::string("0x0000"));
        return static_cast<uint16_t>(std::stoul(v.substr(0, 6), nullptr, 16));
      };
      in.adis_identity.serial_number = hex("serial");
    } else if (type == "gnss_raw") {
      gnss_source = src;
      in.has_gnss = true;
      in.gnss_model = s.value("model", std::string("ublox8"));
    } else if (type == "gpio_event" && s.value("model", std::string()) == "gpio-input") {
      ReplayLine l;
      l.name = s.value("name", "line" + std::to_string(src));
      l.role = s.value("role", std::string("other"));
      l.line_id = s.value("line_id", static_cast<uint16_t>(in.lines.size() + 1));
      line_of_source[src] = in.lines.size();
      in.lines.push_back(std::move(l));
    }
  }
  log::Record rec;
  uint64_t dr_seq = 0;
  while (reader->Next(&rec)) {
    if (rec.source == imu_source && imu_source != 0 && rec.type == log::RecordType::kImuRaw) {
      auto raw = log::ImuRaw::Decode(rec.payload);
      if (!raw.ok() || raw->encoding != log::ImuEncoding::kRegisterWords ||
          raw->word_count() != adis16488::kSampleWordCount) {
        return Status::Error(reader->segments().back().path + ": byte " +
                             std::to_string(rec.offset) +
                             ": imu_raw record is not an ADIS16488 "
                             "sample record");
      }
      hal::Adis16488Emulator::Sample s;
      s.data_ready = rec.capture;
      for (size_t i = 0; i < adis16488::kSampleWordCount; ++i) s.words[i] = raw->word(i);
      in.adis_samples.push_back(s);
      hal::EdgeEvent e;
      e.kernel_time = rec.capture;
      e.sequence = ++dr_seq;
      in.data_ready.push_back(e);
    } else if (rec.source == gnss_source && gnss_source != 0 &&
               rec.type == log::RecordType::kGnssRaw) {
      if (!in.gnss_chunks.empty() && in.gnss_chunks.back().arrival == rec.capture) {
        auto& b = in.gnss_chunks.back().bytes;
        b.insert(b.end(), rec.payload.begin(), rec.payload.end());
      } else {
        in.gnss_chunks.push_back(
            {rec.capture, std::vector<uint8_t>(rec.payload.begin(), rec.payload.end())});
      }
    } else if (rec.type == log::RecordType::kGpioEvent && line_of_source.count(rec.source)) {
      auto g = log::GpioEvent::Decode(rec.payload);
      if (!g.ok()) continue;
      ReplayLine& l = in.lines[line_of_source[rec.source]];
      hal::EdgeEvent e;
      e.line = l.line_id;
      e.edge = g->edge;
      e.kernel_time = g->kernel_time;
      e.sequence = g->line_seqno;
      l.events.push_back(e);
    }
  }
  if (!reader->damage().empty()) {
    const auto& d = reader->damage().front();
    return Status::Error(d.path + ": bytes " + std::to_string(d.begin) + ".." +
                         std::to_string(d.end) + ": " + d.reason +
                         " (replay needs an undamaged log)");
  }
  SetSpan(&in);
  return in;
}

Result<ReplayInput> LoadReplayInput(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return Status::Error(dir + ": not a directory");
  if (fs::exists(dir + "/scenario.toml")) return LoadDgsimOutput(dir);
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    if (e.path().extension() == ".dglog") return LoadLogForReplay(dir);
  }
  return Status::Error(dir + ": neither a dgsim output (scenario.toml) nor a log (*.dglog)");
}

}  // namespace dgkit::firmware
