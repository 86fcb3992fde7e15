// `dgkit match --images images.csv --events EVENTS.csv -o IMAGE_EVENTS.csv [--json FILE]
// [options]`: the images of a flight matched to the trigger and hot-shoe edges of the log
// (docs/cli.md, docs/calib.md §8).
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/calib/image_match.hpp"

namespace dgkit::cli {
namespace {

struct MatchArgs {
  std::string images, events, out, json;
  std::string trigger_line = "trigger", hotshoe_line = "hotshoe", hotshoe_edge = "rising";
  double debounce_ms = 5, delay_min_s = 0, delay_max_s = 1, delay_tolerance_s = 0.1;
  double tolerance_s = 0.75, max_drift_ppm = 500;
  std::vector<double> offset_range;
  bool quiet = false;
};

int Fail(const std::string& what) {
  std::fprintf(stderr, "dgkit match: %s\n", what.c_str());
  return kExitBadInput;
}

int RunMatch(const MatchArgs& a) {
  calib::MatchOptions opt;
  if (a.hotshoe_edge != "rising" && a.hotshoe_edge != "falling") {
    std::fprintf(stderr, "dgkit match: --hotshoe-edge: '%s' is not rising or falling\n",
                 a.hotshoe_edge.c_str());
    return kExitUsage;
  }
  if (a.delay_min_s >= a.delay_max_s) {
    std::fprintf(stderr,
                 "dgkit match: --hotshoe-delay-min-s must be below --hotshoe-delay-max-s\n");
    return kExitUsage;
  }
  opt.hotshoe_polarity =
      a.hotshoe_edge == "falling" ? calib::EdgeKind::kFalling : calib::EdgeKind::kRising;
  opt.debounce_s = a.debounce_ms * 1e-3;
  opt.hotshoe_min_delay_s = a.delay_min_s;
  opt.hotshoe_max_delay_s = a.delay_max_s;
  opt.hotshoe_delay_tolerance_s = a.delay_tolerance_s;
  opt.tolerance_s = a.tolerance_s;
  opt.max_drift_ppm = a.max_drift_ppm;
  if (!a.offset_range.empty()) {
    if (a.offset_range.size() != 2 || !(a.offset_range[0] < a.offset_range[1])) {
      std::fprintf(stderr, "dgkit match: --offset-range: expected MIN,MAX seconds, MIN < MAX\n");
      return kExitUsage;
    }
    opt.offset_min_s = a.offset_range[0];
    opt.offset_max_s = a.offset_range[1];
  }
  auto images = calib::ReadCameraImages(a.images);
  if (!images.ok()) return Fail(images.message());
  auto edges = calib::ReadCameraEdges(a.events, a.trigger_line, a.hotshoe_line);
  if (!edges.ok()) return Fail(edges.message());
  if (edges->triggers.empty() && edges->hotshoes.empty())
    return Fail(a.events + ": no edges of the lines '" + a.trigger_line + "' and '" +
                a.hotshoe_line + "' (give --trigger-line / --hotshoe-line)");
  auto r = calib::MatchImagesToEvents(*images, edges->triggers, edges->hotshoes, opt);
  if (!r.ok()) return Fail(a.images + " vs " + a.events + ": " + r.message());
  for (const std::string& w : r->warnings)
    std::fprintf(stderr, "dgkit match: warning: %s\n", w.c_str());
  if (Status st = calib::WriteImageEvents(a.out, r->image_events); !st.ok())
    return Fail(st.message());
  if (!a.quiet) std::cout << calib::MatchReportText(*r) << std::flush;
  if (!a.json.empty() && !WriteJsonText("match", a.json, calib::MatchReportJson(*r)))
    return kExitBadInput;
  return kExitOk;
}

}  // namespace

void AddMatchCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<MatchArgs>();
  CLI::App* cmd = app.add_subcommand(
      "match", "Images (camera clock) matched to the logged trigger and hot-shoe edges");
  cmd->add_option("--images", a->images, "images.csv: image_id,datetime_original[,file]")
      ->required();
  cmd->add_option("--events", a->events, "the CSV of `dgkit events`")->required();
  cmd->add_option("-o,--out", a->out,
                  "image events CSV (image_id,trigger_seq,t_trigger_gps_s,t_hotshoe_gps_s)")
      ->required();
  AddJsonOption(cmd, &a->json, "the count report");
  cmd->add_option("--trigger-line", a->trigger_line, "name of the trigger line")
      ->capture_default_str();
  cmd->add_option("--hotshoe-line", a->hotshoe_line, "name of the hot-shoe line")
      ->capture_default_str();
  cmd->add_option("--hotshoe-edge", a->hotshoe_edge,
                  "rising|falling: the hot-shoe edges that mark the exposure")
      ->capture_default_str();
  cmd->add_option("--debounce-ms", a->debounce_ms,
                  "a hot-shoe edge this soon after the previous one is a bounce")
      ->check(CLI::Range(0.0, 1000.0))
      ->capture_default_str();
  cmd->add_option("--hotshoe-delay-min-s", a->delay_min_s,
                  "a trigger's hot-shoe edge comes more than this after it")
      ->check(CLI::Range(0.0, 10.0))
      ->capture_default_str();
  cmd->add_option("--hotshoe-delay-max-s", a->delay_max_s, "... and at most this")
      ->check(CLI::Range(0.001, 10.0))
      ->capture_default_str();
  cmd->add_option("--hotshoe-delay-tolerance-s", a->delay_tolerance_s,
                  "around the median delay, the hot-shoe edge of a trigger is within this")
      ->check(CLI::Range(0.001, 10.0))
      ->capture_default_str();
  cmd->add_option("--tolerance-s", a->tolerance_s,
                  "image vs event on the camera clock: |camera + 0.5 - predicted| <= this")
      ->check(CLI::Range(0.5, 4.9))
      ->capture_default_str();
  cmd->add_option("--max-drift-ppm", a->max_drift_ppm,
                  "a larger fitted camera-clock drift is refused")
      ->check(CLI::Range(0.0, 1e5))
      ->capture_default_str();
  cmd->add_option("--offset-range", a->offset_range,
                  "MIN,MAX: search the camera - GPS offset only there (s)")
      ->delimiter(',')
      ->expected(2);
  cmd->add_flag("-q,--quiet", a->quiet, "no report on stdout");
  cmd->callback([a, exit_code]() { *exit_code = RunMatch(*a); });
}

}  // namespace dgkit::cli
