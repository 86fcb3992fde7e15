// Images matched to camera events (docs/calib.md §2).
#include "dgkit/calib/image_events.hpp"

#include <cstdio>
#include <fstream>
#include <set>

#include "dgkit/common/csv.hpp"
#include "dgkit/common/gps_seconds.hpp"

namespace dgkit::calib {

namespace {

// A GPS-seconds field of the file (gps_seconds.hpp), or the error naming the file, line and field.
Result<GpsTime> ParseSeconds(const std::string& text, const std::string& where,
                             const std::string& field) {
  if (const auto t = ParseGpsSeconds(text)) return *t;
  return Status::Error(where + ": field '" + field + "': '" + text +
                       "' is not GPS seconds (digits, optionally '.' and up to 9 decimals)");
}

}  // namespace

Result<std::vector<ImageEvent>> ReadImageEvents(const std::string& path) {
  CsvReader csv;
  if (Status st = csv.Open(path, {"image_id", "trigger_seq", "t_trigger_gps_s"}); !st) return st;
  std::vector<ImageEvent> out;
  std::set<std::string> seen;
  while (csv.Next()) {
    ImageEvent e;
    e.line = csv.line();
    auto id = csv.Text("image_id");
    if (!id.ok()) return id.status();
    e.image_id = id.value();
    if (!seen.insert(e.image_id).second)
      return Status::Error(csv.Where() + ": image '" + e.image_id + "' listed twice");
    auto seq = csv.Integer("trigger_seq");
    if (!seq.ok()) return seq.status();
    e.trigger_seq = seq.value();
    auto tt = csv.Text("t_trigger_gps_s");
    if (!tt.ok()) return tt.status();
    auto t = ParseSeconds(tt.value(), csv.Where(), "t_trigger_gps_s");
    if (!t.ok()) return t.status();
    e.t_trigger = t.value();
    if (!csv.Empty("t_hotshoe_gps_s")) {
      auto th = ParseSeconds(csv.Text("t_hotshoe_gps_s").value(), csv.Where(), "t_hotshoe_gps_s");
      if (!th.ok()) return th.status();
      e.t_hotshoe = th.value();
    }
    out.push_back(std::move(e));
  }
  return out;
}

Status WriteImageEvents(const std::string& path, const std::vector<ImageEvent>& events) {
  std::ofstream out(path);
  if (!out) return Status::Error(path + ": cannot write");
  out << "image_id,trigger_seq,t_trigger_gps_s,t_hotshoe_gps_s\n";
  for (const ImageEvent& e : events) {
    out << e.image_id << ',' << e.trigger_seq << ',' << FormatGpsSeconds(e.t_trigger) << ','
        << (e.t_hotshoe ? FormatGpsSeconds(*e.t_hotshoe) : std::string()) << '\n';
  }
  if (!out) return Status::Error(path + ": write failed");
  return Status::Ok();
}

}  // namespace dgkit::calib
