// dgsim GNSS: GPS LNAV broadcast ephemerides as data, the simulator's own RINEX navigation reader
// (2.10/2.11 and 3.x, GPS records only) and RINEX 3.04 navigation writer, and the time shift that
// moves a real constellation to a scenario epoch.
//
// This is simulator code (design guide, principle 4): it shares nothing with ground/gnss.
// Units as in IS-GPS-200 and RINEX: seconds, metres, radians (RINEX stores radians, LNAV
// semicircles; the subframe encoder converts).
#pragma once

#include "dgsim/gnss/dgkit_names.hpp"

#include <array>
#include <string>
#include <vector>

namespace dgsim::gnss {

// One GPS LNAV ephemeris (subframes 1-3), in RINEX units.
struct LnavEphemeris {
  int prn = 0;
  GpsTime toc;           // clock reference time (GPS time)
  GpsTime toe;           // ephemeris reference time (GPS time)
  int week = 0;          // continuous GPS week of toe
  double toe_s = 0;      // toe, seconds of `week`
  GpsTime transmission;  // transmission time of the message (RINEX "transmission time")
  double af0_s = 0, af1_s_per_s = 0, af2_s_per_s2 = 0;
  int iode = 0, iodc = 0;
  double crs_m = 0, crc_m = 0;
  double cus_rad = 0, cuc_rad = 0, cis_rad = 0, cic_rad = 0;
  double delta_n_rps = 0;
  double m0_rad = 0, e = 0, sqrt_a_sqrt_m = 0;
  double omega0_rad = 0, i0_rad = 0, omega_rad = 0;
  double omega_dot_rps = 0, idot_rps = 0;
  int codes_on_l2 = 1, l2p_data_flag = 0;
  double ura_m = 2.0;  // SV accuracy (m)
  int health = 0;
  double tgd_s = 0;
  double fit_interval_h = 4;
};

// Header data used by the models and written to subframe 4 page 18.
struct NavHeader {
  std::array<double, 4> iono_alpha{};  // s, s/sc, s/sc^2, s/sc^3
  std::array<double, 4> iono_beta{};   // s, s/sc, s/sc^2, s/sc^3
  bool has_iono = false;
  double utc_a0_s = 0, utc_a1_s_per_s = 0;
  int utc_tot_s = 0, utc_wnt = 0;  // reference time of UTC parameters (s of week, full week)
  int leap_seconds = 0;
  bool has_utc = false;
};

struct NavData {
  NavHeader header;
  std::vector<LnavEphemeris> ephemerides;  // sorted by (prn, toe)
};

// Reads the GPS records of a RINEX 2.10/2.11 ("N") or 3.x ("N", system G or M) navigation file.
// Errors name the file, the line number and the field.
Result<NavData> ReadRinexNav(const std::string& path);

// RINEX 3.04 GPS navigation file text.
std::string FormatRinex3Nav(const NavData& nav, const std::string& program);

// The time shift applied to the real ephemerides so that their geometry is seen at the scenario
// epoch. shift = whole_weeks * 1 week + extra_s, extra_s a multiple of 16 s (the LNAV toe/toc
// resolution) in [0, 1 week). toe/toc/transmission move by the shift; Omega0 (referred to the
// start of the toe week) gains omega_e * extra_s so that every satellite's ECEF position at
// t + shift is exactly its original ECEF position at t: the sky seen from the ground at the
// shifted time is that of the original date (e.g. 2005-04-02), only relabelled in time.
struct NavTimeShift {
  int whole_weeks = 0;
  int64_t extra_s = 0;
  int64_t total_ns() const {
    return (static_cast<int64_t>(whole_weeks) * kSecondsPerWeek + extra_s) * kNsPerSecond;
  }
};

// The shift that maps `source_epoch` (a time inside the ephemerides' validity, e.g. the first
// toe) onto `scenario_epoch` (rounded down to the 16 s grid).
NavTimeShift ComputeNavTimeShift(GpsTime source_epoch, GpsTime scenario_epoch);

// Applies the shift (IODE/IODC are kept; UTC reference week moves by the whole weeks).
NavData ShiftNav(const NavData& nav, const NavTimeShift& shift);

// The ephemeris of `prn` a receiver would use at time t: the latest with transmission <= t,
// |t - toe| <= 2 h preferred; nullptr when there is none within 4 h of toe.
const LnavEphemeris* SelectEphemeris(const NavData& nav, int prn, GpsTime t);

}  // namespace dgsim::gnss
