// Physical and GPS interface constants of the GNSS engine (docs/gnss.md, "Constants"). Values and
// their sources: IS-GPS-200 (GPS's own WGS 84 parameters, which the broadcast orbit must use),
// WGS 84 (NIMA TR8350.2) for the ellipsoid.
#pragma once

namespace dgkit::gnss {

inline constexpr double kSpeedOfLight_mps = 299'792'458.0;
// IS-GPS-200 20.3.3.4.3: WGS 84 value of the Earth's gravitational constant for GPS users.
inline constexpr double kGpsMu_m3ps2 = 3.986005e14;
// IS-GPS-200 20.3.3.4.3: WGS 84 value of the Earth's rotation rate.
inline constexpr double kOmegaEarth_rps = 7.2921151467e-5;
// IS-GPS-200 20.3.3.3.3.1: relativistic clock correction constant F = -2 sqrt(mu) / c^2.
inline constexpr double kRelativityF_spsqrtm = -4.442807633e-10;
// IS-GPS-200: the value of pi to convert semicircles (the broadcast angle unit) to radians.
inline constexpr double kGpsPi = 3.1415926535898;

inline constexpr double kFreqL1_hz = 1575.42e6;
inline constexpr double kFreqL2_hz = 1227.60e6;
inline constexpr double kFreqL5_hz = 1176.45e6;
inline constexpr double kWavelengthL1_m = kSpeedOfLight_mps / kFreqL1_hz;
inline constexpr double kWavelengthL2_m = kSpeedOfLight_mps / kFreqL2_hz;

// WGS 84 ellipsoid.
inline constexpr double kWgs84A_m = 6'378'137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;

}  // namespace dgkit::gnss
