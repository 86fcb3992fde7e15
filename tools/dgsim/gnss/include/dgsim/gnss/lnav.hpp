// dgsim GNSS: GPS LNAV (L1 C/A navigation message) subframe encoder, IS-GPS-200 20.3.2-20.3.5.
//
// Subframes 1-3 carry the ephemeris and clock; subframe 4 page 18 the Klobuchar and UTC
// parameters, page 25 A-S flags and health of SVs 25-32; subframe 5 pages 1-24 almanacs of SVs
// 1-24 and page 25 health; subframe 4 pages 2-5, 7-10 almanacs of SVs 25-32. Other pages carry
// their SV ID (52-62) and zero data. The page of a frame is ((TOW of its start / 30) mod 25) + 1.
//
// Parity (IS-GPS-200 Table 20-XIV) chains through D29*/D30* of the previous word; bits 23-24 of
// words 2 and 10 are solved so that D29 = D30 = 0 there, hence every subframe starts with
// D29* = D30* = 0.
#pragma once

#include "dgsim/gnss/nav.hpp"

#include <array>
#include <cstdint>

namespace dgsim::gnss {

// The ephemeris with every field rounded to its LNAV LSB (what the satellite can broadcast),
// so that the simulator's truth, the subframes and the written RINEX agree exactly.
LnavEphemeris QuantizeLnav(const LnavEphemeris& eph);

// The header's Klobuchar and UTC parameters rounded to their subframe 4 page 18 LSBs (RINEX 2
// prints them with 4 digits only).
NavHeader QuantizeLnavHeader(const NavHeader& header);

// The six parity bits D25..D30 of source data bits d1..d24 (d1 = bit 23 of data24), after a
// word that ended with D29*, D30*.
uint32_t LnavParity(uint32_t data24, int d29_star, int d30_star);

// The 30-bit word as transmitted (D1 in bit 29): data complemented when D30* = 1, then parity.
uint32_t LnavOnAirWord(uint32_t data24, int d29_star, int d30_star);

struct LnavSubframe {
  int id = 0;     // 1..5
  int page = 0;   // 1..25 for subframes 4 and 5, else 0
  GpsTime start;  // GPS time of the start of its transmission (a multiple of 6 s)
  std::array<uint32_t, 10> data24{};   // source data bits d1..d24 of each word (upright)
  std::array<uint32_t, 10> onair30{};  // the words as transmitted, with parity
  int d29_star = 0, d30_star = 0;      // D29*, D30* of the word transmitted before word 1
};

// Everything a satellite needs to build its subframes.
struct LnavSource {
  const LnavEphemeris* eph = nullptr;  // the (quantized) ephemeris being broadcast
  const NavData* nav = nullptr;        // header (iono, UTC) and all ephemerides (almanac pages)
  int gps_minus_utc_s = 0;             // leap seconds at the scenario epoch
};

// Builds the subframe whose transmission starts at `start` (must be a multiple of 6 s of GPS
// time), with D29*/D30* of the previous word given (0/0 in a continuous stream).
LnavSubframe BuildLnavSubframe(const LnavSource& src, GpsTime start, int d29_star = 0,
                               int d30_star = 0);

}  // namespace dgsim::gnss
