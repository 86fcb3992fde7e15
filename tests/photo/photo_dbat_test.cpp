// dgkit ba against DBAT's published results (issue 12 must-show 5; docs/accuracy.md "Bundle
// adjustment", public blocks): a PhotoModeler export read by the importer, adjusted by
// BundleAdjust, compared with DBAT's report of the same block (σ0, redundancy, every EOP and its
// σ, every control point's posterior position and σ, the control-point delta RMS).
// - The Strasbourg aerial block (DBAT data/prague2016/sxb, variant w-op0-with-orient: 5 images,
//   16 weighted control points) is committed in tests/photo/data/dbat_sxb (DBAT's BSD-style
//   licence, LICENSE.txt there): always runs.
// - DGKIT_DBAT_DIR=<a DBAT checkout> adds the other variants of that block (one tie point, smart
//   points) and DBAT's `prague2016/cam` calibration-sheet block (a camera with K1 K2 P1 P2, the
//   check of the importer's distortion mapping; compared in DBAT's residual space, the corrected
//   image space) read from the checkout; without it that test skips and says why.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <regex>
#include <sstream>
#include <string>

#include <gtest/gtest.h>

#include "dgkit/photo/bundle.hpp"
#include "dgkit/photo/photomodeler.hpp"
#include "test_paths.hpp"

using namespace dgkit::photo;

namespace {

// The figures of a DBAT result file that the comparison uses.
struct DbatReport {
  double sigma0 = 0;
  int redundancy = 0;
  // image file name -> [ω φ κ (deg) X Y Z] value and deviation
  std::map<std::string, std::array<double, 6>> eop, eop_sd;
  // control point id -> [x y z sx sy sz] posterior
  std::map<std::string, std::array<double, 6>> ctrl_post;
  double ctrl_delta_rms = -1;
};

DbatReport ReadDbatReport(const std::string& path) {
  DbatReport r;
  std::ifstream in(path);
  EXPECT_TRUE(in) << path;
  std::string line, photo;
  int param = -1;  // 0..5 while inside a photo's Omega..Zc
  bool posterior = false, in_ctrl = false;
  const std::regex photo_re(R"(^\s*Photo \d+: (\S+)\s*$)");
  const char* names[6] = {"Omega:", "Phi:", "Kappa:", "Xc:", "Yc:", "Zc:"};
  std::smatch m;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    std::istringstream is(line);
    std::string first;
    is >> first;
    if (first == "Sigma0:" && r.sigma0 == 0) is >> r.sigma0;
    if (first == "Redundancy") is >> r.redundancy;
    if (std::regex_match(line, m, photo_re)) {
      photo = m[1];
      param = -1;
      continue;
    }
    for (int k = 0; k < 6; ++k)
      if (first == names[k] && !photo.empty()) param = k;
    if (param >= 0 && first == "Value:") is >> r.eop[photo][param];
    if (param >= 0 && first == "Deviation:") is >> r.eop_sd[photo][param];
    if (line.find("Quality") != std::string::npos && line.find_first_not_of(' ') == 3)
      photo.clear();
    if (line.find("Ctrl measurements") != std::string::npos) in_ctrl = true;
    if (in_ctrl && first == "Posterior") posterior = true;
    if (in_ctrl && first.rfind("Diff", 0) == 0) posterior = false;
    if (posterior && !first.empty() && std::isdigit(static_cast<unsigned char>(first[0]))) {
      std::string rest = line;
      for (char& c : rest)
        if (c == ',') c = ' ';
      std::istringstream f(rest);
      std::string id;
      std::array<double, 6> v{};
      f >> id >> v[0] >> v[1] >> v[2] >> v[3] >> v[4] >> v[5];
      r.ctrl_post[id] = v;
    }
    if (in_ctrl && first == "RMS:" && r.ctrl_delta_rms < 0) is >> r.ctrl_delta_rms;
  }
  return r;
}

struct Compared {
  double sigma0 = 0, dbat_sigma0 = 0;
  double max_eop_dev = 0;  // max |dgkit − DBAT| / DBAT's σ over all EOP values
  double max_eop_sd_rel = 0;
  double max_ctrl_diff_m = 0, max_ctrl_sd_rel = 0;
  double ctrl_delta_rms = 0, dbat_ctrl_delta_rms = 0;
};

Compared RunAndCompare(const std::string& pmexport, const std::string& ctrl,
                       const std::string& report, bool corrected_space = false) {
  Compared c;
  auto blk = ReadPhotoModelerExport(pmexport);
  EXPECT_TRUE(blk.ok()) << blk.message();
  if (!blk.ok()) return c;
  auto off = ApplyDbatControlFile(ctrl, &blk.value());
  EXPECT_TRUE(off.ok()) << off.message();
  BundleOptions opt;
  opt.outlier_k = 1e9;  // DBAT rejects nothing; neither may we, to compare the same adjustment
  opt.residuals_in_corrected_space = corrected_space;
  auto ba = BundleAdjust(blk->camera, blk->marks, blk->points, nullptr, opt);
  EXPECT_TRUE(ba.ok()) << ba.message();
  if (!ba.ok()) return c;
  const DbatReport d = ReadDbatReport(report);
  c.sigma0 = ba->sigma0;
  c.dbat_sigma0 = d.sigma0;
  EXPECT_EQ(ba->redundancy, d.redundancy) << pmexport;
  EXPECT_EQ(ba->outliers, 0);
  EXPECT_TRUE(ba->left_out.empty())
      << ba->left_out.front().what << ": " << ba->left_out.front().why;
  EXPECT_EQ(ba->eops.size(), d.eop.size());
  for (const auto& e : ba->eops) {
    auto it = d.eop.find(e.eop.image_id);
    EXPECT_NE(it, d.eop.end()) << e.eop.image_id;
    if (it == d.eop.end()) continue;
    const double r2d = 180.0 / M_PI;
    const double ours[6] = {e.eop.opk.omega_rad * r2d,
                            e.eop.opk.phi_rad * r2d,
                            e.eop.opk.kappa_rad * r2d,
                            e.eop.C_m.x(),
                            e.eop.C_m.y(),
                            e.eop.C_m.z()};
    for (int k = 0; k < 6; ++k) {
      const double sd = std::sqrt(e.cov(k < 3 ? k : k, k < 3 ? k : k)) * (k < 3 ? r2d : 1.0);
      const double dsd = d.eop_sd.at(e.eop.image_id)[k];
      c.max_eop_dev = std::max(c.max_eop_dev, std::abs(ours[k] - it->second[k]) / dsd);
      c.max_eop_sd_rel = std::max(c.max_eop_sd_rel, std::abs(sd / dsd - 1.0));
    }
  }
  double d2 = 0;
  int n = 0;
  for (const auto& p : ba->points) {
    if (p.input.kind != PointKind::kGcp) continue;
    auto it = d.ctrl_post.find(p.input.id);
    EXPECT_NE(it, d.ctrl_post.end()) << p.input.id;
    if (it == d.ctrl_post.end()) continue;
    for (int k = 0; k < 3; ++k) {
      c.max_ctrl_diff_m = std::max(c.max_ctrl_diff_m, std::abs(p.point.xyz_m[k] - it->second[k]));
      c.max_ctrl_sd_rel =
          std::max(c.max_ctrl_sd_rel, std::abs(p.point.sigma_m[k] / it->second[3 + k] - 1.0));
    }
    d2 += (p.point.xyz_m - p.input.xyz_m).squaredNorm();
    ++n;
  }
  c.ctrl_delta_rms = std::sqrt(d2 / std::max(1, n));
  c.dbat_ctrl_delta_rms = d.ctrl_delta_rms;
  std::printf(
      "%s: sigma0 %.6f (DBAT %.6f), redundancy %d (DBAT %d), EOPs: max |dgkit - DBAT| %.4f of "
      "DBAT's sigma, sigmas within %.2f %%; control points: max diff %.4f m, sigmas within "
      "%.2f %%, delta RMS %.4f m (DBAT %.3f m)\n",
      std::filesystem::path(pmexport).filename().c_str(), c.sigma0, c.dbat_sigma0, ba->redundancy,
      d.redundancy, c.max_eop_dev, 100 * c.max_eop_sd_rel, c.max_ctrl_diff_m,
      100 * c.max_ctrl_sd_rel, c.ctrl_delta_rms, c.dbat_ctrl_delta_rms);
  return c;
}

// DBAT prints σ0 with 6 digits, EOPs with 6 decimals, their σ and the control points' σ with 3
// significant digits, the control points' posterior with 3 decimals (mm), the delta RMS with 3.
void ExpectSameAsDbat(const Compared& c) {
  EXPECT_NEAR(c.sigma0, c.dbat_sigma0, 2e-6 + 1e-5 * c.dbat_sigma0);
  EXPECT_LT(c.max_eop_dev, 0.01);
  EXPECT_LT(c.max_eop_sd_rel, 0.01);
  EXPECT_LT(c.max_ctrl_diff_m, 0.0006);
  EXPECT_LT(c.max_ctrl_sd_rel, 0.02);
  EXPECT_NEAR(c.ctrl_delta_rms, c.dbat_ctrl_delta_rms, 0.0006);
}

}  // namespace

TEST(PhotoDbat, StrasbourgAerialBlockMatchesDbat) {
  const std::string dir = DGKIT_SOURCE_DIR + "/tests/photo/data/dbat_sxb/";
  ExpectSameAsDbat(RunAndCompare(dir + "w-op0-with-orient-pmexport.txt",
                                 dir + "ctrlpts-weighted.txt",
                                 dir + "w-op0-with-orient-dbatreport.txt"));
}

TEST(PhotoDbat, OtherVariantsFromADbatCheckout) {
  const char* root = std::getenv("DGKIT_DBAT_DIR");
  if (!root || !*root)
    GTEST_SKIP() << "DGKIT_DBAT_DIR is not set (a checkout of github.com/niclasborlin/dbat; "
                    "docs/accuracy.md \"Bundle adjustment\", public blocks)";
  const std::string sxb = std::string(root) + "/data/prague2016/sxb/";
  for (const char* v :
       {"w-op0-no-orient", "w-op1-with-orient", "w-op1-no-orient", "wsmart-with-orient"}) {
    SCOPED_TRACE(v);
    const std::string pm = sxb + "pmexports/" + v + "-pmexport.txt";
    ASSERT_TRUE(std::filesystem::exists(pm)) << pm << " is not in DGKIT_DBAT_DIR";
    ExpectSameAsDbat(RunAndCompare(pm, sxb + "ref/ctrlpts-weighted.txt",
                                   sxb + "dbatexports/" + v + "-dbatreport.txt"));
  }
  const std::string cam = std::string(root) + "/data/prague2016/cam/";
  for (const char* v : {"weighted-with-orient", "weighted-no-orient"}) {
    SCOPED_TRACE(v);
    const std::string pm = cam + "pmexports/" + v + "-pmexport.txt";
    ASSERT_TRUE(std::filesystem::exists(pm)) << pm << " is not in DGKIT_DBAT_DIR";
    ExpectSameAsDbat(RunAndCompare(pm, cam + "ref/ctrlpts-weighted.txt",
                                   cam + "dbatexports/" + v + "-dbatreport.txt", true));
  }
}

// Found by photo_fuzz (docs/robustness.md): an image width of 8858012996 px (the width and
// height run together) overflowed the conversion to int (UBSan); refused as no image size.
TEST(PhotoDbat, FuzzImageSizeBeyondIntIsRefused) {
  const std::string path = std::filesystem::path(::testing::TempDir()) / "pm_fuzz_size.txt";
  std::ofstream(path) << "Bundle Soln \r\n 0.000500 20 8858012996 12996\r\n";
  auto blk = ReadPhotoModelerExport(path);
  ASSERT_FALSE(blk.ok());
  EXPECT_NE(blk.message().find(path + ":2: no image size"), std::string::npos) << blk.message();
}

// Found by photo_fuzz (docs/robustness.md): a marked point on photo 4.4e47 overflowed the
// conversion to long (UBSan); refused as a photo not in the image list.
TEST(PhotoDbat, FuzzMarkedPointPhotoIdBeyondLongIsRefused) {
  std::ifstream in(DGKIT_SOURCE_DIR + "/tests/photo/data/dbat_sxb/w-op0-with-orient-pmexport.txt");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::string mark = "   0      333 2158.2500 1135.5000";
  const size_t at = text.find(mark);
  ASSERT_NE(at, std::string::npos);
  text.replace(at, 4, "4.4e47");
  const std::string path = std::filesystem::path(::testing::TempDir()) / "pm_fuzz_photo.txt";
  std::ofstream(path) << text;
  auto blk = ReadPhotoModelerExport(path);
  ASSERT_FALSE(blk.ok());
  EXPECT_NE(blk.message().find("which is not in the image list"), std::string::npos)
      << blk.message();
}
