// Issue 3, must-show 3, on the dgsim output: RTKLIB (Debian's convbin and rnx2rtkp; they share no
// code with dgsim) converts DIR/devices/ublox.ubx of the `smoke` preset and solves L1 kinematic
// RTK against DIR/base/base.obs + base.nav; >= 95 % of the epochs are fixed and the fixed antenna
// positions are within 3 cm (3D RMS) of truth/antenna.csv. This checks the whole chain at once:
// the rover observables and their time tags, the LNAV subframes (convbin decodes the rover's
// ephemerides from RXM-SFRB), the base RINEX, the lever arm and the antenna truth file.
//
// RTKLIB's relative mode models only the hydrostatic troposphere, so the must-show figure is
// measured in a dry atmosphere (docs/dgsim.md §11); the default humid atmosphere is run as well:
// RTKLIB still fixes, with a height bias of the size the wet-delay difference predicts.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "dgsim/gnss/models.hpp"
#include "dgsim/gnss/nav.hpp"
#include "dgsim_test_util.hpp"

namespace dgsim {
namespace {

namespace fs = std::filesystem;

bool HaveTool(const char* name) {
  return std::system((std::string("command -v ") + name + " > /dev/null 2>&1").c_str()) == 0;
}

struct PosRow {
  double t_gps_s = 0;
  std::array<double, 3> r{};
  int q = 0;
};

// RTKLIB .pos (rnx2rtkp -e: ECEF; times "yyyy/mm/dd hh:mm:ss.sss" GPST).
std::vector<PosRow> ReadPos(const std::string& path) {
  std::vector<PosRow> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    int y, mo, d, h, mi;
    double s;
    PosRow r;
    if (std::sscanf(line.c_str(), "%d/%d/%d %d:%d:%lf %lf %lf %lf %d", &y, &mo, &d, &h, &mi, &s,
                    &r.r[0], &r.r[1], &r.r[2], &r.q) != 10)
      continue;
    std::tm tm{};
    tm.tm_year = y - 1900;
    tm.tm_mon = mo - 1;
    tm.tm_mday = d;
    tm.tm_hour = h;
    tm.tm_min = mi;
    // GPS time has no leap seconds: seconds since 1980-01-06 by the civil calendar.
    const double days = static_cast<double>(timegm(&tm) - 315964800) / 86400.0;
    r.t_gps_s = days * 86400.0 + s;
    rows.push_back(r);
  }
  return rows;
}

struct Figures {
  std::string dir;  // kept when a check fails, for inspection
  int epochs = 0, solutions = 0, fixed = 0, wrong_fixes = 0;
  double fixed_pct = 0, rms_3d_m = 0, max_3d_m = 0, rms_up_m = 0, mean_up_m = 0;
};

std::array<double, 3> BaseEcef(const std::string& gnss_toml) {
  const std::string t = test::ReadFile(gnss_toml);
  std::smatch m;
  std::regex re(R"(\n\[base\][^\[]*r_e_m = \[([^,]+), ([^,]+), ([^\]]+)\])");
  EXPECT_TRUE(std::regex_search(t, m, re)) << gnss_toml;
  return {std::stod(m[1]), std::stod(m[2]), std::stod(m[3])};
}

// dgsim on `scenario_text` (a scenario file), convbin, rnx2rtkp; figures against antenna.csv.
Figures Solve(const std::string& name, const std::string& scenario_text) {
  Figures f;
  const std::string dir = test::TempDir("rtklib_" + name);
  f.dir = dir;
  test::WriteText(dir + "/scenario.in.toml", scenario_text);
  const auto run = test::RunDgsim("--scenario " + dir + "/scenario.in.toml --out " + dir);
  EXPECT_EQ(run.exit_code, 0) << run.err;
  if (run.exit_code != 0) return f;
  f.epochs = static_cast<int>(test::ReadCsv(dir + "/truth/gnss_epochs.csv").rows.size());
  std::string cmd = "cd " + dir +
                    " && convbin -r ubx -v 3.04 -od -os -o rover.obs -n rover.nav devices/ublox.ubx"
                    " > convbin.log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  // The ephemerides convbin decoded from the rover's subframes (RTKLIB's LNAV decoder) are the
  // ones of base.nav (the simulation's truth), field by field. LNAV carries the week modulo 1024
  // and convbin resolves it against today's date, so a 2005 flight decodes 19.6 years late: toe
  // and toc are compared modulo 1024 weeks.
  {
    namespace g = dgsim::gnss;
    auto conv = g::ReadRinexNav(dir + "/rover.nav");
    auto ours = g::ReadRinexNav(dir + "/base/base.nav");
    EXPECT_TRUE(conv.ok() && ours.ok());
    int matched = 0;
    if (conv.ok() && ours.ok())
      for (const auto& e : conv->ephemerides)
        for (const auto& m : ours->ephemerides) {
          constexpr int64_t kRollover = 1024 * dgkit::kNsPerWeek;
          auto same_mod = [&](dgkit::GpsTime a, dgkit::GpsTime b) {
            return ((a - b) % kRollover + kRollover) % kRollover == 0;
          };
          if (m.prn != e.prn || m.iode != e.iode || !same_mod(m.toe, e.toe)) continue;
          auto same = [](double a, double b) { return std::fabs(a - b) <= 1e-11 * std::fabs(b); };
          EXPECT_TRUE(same(e.sqrt_a_sqrt_m, m.sqrt_a_sqrt_m) && same(e.e, m.e) &&
                      same(e.m0_rad, m.m0_rad) && same(e.omega0_rad, m.omega0_rad) &&
                      same(e.i0_rad, m.i0_rad) && same(e.omega_rad, m.omega_rad) &&
                      same(e.af0_s, m.af0_s) && same(e.af1_s_per_s, m.af1_s_per_s) &&
                      same_mod(e.toc, m.toc) && e.iodc == m.iodc)
              << "PRN " << e.prn;
          ++matched;
        }
    EXPECT_GE(matched, 8) << "convbin decoded few ephemerides from the subframes";
    EXPECT_EQ(matched, conv.ok() ? static_cast<int>(conv->ephemerides.size()) : -1);
  }

  const auto base = BaseEcef(dir + "/truth/gnss.toml");
  char r[128];
  std::snprintf(r, sizeof r, "%.4f %.4f %.4f", base[0], base[1], base[2]);
  // Broadcast Klobuchar and RTKLIB's own Saastamoinen at both receivers (the rover flies ~300 m
  // above the base), fix-and-hold ambiguity resolution.
  test::WriteText(dir + "/rtk.conf",
                  "pos1-tropopt       =saas\npos1-ionoopt       =brdc\n"
                  "pos2-armode        =fix-and-hold\n");
  cmd = "cd " + dir + " && rnx2rtkp -k rtk.conf -p 2 -f 1 -e -r " + r +
        " -o kinematic.pos rover.obs base/base.obs base/base.nav > rnx2rtkp.log 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const auto rows = ReadPos(dir + "/kinematic.pos");
  f.solutions = static_cast<int>(rows.size());
  const test::AntennaPath truth(dir + "/truth/antenna.csv");
  double s2 = 0, su = 0, su2 = 0;
  for (const PosRow& row : rows) {
    if (row.q != 1 || !truth.Covers(row.t_gps_s)) continue;
    ++f.fixed;
    const auto t = truth.At(row.t_gps_s);
    const double e = test::Dist(row.r, t);
    // Up component: along the ellipsoid normal ~ the geocentric direction here (< 0.2 deg off).
    const double n = std::sqrt(t[0] * t[0] + t[1] * t[1] + t[2] * t[2]);
    const double up =
        ((row.r[0] - t[0]) * t[0] + (row.r[1] - t[1]) * t[1] + (row.r[2] - t[2]) * t[2]) / n;
    s2 += e * e;
    su += up;
    su2 += up * up;
    f.max_3d_m = std::max(f.max_3d_m, e);
    if (e > 0.10) ++f.wrong_fixes;
  }
  if (f.fixed > 0) {
    f.rms_3d_m = std::sqrt(s2 / f.fixed);
    f.mean_up_m = su / f.fixed;
    f.rms_up_m = std::sqrt(su2 / f.fixed);
  }
  f.fixed_pct = 100.0 * f.fixed / std::max(f.epochs, 1);
  std::printf(
      "%s: %d epochs, %d solutions, %d fixed (%.1f %%), fixed 3D RMS %.4f m (max %.4f m; up: mean "
      "%+.4f m, RMS %.4f m), %d fixes > 10 cm  [%s]\n",
      name.c_str(), f.epochs, f.solutions, f.fixed, f.fixed_pct, f.rms_3d_m, f.max_3d_m,
      f.mean_up_m, f.rms_up_m, f.wrong_fixes, dir.c_str());
  return f;
}

void CleanUp(const Figures& f) {
  if (!::testing::Test::HasFailure() && !f.dir.empty()) fs::remove_all(f.dir);
}

#define REQUIRE_TOOLS()                                                                      \
  if (!HaveTool("convbin") || !HaveTool("rnx2rtkp"))                                         \
    GTEST_SKIP() << "RTKLIB convbin/rnx2rtkp not installed (tools/install-deps.sh installs " \
                    "rtklib)";

TEST(DgsimRtklib, SmokeFlightFixesAndMatchesTheAntennaTruth) {
  REQUIRE_TOOLS();
  const Figures f = Solve("smoke_dry", "preset = \"smoke\"\n[gnss]\nrelative_humidity = 0.0\n");
  EXPECT_GT(f.epochs, 600);  // 139 s at 5 Hz
  EXPECT_GE(f.fixed, 0.95 * f.epochs);
  EXPECT_LT(f.rms_3d_m, 0.03);
  EXPECT_EQ(f.wrong_fixes, 0);
  CleanUp(f);
}

TEST(DgsimRtklib, SmokeFlightAtTenHertzOnAnM8) {
  REQUIRE_TOOLS();
  const Figures f = Solve("smoke_m8_dry",
                          "preset = \"smoke\"\n[gnss]\nrelative_humidity = 0.0\n"
                          "receiver = \"ublox-m8\"\nrate_hz = 10.0\n");
  EXPECT_GT(f.epochs, 1200);
  EXPECT_GE(f.fixed, 0.95 * f.epochs);
  EXPECT_LT(f.rms_3d_m, 0.03);
  EXPECT_EQ(f.wrong_fixes, 0);
  CleanUp(f);
}

// Default humid atmosphere: RTKLIB ignores the wet delay difference between the base and the
// aircraft; its fixed heights are biased by a few times that zenith difference (mask 15 deg).
TEST(DgsimRtklib, HumidSmokeFlightBiasesRtklibHeightsAsPredicted) {
  REQUIRE_TOOLS();
  const Figures f = Solve("smoke_humid", "preset = \"smoke\"\n");
  EXPECT_GE(f.fixed, 0.95 * f.epochs);
  EXPECT_EQ(f.wrong_fixes, 0);
  // The simulator's own model: zenith wet delay at the base (25 m) minus at 325 m.
  namespace g = dgsim::gnss;
  const g::Geodetic ground{23.0 * M_PI / 180, 120.22 * M_PI / 180, 25.0};
  const g::Geodetic air{23.0 * M_PI / 180, 120.22 * M_PI / 180, 325.0};
  const double dzwd =
      (g::TroposphereDelayM(ground, M_PI / 2, 0.7) - g::TroposphereDelayM(ground, M_PI / 2, 0)) -
      (g::TroposphereDelayM(air, M_PI / 2, 0.7) - g::TroposphereDelayM(air, M_PI / 2, 0));
  std::printf("zenith wet delay ground - 300 m: %.4f m; RTKLIB mean up error %+.4f m\n", dzwd,
              f.mean_up_m);
  EXPECT_GT(dzwd, 0.010);
  // Relative to the base, the rover's ranges carry dzwd x mapping(el) less delay than RTKLIB
  // models. Differencing (the clock) absorbs the common part; what grows toward low elevations
  // maps into the height with the opposite sign of the delay error: the rover appears lower by
  // 1-4 x dzwd, and the error is (almost) all in the height.
  EXPECT_LT(f.mean_up_m, -1.0 * dzwd);
  EXPECT_GT(f.mean_up_m, -4.0 * dzwd);
  EXPECT_GT(f.rms_up_m * f.rms_up_m, 0.8 * f.rms_3d_m * f.rms_3d_m);
  CleanUp(f);
}

}  // namespace
}  // namespace dgsim
