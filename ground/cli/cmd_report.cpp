// `dgkit report [--pos POS] [--calibrate calibrate.json] [--verify verify.json] [--eops EOPS.csv]
// [--points POINTS.csv] [--frame FILE | --origin LAT,LON,H] [--title T] [-o report.html]
// [--json report.json]`: the report page and its data (docs/report.md). Exit 0 ok, 1 bad input
// (or gnuplot missing), 2 usage.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/common/json_text.hpp"
#include "dgkit/photo/files.hpp"
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/report/report.hpp"

namespace dgkit::cli {

namespace {

struct ReportArgs {
  std::string pos, calibrate, verify, eops, points, frame, origin, title, out, json;
  std::vector<std::string> compare;
};

int Fail(const std::string& msg, int code) {
  std::fprintf(stderr, "dgkit report: %s\n", msg.c_str());
  return code;
}

int RunReport(const ReportArgs& a) {
  if (a.pos.empty() && a.calibrate.empty() && a.verify.empty() && a.eops.empty())
    return Fail("nothing to report: give at least one of --pos, --calibrate, --verify, --eops",
                kExitUsage);
  if (a.out.empty() && a.json.empty())
    return Fail("give -o report.html and/or --json FILE", kExitUsage);
  if (!a.frame.empty() && !a.origin.empty())
    return Fail("give --frame or --origin, not both", kExitUsage);
  report::ReportInputs in;
  if (!a.title.empty()) in.title = a.title;
  if (!a.pos.empty()) {
    auto t = report::ReadPosAuto(a.pos);
    if (!t.ok()) return Fail(t.message(), kExitBadInput);
    in.pos = std::move(t.value());
    in.pos_file = a.pos;
  }
  if (!a.frame.empty()) {
    auto f = pos::ReadMapFrame(a.frame);
    if (!f.ok()) return Fail(f.message(), kExitBadInput);
    in.frame = f.value();
    in.frame_from = a.frame;
  } else if (!a.origin.empty()) {
    auto f = pos::ParseMapOrigin(a.origin);
    if (!f.ok()) return Fail("--origin: " + f.message(), kExitUsage);
    in.frame = f.value();
    in.frame_from = "--origin " + a.origin;
  }
  if (!a.calibrate.empty()) {
    auto c = report::ReadCalibrate(a.calibrate);
    if (!c.ok()) return Fail(c.message(), kExitBadInput);
    in.calibrate = std::move(c.value());
  }
  if (!a.verify.empty()) {
    auto v = report::ReadVerify(a.verify);
    if (!v.ok()) return Fail(v.message(), kExitBadInput);
    in.verify = std::move(v.value());
  }
  for (const std::string& spec : a.compare) {
    const size_t eq = spec.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == spec.size())
      return Fail("--compare '" + spec + "': expected LABEL=verify.json", kExitUsage);
    if (a.verify.empty()) return Fail("--compare needs --verify (the run compared)", kExitUsage);
    auto v = report::ReadVerify(spec.substr(eq + 1));
    if (!v.ok()) return Fail(v.message(), kExitBadInput);
    in.compare.emplace_back(spec.substr(0, eq), std::move(v.value()));
  }
  if (!a.eops.empty()) {
    auto e = photo::ReadEopsCsv(a.eops);
    if (!e.ok()) return Fail(e.message(), kExitBadInput);
    in.eops = std::move(e.value());
    in.eops_file = a.eops;
  }
  if (!a.points.empty()) {
    auto p = photo::ReadPointsCsv(a.points);
    if (!p.ok()) return Fail(p.message(), kExitBadInput);
    in.points = std::move(p.value());
    in.points_file = a.points;
  }
  const nlohmann::json r = report::BuildReport(in);
  if (!WriteJsonOutput("report", a.json, r, 1)) return kExitBadInput;
  if (!a.out.empty()) {
    auto html = report::RenderHtml(r);
    if (!html.ok()) return Fail(html.message(), kExitBadInput);
    std::ofstream f(a.out, std::ios::binary);
    f << html.value();
    if (!f) return Fail(a.out + ": cannot write", kExitBadInput);
    if (a.json != "-") std::printf("%s: report written\n", a.out.c_str());
  }
  for (const auto& m : r["missing"])
    std::fprintf(stderr, "dgkit report: missing: %s\n", m.get<std::string>().c_str());
  return kExitOk;
}

}  // namespace

void AddReportCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<ReportArgs>();
  CLI::App* sub =
      app.add_subcommand("report", "HTML report and report.json of a calibration and DG mission");
  sub->add_option("--pos", args->pos, "POS (binary or CSV): trajectory and POS sigma");
  sub->add_option("--calibrate", args->calibrate, "calibrate.json (dgkit calibrate --json)");
  sub->add_option("--verify", args->verify, "verify.json (dgkit verify --json)");
  sub->add_option("--compare", args->compare,
                  "LABEL=verify.json of another run to compare with (repeatable; Tables 4-5)");
  sub->add_option("--eops", args->eops, "EOPs CSV in the m frame (photo centres)");
  sub->add_option("--points", args->points, "surveyed points CSV (check-point positions)");
  sub->add_option("--frame", args->frame, "mapping frame TOML (puts the POS into m)");
  sub->add_option("--origin", args->origin, "mapping frame origin LAT,LON,H");
  sub->add_option("--title", args->title, "page title");
  sub->add_option("-o,--out", args->out, "HTML page to write");
  AddJsonOption(sub, &args->json, "report.json");
  sub->callback([args, exit_code] { *exit_code = RunReport(*args); });
}

}  // namespace dgkit::cli
