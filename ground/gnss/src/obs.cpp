// Observation data helpers (docs/gnss.md, "Observations").
#include "dgkit/gnss/obs.hpp"

#include <algorithm>
#include <utility>
#include <vector>

#include "dgkit/gnss/constants.hpp"

namespace dgkit::gnss {

double SignalObs::frequency_hz(System sys, int glonass_fcn) const {
  switch (sys) {
    case System::kGps:
    case System::kSbas:
    case System::kQzss:
      if (band == '1') return kFreqL1_hz;
      if (band == '2') return kFreqL2_hz;
      if (band == '5') return kFreqL5_hz;
      if (band == '6' && sys == System::kQzss) return 1278.75e6;
      return 0;
    case System::kGalileo:
      if (band == '1') return kFreqL1_hz;
      if (band == '5') return kFreqL5_hz;
      if (band == '7') return 1207.140e6;
      if (band == '8') return 1191.795e6;
      if (band == '6') return 1278.75e6;
      return 0;
    case System::kBeidou:
      if (band == '2') return 1561.098e6;
      if (band == '1') return kFreqL1_hz;
      if (band == '5') return kFreqL5_hz;
      if (band == '7') return 1207.140e6;
      if (band == '8') return 1191.795e6;
      if (band == '6') return 1268.52e6;
      return 0;
    case System::kGlonass:
      if (band == '1') return 1602.0e6 + 0.5625e6 * glonass_fcn;
      if (band == '2') return 1246.0e6 + 0.4375e6 * glonass_fcn;
      if (band == '3') return 1202.025e6;
      return 0;
    case System::kIrnss:
      if (band == '5') return kFreqL5_hz;
      if (band == '9') return 2492.028e6;
      return 0;
  }
  return 0;
}

const SignalObs* SatObs::Find(char band, char attr) const {
  for (int i = 0; i < num_signals; ++i) {
    if (signals[i].band == band && signals[i].attr == attr) return &signals[i];
  }
  return nullptr;
}

SignalObs* SatObs::Find(char band, char attr) {
  for (int i = 0; i < num_signals; ++i) {
    if (signals[i].band == band && signals[i].attr == attr) return &signals[i];
  }
  return nullptr;
}

SignalObs* SatObs::FindOrAdd(char band, char attr) {
  if (SignalObs* s = Find(band, attr)) return s;
  if (num_signals >= kMaxSignals) return nullptr;
  SignalObs& s = signals[num_signals++];
  s = SignalObs{};
  s.band = band;
  s.attr = attr;
  return &s;
}

const SignalObs* SatObs::FirstWithPr(char band) const {
  for (int i = 0; i < num_signals; ++i) {
    if (signals[i].band == band && signals[i].has_pr()) return &signals[i];
  }
  return nullptr;
}

SignalObs* SatObs::FirstWithPr(char band) {
  return const_cast<SignalObs*>(std::as_const(*this).FirstWithPr(band));
}

double MedianEpochInterval_s(const ObsData& obs) {
  std::vector<double> d;
  for (size_t k = 1; k < obs.epochs.size() && k <= 200; ++k)
    d.push_back(static_cast<double>(obs.epochs[k].t - obs.epochs[k - 1].t) * 1e-9);
  if (d.empty()) return 0;
  std::nth_element(d.begin(), d.begin() + static_cast<long>(d.size() / 2), d.end());
  return d[d.size() / 2];
}

const SatObs* ObsEpoch::Find(SatId sat) const {
  for (const SatObs& s : sats) {
    if (s.sat == sat) return &s;
  }
  return nullptr;
}

}  // namespace dgkit::gnss
