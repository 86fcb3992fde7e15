// dgsim's u-blox 8 stream carries RXM-SFRBX words as a real receiver sends them (issue 9,
// must-shows 2 and 3): RTKLIB's convbin (an independent LNAV decoder) recovers every ephemeris
// field of the simulation's truth (base/base.nav) from them, dgkit's decoder the same ephemerides
// with no parity failure, and `dgkit gnss --mode single` solves from the capture alone.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include <nlohmann/json.hpp>

#include "cli_runner.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "dgsim/dgsim_test_util.hpp"
#include "test_paths.hpp"

namespace dgkit::gnss {
namespace {

namespace fs = std::filesystem;

bool HaveTool(const char* name) {
  return std::system((std::string("command -v ") + name + " > /dev/null 2>&1").c_str()) == 0;
}

// Every field of two ephemerides of one data set; `weeks_mod_1024`: times compared modulo 1024
// weeks (convbin resolves the 10-bit week against today's date: a 2005 sky decodes 19.6 years
// late).
void ExpectSameEphemeris(const GpsEphemeris& a, const GpsEphemeris& b, bool weeks_mod_1024) {
  const std::string what = "G" + std::to_string(a.sat.prn) + " IODE " + std::to_string(a.iode);
  auto same = [](double x, double y) { return std::fabs(x - y) <= 1e-11 * std::fabs(y) + 1e-300; };
  auto same_time = [&](GpsTime x, GpsTime y) {
    const int64_t d = x - y;
    if (!weeks_mod_1024) return std::llabs(d) <= 1000;  // ns: RINEX prints whole seconds
    constexpr int64_t kRollover = 1024 * kNsPerWeek;
    return std::llabs(((d % kRollover) + kRollover + kRollover / 2) % kRollover - kRollover / 2) <=
           1000;
  };
  EXPECT_TRUE(same_time(a.toc, b.toc)) << what;
  EXPECT_TRUE(same_time(a.toe, b.toe)) << what;
  EXPECT_TRUE(same(a.af0_s, b.af0_s)) << what << " af0";
  EXPECT_TRUE(same(a.af1_s_per_s, b.af1_s_per_s)) << what << " af1";
  EXPECT_TRUE(same(a.af2_sps2, b.af2_sps2)) << what << " af2";
  EXPECT_TRUE(same(a.tgd_s, b.tgd_s)) << what << " tgd";
  EXPECT_EQ(a.iodc, b.iodc) << what;
  EXPECT_EQ(a.health, b.health) << what;
  EXPECT_EQ(a.codes_on_l2, b.codes_on_l2) << what;
  EXPECT_EQ(a.l2p_data_flag, b.l2p_data_flag) << what;
  // LNAV carries the URA index; a RINEX file the metres (base.nav: the source file's value).
  EXPECT_EQ(UraIndexFromMetres(a.ura_m), UraIndexFromMetres(b.ura_m)) << what << " URA";
  EXPECT_TRUE(same(a.sqrt_a_sqrtm, b.sqrt_a_sqrtm)) << what << " sqrtA";
  EXPECT_TRUE(same(a.e, b.e)) << what << " e";
  EXPECT_TRUE(same(a.i0_rad, b.i0_rad)) << what << " i0";
  EXPECT_TRUE(same(a.omega0_rad, b.omega0_rad)) << what << " Omega0";
  EXPECT_TRUE(same(a.omega_rad, b.omega_rad)) << what << " omega";
  EXPECT_TRUE(same(a.m0_rad, b.m0_rad)) << what << " M0";
  EXPECT_TRUE(same(a.delta_n_rps, b.delta_n_rps)) << what << " dn";
  EXPECT_TRUE(same(a.omega_dot_rps, b.omega_dot_rps)) << what << " OmegaDot";
  EXPECT_TRUE(same(a.idot_rps, b.idot_rps)) << what << " IDOT";
  EXPECT_TRUE(same(a.cuc_rad, b.cuc_rad)) << what << " Cuc";
  EXPECT_TRUE(same(a.cus_rad, b.cus_rad)) << what << " Cus";
  EXPECT_TRUE(same(a.crc_m, b.crc_m)) << what << " Crc";
  EXPECT_TRUE(same(a.crs_m, b.crs_m)) << what << " Crs";
  EXPECT_TRUE(same(a.cic_rad, b.cic_rad)) << what << " Cic";
  EXPECT_TRUE(same(a.cis_rad, b.cis_rad)) << what << " Cis";
  EXPECT_EQ(a.fit_interval_h, b.fit_interval_h) << what;
}

const GpsEphemeris* FindSet(const std::vector<const GpsEphemeris*>& all, const GpsEphemeris& e) {
  for (const GpsEphemeris* m : all)
    if (m->sat == e.sat && m->iode == e.iode && m->iodc == e.iodc) return m;
  return nullptr;
}

class DgsimSfrbx : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = new std::string(::dgsim::test::TempDir("sfrbx_m8"));
    ::dgsim::test::WriteText(
        *dir_ + "/m8.toml", "preset = \"smoke\"\n[gnss]\nreceiver = \"ublox-m8\"\nrate_hz = 5.0\n");
    const auto r =
        ::dgsim::test::RunDgsim("--scenario " + *dir_ + "/m8.toml --out " + *dir_ + "/sim");
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  static void TearDownTestSuite() {
    if (!::testing::Test::HasFailure()) fs::remove_all(*dir_);
    delete dir_;
  }
  static std::string sim() { return *dir_ + "/sim"; }
  static std::string* dir_;
};
std::string* DgsimSfrbx::dir_;

TEST_F(DgsimSfrbx, ConvbinRecoversEveryFieldAndDgkitTheSameEphemerides) {
  if (!HaveTool("convbin")) GTEST_SKIP() << "convbin (Debian package rtklib) not installed";
  const std::string cmd = "cd " + sim() +
                          " && convbin -r ubx -v 3.04 -n rover.nav -o /dev/null devices/ublox.ubx"
                          " > convbin.log 2>&1";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  auto truth = ReadRinexNav(sim() + "/base/base.nav");
  auto conv = ReadRinexNav(sim() + "/rover.nav");
  ASSERT_TRUE(truth.ok()) << truth.message();
  ASSERT_TRUE(conv.ok()) << conv.message();
  const auto truth_all = truth->All(), conv_all = conv->All();
  ASSERT_GE(conv_all.size(), 8u) << "convbin decoded few ephemerides from the SFRBX words";
  for (const GpsEphemeris* c : conv_all) {
    const GpsEphemeris& e = *c;
    const GpsEphemeris* t = FindSet(truth_all, e);
    ASSERT_NE(t, nullptr) << "G" << e.sat.prn << " IODE " << e.iode << " not in base.nav";
    ExpectSameEphemeris(e, *t, /*weeks_mod_1024=*/true);
  }

  auto ours = ReadUbxFile(sim() + "/devices/ublox.ubx");
  ASSERT_TRUE(ours.ok()) << ours.message();
  EXPECT_EQ(ours->stats.lnav.words_bad_parity, 0u);
  EXPECT_EQ(ours->stats.lnav.subframes_bad_parity, 0u);
  EXPECT_GT(ours->stats.lnav.subframes, 100u);
  const auto ours_all = ours->nav.All();
  EXPECT_EQ(ours_all.size(), conv_all.size());
  for (const GpsEphemeris* o : ours_all) {
    const GpsEphemeris& e = *o;
    const GpsEphemeris* t = FindSet(truth_all, e);
    ASSERT_NE(t, nullptr) << "G" << e.sat.prn << " IODE " << e.iode << " not in base.nav";
    ExpectSameEphemeris(e, *t, /*weeks_mod_1024=*/false);
    EXPECT_NE(FindSet(conv_all, e), nullptr) << "G" << e.sat.prn << " not decoded by convbin";
  }
}

TEST_F(DgsimSfrbx, SinglePointFromTheCaptureAlone) {
  const std::string dgkit = DGKIT_BINARY_DIR + "/ground/dgkit";
  const auto r = testing::RunCommand(
      dgkit, {"gnss", "--mode", "single", "--rover", sim() + "/devices/ublox.ubx", "-o",
              *dir_ + "/single.pos", "--json", *dir_ + "/single.json"});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("parity"), std::string::npos) << r.err;
  const auto json = nlohmann::json::parse(testing::ReadWholeFile(*dir_ + "/single.json"));
  const long epochs = json.at("epochs").get<long>(), solutions = json.at("solutions").get<long>();
  EXPECT_GT(epochs, 600);  // 139 s at 5 Hz
  // The capture is read whole before solving, so the ephemerides decoded from its subframes serve
  // the epochs before them too: every epoch has a solution.
  EXPECT_EQ(solutions, epochs) << json.dump();

  // Without subframe 4 page 18 in 139 s the capture has no Klobuchar set: it is said, and taken
  // from a navigation file given.
  EXPECT_NE(r.err.find("no Klobuchar coefficients"), std::string::npos) << r.err;
  const auto r2 = testing::RunCommand(
      dgkit, {"gnss", "--mode", "single", "--rover", sim() + "/devices/ublox.ubx", "--nav",
              sim() + "/base/base.nav", "-o", *dir_ + "/single2.pos"});
  ASSERT_EQ(r2.exit_code, 0) << r2.err;
  EXPECT_NE(r2.err.find("Klobuchar coefficients from " + sim() + "/base/base.nav"),
            std::string::npos)
      << r2.err;
}

}  // namespace
}  // namespace dgkit::gnss
