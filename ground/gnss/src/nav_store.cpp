// Broadcast navigation data store and URA / fit-interval tables (docs/gnss.md).
#include "dgkit/gnss/nav_store.hpp"

#include <algorithm>
#include <cstdlib>

namespace dgkit::gnss {

double UraMetres(int ura_index) {
  // IS-GPS-200 20.3.3.3.1.3: X = 2^(1 + N/2) for N <= 6 (rounded to 2.8, 5.7, 11.3 for N = 1, 3,
  // 5), X = 2^(N - 2) for 6 < N < 15.
  static constexpr double kNominal[16] = {2.0,    2.8,    4.0,    5.7,   8.0,   11.3,
                                          16.0,   32.0,   64.0,   128.0, 256.0, 512.0,
                                          1024.0, 2048.0, 4096.0, 6144.0};
  if (ura_index < 0) return kNominal[0];
  if (ura_index > 15) return kNominal[15];
  return kNominal[ura_index];
}

int UraIndexFromMetres(double ura_m) {
  // IS-GPS-200 20.3.3.3.1.3: index N covers URA up to these bounds (0 < URA <= 2.4 m is N = 0).
  static constexpr double kUpper[15] = {2.4,  3.4,   4.85,  6.85,  9.65,   13.65,  24.0,  48.0,
                                        96.0, 192.0, 384.0, 768.0, 1536.0, 3072.0, 6144.0};
  for (int i = 0; i < 15; ++i) {
    if (ura_m <= kUpper[i] * (1 + 1e-9)) return i;
  }
  return 15;
}

double FitIntervalHours(bool flag, int iodc) {
  if (!flag) return 4;
  // IS-GPS-200 Table 20-XII (fit interval flag 1): by IODC range.
  if (iodc >= 240 && iodc <= 247) return 8;
  if ((iodc >= 248 && iodc <= 255) || iodc == 496) return 14;
  if ((iodc >= 497 && iodc <= 503) || (iodc >= 1021 && iodc <= 1023)) return 26;
  if (iodc >= 504 && iodc <= 510) return 50;
  if (iodc == 511 || (iodc >= 752 && iodc <= 756)) return 74;
  if (iodc >= 757 && iodc <= 763) return 98;
  if ((iodc >= 764 && iodc <= 767) || (iodc >= 1008 && iodc <= 1010)) return 122;
  if (iodc >= 1011 && iodc <= 1020) return 146;
  return 6;
}

double MaxEphemerisAgeSeconds(const GpsEphemeris& eph) {
  return std::max(7200.0, eph.fit_interval_h * 1800.0);
}

NavStore::NavStore() : by_sat_(kMaxSatIndex) {}

bool NavStore::Add(const GpsEphemeris& eph) {
  if (!eph.sat.valid()) return false;
  auto& list = by_sat_[static_cast<size_t>(eph.sat.Index())];
  for (GpsEphemeris& e : list) {
    if (e.iode == eph.iode && e.iodc == eph.iodc && e.toe == eph.toe && e.toc == eph.toc) {
      e = eph;
      return false;
    }
  }
  auto at =
      std::upper_bound(list.begin(), list.end(), eph,
                       [](const GpsEphemeris& a, const GpsEphemeris& b) { return a.toe < b.toe; });
  list.insert(at, eph);
  ++count_;
  return true;
}

void NavStore::Merge(const NavStore& other) {
  for (const auto& list : other.by_sat_) {
    for (const GpsEphemeris& e : list) Add(e);
  }
  if (!iono.valid && other.iono.valid) iono = other.iono;
  if (!utc.valid && other.utc.valid) utc = other.utc;
  if (!leap_seconds && other.leap_seconds) leap_seconds = other.leap_seconds;
}

namespace {
const GpsEphemeris* Best(const std::vector<GpsEphemeris>& list, GpsTime t, int iode) {
  const GpsEphemeris* best = nullptr;
  int64_t best_dt = 0;
  for (const GpsEphemeris& e : list) {
    if (iode >= 0 && e.iode != iode) continue;
    const int64_t dt = std::llabs(t - e.toe);
    if (static_cast<double>(dt) * 1e-9 > MaxEphemerisAgeSeconds(e)) continue;
    if (!best || dt <= best_dt) {  // list is by toe: '<=' takes the later toe at a tie
      best = &e;
      best_dt = dt;
    }
  }
  return best;
}
}  // namespace

const GpsEphemeris* NavStore::Select(SatId sat, GpsTime t) const {
  if (!sat.valid()) return nullptr;
  return Best(by_sat_[static_cast<size_t>(sat.Index())], t, -1);
}

const GpsEphemeris* NavStore::SelectIode(SatId sat, GpsTime t, int iode) const {
  if (!sat.valid()) return nullptr;
  return Best(by_sat_[static_cast<size_t>(sat.Index())], t, iode);
}

const std::vector<GpsEphemeris>& NavStore::ForSat(SatId sat) const {
  static const std::vector<GpsEphemeris> kEmpty;
  if (!sat.valid()) return kEmpty;
  return by_sat_[static_cast<size_t>(sat.Index())];
}

std::vector<const GpsEphemeris*> NavStore::All() const {
  std::vector<const GpsEphemeris*> out;
  out.reserve(count_);
  for (const auto& list : by_sat_) {
    for (const GpsEphemeris& e : list) out.push_back(&e);
  }
  std::stable_sort(out.begin(), out.end(), [](const GpsEphemeris* a, const GpsEphemeris* b) {
    if (a->toc != b->toc) return a->toc < b->toc;
    return a->sat < b->sat;
  });
  return out;
}

}  // namespace dgkit::gnss
