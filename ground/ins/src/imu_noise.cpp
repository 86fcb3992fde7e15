// IMU presets (docs/ins.md): the paper's Figure 9, read in the units dgsim uses (docs/dgsim.md).
#include "dgkit/ins/imu_noise.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>

namespace dgkit::ins {

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr double kMg = 9.80665e-3;

// In-run bias: the Allan floor F (the data sheets' "in-run bias stability") of a 1/f (flicker)
// band, which dgsim (docs/dgsim.md §5) and a real sensor realise as a sum of first-order
// Gauss–Markov terms, two per decade from 0.01 s up, each with variance c·F², c = (ln10/2)/(2 ln2)
// = 0.83. The filter carries one Gauss–Markov state per axis; the band is split (docs/ins.md,
// "IMU presets"):
// - the terms of τ ≤ 3.2 s are white to the filter (updates every 0.1-0.2 s, dynamics of 10 s):
//   their low-frequency density Σ 2cF²τ_i = 7.7 F² is added to the ARW / VRW density — for the
//   ADIS16488's accelerometer it is 33 times the VRW's (its Allan deviation at 1 s is the flicker
//   floor 0.1 mg, not the VRW's 0.05 mg);
// - the rest as one Gauss–Markov process with τ = 200 s and σ = 4F (the variance of all the
//   terms above 10 s is 6.6F², σ 2.6F; one state of 200 s under-represents the 10-30 s terms,
//   and σ = 2F left pitch σ 1.5× too small on UAV-ADIS-300: measured, docs/accuracy.md).
constexpr double kFlickerWhite = 7.7;  // Σ 2c·τ_i over τ_i = 0.01 … 3.16 s (s)
constexpr double kFlickerSigma = 4.0;

ImuNoise Make(const char* name, double arw_deg_rthr, double gyro_bi_dph, double gyro_on_dps,
              double vrw_mg_rthr, double accel_bi_mg, double accel_on_mg, double gyro_sf_ppm,
              double accel_sf_ppm, double misalign_deg) {
  ImuNoise n;
  n.name = name;
  const double F_g = gyro_bi_dph * kDeg / 3600.0, F_a = accel_bi_mg * kMg;
  n.gyro_arw_rad_per_rts = std::hypot(arw_deg_rthr * kDeg / 60.0, std::sqrt(kFlickerWhite) * F_g);
  n.accel_vrw_mps_per_rts = std::hypot(vrw_mg_rthr * kMg / 60.0, std::sqrt(kFlickerWhite) * F_a);
  n.gyro_bias_sigma_rps = kFlickerSigma * F_g;
  n.accel_bias_sigma_mps2 = kFlickerSigma * F_a;
  n.gyro_bias_tau_s = 200;
  n.accel_bias_tau_s = 200;
  n.gyro_turn_on_rps = gyro_on_dps * kDeg;
  n.accel_turn_on_mps2 = accel_on_mg * kMg;
  n.gyro_scale_sigma_ppm = gyro_sf_ppm;
  n.accel_scale_sigma_ppm = accel_sf_ppm;
  // Misalignment bound (Figure 9: ±0.1° ADIS16488, ±0.3° MMQ-G) read as a uniform distribution.
  n.gyro_misalignment_sigma_rad = n.accel_misalignment_sigma_rad =
      misalign_deg * kDeg / std::sqrt(3.0);
  return n;
}
}  // namespace

std::optional<ImuNoise> ImuPreset(const std::string& name) {
  std::string k;
  for (char c : name)
    if (c != '-' && c != '_') k += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (k == "adis16488") return Make("adis16488", 0.3, 6.25, 0.2, 2.9, 0.1, 16, 3000, 3000, 0.1);
  if (k == "mmqg") return Make("mmqg", 0.3, 100, 0.03, 0.5, 3, 2.5, 1000, 1000, 0.3);
  return std::nullopt;
}

}  // namespace dgkit::ins
