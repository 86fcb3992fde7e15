// The frame a dgsim flight's POS is in, and dgsim's true mounting expressed in it (docs/ins.md
// "What limits roll and pitch"). dgsim's IMU measures T·true with T = I + diag(scale) + M; the
// antisymmetric part of M turns the triad against the body frame b. The part common to both triads
// cannot be seen from inside the IMU (it is a rotated body frame), so the INS/GNSS filter takes the
// accelerometer triad's own frame s = R_s_b·b as its body frame, and a calibration from the POS
// finds the lever arm and boresight against s — what DG needs, since a mission with the same IMU
// unit (`imu.unit_seed`) is in the same s. Tests that compare a calibration (or use the truth as
// one) therefore express the truth in s. Shared by tests/ins, tests/calib and tests/dg.
#pragma once

#include <cmath>
#include <fstream>
#include <sstream>
#include <string>

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "dgkit/common/rotation.hpp"

namespace dgkit::test_truth {

// "key = [[a, b, c], [d, e, f], [g, h, i]]" of a dgsim truth TOML (imu.toml, mounting.toml),
// row-major; NaN where the key is missing.
inline Eigen::Matrix3d TruthMatrix3(const std::string& path, const std::string& key) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key + " = ", 0) != 0) continue;
    for (char& c : line)
      if (c == '[' || c == ']' || c == ',') c = ' ';
    std::istringstream ss(line.substr(key.size() + 3));
    Eigen::Matrix3d m;
    for (int i = 0; i < 9; ++i) ss >> m(i / 3, i % 3);
    if (!ss.fail()) return m;
  }
  return Eigen::Matrix3d::Constant(NAN);
}

// The rotation part of a triad's T = I + diag(scale) + M: the antisymmetric part of M as the
// rotation R_s_b from b to the triad's own (rotated) frame, measured ≈ R_s_b·true.
inline Eigen::Matrix3d TriadRotation(const Eigen::Matrix3d& T) {
  const Eigen::Matrix3d A = 0.5 * (T - T.transpose());  // [v×] with v = (A21, A02, A10)
  const Eigen::Vector3d v(A(2, 1), A(0, 2), A(1, 0));
  return v.norm() > 0 ? Eigen::AngleAxisd(v.norm(), v.normalized()).toRotationMatrix()
                      : Eigen::Matrix3d::Identity();
}

// The accelerometer triad's rotation of a flight directory (DIR/truth/imu.toml).
inline Eigen::Matrix3d AccelTriadRotation(const std::string& sim_dir) {
  return TriadRotation(TruthMatrix3(sim_dir + "/truth/imu.toml", "accel_T"));
}

// The true camera mounting in the triad frame s: r_s = R_s_b·r_b; R_c_s = R_s_b·R_mount·R_bore
// = R_mount·R_bore' with R_bore' = R_mountᵀ·R_s_b·R_mount·R_bore.
struct MountingInTriad {
  Eigen::Vector3d r_s_cam_m;
  rot::OmegaPhiKappa boresight;  // R_bore', radians
};
inline MountingInTriad MountingInTriadFrame(const Eigen::Vector3d& r_b_cam_m,
                                            const rot::OmegaPhiKappa& boresight_b,
                                            const Eigen::Matrix3d& R_mount,
                                            const Eigen::Matrix3d& R_s_b) {
  MountingInTriad m;
  m.r_s_cam_m = R_s_b * r_b_cam_m;
  m.boresight =
      rot::OpkFromMatrix(R_mount.transpose() * R_s_b * R_mount * rot::MatrixFromOpk(boresight_b));
  return m;
}

}  // namespace dgkit::test_truth
