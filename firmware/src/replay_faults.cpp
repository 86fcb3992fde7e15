#include "dgkit/firmware/replay_faults.hpp"

#include <algorithm>
#include <cmath>

#include <toml++/toml.h>

namespace dgkit::firmware {

namespace {

constexpr int64_t kPreRollNs = 3'000'000'000;  // replay.cpp: the clock starts 3 s early

std::string At(const std::string& path, const toml::source_region& r) {
  return path + ":" + std::to_string(r.begin.line) + ":" + std::to_string(r.begin.column);
}

int64_t SecondsToNs(double s) {
  return static_cast<int64_t>(std::llround(s * 1e9));
}

}  // namespace

MonoTime ReplayFault::from(MonoTime origin) const {
  return MonoTime{origin.ns + SecondsToNs(at_s)};
}
MonoTime ReplayFault::to(MonoTime origin) const {
  return MonoTime{origin.ns + SecondsToNs(at_s + duration_s)};
}

const char* ReplayFaultName(ReplayFault::Kind k) {
  switch (k) {
    case ReplayFault::Kind::kGnssUnplug:
      return "gnss_unplug";
    case ReplayFault::Kind::kGnssGarbage:
      return "gnss_garbage";
    case ReplayFault::Kind::kPpsLost:
      return "pps_lost";
    case ReplayFault::Kind::kDiskLow:
      return "disk_low";
  }
  return "?";
}

Result<std::vector<ReplayFault>> LoadReplayFaults(const std::string& path) {
  toml::table root;
  try {
    root = toml::parse_file(path);
  } catch (const toml::parse_error& e) {
    return Status::Error(At(path, e.source()) + ": " + std::string(e.description()));
  }
  for (const auto& [key, node] : root) {
    if (key.str() != "fault") {
      return Status::Error(At(path, node.source()) + ": unknown key '" + std::string(key.str()) +
                           "' (expected [[fault]] tables)");
    }
  }
  std::vector<ReplayFault> out;
  const toml::array* faults = root["fault"].as_array();
  if (root.contains("fault") && faults == nullptr) {
    return Status::Error(At(path, root["fault"].node()->source()) +
                         ": 'fault' must be an array of tables ([[fault]])");
  }
  if (faults == nullptr) return out;
  for (const toml::node& n : *faults) {
    const toml::table* t = n.as_table();
    if (t == nullptr) return Status::Error(At(path, n.source()) + ": a fault must be a table");
    ReplayFault f;
    f.line = static_cast<int>(n.source().begin.line);
    const std::string where = path + ":" + std::to_string(f.line);
    const auto kind = (*t)["kind"].value<std::string>();
    if (!kind) return Status::Error(where + ": key 'kind' is missing (a string)");
    std::vector<std::string> keys = {"kind", "at_s"};
    if (*kind == "gnss_unplug") {
      f.kind = ReplayFault::Kind::kGnssUnplug;
      keys.push_back("duration_s");
    } else if (*kind == "gnss_garbage") {
      f.kind = ReplayFault::Kind::kGnssGarbage;
      keys.insert(keys.end(), {"bytes", "seed"});
    } else if (*kind == "pps_lost") {
      f.kind = ReplayFault::Kind::kPpsLost;
      keys.push_back("duration_s");
    } else if (*kind == "disk_low") {
      f.kind = ReplayFault::Kind::kDiskLow;
      keys.insert(keys.end(), {"duration_s", "free_mb"});
    } else {
      return Status::Error(where + ": key 'kind': '" + *kind +
                           "' is not one of gnss_unplug, gnss_garbage, pps_lost, disk_low");
    }
    for (const auto& [key, value] : *t) {
      if (std::find(keys.begin(), keys.end(), std::string(key.str())) == keys.end()) {
        return Status::Error(At(path, value.source()) + ": key '" + std::string(key.str()) +
                             "' is not a key of a " + *kind + " fault");
      }
    }
    auto number = [&](const char* key, double lo, double hi, bool required, double* v) -> Status {
      const toml::node* x = t->get(key);
      if (x == nullptr) {
        return required ? Status::Error(where + ": key '" + key + "' is missing") : Status::Ok();
      }
      const std::optional<double> d = x->value<double>();
      if (!d || !std::isfinite(*d) || *d < lo || *d > hi) {
        return Status::Error(At(path, x->source()) + ": key '" + key + "': must be a number in [" +
                             std::to_string(lo) + ", " + std::to_string(hi) + "]");
      }
      *v = *d;
      return Status::Ok();
    };
    double at = 0, duration = 0, bytes = 0, seed = 1, free_mb = 0;
    const bool has_duration = f.kind != ReplayFault::Kind::kGnssGarbage;
    for (Status st :
         {number("at_s", 0, 1e6, true, &at),
          number("duration_s", 1e-3, 1e6, has_duration, &duration),
          number("bytes", 1, 1 << 20, f.kind == ReplayFault::Kind::kGnssGarbage, &bytes),
          number("seed", 0, 9e15, false, &seed),
          number("free_mb", 0, 1e9, f.kind == ReplayFault::Kind::kDiskLow, &free_mb)}) {
      if (!st.ok()) return st;
    }
    f.at_s = at;
    f.duration_s = duration;
    f.bytes = static_cast<uint64_t>(bytes);
    f.seed = static_cast<uint64_t>(seed);
    f.free_mb = static_cast<uint64_t>(free_mb);
    out.push_back(f);
  }
  return out;
}

MonoTime ReplayFaultOrigin(const ReplayInput& input) {
  return MonoTime{input.start.ns + kPreRollNs};
}

std::vector<uint64_t> ApplyInputFaults(const std::vector<ReplayFault>& faults, ReplayInput* input) {
  const MonoTime origin = ReplayFaultOrigin(*input);
  std::vector<uint64_t> removed(faults.size(), 0);
  for (size_t i = 0; i < faults.size(); ++i) {
    const ReplayFault& f = faults[i];
    if (f.kind != ReplayFault::Kind::kPpsLost) continue;
    const int64_t a = f.from(origin).ns, b = f.to(origin).ns;
    for (ReplayLine& l : input->lines) {
      if (l.role != "pps") continue;
      // The line simply has no edges in the window: the later edges' per-line sequence numbers
      // go on without a gap, as the kernel's would (a gap would read as edges lost in its FIFO).
      uint64_t gone = 0;
      std::vector<hal::EdgeEvent> kept;
      kept.reserve(l.events.size());
      for (hal::EdgeEvent e : l.events) {
        if (e.kernel_time.ns >= a && e.kernel_time.ns < b) {
          ++gone;
          continue;
        }
        if (e.sequence > gone) e.sequence -= gone;
        kept.push_back(e);
      }
      l.events = std::move(kept);
      removed[i] += gone;
    }
  }
  return removed;
}

std::vector<uint8_t> GarbageBytes(uint64_t bytes, uint64_t seed) {
  std::vector<uint8_t> out(bytes);
  uint64_t x = seed;
  for (size_t i = 0; i < out.size(); i += 8) {
    x += 0x9E3779B97F4A7C15ull;  // SplitMix64 (Steele, Lea, Flood 2014)
    uint64_t z = x;
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    z ^= z >> 31;
    for (size_t k = 0; k < 8 && i + k < out.size(); ++k)
      out[i + k] = static_cast<uint8_t>(z >> (8 * k));
  }
  return out;
}

}  // namespace dgkit::firmware
