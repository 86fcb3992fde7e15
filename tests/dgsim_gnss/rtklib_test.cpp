// Independent GNSS check of dgsim (issue 3, must-show 3): Debian's RTKLIB converts the
// simulated u-blox 6 stream (convbin) and solves L1 kinematic RTK against the simulated base
// (rnx2rtkp -p 2 -f 1); the fixed antenna positions are compared with the truth path. RTKLIB
// shares no code with dgsim, so agreement tests the observables, the time tags, the subframes
// (convbin decodes the ephemerides from RXM-SFRB) and the RINEX writers together.
#include "dgsim/gnss/gnss_sim.hpp"
#include "dgsim_gnss/trajectories.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <sstream>
#include "test_paths.hpp"

using namespace dgkit;
using namespace dgsim::gnss;
using namespace dgsim_test;

namespace {

const std::string kNav = DGKIT_DATA_DIR + "/gnss/geonet-rtk/30400920.05n";

bool HaveTool(const char* name) {
  std::string cmd = std::string("command -v ") + name + " > /dev/null 2>&1";
  return std::system(cmd.c_str()) == 0;
}

int RunCommand(const std::string& cmd) {
  int rc = std::system(cmd.c_str());
  return rc;
}

struct PosRow {
  GpsTime t;
  Eigen::Vector3d r_e_m;
  int q = 0, ns = 0;
  double ratio = 0;
};

// RTKLIB .pos with ECEF positions; the time is GPST as "week tow" or "yyyy/mm/dd hh:mm:ss".
std::vector<PosRow> ReadPos(const std::string& path) {
  std::vector<PosRow> rows;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    if (line.empty() || line[0] == '%') continue;
    std::istringstream is(line);
    std::string a, b;
    is >> a >> b;
    std::optional<GpsTime> t;
    if (a.find('/') != std::string::npos) {
      int y, mo, d, h, mi;
      double s;
      if (std::sscanf((a + " " + b).c_str(), "%d/%d/%d %d:%d:%lf", &y, &mo, &d, &h, &mi, &s) != 6)
        continue;
      const int whole = static_cast<int>(std::floor(s));
      t = FromGpsCalendar({y, mo, d, h, mi, whole, std::llround((s - whole) * 1e9)});
    } else {
      t = FromWeekTowSeconds(std::stoi(a), std::stod(b));
    }
    PosRow r;
    double sd[6], age;
    is >> r.r_e_m.x() >> r.r_e_m.y() >> r.r_e_m.z() >> r.q >> r.ns;
    for (double& x : sd) is >> x;
    is >> age >> r.ratio;
    if (!t || !is) continue;
    r.t = *t;
    rows.push_back(r);
  }
  return rows;
}

struct RtkFigures {
  int sim_epochs = 0, pos_epochs = 0, fixed = 0;
  double rms_fixed_3d_m = 0, max_fixed_3d_m = 0;
  int wrong_fixes = 0;  // fixed epochs > 10 cm from truth
};

// Simulates, converts and solves one flight; files are kept in the build tree for inspection.
RtkFigures RunFlight(const std::string& name, const AntennaTrajectory& traj, GnssSimConfig c) {
  RtkFigures f;
  const std::string dir = DGKIT_BINARY_DIR + "/dgsim_gnss_rtk/" + name;
  std::filesystem::create_directories(dir);
  auto res = SimulateGnss(c, traj);
  EXPECT_TRUE(res.ok()) << res.message();
  if (!res.ok()) return f;
  f.sim_epochs = res->stats.rover_epochs;
  EXPECT_TRUE(WriteFile(dir + "/rover.ubx", res->RoverStream()).ok());
  EXPECT_TRUE(WriteFile(dir + "/base.obs", res->base_obs_rinex).ok());
  EXPECT_TRUE(WriteFile(dir + "/base.nav", res->base_nav_rinex).ok());
  {
    std::ofstream truth(dir + "/antenna_truth.csv");
    truth << "gps_time_s,x_m,y_m,z_m\n";
    char buf[160];
    for (const auto& ep : res->rover_epochs) {
      std::snprintf(buf, sizeof buf, "%.9f,%.4f,%.4f,%.4f\n", ep.t_true.seconds(),
                    ep.antenna.r_e_m.x(), ep.antenna.r_e_m.y(), ep.antenna.r_e_m.z());
      truth << buf;
    }
  }
  std::string cmd = "cd " + dir +
                    " && convbin -r ubx -v 3.04 -od -os -o rover.obs -n rover.nav rover.ubx"
                    " > convbin.log 2>&1";
  EXPECT_EQ(RunCommand(cmd), 0) << cmd;
  // convbin decoded the ephemerides from our RXM-SFRB subframes: they must be ours, field by
  // field (RTKLIB's own LNAV decoder against our encoder).
  {
    auto conv = ReadRinexNav(dir + "/rover.nav");
    EXPECT_TRUE(conv.ok()) << conv.message();
    int matched = 0;
    if (conv.ok()) {
      for (const auto& e : conv->ephemerides) {
        for (const auto& m : res->nav.ephemerides) {
          if (m.prn != e.prn || m.iode != e.iode || m.toe != e.toe) continue;
          auto rel = [](double a, double b) {
            return std::fabs(a - b) <= 1e-11 * std::fabs(b) + 1e-30;
          };
          EXPECT_TRUE(rel(e.sqrt_a_sqrt_m, m.sqrt_a_sqrt_m) && rel(e.e, m.e) &&
                      rel(e.m0_rad, m.m0_rad) && rel(e.omega0_rad, m.omega0_rad) &&
                      rel(e.i0_rad, m.i0_rad) && rel(e.omega_rad, m.omega_rad) &&
                      rel(e.omega_dot_rps, m.omega_dot_rps) && rel(e.delta_n_rps, m.delta_n_rps) &&
                      rel(e.af0_s, m.af0_s) && rel(e.af1_s_per_s, m.af1_s_per_s) &&
                      rel(e.tgd_s, m.tgd_s) && rel(e.crs_m, m.crs_m) && rel(e.cuc_rad, m.cuc_rad) &&
                      e.iodc == m.iodc && e.toc == m.toc)
              << "PRN " << e.prn;
          ++matched;
        }
      }
      EXPECT_GE(matched, 6) << "convbin decoded too few ephemerides from RXM-SFRB";
      EXPECT_EQ(matched, static_cast<int>(conv->ephemerides.size()));
    }
  }
  char base[128];
  std::snprintf(base, sizeof base, "%.4f %.4f %.4f", c.base_r_e_m.x(), c.base_r_e_m.y(),
                c.base_r_e_m.z());
  // RTKLIB's own Saastamoinen and broadcast Klobuchar on both receivers: the rover flies 300 m
  // above the base, so the differential troposphere (~9 cm zenith) must be modelled.
  EXPECT_TRUE(WriteFile(dir + "/rtk.conf",
                        std::string("pos1-tropopt       =saas\npos1-ionoopt       =brdc\n"))
                  .ok());
  cmd = "cd " + dir + " && rnx2rtkp -k rtk.conf -p 2 -f 1 -e -d 6 -r " + base +
        " -o kinematic.pos rover.obs base.obs base.nav rover.nav > rnx2rtkp.log 2>&1";
  EXPECT_EQ(RunCommand(cmd), 0) << cmd;
  auto rows = ReadPos(dir + "/kinematic.pos");
  f.pos_epochs = static_cast<int>(rows.size());
  double s2 = 0;
  for (const auto& r : rows) {
    if (r.q != 1) continue;
    ++f.fixed;
    const double err = (r.r_e_m - traj(r.t).r_e_m).norm();
    s2 += err * err;
    f.max_fixed_3d_m = std::max(f.max_fixed_3d_m, err);
    if (err > 0.10) ++f.wrong_fixes;
  }
  if (f.fixed > 0) f.rms_fixed_3d_m = std::sqrt(s2 / f.fixed);
  std::printf(
      "%s: %d simulated epochs, %d solutions, %d fixed (%.1f %%), fixed 3D RMS %.4f m, "
      "max %.4f m, %d fixes > 10 cm\n",
      name.c_str(), f.sim_epochs, f.pos_epochs, f.fixed,
      100.0 * f.fixed / std::max(f.sim_epochs, 1), f.rms_fixed_3d_m, f.max_fixed_3d_m,
      f.wrong_fixes);
  return f;
}

GnssSimConfig FlightConfig(uint64_t seed) {
  GnssSimConfig c;
  c.nav_path = kNav;
  c.start = *FromGpsCalendar({2024, 5, 20, 2, 0, 0, 0});
  c.end = c.start + 120 * kNsPerSecond;
  c.seed = seed;
  // The sky of 2005-04-02 12:30 GPST (9 satellites above 15 deg at Tainan). At 00:00 only 7
  // are above RTKLIB's 15 deg mask and its L1 ambiguity resolution then needs ~80 s.
  c.source_offset_s = 12.5 * 3600;
  Enu f;
  c.base_r_e_m = f.ToEcef({-3000, -2500, 0});  // 3.9 km from the circle's centre
  return c;
}

#define REQUIRE_TOOLS()                                                                      \
  if (!std::filesystem::exists(kNav)) GTEST_SKIP() << "real data missing: " << kNav;         \
  if (!HaveTool("convbin") || !HaveTool("rnx2rtkp"))                                         \
    GTEST_SKIP() << "RTKLIB convbin/rnx2rtkp not installed (tools/install-deps.sh installs " \
                    "rtklib)";

}  // namespace

// RTKLIB's relative mode models only the hydrostatic troposphere (Saastamoinen with zero
// humidity, Niell mapping) at rover and base. The must-show figure (fixes >= 95 %, fixed
// positions within 3 cm 3D RMS of truth) is therefore measured in a dry atmosphere, where every
// simulated effect is one RTKLIB models; the humid default follows below.
TEST(DgsimGnssRtklib, KinematicL1FixesTheCircleFlight) {
  REQUIRE_TOOLS();
  GnssSimConfig c = FlightConfig(11);
  c.atmosphere.relative_humidity = 0.0;
  RtkFigures f = RunFlight("circle", Circle(c.start), c);
  EXPECT_GE(f.fixed, 0.95 * f.sim_epochs);
  EXPECT_LT(f.rms_fixed_3d_m, 0.03);
  EXPECT_EQ(f.wrong_fixes, 0);
}

TEST(DgsimGnssRtklib, KinematicL1FixesTheLineFlight) {
  REQUIRE_TOOLS();
  GnssSimConfig c = FlightConfig(12);
  c.atmosphere.relative_humidity = 0.0;
  // Centred on the origin: from 2 km west to 2 km east.
  RtkFigures f = RunFlight("line", Line(c.start + 60 * kNsPerSecond), c);
  EXPECT_GE(f.fixed, 0.95 * f.sim_epochs);
  EXPECT_LT(f.rms_fixed_3d_m, 0.03);
  EXPECT_EQ(f.wrong_fixes, 0);
}

// The default, humid standard atmosphere (70 %): the zenith wet delay is ~1.4 cm smaller at
// 300 m than on the ground. RTKLIB ignores that difference, which maps into its heights as a
// bias of 2-3x the zenith difference (15 deg mask); it still fixes every epoch.
TEST(DgsimGnssRtklib, HumidAtmosphereBiasesRtklibHeightsAsPredicted) {
  REQUIRE_TOOLS();
  GnssSimConfig c = FlightConfig(11);
  auto traj = Circle(c.start);
  RtkFigures f = RunFlight("circle_humid", traj, c);
  EXPECT_GE(f.fixed, 0.95 * f.sim_epochs);
  EXPECT_EQ(f.wrong_fixes, 0);
  // Predicted zenith wet difference from the simulator's own model.
  const Geodetic ground = EcefToGeodetic(c.base_r_e_m);
  const Geodetic air = EcefToGeodetic(traj(c.start).r_e_m);
  const double dzwd =
      (TroposphereDelayM(ground, M_PI / 2, 0.7) - TroposphereDelayM(ground, M_PI / 2, 0)) -
      (TroposphereDelayM(air, M_PI / 2, 0.7) - TroposphereDelayM(air, M_PI / 2, 0));
  std::printf("zenith wet delay ground - 300 m: %.4f m; RTKLIB fixed 3D RMS %.4f m\n", dzwd,
              f.rms_fixed_3d_m);
  EXPECT_GT(dzwd, 0.010);
  EXPECT_LT(f.rms_fixed_3d_m, 4 * dzwd);
  EXPECT_GT(f.rms_fixed_3d_m, 1 * dzwd);
}

// RTKLIB single point positioning on the simulated base: within a few metres of its truth
// (broadcast iono + Saastamoinen in RTKLIB; the simulated errors are the iono/tropo model
// differences, the per-satellite broadcast error, code noise and multipath).
TEST(DgsimGnssRtklib, SinglePointOnTheBaseIsWithinAFewMetres) {
  REQUIRE_TOOLS();
  GnssSimConfig c = FlightConfig(13);
  const std::string dir = DGKIT_BINARY_DIR + "/dgsim_gnss_rtk/base_spp";
  std::filesystem::create_directories(dir);
  auto res = SimulateGnss(c, Line(c.start));
  ASSERT_TRUE(res.ok()) << res.message();
  ASSERT_TRUE(WriteFile(dir + "/base.obs", res->base_obs_rinex).ok());
  ASSERT_TRUE(WriteFile(dir + "/base.nav", res->base_nav_rinex).ok());
  // The single-point configuration of the GEONET reference results: broadcast iono,
  // Saastamoinen, 15 deg mask.
  const std::string conf = DGKIT_DATA_DIR + "/gnss/geonet-rtk/rtklib-spp-brdc.conf";
  std::string cmd = "cd " + dir + " && rnx2rtkp -k " + conf +
                    " -p 0 -e -o spp.pos base.obs base.nav > rnx2rtkp.log 2>&1";
  ASSERT_EQ(RunCommand(cmd), 0) << cmd;
  auto rows = ReadPos(dir + "/spp.pos");
  ASSERT_GE(rows.size(), 100u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  double worst = 0;
  for (const auto& r : rows) {
    mean += r.r_e_m;
    worst = std::max(worst, (r.r_e_m - c.base_r_e_m).norm());
  }
  mean /= static_cast<double>(rows.size());
  const double bias = (mean - c.base_r_e_m).norm();
  std::printf("base SPP: %zu epochs, mean 3D error %.2f m, worst %.2f m\n", rows.size(), bias,
              worst);
  EXPECT_LT(bias, 5.0);
  EXPECT_LT(worst, 10.0);
}
