// The broadcast navigation data of a session (docs/gnss.md, "Selecting an ephemeris"): GPS LNAV
// ephemerides by satellite, the Klobuchar coefficients and GPS-UTC parameters. Filled from
// RINEX navigation files and/or decoded subframes; read by the models.
#pragma once

#include <optional>
#include <vector>

#include "dgkit/common/time.hpp"
#include "dgkit/gnss/ephemeris.hpp"
#include "dgkit/gnss/sat.hpp"

namespace dgkit::gnss {

class NavStore {
 public:
  NavStore();

  // Adds an ephemeris. One with the same satellite, IODE, IODC, toe and toc as a stored one
  // replaces it (the same data set heard again or read from a second file); returns true when
  // the data set was new.
  bool Add(const GpsEphemeris& eph);
  // Adds every ephemeris of `other`; takes its iono/UTC parameters where this has none.
  void Merge(const NavStore& other);

  // The ephemeris of `sat` to use at GPS time t: among those with |t - toe| <= max age (half the
  // fit interval, at least 2 h) the one with the smallest |t - toe|; at a tie the later toe.
  // Health is not looked at (the solver decides). nullptr when none qualifies.
  const GpsEphemeris* Select(SatId sat, GpsTime t) const;
  // The same, restricted to one IODE (so that rover and base use one data set); nullptr when
  // that data set is not stored or too old at t.
  const GpsEphemeris* SelectIode(SatId sat, GpsTime t, int iode) const;

  // All ephemerides of one satellite, by toe.
  const std::vector<GpsEphemeris>& ForSat(SatId sat) const;
  // All ephemerides, ordered by toc, then satellite.
  std::vector<const GpsEphemeris*> All() const;
  size_t size() const { return count_; }

  KlobucharParams iono;
  GpsUtcParams utc;
  std::optional<int> leap_seconds;  // GPST - UTC, from a RINEX header or subframe 4 page 18

 private:
  std::vector<std::vector<GpsEphemeris>> by_sat_;  // kMaxSatIndex slots, each sorted by toe
  size_t count_ = 0;
};

// Largest |t - toe| at which an ephemeris is used: max(2 h, half its fit interval).
double MaxEphemerisAgeSeconds(const GpsEphemeris& eph);

}  // namespace dgkit::gnss
