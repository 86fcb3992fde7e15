// dgsim GNSS simulation: determinism, observation equations, receiver clock tags, sharp-turn
// slips and partial outages, and the UBX/RINEX outputs' structure.
#include "dgsim/gnss/gnss_sim.hpp"
#include "dgsim_gnss/trajectories.hpp"

#include <dgkit/common/bytes.hpp>
#include <dgkit/common/ubx.hpp>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include "test_paths.hpp"

using namespace dgkit;
using namespace dgsim::gnss;
using namespace dgsim_test;

namespace {

const std::string kNav = DGKIT_DATA_DIR + "/gnss/geonet-rtk/30400920.05n";

GnssSimConfig BaseConfig(double duration_s) {
  GnssSimConfig c;
  c.nav_path = kNav;
  c.start = *FromGpsCalendar({2024, 5, 20, 2, 0, 0, 0});
  c.end = c.start + static_cast<int64_t>(duration_s * 1e9);
  c.seed = 7;
  Enu f;
  c.base_r_e_m = f.ToEcef({-3000, -2500, 0});
  return c;
}

#define REQUIRE_DATA() \
  if (!std::filesystem::exists(kNav)) GTEST_SKIP() << "real data missing: " << kNav;

struct OwnedFrame {
  uint8_t cls, id;
  std::vector<uint8_t> payload;
};
// Splits the stream with the common UBX framer (checksums verified there).
std::vector<OwnedFrame> Deframe(const std::vector<uint8_t>& stream) {
  ubx::Framer fr;
  std::vector<OwnedFrame> frames;
  fr.Push(stream, [&](const ubx::Frame& f) {
    frames.push_back({f.cls, f.id, {f.payload.begin(), f.payload.end()}});
  });
  fr.Finish([&](const ubx::Frame& f) {
    frames.push_back({f.cls, f.id, {f.payload.begin(), f.payload.end()}});
  });
  EXPECT_EQ(fr.stats().garbage_bytes, 0u);
  EXPECT_EQ(fr.stats().checksum_errors, 0u);
  return frames;
}

}  // namespace

TEST(DgsimGnssSim, SameSeedSameBytesDifferentSeedDifferentNoise) {
  REQUIRE_DATA();
  GnssSimConfig c = BaseConfig(60);
  c.event_times = {c.start + 10'123'456'789LL, c.start + 31'000'000'000LL};
  auto traj = Circle(c.start);
  auto a = SimulateGnss(c, traj);
  ASSERT_TRUE(a.ok()) << a.message();
  auto b = SimulateGnss(c, traj);
  ASSERT_TRUE(b.ok());
  EXPECT_EQ(a->RoverStream(), b->RoverStream());
  EXPECT_EQ(a->base_obs_rinex, b->base_obs_rinex);
  EXPECT_EQ(a->base_nav_rinex, b->base_nav_rinex);
  c.seed = 8;
  auto d = SimulateGnss(c, traj);
  ASSERT_TRUE(d.ok());
  EXPECT_NE(a->RoverStream(), d->RoverStream());
  EXPECT_NE(a->base_obs_rinex, d->base_obs_rinex);
  // Same truth: the same satellites at the same ranges; only the noise differs.
  ASSERT_EQ(a->rover_epochs.size(), d->rover_epochs.size());
  double max_noise_diff = 0;
  for (size_t i = 0; i < a->rover_epochs.size(); ++i) {
    const auto &ea = a->rover_epochs[i], &ed = d->rover_epochs[i];
    EXPECT_EQ((ea.antenna.r_e_m - ed.antenna.r_e_m).norm() < 1e-3, true);
    for (const auto& oa : ea.obs)
      for (const auto& od : ed.obs)
        if (oa.prn == od.prn) {
          EXPECT_NEAR(oa.range_m, od.range_m, 1.0);  // clock random walk moves t_true by ns
          max_noise_diff = std::max(max_noise_diff, std::fabs((oa.pseudorange_m - oa.range_m) -
                                                              (od.pseudorange_m - od.range_m)));
        }
  }
  EXPECT_GT(max_noise_diff, 0.1);
}

// The pseudorange minus every modelled term leaves only noise + multipath; carrier minus code
// is constant (2 I + N lambda) apart from noise; the receiver's time tags sit at x.999 s.
TEST(DgsimGnssSim, StaticReceiverObservationsFollowTheModel) {
  REQUIRE_DATA();
  GnssSimConfig c = BaseConfig(120);
  Enu f;
  auto res = SimulateGnss(c, StaticPoint(f.ToEcef({0, 0, 2})));
  ASSERT_TRUE(res.ok()) << res.message();
  ASSERT_EQ(res->rover_epochs.size(), 600u);  // 5 Hz
  double s2 = 0;
  int n = 0;
  std::map<int, std::vector<double>> cmc;  // carrier - code (m), per PRN
  for (const auto& ep : res->rover_epochs) {
    EXPECT_EQ(ToWeekTow(ep.tag).tow_ns % 200'000'000, 199'000'000);  // x.199, ..., x.999
    EXPECT_NEAR(ep.clock_bias_s, -0.9e-3, 1e-5);
    EXPECT_GE(ep.obs.size(), 6u);
    for (const auto& o : ep.obs) {
      double model = o.range_m + kSpeedOfLight * ep.clock_bias_s - o.sat_clock_m + o.iono_m +
                     o.tropo_m +
                     SatelliteRangeBiasM(c.seed, o.prn, c.rover.broadcast_range_error_sigma_m);
      s2 += std::pow(o.pseudorange_m - model, 2);
      ++n;
      cmc[o.prn].push_back(o.carrier_cycles * kL1WavelengthM - o.pseudorange_m + 2 * o.iono_m);
      EXPECT_GT(o.el_rad, 5 * M_PI / 180);
    }
  }
  const double rms = std::sqrt(s2 / n);
  std::printf("static: %d observations, code residual RMS %.3f m\n", n, rms);
  EXPECT_GT(rms, 0.1);
  EXPECT_LT(rms, 0.8);
  for (auto& [prn, v] : cmc) {
    // No slip in 2 minutes at the default rate here: carrier - code is constant within the
    // code noise (a cycle slip would show as a 19 cm step; a missing 2I would drift).
    double m = 0;
    for (double x : v) m += x;
    m /= static_cast<double>(v.size());
    double sd = 0;
    for (double x : v) sd += (x - m) * (x - m);
    sd = std::sqrt(sd / static_cast<double>(v.size()));
    EXPECT_LT(sd, 1.0) << "PRN " << prn;
    // The integer ambiguity: (carrier - code + 2I) / lambda is near an integer up to code noise.
  }
  EXPECT_EQ(res->stats.slips, 0);
  // Doppler agrees with the carrier-phase rate: no bias (a sign error or a missing clock-drift
  // term would be ~80 Hz), scatter from phase noise, Doppler noise and clock noise (~0.1 Hz).
  double dsum = 0, dsum2 = 0;
  int dn = 0;
  for (size_t k = 0; k + 1 < res->rover_epochs.size(); ++k) {
    const auto& e0 = res->rover_epochs[k];
    const auto& e1 = res->rover_epochs[k + 1];
    for (const auto& o0 : e0.obs)
      for (const auto& o1 : e1.obs)
        if (o0.prn == o1.prn) {
          const double rate = (o1.carrier_cycles - o0.carrier_cycles) / 0.2;
          const double d = -0.5 * (o0.doppler_hz + o1.doppler_hz) - rate;
          dsum += d;
          dsum2 += d * d;
          ++dn;
        }
  }
  std::printf("Doppler - phase rate: mean %.4f Hz, RMS %.3f Hz over %d pairs\n", dsum / dn,
              std::sqrt(dsum2 / dn), dn);
  EXPECT_LT(std::fabs(dsum / dn), 0.02);
  EXPECT_LT(std::sqrt(dsum2 / dn), 0.3);
}

TEST(DgsimGnssSim, SharpTurnCausesSlipsAndPartialOutage) {
  REQUIRE_DATA();
  GnssSimConfig c = BaseConfig(90);
  c.simulate_base = false;
  auto res = SimulateGnss(c, SharpTurn(c.start, 30.0));  // 70 m radius: bank 58 deg
  ASSERT_TRUE(res.ok()) << res.message();
  int outage = 0, before = 100, after = 100;
  double max_tilt = 0;
  for (const auto& ep : res->rover_epochs) {
    const double t = static_cast<double>(ep.tag - c.start) * 1e-9;
    max_tilt = std::max(max_tilt, ep.tilt_rad);
    if (ep.obs.size() < 4) ++outage;
    if (t < 29) before = std::min(before, static_cast<int>(ep.obs.size()));
    if (t > 50) after = std::min(after, static_cast<int>(ep.obs.size()));
  }
  std::printf("sharp turn: max tilt %.1f deg, %d epochs with < 4 satellites, %d slips\n",
              max_tilt * 180 / M_PI, outage, res->stats.slips);
  EXPECT_GT(max_tilt * 180 / M_PI, 55);
  EXPECT_GT(outage, 10);  // the turn lasts ~6.7 s = 33 epochs at 5 Hz
  EXPECT_EQ(res->stats.outage_epochs, outage);
  EXPECT_GE(before, 6);
  EXPECT_GE(after, 6);  // re-acquired after the turn
  EXPECT_GT(res->stats.slips, 0);
  // Every satellite back after the turn restarts with loss of lock.
  int relock = 0;
  for (const auto& ep : res->rover_epochs) {
    const double t = static_cast<double>(ep.tag - c.start) * 1e-9;
    if (t > 36 && t < 45)
      for (const auto& o : ep.obs) relock += o.loss_of_lock;
  }
  EXPECT_GT(relock, 2);
}

TEST(DgsimGnssSim, Ublox6StreamFramesAndMessages) {
  REQUIRE_DATA();
  GnssSimConfig c = BaseConfig(40);
  c.event_times = {c.start + 5'500'000'000LL, c.start + 5'550'000'000LL,
                   c.start + 12'000'000'000LL};
  auto res = SimulateGnss(c, Line(c.start));
  ASSERT_TRUE(res.ok()) << res.message();
  auto frames = Deframe(res->RoverStream());
  std::map<std::pair<int, int>, int> count;  // (class, id)
  for (const auto& f : frames) count[std::make_pair(int{f.cls}, int{f.id})]++;
  EXPECT_EQ(count[std::make_pair(0x02, 0x10)], 200);  // RXM-RAW, 5 Hz, 40 s
  EXPECT_EQ(count[std::make_pair(0x01, 0x07)], 40);   // NAV-PVT, 1 Hz
  // TIM-TP: one per second, sent in the second before its pulse (pulses at +1 s .. +41 s: the
  // last epoch, true time +40.000 s, leaves after +40 s and announces +41 s).
  EXPECT_EQ(count[std::make_pair(0x0D, 0x01)], 41);
  EXPECT_EQ(count[std::make_pair(0x0D, 0x03)],
            2);  // TIM-TM2: two marks in one epoch -> the last one only
  EXPECT_GT(count[std::make_pair(0x02, 0x11)], 30);  // RXM-SFRB, one per satellite every 6 s
  EXPECT_EQ(static_cast<int>(res->pps_edges.size()), 41);
  ASSERT_EQ(res->pps_seconds.size(), res->pps_edges.size());
  for (size_t i = 0; i < res->pps_edges.size(); ++i) {
    EXPECT_EQ(res->pps_seconds[i], c.start + static_cast<int64_t>(i + 1) * kNsPerSecond);
    EXPECT_LE(std::abs(res->pps_edges[i] - res->pps_seconds[i]), 11);  // qErr, +-10.5 ns
  }
  // TIM-TM2 count tells the lost mark: 2 then 3.
  std::vector<int> counts;
  for (const auto& f : frames)
    if (f.cls == 0x0D && f.id == 0x03)
      counts.push_back(bytes::LoadLE<uint16_t>(f.payload.data() + 2));
  ASSERT_EQ(counts.size(), 2u);
  EXPECT_EQ(counts[0], 2);
  EXPECT_EQ(counts[1], 3);
  // Emission times never go backwards.
  for (size_t i = 1; i < res->rover_frames.size(); ++i)
    EXPECT_GE(res->rover_frames[i].t_emit, res->rover_frames[i - 1].t_emit);
}

TEST(DgsimGnssSim, UbloxM8StreamHasRawxAndSfrbxWithParity) {
  REQUIRE_DATA();
  GnssSimConfig c = BaseConfig(40);
  c.receiver = UbloxGeneration::kUbloxM8;
  c.simulate_base = false;
  auto res = SimulateGnss(c, Line(c.start));
  ASSERT_TRUE(res.ok()) << res.message();
  auto frames = Deframe(res->RoverStream());
  int rawx = 0, sfrbx = 0;
  for (const auto& f : frames) {
    if (f.cls == 0x02 && f.id == 0x15) {
      ++rawx;
      ASSERT_GE(f.payload.size(), 16u);
      EXPECT_EQ(f.payload.size(), 16u + 32u * f.payload[11]);
    }
    if (f.cls == 0x02 && f.id == 0x13) {
      ++sfrbx;
      ASSERT_EQ(f.payload.size(), 48u);
      // As a u-blox 8 sends them (docs/ubx.md, "RXM-SFRBX, GPS L1 C/A"): each word carries the
      // D29*, D30* its parity needs in bits 31-30; a whole word is complemented when D30* = 1,
      // so bit 30 is always 0 and the data bits are upright.
      for (int k = 0; k < 10; ++k) {
        uint32_t w = bytes::LoadLE<uint32_t>(f.payload.data() + 8 + 4 * k);
        EXPECT_EQ((w >> 30) & 1u, 0u) << "word " << k + 1;
        uint32_t data = (w >> 6) & 0xFFFFFF;
        EXPECT_EQ(w & 0x3F, LnavParity(data, static_cast<int>(w >> 31), 0)) << "word " << k + 1;
      }
      EXPECT_EQ((bytes::LoadLE<uint32_t>(f.payload.data() + 8) >> 22) & 0xFF, 0x8Bu);
    }
  }
  EXPECT_EQ(rawx, 200);
  EXPECT_GT(sfrbx, 30);
}

TEST(DgsimGnssSim, BadConfigurationIsReported) {
  GnssSimConfig c = BaseConfig(10);
  c.nav_path = "/nonexistent/brdc.nav";
  auto r = SimulateGnss(c, Line(c.start));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("/nonexistent/brdc.nav"), std::string::npos);
  REQUIRE_DATA();
  c = BaseConfig(10);
  c.source_offset_s = 5 * 86400;  // beyond the file
  r = SimulateGnss(c, Line(c.start));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("ephemerides"), std::string::npos) << r.message();
  c = BaseConfig(10);
  c.rover.rate_hz = 3;  // 333.33 ms is not a whole millisecond
  r = SimulateGnss(c, Line(c.start));
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.message().find("rate_hz"), std::string::npos) << r.message();
}
