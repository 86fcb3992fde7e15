// `dgkit georef --pos POS --image-events FILE (--calibration CAL.toml | --payload P.toml --dt S)
// (--origin LAT,LON,H | --frame FILE) [--camera CAM.toml] [-o DIR] [--crs m|geodetic|EPSG:N]
// [--height ellipsoidal|egm96] [--angles opk|ypr] [--eops F] [--metashape F] [--pix4d F] [--odm F]
// [--colmap DIR] [--geojson F] [--kml F] [--json FILE]`: direct georeferencing (docs/dg.md).
// Exit 0 ok, 1 bad input, 2 usage.
#include <cstdio>
#include <fstream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/calib/calibration_file.hpp"
#include "dgkit/calib/image_events.hpp"
#include "dgkit/dg/exports.hpp"
#include "dgkit/dg/georef.hpp"
#include "dgkit/photo/camera.hpp"
#include "dgkit/pos/map_frame.hpp"
#include "dgkit/pos/payload.hpp"
#include "dgkit/pos/pos_io.hpp"

namespace dgkit::cli {

namespace {

struct GeorefArgs {
  std::string pos, events, calibration, payload, camera, origin, frame, out,
      crs = "m", height = "ellipsoidal", angles = "opk", json;
  double dt_s = 0, sd_dt_s = 0;
  bool dt_given = false;
  dg::ExportOptions ex;
};

int Fail(const std::string& msg, int code) {
  std::fprintf(stderr, "dgkit georef: %s\n", msg.c_str());
  return code;
}

Result<pos::Trajectory> ReadPosAny(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return Status::Error(path + ": cannot open");
  char magic[6] = {0};
  f.read(magic, 6);
  if (f.gcount() == 6 && std::string(magic, 6) == "DGKPOS") return pos::ReadBinary(path);
  return pos::ReadCsv(path);
}

int RunGeoref(GeorefArgs& a) {
  if (a.calibration.empty() == a.payload.empty())
    return Fail("give one of --calibration CAL.toml or --payload P.toml (with --dt S)", kExitUsage);
  if (!a.payload.empty() && !a.dt_given)
    return Fail("--payload needs --dt S (the camera's exposure delay, a constant)", kExitUsage);
  if (a.origin.empty() == a.frame.empty())
    return Fail("give one of --origin LAT,LON,H or --frame FILE (the mapping frame)", kExitUsage);
  dg::HeightRef height;
  if (a.height == "ellipsoidal")
    height = dg::HeightRef::kEllipsoidal;
  else if (a.height == "egm96")
    height = dg::HeightRef::kEgm96;
  else
    return Fail("--height '" + a.height + "': ellipsoidal or egm96", kExitUsage);
  if (a.angles == "opk")
    a.ex.angles = dg::AngleSet::kOpk;
  else if (a.angles == "ypr")
    a.ex.angles = dg::AngleSet::kYpr;
  else
    return Fail("--angles '" + a.angles + "': opk or ypr", kExitUsage);
  a.ex.height = height;
  a.ex.crs = a.crs;
  a.ex.out_dir = a.out;
  if (a.out.empty() && a.ex.eops_csv.empty() && a.ex.metashape.empty() && a.ex.pix4d.empty() &&
      a.ex.odm.empty() && a.ex.colmap_dir.empty() && a.ex.geojson.empty() && a.ex.kml.empty())
    return Fail("nothing to write: give -o DIR or a per-format option", kExitUsage);

  auto frame = a.frame.empty() ? pos::ParseMapOrigin(a.origin) : pos::ReadMapFrame(a.frame);
  if (!frame.ok()) return Fail(frame.message(), a.frame.empty() ? kExitUsage : kExitBadInput);
  auto traj = ReadPosAny(a.pos);
  if (!traj.ok()) return Fail(traj.message(), kExitBadInput);
  auto events = calib::ReadImageEvents(a.events);
  if (!events.ok()) return Fail(events.message(), kExitBadInput);
  calib::SystemCalibration cal;
  if (!a.calibration.empty()) {
    auto c = calib::ReadCalibration(a.calibration);
    if (!c.ok()) return Fail(c.message(), kExitBadInput);
    cal = c.value();
  } else {
    auto p = pos::ReadPayload(a.payload);
    if (!p.ok()) return Fail(p.message(), kExitBadInput);
    cal = dg::CalibrationFromPayload(p.value(), a.dt_s, a.sd_dt_s);
  }
  photo::Camera cam;
  if (!a.camera.empty()) {
    auto c = photo::LoadCameraToml(a.camera);
    if (!c.ok()) return Fail(c.message(), kExitBadInput);
    cam = c.value();
    a.ex.camera = &cam;
  }
  auto r = dg::Georeference(traj.value(), frame.value(), cal, events.value());
  if (!r.ok()) return Fail(a.events + ": " + r.message(), kExitBadInput);
  for (const auto& l : r->left_out)
    std::fprintf(stderr, "dgkit georef: left out: image %s: %s\n", l.image_id.c_str(),
                 l.reason.c_str());
  auto files = dg::WriteExports(r.value(), frame.value(), a.ex);
  if (!files.ok()) return Fail(files.message(), kExitBadInput);
  // With --json - the summary goes to stderr, so that stdout is the JSON alone.
  FILE* summary = a.json == "-" ? stderr : stdout;
  std::fprintf(summary,
               "dgkit georef: %zu images georeferenced, %zu left out (calibration %s, dt %.6f s)\n",
               r->eops.size(), r->left_out.size(), cal.method.c_str(), cal.dt_s);
  for (const auto& f : files.value()) std::fprintf(summary, "  %s\n", f.c_str());
  if (!a.json.empty() && !WriteJsonText("georef", a.json, dg::GeorefJson(r.value(), files.value())))
    return kExitBadInput;
  return kExitOk;
}

}  // namespace

void AddGeorefCommand(CLI::App& app, int* exit_code) {
  auto a = std::make_shared<GeorefArgs>();
  CLI::App* sub = app.add_subcommand(
      "georef", "Direct georeferencing: EOPs of every image from POS + calibration (docs/dg.md)");
  sub->add_option("--pos", a->pos, "POS (dgkit binary or CSV, docs/pos.md)")->required();
  sub->add_option("--image-events", a->events, "images matched to events (docs/calib.md §2)")
      ->required();
  sub->add_option("--calibration", a->calibration, "calibration TOML (docs/calib.md §1)");
  sub->add_option("--payload", a->payload, "payload TOML: nominal mounting (with --dt)");
  sub->add_option("--dt", a->dt_s, "exposure delay (s) with --payload")
      ->each([a](const std::string&) { a->dt_given = true; });
  sub->add_option("--sd-dt", a->sd_dt_s, "its standard deviation (s), default 0");
  sub->add_option("--origin", a->origin, "mapping frame origin LAT,LON,H (deg, deg, m)");
  sub->add_option("--frame", a->frame, "mapping frame TOML (DIR/photo/frame.toml)");
  sub->add_option("--camera", a->camera, "camera TOML (COLMAP cameras.txt)");
  sub->add_option("-o,--out", a->out, "output directory: every format");
  sub->add_option("--crs", a->crs, "m | geodetic | EPSG:N (projected) for Metashape/Pix4D/ODM");
  sub->add_option("--height", a->height, "ellipsoidal | egm96");
  sub->add_option("--angles", a->angles, "opk | ypr (of --metashape / --pix4d)");
  sub->add_option("--eops", a->ex.eops_csv, "dgkit EOP CSV (m frame, with sd)");
  sub->add_option("--metashape", a->ex.metashape, "Metashape reference CSV");
  sub->add_option("--pix4d", a->ex.pix4d, "Pix4D image geolocation + orientation file");
  sub->add_option("--odm", a->ex.odm, "OpenDroneMap geo.txt");
  sub->add_option("--colmap", a->ex.colmap_dir, "COLMAP text model directory (m frame)");
  sub->add_option("--geojson", a->ex.geojson, "GeoJSON of the photo centres");
  sub->add_option("--kml", a->ex.kml, "KML of the photo centres");
  AddJsonOption(sub, &a->json);
  sub->callback([a, exit_code] { *exit_code = RunGeoref(*a); });
}

}  // namespace dgkit::cli
