// Divergence-free L1 code smoothing (smoothing.hpp; docs/gnss.md).
#include "dgkit/gnss/smoothing.hpp"

#include <algorithm>
#include <array>
#include <cmath>

#include "dgkit/gnss/constants.hpp"

namespace dgkit::gnss {

namespace {

constexpr double kGammaL1L2 = (kFreqL1_hz / kFreqL2_hz) * (kFreqL1_hz / kFreqL2_hz);

const SignalObs* FirstL2Phase(const SatObs& so) {
  for (int k = 0; k < so.num_signals; ++k) {
    const SignalObs& s = so.signals[static_cast<size_t>(k)];
    if (s.band == '2' && s.has_cp() && s.cp_cycles != 0) return &s;
  }
  return nullptr;
}

struct Filter {
  bool on = false;
  int n = 0;
  double code_m = 0;                   // smoothed code at t
  double phase1_m = 0, geofree_m = 0;  // L1 phase and L1 - L2 phase (m) at t
  GpsTime t;
};

}  // namespace

bool HasGpsL1L2Phase(const ObsData& obs) {
  for (const ObsEpoch& e : obs.epochs)
    for (const SatObs& so : e.sats) {
      if (so.sat.sys != System::kGps) continue;
      const SignalObs* l1 = so.FirstWithPr('1');
      if (l1 && l1->has_cp() && l1->cp_cycles != 0 && FirstL2Phase(so)) return true;
    }
  return false;
}

CodeSmoothingStats SmoothL1CodeDivergenceFree(ObsData* obs, const CodeSmoothingOptions& o) {
  CodeSmoothingStats st;
  const double interval_s = MedianEpochInterval_s(*obs);
  st.window = interval_s > 0
                  ? std::max(1, static_cast<int>(std::lround(o.time_constant_s / interval_s)))
                  : 1;
  std::array<Filter, SatId::kPrnSlots> filters{};
  for (ObsEpoch& e : obs->epochs) {
    const bool power_failure = e.flag == 1;
    for (SatObs& so : e.sats) {
      if (so.sat.sys != System::kGps || !so.sat.valid()) continue;
      SignalObs* l1 = so.FirstWithPr('1');
      if (!l1) continue;
      Filter& f = filters[so.sat.prn];
      const SignalObs* l2 = FirstL2Phase(so);
      if (!l1->has_cp() || l1->cp_cycles == 0 || !l2) {
        f.on = false;
        ++st.single_frequency;
        continue;
      }
      const double phase1_m = kWavelengthL1_m * l1->cp_cycles;
      const double geofree_m = phase1_m - kWavelengthL2_m * l2->cp_cycles;
      bool restart = !f.on || power_failure || (l1->lli & kLliSlip) || (l2->lli & kLliSlip);
      if (!restart && interval_s > 0 &&
          static_cast<double>(e.t - f.t) * 1e-9 > o.max_gap_intervals * interval_s)
        restart = true;
      double predicted = 0;
      if (!restart) {
        const double d_iono1_m = (geofree_m - f.geofree_m) / (kGammaL1L2 - 1.0);
        predicted = f.code_m + (phase1_m - f.phase1_m) + 2.0 * d_iono1_m;
        if (!(std::abs(l1->pr_m - predicted) <= o.max_jump_m)) {  // also a non-finite prediction
          restart = true;
          ++st.jumps;
        }
      }
      if (restart) {
        f.on = true;
        f.n = 1;
        f.code_m = l1->pr_m;
        ++st.restarts;
      } else {
        f.n = std::min(f.n + 1, st.window);
        f.code_m = l1->pr_m / f.n + (1.0 - 1.0 / f.n) * predicted;
        l1->pr_m = f.code_m;
        ++st.smoothed;
      }
      f.phase1_m = phase1_m;
      f.geofree_m = geofree_m;
      f.t = e.t;
    }
  }
  return st;
}

}  // namespace dgkit::gnss
