// Edges with GPS times, their CSV and summary (docs/cli.md, `dgkit events`).
#include "dgkit/io/events.hpp"

#include <algorithm>
#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <map>

#include "dgkit/common/gps_seconds.hpp"

namespace dgkit::io {

std::vector<EdgeRow> ListEdges(const ClockInputs& in, const ClockModel& model,
                               const EventsOptions& options) {
  std::map<uint16_t, std::string> names;
  for (const GpioLineInfo& l : in.lines) names[l.source] = l.name;
  std::vector<EdgeRow> rows;
  rows.reserve(in.edges.size() + (options.include_dr ? in.dr_edges.size() : 0));
  for (const EdgeStamp& e : in.edges) {
    const bool is_pps = in.pps_source && e.source == *in.pps_source;
    auto it = names.find(e.source);
    rows.push_back({e.source, it != names.end() ? it->second : "line" + std::to_string(e.source),
                    e.seq, e.mono,
                    model.ToGps(e.mono, is_pps ? LineKind::kPps : LineKind::kOther)});
  }
  if (options.include_dr) {
    std::map<uint16_t, std::string> dr;
    for (const GpioLineInfo& l : in.dr_lines) dr[l.source] = l.name;
    for (const EdgeStamp& e : in.dr_edges)
      rows.push_back({e.source, dr[e.source], e.seq, e.mono, model.ToGps(e.mono)});
  }
  std::stable_sort(rows.begin(), rows.end(), [](const EdgeRow& a, const EdgeRow& b) {
    if (a.mono != b.mono) return a.mono < b.mono;
    return a.source < b.source;
  });
  return rows;
}

Status WriteEventsCsv(const std::string& path, const std::vector<EdgeRow>& rows) {
  FILE* f = path == "-" ? stdout : std::fopen(path.c_str(), "w");
  if (!f) return Status::Error(path + ": cannot create: " + std::strerror(errno));
  std::fputs("source,name,seq,mono_ns,t_gps_s,sd_s\n", f);
  for (const EdgeRow& r : rows) {
    std::fprintf(f, "%u,%s,%u,%" PRId64 ",%s,%.3e\n", r.source, r.name.c_str(), r.seq, r.mono.ns,
                 FormatGpsSeconds(r.gps.t).c_str(), r.gps.sd_s);
  }
  const bool bad = std::ferror(f) != 0;
  if (f != stdout) {
    if (std::fclose(f) != 0 || bad) return Status::Error(path + ": write failed");
  } else if (std::fflush(f) != 0 || bad) {
    return Status::Error("<stdout>: write failed");
  }
  return Status::Ok();
}

nlohmann::json ClockReportJson(const ClockReport& r) {
  nlohmann::json gaps = nlohmann::json::array();
  for (const ClockGap& g : r.gaps) {
    gaps.push_back({{"t_begin_gps_s", g.t_begin.seconds()},
                    {"t_end_gps_s", g.t_end.seconds()},
                    {"missing_pulses", g.missing_pulses}});
  }
  return {
      {"source", r.source == ClockSource::kPps ? "pps" : "gnss_receive_times"},
      {"pps_edges", r.pps_edges},
      {"pairs_used", r.pairs_used},
      {"pairs_rejected",
       {{"unlabelled", r.rejected_unlabelled},
        {"duplicate", r.rejected_duplicate},
        {"gross", r.rejected_gross},
        {"outlier", r.rejected_outlier}}},
      {"labels", {{"tim_tp", r.labels_tim_tp}, {"fix", r.labels_fix}}},
      {"residual_rms_ns", r.residual_rms_ns},
      {"residual_max_ns", r.residual_max_ns},
      {"edge_sigma_ns", r.sigma_edge_ns},
      {"drift_ppm", {{"first", r.drift_ppm_first}, {"last", r.drift_ppm_last}}},
      {"t_first_gps_s", r.t_first.seconds()},
      {"t_last_gps_s", r.t_last.seconds()},
      {"gaps", gaps},
      {"live_clock_sync",
       {{"compared", r.live_compared},
        {"label_mismatch", r.live_label_mismatch},
        {"rms_ns", r.live_rms_ns},
        {"max_ns", r.live_max_ns}}},
      {"tim_tm2", {{"matched", r.tm2_matched}, {"mean_ns", r.tm2_mean_ns}, {"sd_ns", r.tm2_sd_ns}}},
      {"pps_extra_latency_ns", r.pps_extra_latency_ns},
      {"pps_latency_source", r.pps_latency_source},
      {"warnings", r.warnings},
  };
}

nlohmann::json EventsSummaryJson(const std::vector<EdgeRow>& rows, const ClockReport& report) {
  std::map<std::string, size_t> per_line;
  size_t extrapolated = 0;
  for (const EdgeRow& r : rows) {
    ++per_line[r.name];
    extrapolated += r.gps.extrapolated ? 1 : 0;
  }
  nlohmann::json lines = nlohmann::json::object();
  for (const auto& [name, n] : per_line) lines[name] = n;
  return {{"edges", rows.size()},
          {"edges_per_line", lines},
          {"edges_extrapolated", extrapolated},
          {"clock", ClockReportJson(report)}};
}

}  // namespace dgkit::io
