// `dgkit verify EOPS.csv --camera CAM.toml --measurements M.csv[:SIGMA_PX] --points P.csv
// [--eop-covariance FILE] [--use-gcps] [--floor-eops EOPS.csv] [--compare OTHER.json]
// [--pos-correlation-s S] [--name NAME] [-o TABLE.txt] [--json FILE]`: check-point verification
// of direct georeferencing (docs/dg.md §4). Exit 0 ok, 1 bad input, 2 usage.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/dg/verify.hpp"

namespace dgkit::cli {

namespace {

struct VerifyArgs {
  std::string eops, camera, measurements, points, eop_cov, floor, compare, out, json, name = "DG";
  bool use_gcps = false, no_cov = false;
  double pos_corr_s = 10.0;
};

int Fail(const std::string& msg, int code) {
  std::fprintf(stderr, "dgkit verify: %s\n", msg.c_str());
  return code;
}

int RunVerify(const VerifyArgs& a) {
  dg::VerifyInputs in;
  auto cam = photo::LoadCameraToml(a.camera);
  if (!cam.ok()) return Fail(cam.message(), kExitBadInput);
  in.camera = cam.value();
  auto e = photo::ReadEopsCsv(a.eops);
  if (!e.ok()) return Fail(e.message(), kExitBadInput);
  in.eops = e.value();
  auto sd = dg::ReadEopSigmas(a.eops);
  if (!sd.ok()) return Fail(sd.message(), kExitBadInput);
  in.eop_sd = sd.value();
  std::string cov = a.eop_cov;
  if (cov.empty() && !a.no_cov) {
    const auto beside = std::filesystem::path(a.eops).parent_path() / "eop_covariance.json";
    if (std::filesystem::exists(beside)) cov = beside.string();
  }
  if (!cov.empty()) {
    auto c = dg::ReadEopCovariance(cov);
    if (!c.ok()) return Fail(c.message(), kExitBadInput);
    in.eop_cov = c.value();
  }
  std::string mpath = a.measurements;
  double sigma = 1.0;
  if (const size_t colon = mpath.rfind(':'); colon != std::string::npos) {
    char* end = nullptr;
    const double v = std::strtod(mpath.c_str() + colon + 1, &end);
    if (end != mpath.c_str() + colon + 1 && *end == '\0') {
      if (!(v > 0) || !std::isfinite(v))
        return Fail("--measurements " + mpath + ": the sigma must be a positive number of pixels",
                    kExitUsage);
      sigma = v;
      mpath = mpath.substr(0, colon);
    }
  }
  auto m = photo::ReadMeasurementsCsv(mpath, sigma);
  if (!m.ok()) return Fail(m.message(), kExitBadInput);
  in.measurements = m.value();
  auto p = photo::ReadPointsCsv(a.points);
  if (!p.ok()) return Fail(p.message(), kExitBadInput);
  in.points = p.value();
  if (!a.floor.empty()) {
    auto f = photo::ReadEopsCsv(a.floor);
    if (!f.ok()) return Fail(f.message(), kExitBadInput);
    in.floor_eops = f.value();
  }
  dg::VerifyOptions opt;
  opt.use_gcps = a.use_gcps;
  opt.pos_correlation_s = a.pos_corr_s;
  if (!(a.pos_corr_s >= 0) || !std::isfinite(a.pos_corr_s))
    return Fail("--pos-correlation-s must be >= 0", kExitUsage);
  auto r = dg::Verify(in, opt);
  if (!r.ok()) return Fail(a.points + ": " + r.message(), kExitBadInput);
  for (const auto& n : r->dg.not_verified)
    std::fprintf(stderr, "dgkit verify: not verified: %s: %s\n", n.point_id.c_str(),
                 n.reason.c_str());
  const std::string table = dg::VerifyTable(r.value(), a.name);
  // With --json - the table goes to stderr, so that stdout is the JSON alone.
  std::fputs(table.c_str(), a.json == "-" ? stderr : stdout);
  if (!a.out.empty()) {
    std::ofstream o(a.out);
    if (!o) return Fail(a.out + ": cannot open for writing", kExitBadInput);
    o << table;
  }
  if (!a.json.empty()) {
    auto j = dg::VerifyJson(r.value(), a.compare);
    if (!j.ok()) return Fail(j.message(), kExitBadInput);
    if (!WriteJsonText("verify", a.json, j.value())) return kExitBadInput;
  } else if (!a.compare.empty()) {
    auto j = dg::VerifyJson(r.value(), a.compare);
    if (!j.ok()) return Fail(j.message(), kExitBadInput);
  }
  if (r->dg.stats.count == 0) return Fail("no check point could be verified", kExitBadInput);
  return kExitOk;
}

}  // namespace

void AddVerifyCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<VerifyArgs>();
  CLI::App* sub = app.add_subcommand(
      "verify", "Check-point verification of DG EOPs: the paper's Tables 2-6 (docs/dg.md)");
  sub->add_option("eops", a->eops, "DG EOPs (georef's eops.csv)")->required();
  sub->add_option("--camera", a->camera, "camera TOML")->required();
  sub->add_option("--measurements", a->measurements, "image measurements CSV[:SIGMA_PX]")
      ->required();
  sub->add_option("--points", a->points, "surveyed points CSV (kind check; gcp with --use-gcps)")
      ->required();
  sub->add_option("--eop-covariance", a->eop_cov,
                  "georef's eop_covariance.json (default: beside the EOPs when there)");
  sub->add_flag("--no-eop-covariance", a->no_cov, "use the EOP sd columns only");
  sub->add_flag("--use-gcps", a->use_gcps, "the gcp points are check points too");
  sub->add_option("--floor-eops", a->floor, "true or BA EOPs: the floor");
  sub->add_option("--compare", a->compare, "another run's verify.json: improvement rates");
  sub->add_option("--pos-correlation-s", a->pos_corr_s,
                  "time constant of the POS error correlation between images (default 10 s)");
  sub->add_option("--name", a->name, "run name in the table (e.g. UAV-ADIS-300)");
  sub->add_option("-o,--out", a->out, "write the table here too");
  AddJsonOption(sub, &a->json, "verify.json");
  sub->callback([a, exit_code] { *exit_code = RunVerify(*a); });
}

}  // namespace dgkit::cli
