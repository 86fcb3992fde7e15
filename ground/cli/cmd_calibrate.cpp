// `dgkit calibrate --pos POS --image-events FILE --eops EOPS.csv [--ba-json BA.json]
// (--origin LAT,LON,H | --frame FILE) [--payload FILE] [--method traditional|paper|rigorous|all]
// -o CAL.toml [--json FILE] [--table FILE]`: lever arm, boresight and exposure delay from a
// calibration flight (docs/calib.md §6). Exit 0 ok, 1 bad input, 2 usage.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/calib/calibrate.hpp"
#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/pos/payload.hpp"
#include "dgkit/pos/pos_io.hpp"

namespace dgkit::cli {

namespace {

struct CalibrateArgs {
  std::string pos, image_events, eops, ba_json, origin, frame, payload, method = "all", out, json,
                                                                        table, flight;
  double jitter_s = -1, hotshoe_latency_s = std::nan(""), pos_correlation_s = 60,
         att_correlation_s = 3600, heading_correlation_s = 15, eop_correlation_s = 30,
         required_dt_sigma_s = 1e-3;
  bool no_priors = false;
};

int Fail(const std::string& msg, int code) {
  std::fprintf(stderr, "dgkit calibrate: %s\n", msg.c_str());
  return code;
}

Status WriteText(const std::string& path, const std::string& text) {
  if (path == "-") {
    std::cout << text;
    return Status::Ok();
  }
  std::ofstream f(path);
  if (!f) return Status::Error(path + ": cannot open for writing");
  f << text;
  return f ? Status::Ok() : Status::Error(path + ": write failed");
}

int RunCalibrate(const CalibrateArgs& a) {
  using namespace dgkit::calib;
  if (a.origin.empty() == a.frame.empty())
    return Fail("give the mapping frame with exactly one of --origin LAT,LON,H or --frame FILE",
                kExitUsage);
  CalibrationOptions opt;
  if (a.method == "traditional" || a.method == "paper" || a.method == "rigorous") {
    opt.traditional = a.method == "traditional";
    opt.paper = a.method == "paper";
    opt.rigorous = a.method == "rigorous";
  } else if (a.method != "all") {
    return Fail("--method '" + a.method + "': expected traditional, paper, rigorous or all",
                kExitUsage);
  }
  if (a.jitter_s >= 0) opt.exposure_jitter_s = a.jitter_s;
  if (std::isfinite(a.hotshoe_latency_s)) opt.hotshoe_latency_s = a.hotshoe_latency_s;
  if (!(a.pos_correlation_s >= 0) || !(a.att_correlation_s >= 0) || !(a.heading_correlation_s >= 0))
    return Fail("--pos-correlation-s / --att-correlation-s / --heading-correlation-s must be >= 0",
                kExitUsage);
  opt.pos_correlation_s = a.pos_correlation_s;
  opt.att_correlation_s = a.att_correlation_s;
  opt.heading_correlation_s = a.heading_correlation_s;
  if (!(a.eop_correlation_s >= 0)) return Fail("--eop-correlation-s must be >= 0", kExitUsage);
  opt.eop_correlation_s = a.eop_correlation_s;
  if (!(a.required_dt_sigma_s > 0)) return Fail("--required-dt-sigma-s must be > 0", kExitUsage);
  opt.required_dt_sigma_s = a.required_dt_sigma_s;

  CalibrationInput in;
  in.flight = a.flight.empty() ? a.pos : a.flight;
  in.pos_file = a.pos;
  in.events_file = a.image_events;
  in.eops_file = a.eops;
  auto frame = a.origin.empty() ? pos::ReadMapFrame(a.frame) : pos::ParseMapOrigin(a.origin);
  if (!frame.ok()) return Fail(frame.message(), a.origin.empty() ? kExitBadInput : kExitUsage);
  in.frame = frame.value();
  // The POS: dgkit binary, or its CSV (by the extension).
  const bool csv = a.pos.size() > 4 && a.pos.substr(a.pos.size() - 4) == ".csv";
  auto traj = csv ? pos::ReadCsv(a.pos) : pos::ReadBinary(a.pos);
  if (!traj.ok()) return Fail(traj.message(), kExitBadInput);
  in.pos = &traj.value();
  auto events = ReadImageEvents(a.image_events);
  if (!events.ok()) return Fail(events.message(), kExitBadInput);
  in.events = std::move(events.value());
  auto eops = ReadCalibrationEops(a.eops, a.ba_json);
  if (!eops.ok()) return Fail(eops.message(), kExitBadInput);
  in.eops = std::move(eops.value());
  if (!a.payload.empty()) {
    auto p = pos::ReadPayload(a.payload);
    if (!p.ok()) return Fail(p.message(), kExitBadInput);
    if (p->camera.present) {
      if (p->camera.mount != "nadir")
        return Fail(a.payload + ": camera.mount '" + p->camera.mount + "': only nadir is known",
                    kExitBadInput);
      in.nominal.r_b_cam_m = p->camera.r_b_cam_m;
      in.nominal.r_b_cam_sigma_m = p->camera.r_b_cam_sigma_m;
      in.nominal.boresight = {rot::DegToRad(p->camera.boresight_deg[0]),
                              rot::DegToRad(p->camera.boresight_deg[1]),
                              rot::DegToRad(p->camera.boresight_deg[2])};
      in.nominal.boresight_sigma_rad = rot::DegToRad(p->camera.boresight_sigma_deg);
      in.nominal.use_prior =
          !a.no_priors && in.nominal.r_b_cam_sigma_m > 0 && in.nominal.boresight_sigma_rad > 0;
    } else {
      in.nominal.use_prior = false;
    }
  } else {
    in.nominal.use_prior = false;
  }

  auto run = Calibrate(in, opt);
  if (!run.ok()) return Fail(run.message(), kExitBadInput);
  const CalibrationRun& r = run.value();
  for (const auto& l : r.left_out)
    if (l.reason.rfind("no EOP", 0) != 0)
      std::fprintf(stderr, "dgkit calibrate: left out: image %s: %s\n", l.image_id.c_str(),
                   l.reason.c_str());
  for (const auto& w : r.warnings)
    std::fprintf(stderr, "dgkit calibrate: warning: %s\n", w.c_str());

  const int method = opt.rigorous ? kRigorous : opt.paper ? kPaper : kTraditional;
  if (Status s = WriteCalibration(a.out, ToSystemCalibration(r, method)); !s)
    return Fail(s.message(), kExitBadInput);
  const std::string table = CalibrationTable(r);
  if (!a.table.empty())
    if (Status s = WriteText(a.table, table); !s) return Fail(s.message(), kExitBadInput);
  if (!WriteJsonText("calibrate", a.json, CalibrationJson(r))) return kExitBadInput;
  if (a.json != "-" && a.table != "-") std::printf("%s", table.c_str());
  return kExitOk;
}

}  // namespace

void AddCalibrateCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<CalibrateArgs>();
  CLI::App* sub = app.add_subcommand(
      "calibrate",
      "Lever arm, boresight and exposure delay from a calibration flight (docs/calib.md)");
  sub->add_option("--pos", args->pos, "POS: dgkit binary, or its CSV (*.csv)")->required();
  sub->add_option("--image-events", args->image_events,
                  "images matched to events (docs/calib.md §2)")
      ->required();
  sub->add_option("--eops", args->eops, "EOP CSV of the calibration images (m frame, sd columns)")
      ->required();
  sub->add_option("--ba-json", args->ba_json,
                  "dgkit ba --json output: the full EOP covariance (instead of the sd columns)");
  sub->add_option("--origin", args->origin, "mapping frame origin LAT,LON,H (deg, deg, m)");
  sub->add_option("--frame", args->frame, "mapping frame file (dgsim: DIR/photo/frame.toml)");
  sub->add_option("--payload", args->payload,
                  "payload TOML: the nominal camera mounting (start values and priors)");
  sub->add_option("--method", args->method,
                  "traditional|paper|rigorous|all (default all; the file gets the rigorous one)");
  sub->add_option("--exposure-jitter-s", args->jitter_s,
                  "σ of the per-image delay (default: the hot-shoe delays' spread)");
  sub->add_option("--hotshoe-latency-s", args->hotshoe_latency_s,
                  "hot-shoe edge after mid-exposure, if known");
  sub->add_option("--pos-correlation-s", args->pos_correlation_s,
                  "correlation time of the POS position errors between images (default 60 s)");
  sub->add_option("--att-correlation-s", args->att_correlation_s,
                  "correlation time of the POS roll/pitch errors (body frame; default 3600 s)");
  sub->add_option("--heading-correlation-s", args->heading_correlation_s,
                  "correlation time of the POS heading error (about body z; default 15 s)");
  sub->add_option("--eop-correlation-s", args->eop_correlation_s,
                  "correlation time of the EOP errors between images (default 30 s)");
  sub->add_option("--required-dt-sigma-s", args->required_dt_sigma_s,
                  "observability warning when the flight alone gives sigma(dt) above this "
                  "(default 0.001 s)");
  sub->add_flag("--no-priors", args->no_priors, "do not use the payload's mounting as priors");
  sub->add_option("--flight", args->flight, "name of the flight for the outputs (default: --pos)");
  sub->add_option("-o,--out", args->out, "calibration TOML to write")->required();
  AddJsonOption(sub, &args->json, "calibrate.json");
  sub->add_option("--table", args->table, "the Table 1 text (- = stdout)");
  sub->callback([args, exit_code] { *exit_code = RunCalibrate(*args); });
}

}  // namespace dgkit::cli
