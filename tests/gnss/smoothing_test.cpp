// Divergence-free L1 code smoothing (ground/gnss/smoothing.hpp; docs/gnss.md) on synthetic
// observations with a strong ionosphere ramp: no divergence, the noise reduction of an N-epoch
// filter, restarts on slips, jumps and gaps, single-frequency satellites left alone.
#include "dgkit/gnss/smoothing.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "dgkit/gnss/constants.hpp"

namespace dgkit::gnss {
namespace {

constexpr double kGamma = (kFreqL1_hz / kFreqL2_hz) * (kFreqL1_hz / kFreqL2_hz);

struct Truth {
  double range_m = 0, iono1_m = 0;  // geometric range (with clocks), L1 ionosphere delay
};

// One GPS satellite (PRN 5) every `dt` s: code = range + I + noise, L1 phase = range - I, L2
// phase = range - gamma I, integer ambiguities; `with_l2` false leaves L2 out.
struct Scenario {
  double dt = 1.0;
  int epochs = 600;
  double code_sigma_m = 0.3;
  double iono_rate_mps = 0.01;  // 1 cm/s of L1 delay change: a strong, fast ionosphere
  bool with_l2 = true;
};

ObsData Make(const Scenario& sc, std::vector<Truth>* truth, uint32_t seed = 1) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, sc.code_sigma_m);
  ObsData d;
  for (int k = 0; k < sc.epochs; ++k) {
    const double t = k * sc.dt;
    Truth tr{2.2e7 + 300.0 * t + 0.5 * 0.1 * t * t, 3.0 + sc.iono_rate_mps * t};
    ObsEpoch e;
    e.t = GpsTime::FromSeconds(1.0e9 + t);
    SatObs so;
    so.sat = SatId{System::kGps, 5};
    SignalObs* l1 = so.FindOrAdd('1', 'C');
    l1->have = kHavePr | kHaveCp;
    l1->pr_m = tr.range_m + tr.iono1_m + noise(rng);
    l1->cp_cycles = (tr.range_m - tr.iono1_m) / kWavelengthL1_m + 12345;
    if (sc.with_l2) {
      SignalObs* l2 = so.FindOrAdd('2', 'W');
      l2->have = kHaveCp;
      l2->cp_cycles = (tr.range_m - kGamma * tr.iono1_m) / kWavelengthL2_m - 6789;
    }
    e.sats.push_back(so);
    d.epochs.push_back(e);
    truth->push_back(tr);
  }
  return d;
}

double CodeError(const ObsData& d, const std::vector<Truth>& truth, size_t k) {
  return d.epochs[k].sats[0].FirstWithPr('1')->pr_m - (truth[k].range_m + truth[k].iono1_m);
}

TEST(GnssSmoothing, NoDivergenceAndTheNoiseOfAnNEpochFilter) {
  Scenario sc;
  std::vector<Truth> truth;
  ObsData d = Make(sc, &truth);
  const ObsData raw = d;
  ASSERT_TRUE(HasGpsL1L2Phase(d));
  const CodeSmoothingStats st = SmoothL1CodeDivergenceFree(&d);  // 100 s at 1 s: N = 100
  EXPECT_EQ(st.window, 100);
  EXPECT_EQ(st.restarts, 1u);
  EXPECT_EQ(st.smoothed, static_cast<uint64_t>(sc.epochs - 1));
  // Steady state (after 3 N): a filter of N epochs averages white noise to about
  // sigma / sqrt(2N - 1) = 0.021 m; the 6 m ionosphere ramp of the run leaves no bias. The
  // single-frequency filter would lag by 2 * rate * (N - 1) * dt = 2 m.
  double s = 0, s2 = 0;
  int n = 0;
  for (size_t k = 300; k < truth.size(); ++k) {
    const double e = CodeError(d, truth, k);
    s += e;
    s2 += e * e;
    ++n;
  }
  const double mean = s / n, rms = std::sqrt(s2 / n);
  EXPECT_LT(std::abs(mean), 0.02) << mean;
  EXPECT_LT(rms, 0.045) << rms;
  EXPECT_GT(rms, 0.01) << rms;  // smoothed, not replaced by the truth
  EXPECT_EQ(CodeError(d, truth, 0), CodeError(raw, truth, 0));  // the first value stays raw
}

TEST(GnssSmoothing, WindowFromTheMedianIntervalAndTheTimeConstant) {
  Scenario sc;
  sc.dt = 30;
  sc.epochs = 20;
  std::vector<Truth> truth;
  ObsData d = Make(sc, &truth);
  EXPECT_EQ(SmoothL1CodeDivergenceFree(&d).window, 3);  // 100 s / 30 s
  CodeSmoothingOptions o;
  o.time_constant_s = 10;  // shorter than the interval: N = 1, every value stays raw
  std::vector<Truth> t2;
  ObsData raw = Make(sc, &t2), d2 = raw;
  const CodeSmoothingStats st = SmoothL1CodeDivergenceFree(&d2, o);
  EXPECT_EQ(st.window, 1);
  for (size_t k = 0; k < d2.epochs.size(); ++k)
    EXPECT_DOUBLE_EQ(d2.epochs[k].sats[0].signals[0].pr_m, raw.epochs[k].sats[0].signals[0].pr_m);
}

TEST(GnssSmoothing, RestartsOnSlipFlagJumpAndGap) {
  Scenario sc;
  sc.epochs = 400;
  std::vector<Truth> truth;
  ObsData d = Make(sc, &truth);
  const ObsData raw = d;
  // A flagged L2 slip at 100, an unflagged L1 slip of 200 cycles (38 m) at 200, a gap of 5
  // epochs before 300.
  for (size_t k = 100; k < d.epochs.size(); ++k) d.epochs[k].sats[0].signals[1].cp_cycles += 77;
  d.epochs[100].sats[0].signals[1].lli = kLliSlip;
  for (size_t k = 200; k < d.epochs.size(); ++k) d.epochs[k].sats[0].signals[0].cp_cycles += 200;
  ObsData g;
  std::vector<Truth> tg;
  for (size_t k = 0; k < d.epochs.size(); ++k) {
    if (k >= 295 && k < 300) continue;
    g.epochs.push_back(d.epochs[k]);
    tg.push_back(truth[k]);
  }
  const CodeSmoothingStats st = SmoothL1CodeDivergenceFree(&g);
  EXPECT_EQ(st.restarts, 4u);  // start, slip flag, jump, gap
  EXPECT_EQ(st.jumps, 1u);
  EXPECT_EQ(st.smoothed, static_cast<uint64_t>(g.epochs.size() - 4));
  // Each restart takes the raw code; nothing after it carries the slipped phase.
  auto raw_at = [&](size_t k) { return raw.epochs[k].sats[0].signals[0].pr_m; };
  EXPECT_EQ(g.epochs[100].sats[0].signals[0].pr_m, raw_at(100));
  EXPECT_EQ(g.epochs[200].sats[0].signals[0].pr_m, raw_at(200));
  EXPECT_EQ(g.epochs[295].sats[0].signals[0].pr_m, raw_at(300));  // the epoch after the gap
  for (size_t k = 0; k < g.epochs.size(); ++k)
    EXPECT_LT(std::abs(CodeError(g, tg, k)), 1.5) << k;  // 5 sigma of the raw code
}

TEST(GnssSmoothing, SingleFrequencyAndOtherSystemsAreLeftAlone) {
  Scenario sc;
  sc.with_l2 = false;
  sc.epochs = 50;
  std::vector<Truth> truth;
  ObsData d = Make(sc, &truth);
  for (auto& e : d.epochs) {
    SatObs glo = e.sats[0];
    glo.sat = SatId{System::kGlonass, 5};
    e.sats.push_back(glo);
  }
  EXPECT_FALSE(HasGpsL1L2Phase(d));
  const ObsData raw = d;
  const CodeSmoothingStats st = SmoothL1CodeDivergenceFree(&d);
  EXPECT_EQ(st.smoothed, 0u);
  EXPECT_EQ(st.single_frequency, 50u);
  for (size_t k = 0; k < d.epochs.size(); ++k)
    for (size_t s = 0; s < 2; ++s)
      EXPECT_EQ(d.epochs[k].sats[s].signals[0].pr_m, raw.epochs[k].sats[s].signals[0].pr_m);
}

}  // namespace
}  // namespace dgkit::gnss
