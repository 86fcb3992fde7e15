// RTKLIB .pos files in every layout rnx2rtkp writes (ground/gnss/solution_io.hpp, ReadPosFile;
// docs/gnss.md, "Solution files"): rnx2rtkp is run in the test on the GEONET pair with the options
// of each layout, and every file must read back to the ECEF positions, GPS times and ECEF
// covariances of the `-e` (x/y/z-ecef, GPST week/tow) file. Layouts that cannot be converted
// exactly, and NMEA output, are refused with a message naming the file, line and field.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "dgkit/gnss/solution_io.hpp"
#include "gnss/gnss_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

const std::string kGeonet = DGKIT_DATA_DIR + "/gnss/geonet-rtk";
const char* kBase = "-3978241.958 3382840.234 3649900.853";
constexpr double kPi = 3.14159265358979323846;

// rnx2rtkp -p 2 -f 1 (L1 kinematic against the known base) with `opts`, into DIR/NAME.pos.
// "" when rtklib is not installed; a failed run is a test failure.
std::string Rnx2rtkp(const std::string& dir, const std::string& name, const std::string& opts) {
  const std::string out = dir + "/" + name + ".pos";
  const std::string cmd = "rnx2rtkp -p 2 -f 1 -r " + std::string(kBase) + " " + opts + " -o " +
                          out + " " + kGeonet + "/07590920.05o " + kGeonet + "/30400920.05o " +
                          kGeonet + "/30400920.05n 2>/dev/null";
  if (std::system(cmd.c_str()) != 0) {
    ADD_FAILURE() << "failed: " << cmd;
    return "";
  }
  return out;
}

std::string WriteText(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// The local east, north, up unit vectors in ECEF at geodetic lat/lon (written out here, not
// taken from the library).
Eigen::Matrix3d EnuBasis(double lat_rad, double lon_rad) {
  const double sl = std::sin(lat_rad), cl = std::cos(lat_rad);
  const double so = std::sin(lon_rad), co = std::cos(lon_rad);
  Eigen::Matrix3d m;
  m.col(0) << -so, co, 0;
  m.col(1) << -sl * co, -sl * so, cl;
  m.col(2) << cl * co, cl * so, sl;
  return m;
}

// Bound of |c - c_true| for the covariance terms of printed standard deviations: RTKLIB prints
// s = sign(c) sqrt|c| to `half_ulp` * 2 (e.g. %8.4f: half_ulp 5e-5), so c = s|s| is off by at
// most 2|s| half_ulp + half_ulp^2.
Eigen::Matrix3d PrintBound(const Eigen::Matrix3d& c, double half_ulp) {
  Eigen::Matrix3d b;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      b(i, j) = 2 * std::sqrt(std::fabs(c(i, j))) * half_ulp + half_ulp * half_ulp;
  return b;
}

class PosLayouts : public ::testing::Test {
 protected:
  void SetUp() override {
    if (!gnss_test::ReadText(kGeonet + "/30400920.05n"))
      GTEST_SKIP() << "real data missing: the GEONET pair under " << kGeonet;
    if (!gnss_test::HaveTool("rnx2rtkp")) GTEST_SKIP() << "rnx2rtkp (Debian rtklib) not installed";
    dir_ = gnss_test::TestDir("pos_layouts");
    const std::string ref = Rnx2rtkp(dir_, "xyz", "-e");
    ASSERT_FALSE(ref.empty());
    auto f = ReadPosFile(ref);
    ASSERT_TRUE(f.ok()) << f.message();
    ref_ = *f;
    ASSERT_EQ(ref_.layout.coordinates, PosCoordinates::kEcef);
    ASSERT_EQ(ref_.records.size(), 115u);
  }

  // Reads `path` and compares every row with the -e file: same count, the same GPS time within
  // `dt_ns`, ECEF within 1 mm, the same Q/ns/ratio, and the ECEF covariance within the bound that
  // the printed digits of both files allow (rotated from ENU through |R| |R|^T).
  void ExpectSameAsEcef(const std::string& path, PosCoordinates coords, int64_t dt_ns) {
    auto f = ReadPosFile(path);
    ASSERT_TRUE(f.ok()) << f.message();
    EXPECT_EQ(f->layout.coordinates, coords) << path;
    ASSERT_EQ(f->records.size(), ref_.records.size()) << path;
    double max_dr = 0;
    int64_t max_dt = 0;
    for (size_t i = 0; i < ref_.records.size(); ++i) {
      const PosRecord& a = ref_.records[i];
      const PosRecord& b = f->records[i];
      max_dt = std::max<int64_t>(max_dt, std::llabs(b.t.ns - a.t.ns));
      max_dr = std::max(max_dr, (b.r_e_m - a.r_e_m).norm());
      EXPECT_EQ(b.q, a.q) << path << " row " << i;
      EXPECT_EQ(b.ns, a.ns) << path << " row " << i;
      EXPECT_EQ(b.ratio, a.ratio) << path << " row " << i;
      // The rotation the file's covariance went through (identity for ECEF).
      Eigen::Matrix3d r = Eigen::Matrix3d::Identity();
      if (coords == PosCoordinates::kGeodeticDeg || coords == PosCoordinates::kGeodeticDms) {
        const double p = std::hypot(b.r_e_m.x(), b.r_e_m.y());
        // Geodetic latitude to well below the 1e-9 rad that matters for a rotation here.
        const double e2 = 6.69437999014e-3;
        double lat = std::atan2(b.r_e_m.z(), p * (1 - e2));
        for (int k = 0; k < 5; ++k) {
          const double n = 6378137.0 / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
          lat = std::atan2(b.r_e_m.z() + e2 * n * std::sin(lat), p);
        }
        r = EnuBasis(lat, std::atan2(b.r_e_m.y(), b.r_e_m.x()));
      } else if (coords == PosCoordinates::kEnuBaseline) {
        r = EnuBasis(35.132057068 * kPi / 180, 139.624306577 * kPi / 180);  // the ref pos
      }
      const Eigen::Matrix3d c_local = r.transpose() * b.cov_r_e_m2 * r;
      const Eigen::Matrix3d bound =
          r.cwiseAbs() * PrintBound(c_local, 5e-5) * r.cwiseAbs().transpose() +
          PrintBound(a.cov_r_e_m2, 5e-5);
      const Eigen::Matrix3d diff = (b.cov_r_e_m2 - a.cov_r_e_m2).cwiseAbs();
      for (int k = 0; k < 9; ++k) {
        ASSERT_LE(diff(k), bound(k))
            << path << " row " << i << " covariance term " << k << "\nread:\n"
            << b.cov_r_e_m2 << "\n-e file:\n"
            << a.cov_r_e_m2;
      }
    }
    EXPECT_LE(max_dt, dt_ns) << path;
    EXPECT_LT(max_dr, 1e-3) << path;
    std::printf("%-60s max |dr| %.2e m, max |dt| %lld ns\n", path.c_str(), max_dr,
                static_cast<long long>(max_dt));
  }

  std::string dir_;
  PosFile ref_;
};

TEST_F(PosLayouts, GeodeticDegreesGpstWeekTow) {
  // rnx2rtkp's default: latitude/longitude/height, GPST as week and seconds.
  const std::string p = Rnx2rtkp(dir_, "llh", "");
  auto f = ReadPosFile(p);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->layout.time_system, PosTimeSystem::kGpst);
  EXPECT_EQ(f->layout.time_format, PosTimeFormat::kWeekTow);
  ExpectSameAsEcef(p, PosCoordinates::kGeodeticDeg, 0);
}

TEST_F(PosLayouts, CalendarTimeGpst) {
  const std::string p = Rnx2rtkp(dir_, "llh_t", "-t");
  auto f = ReadPosFile(p);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->layout.time_format, PosTimeFormat::kCalendar);
  ExpectSameAsEcef(p, PosCoordinates::kGeodeticDeg, 0);
  ExpectSameAsEcef(Rnx2rtkp(dir_, "xyz_t", "-e -t"), PosCoordinates::kEcef, 0);
}

TEST_F(PosLayouts, UtcWeekTowAndCalendar) {
  // UTC is 13 s behind GPST in 2005: the rows say 518387 (23:59:47) where the -e file says
  // 518400 (00:00:00).
  struct Case {
    const char* name;
    const char* opts;
    const char* first_time;
    PosCoordinates coords;
  };
  for (const Case& c :
       {Case{"utc", "-u", "\n1316 518387.000 ", PosCoordinates::kGeodeticDeg},
        Case{"utc_t", "-u -t", "\n2005/04/01 23:59:47.000 ", PosCoordinates::kGeodeticDeg},
        Case{"utc_e_t", "-e -u -t", "\n2005/04/01 23:59:47.000 ", PosCoordinates::kEcef}}) {
    const std::string p = Rnx2rtkp(dir_, c.name, c.opts);
    auto f = ReadPosFile(p);
    ASSERT_TRUE(f.ok()) << f.message();
    EXPECT_EQ(f->layout.time_system, PosTimeSystem::kUtc) << c.opts;
    EXPECT_NE(ReadText(p).find(c.first_time), std::string::npos) << p;
    ExpectSameAsEcef(p, c.coords, 0);
  }
}

TEST_F(PosLayouts, JstFromAConfigurationFile) {
  const std::string conf = WriteText(dir_ + "/jst.conf", "out-timesys=jst\n");
  const std::string p = Rnx2rtkp(dir_, "jst", "-k " + conf + " -t");
  auto f = ReadPosFile(p);
  ASSERT_TRUE(f.ok()) << f.message();
  EXPECT_EQ(f->layout.time_system, PosTimeSystem::kJst);
  ExpectSameAsEcef(p, PosCoordinates::kGeodeticDeg, 0);
}

TEST_F(PosLayouts, EnuBaselineFromTheRefPos) {
  const std::string p = Rnx2rtkp(dir_, "enu", "-a");
  auto f = ReadPosFile(p);
  ASSERT_TRUE(f.ok()) << f.message();
  ASSERT_TRUE(f->layout.has_ref_pos);
  // The header gives the base in degrees (9 decimals) and metres (4): 0.1 mm of the base.
  const Eigen::Vector3d base(-3978241.958, 3382840.234, 3649900.853);
  EXPECT_LT((f->layout.r_ref_e_m - base).norm(), 2e-4);
  ExpectSameAsEcef(p, PosCoordinates::kEnuBaseline, 0);
}

TEST_F(PosLayouts, DegreesMinutesSecondsSeparatorsAndDigits) {
  // -g d m s (with the separator inside the angles too), -s ',' and -d 6 time decimals: the
  // -d 6 times are the unrounded ones, within 0.5 ms of the -e file's.
  ExpectSameAsEcef(Rnx2rtkp(dir_, "dms", "-g"), PosCoordinates::kGeodeticDms, 0);
  ExpectSameAsEcef(Rnx2rtkp(dir_, "dms_comma_d6", "-g -s , -d 6"), PosCoordinates::kGeodeticDms,
                   500'000);
  ExpectSameAsEcef(Rnx2rtkp(dir_, "xyz_semicolon_t", "-e -t -s ';'"), PosCoordinates::kEcef, 0);
  ExpectSameAsEcef(Rnx2rtkp(dir_, "enu_comma", "-a -s ,"), PosCoordinates::kEnuBaseline, 0);
  const std::string d0 = Rnx2rtkp(dir_, "xyz_d0", "-e -d 0");
  ExpectSameAsEcef(d0, PosCoordinates::kEcef, 500'000'000);
}

TEST_F(PosLayouts, VelocityColumnsOfOutOutvel) {
  // RTKLIB's out-outvel=on adds vn ve vu (geodetic) or vx vy vz (ECEF) and six standard
  // deviations. RTKLIB's kinematic mode without dynamics estimates no velocity: it prints zeros
  // (the conversion itself is checked on a written row in PosLayoutsText below).
  const std::string conf = WriteText(dir_ + "/vel.conf", "out-outvel=on\n");
  for (const char* opts : {"", "-e"}) {
    const std::string p = Rnx2rtkp(dir_, std::string("vel") + opts, "-k " + conf + " " + opts);
    auto f = ReadPosFile(p);
    ASSERT_TRUE(f.ok()) << f.message();
    EXPECT_TRUE(f->layout.has_velocity);
    ASSERT_EQ(f->records.size(), ref_.records.size());
    for (size_t i = 0; i < f->records.size(); ++i) {
      EXPECT_LT((f->records[i].r_e_m - ref_.records[i].r_e_m).norm(), 1e-3);
      ASSERT_TRUE(f->records[i].has_velocity);
      EXPECT_EQ(f->records[i].v_e_mps.norm(), 0.0);
      EXPECT_EQ(f->records[i].cov_v_e.norm(), 0.0);
    }
  }
}

TEST(PosLayoutsText, GeodeticVelocityIsNorthEastUpRotatedIntoEcef) {
  // One geodetic row with velocity vn=1 ve=2 vu=3 m/s and sdvn=0.1 sdve=0.2 sdvu=0.3: the ECEF
  // velocity is 2 e + 1 n + 3 u, and the covariance R diag(0.04, 0.01, 0.09) R^T (ENU order).
  const std::string dir = gnss_test::TestDir("pos_layouts_text");
  const std::string p = WriteText(
      dir + "/v.pos",
      "% (lat/lon/height=WGS84/ellipsoidal,Q=1:fix,2:float,3:sbas,4:dgps,5:single,6:ppp,ns=# of "
      "satellites)\n"
      "%  GPST          latitude(deg) longitude(deg)  height(m)   Q  ns   sdn(m)   sde(m)   sdu(m)"
      "  sdne(m)  sdeu(m)  sdun(m) age(s)  ratio    vn(m/s)    ve(m/s)    vu(m/s)      sdvn     "
      "sdve     sdvu    sdvne    sdveu    sdvun\n"
      "1316 518400.000   35.000000000  139.000000000    50.0000   5   7   1.0000   2.0000   "
      "3.0000   0.0000   0.0000   0.0000   0.00    0.0    1.00000    2.00000    3.00000   "
      "0.10000  0.20000  0.30000  0.00000  0.00000  0.00000\n");
  auto f = ReadPosFile(p);
  ASSERT_TRUE(f.ok()) << f.message();
  ASSERT_EQ(f->records.size(), 1u);
  const PosRecord& r = f->records[0];
  EXPECT_EQ(r.t.ns, FromWeekTow(1316, 518400'000'000'000LL).ns);
  const Eigen::Matrix3d enu = EnuBasis(35 * kPi / 180, 139 * kPi / 180);
  EXPECT_LT((r.v_e_mps - (2 * enu.col(0) + 1 * enu.col(1) + 3 * enu.col(2))).norm(), 1e-12);
  const Eigen::Matrix3d cv = enu * Eigen::Vector3d(0.04, 0.01, 0.09).asDiagonal() * enu.transpose();
  EXPECT_LT((r.cov_v_e - cv).norm(), 1e-12);
  const Eigen::Matrix3d cr = enu * Eigen::Vector3d(4, 1, 9).asDiagonal() * enu.transpose();
  EXPECT_LT((r.cov_r_e_m2 - cr).norm(), 1e-9);
  // Height 50 m above the ellipsoid at 35 N: |r| from the WGS 84 radii.
  const double a = 6378137.0, e2 = 6.69437999014e-3, lat = 35 * kPi / 180;
  const double n = a / std::sqrt(1 - e2 * std::sin(lat) * std::sin(lat));
  const Eigen::Vector3d want((n + 50) * std::cos(lat) * std::cos(139 * kPi / 180),
                             (n + 50) * std::cos(lat) * std::sin(139 * kPi / 180),
                             (n * (1 - e2) + 50) * std::sin(lat));
  EXPECT_LT((r.r_e_m - want).norm(), 1e-6);
}

// The message of a refused file: it names the file and the line.
void ExpectRefused(const std::string& path, const std::string& line_and_field,
                   const std::string& what) {
  auto f = ReadPosFile(path);
  ASSERT_FALSE(f.ok()) << path << " read as a .pos file";
  EXPECT_EQ(f.message().rfind(path + ":" + line_and_field, 0), 0u) << f.message();
  EXPECT_NE(f.message().find(what), std::string::npos) << f.message();
}

TEST_F(PosLayouts, UnreadableLayoutsAreRefused) {
  // NMEA (-n) is not a .pos file.
  ExpectRefused(Rnx2rtkp(dir_, "nmea", "-n"), "1: field 'line'", "NMEA");
  // Heights above the geoid: the geoid model is not in the file.
  const std::string geoid = WriteText(dir_ + "/geoid.conf", "out-height=geodetic\n");
  const std::string pg = Rnx2rtkp(dir_, "geoid", "-k " + geoid);
  const std::string tg = ReadText(pg);
  const int legend_line = static_cast<int>(
      std::count(tg.begin(), tg.begin() + static_cast<long>(tg.find("% (lat/lon/height")), '\n') +
      1);
  ExpectRefused(pg, std::to_string(legend_line) + ": field 'height'", "geoid");
  // A baseline file whose "% ref pos" line was removed: the origin is unknown.
  const std::string enu = ReadText(Rnx2rtkp(dir_, "enu", "-a"));
  std::string cut;
  std::istringstream in(enu);
  int title_line = 0, n = 0;
  for (std::string l; std::getline(in, l);) {
    if (l.rfind("% ref pos", 0) == 0) continue;
    ++n;
    if (l.rfind("%  GPST", 0) == 0) title_line = n;
    cut += l + "\n";
  }
  ExpectRefused(WriteText(dir_ + "/enu_no_ref.pos", cut),
                std::to_string(title_line) + ": field 'ref pos'", "origin");
  // Rows without a header: the layout cannot be told.
  const std::string xyz = ReadText(dir_ + "/xyz.pos");
  std::string rows;
  std::istringstream rin(xyz);
  for (std::string l; std::getline(rin, l);)
    if (!l.empty() && l[0] != '%') rows += l + "\n";
  ExpectRefused(WriteText(dir_ + "/rows_only.pos", rows), "1: field 'header'", "layout");
  // A row cut short, a 'nan' and an 'inf' in a real file.
  const size_t first_row = xyz.find("\n1316 ") + 1;
  const int row_line =
      static_cast<int>(std::count(xyz.begin(), xyz.begin() + static_cast<long>(first_row), '\n')) +
      1;
  const size_t eol = xyz.find('\n', first_row);
  std::string short_row = xyz;
  short_row.erase(eol - 20, 20);
  ExpectRefused(WriteText(dir_ + "/short.pos", short_row), std::to_string(row_line) + ":",
                "expected 15 fields");
  for (const char* bad : {"nan", "inf", "-inf", "NaN", "1e999"}) {
    std::string t = xyz;
    const size_t x = t.find("-3976219.2318", first_row);
    t.replace(x, 13, bad);
    ExpectRefused(WriteText(dir_ + "/bad.pos", t), std::to_string(row_line) + ": field 'x-ecef(m)'",
                  "not a number");
    t = xyz;
    const size_t sdz = t.find(" 1.0375 ", first_row);
    t.replace(sdz + 1, 6, bad);
    ExpectRefused(WriteText(dir_ + "/bad.pos", t), std::to_string(row_line) + ": field 'sdz(m)'",
                  "not a number");
  }
  // The old reader's failure: a geodetic file is never taken for ECEF (lat 35.16 m "x").
  auto llh = ReadPosFile(Rnx2rtkp(dir_, "llh", ""));
  ASSERT_TRUE(llh.ok()) << llh.message();
  EXPECT_GT(llh->records[0].r_e_m.norm(), 6.3e6);
}

TEST_F(PosLayouts, DamagedFilesAreRefusedOrReadFinite) {
  // A property test: 400 copies of real files (each layout) with 1-4 random bytes changed (seeded).
  // Each is refused with one line naming the file, or read with finite numbers only.
  const std::vector<std::string> files = {
      ReadText(dir_ + "/xyz.pos"), ReadText(Rnx2rtkp(dir_, "llh", "")),
      ReadText(Rnx2rtkp(dir_, "enu", "-a")), ReadText(Rnx2rtkp(dir_, "dms", "-g -s , -t -u"))};
  for (const std::string& t : files) {
    auto f = ParsePos(t, "intact.pos");
    ASSERT_TRUE(f.ok()) << f.message();
    ASSERT_EQ(f->records.size(), 115u);
  }
  int refused = 0, read = 0;
  for (uint32_t seed = 1; seed <= 400; ++seed) {
    std::mt19937 rng(seed);
    std::string t = files[seed % files.size()];
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int i = 0; i < flips; ++i) {
      const char alphabet[] = "0123456789.-+ ,/:%naieEdD\n\t(x";
      t[rng() % t.size()] =
          rng() % 3 ? alphabet[rng() % (sizeof alphabet - 1)] : static_cast<char>(rng() % 256);
    }
    auto f = ParsePos(t, "damaged.pos");
    if (!f.ok()) {
      ++refused;
      EXPECT_EQ(f.message().rfind("damaged.pos:", 0), 0u) << f.message();
      EXPECT_EQ(f.message().find('\n'), std::string::npos) << f.message();
      continue;
    }
    ++read;
    for (const PosRecord& r : f->records) {
      ASSERT_TRUE(r.r_e_m.allFinite() && r.cov_r_e_m2.allFinite() && std::isfinite(r.age_s) &&
                  std::isfinite(r.ratio) && r.v_e_mps.allFinite() && r.cov_v_e.allFinite())
          << "seed " << seed;
    }
  }
  std::printf("damaged .pos files: %d refused, %d read\n", refused, read);
  EXPECT_GT(refused, 0);
  EXPECT_GT(read, 0);
}

}  // namespace
}  // namespace dgkit::gnss
