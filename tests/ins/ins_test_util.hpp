// Helpers for the INS tests: run dgsim and dgkit, read dgsim's truth.
#pragma once

#include <unistd.h>

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "dgkit/common/rotation.hpp"
#include "dgkit/ins/imu_text.hpp"
#include "dgkit/pos/trajectory.hpp"
#include "dgsim_triad_frame.hpp"
#include "scratch_dir.hpp"
#include "test_paths.hpp"

namespace dgkit::ins::test {

// A fresh directory /tmp/ins_PID_NAME, removed at the end of the test program.
inline std::string TempDir(const std::string& name) {
  return dgkit::testing::ScratchDir("ins", name);
}

// Runs a shell command; returns its exit code (stderr to err_file when given).
inline int Run(const std::string& cmd) {
  const int st = std::system(cmd.c_str());
  return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

inline std::string Dgsim() {
  return DGKIT_BINARY_DIR + "/tools/dgsim";
}
inline std::string Dgkit() {
  return DGKIT_BINARY_DIR + "/ground/dgkit";
}

// "key = value" lines of a flat TOML (dgsim's truth/imu.toml).
inline double TomlNumber(const std::string& path, const std::string& key) {
  std::ifstream f(path);
  std::string line;
  while (std::getline(f, line)) {
    if (line.rfind(key + " = ", 0) == 0) return std::strtod(line.c_str() + key.size() + 3, nullptr);
  }
  ADD_FAILURE() << path << ": no key " << key;
  return NAN;
}

// dgsim's truth matrices and the triad frame (tests/dgsim_triad_frame.hpp), one place for all
// tests.
inline Eigen::Matrix3d TomlMatrix3(const std::string& path, const std::string& key) {
  const Eigen::Matrix3d m = test_truth::TruthMatrix3(path, key);
  if (!m.allFinite()) ADD_FAILURE() << path << ": no 3 x 3 key " << key;
  return m;
}
using test_truth::TriadRotation;

// The truth expressed for a triad frame s = R_s_b·b: R_n_s = R_n_b·R_s_bᵀ.
inline pos::Trajectory InTriadFrame(const pos::Trajectory& truth, const Eigen::Matrix3d& R_s_b) {
  pos::Trajectory t = truth;
  const Eigen::Quaterniond q_b_s(R_s_b.transpose());
  for (auto& s : t.samples) s.q_b_n = (s.q_b_n * q_b_s).normalized();
  return t;
}

struct CsvTable {
  std::vector<std::string> header;
  std::vector<std::vector<double>> rows;
  int Col(const std::string& n) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return static_cast<int>(i);
    ADD_FAILURE() << "no column " << n;
    return 0;
  }
};

// Numeric CSV (non-numeric fields read as NaN).
inline CsvTable ReadCsvTable(const std::string& path) {
  CsvTable t;
  std::ifstream f(path);
  std::string line;
  std::getline(f, line);
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) t.header.push_back(c);
  }
  while (std::getline(f, line)) {
    std::vector<double> row;
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      row.push_back(end == c.c_str() ? NAN : v);
    }
    t.rows.push_back(row);
  }
  return t;
}

// dgsim's truth trajectory as a POS (time, position, velocity, attitude; no covariance).
inline pos::Trajectory TruthTrajectory(const std::string& dir) {
  const CsvTable t = ReadCsvTable(dir + "/truth/trajectory.csv");
  const int it = t.Col("t_gps_s"), ix = t.Col("x_e_m"), iy = t.Col("y_e_m"), iz = t.Col("z_e_m");
  const int ivn = t.Col("vn_mps"), ive = t.Col("ve_mps"), ivd = t.Col("vd_mps");
  const int ir = t.Col("roll_deg"), ip = t.Col("pitch_deg"), iw = t.Col("yaw_deg");
  pos::Trajectory traj;
  traj.source = dir + "/truth/trajectory.csv";
  for (const auto& r : t.rows) {
    pos::PosSample s;
    s.t = GpsTime::FromSeconds(r[it]);
    s.r_e_m = {r[ix], r[iy], r[iz]};
    s.v_n_mps = {r[ivn], r[ive], r[ivd]};
    s.q_b_n = Eigen::Quaterniond(
        rot::RbnFromRpy({rot::DegToRad(r[ir]), rot::DegToRad(r[ip]), rot::DegToRad(r[iw])}));
    traj.samples.push_back(s);
  }
  return traj;
}

inline Result<io::ImuSeries> DgsimImu(const std::string& dir,
                                      const std::string& device = "imu_adis16488.csv") {
  const double t0 = TomlNumber(dir + "/truth/imu.toml", "first_sample_t_gps_s");
  const double T = TomlNumber(dir + "/truth/imu.toml", "true_period_s");
  ImuTextOptions o;
  o.nominal_rate_hz = TomlNumber(dir + "/truth/imu.toml", "nominal_rate_hz");
  return ReadDgsimImuCsv(dir + "/devices/" + device, t0, T, o);
}

// Errors of a trajectory against the truth: NED position (m), attitude as roll, pitch, yaw
// differences (rad), at each sample of `est` inside the truth span.
struct ErrorSeries {
  std::vector<double> t_s;
  std::vector<Eigen::Vector3d> dpos_ned_m, datt_rad;  // est - truth
  std::vector<pos::Sigmas> sigma;
};

inline double WrapPi(double a) {
  while (a > rot::kPi) a -= 2 * rot::kPi;
  while (a < -rot::kPi) a += 2 * rot::kPi;
  return a;
}

inline ErrorSeries Errors(const pos::Trajectory& est, const pos::Trajectory& truth, double t_from_s,
                          int stride = 1) {
  ErrorSeries e;
  for (size_t i = 0; i < est.samples.size(); i += stride) {
    const auto& s = est.samples[i];
    if (s.t.seconds() < t_from_s) continue;
    auto tr = pos::Interpolate(truth, s.t);
    if (!tr.ok()) continue;
    const pos::Geodetic g = pos::ToGeodetic(tr->r_e_m);
    const Eigen::Vector3d d =
        rot::RneFromLatLon(g.lat_rad, g.lon_rad).transpose() * (s.r_e_m - tr->r_e_m);
    const rot::RollPitchYaw a = rot::RpyFromRbn(s.q_b_n.toRotationMatrix());
    const rot::RollPitchYaw b = rot::RpyFromRbn(tr->q_b_n.toRotationMatrix());
    e.t_s.push_back(s.t.seconds());
    e.dpos_ned_m.push_back(d);
    e.datt_rad.push_back({WrapPi(a.roll_rad - b.roll_rad), WrapPi(a.pitch_rad - b.pitch_rad),
                          WrapPi(a.yaw_rad - b.yaw_rad)});
    e.sigma.push_back(pos::SigmasOf(s));
  }
  return e;
}

struct Accuracy {
  double pos_3d_rms_m = 0, roll_rms_deg = 0, pitch_rms_deg = 0, yaw_rms_deg = 0;
  Eigen::Vector3d pos_within_2sigma = Eigen::Vector3d::Zero();  // fractions N, E, D
  Eigen::Vector3d att_within_2sigma = Eigen::Vector3d::Zero();  // roll, pitch, yaw
  size_t n = 0;
};

inline Accuracy Summarize(const ErrorSeries& e) {
  Accuracy a;
  a.n = e.t_s.size();
  if (a.n == 0) return a;
  double p2 = 0, r2 = 0, q2 = 0, y2 = 0;
  for (size_t i = 0; i < a.n; ++i) {
    p2 += e.dpos_ned_m[i].squaredNorm();
    r2 += e.datt_rad[i].x() * e.datt_rad[i].x();
    q2 += e.datt_rad[i].y() * e.datt_rad[i].y();
    y2 += e.datt_rad[i].z() * e.datt_rad[i].z();
    for (int k = 0; k < 3; ++k) {
      if (std::abs(e.dpos_ned_m[i][k]) <= 2 * e.sigma[i].pos_ned_m[k]) a.pos_within_2sigma[k] += 1;
      if (std::abs(e.datt_rad[i][k]) <= 2 * e.sigma[i].rpy_rad[k]) a.att_within_2sigma[k] += 1;
    }
  }
  const double n = static_cast<double>(a.n);
  a.pos_3d_rms_m = std::sqrt(p2 / n);
  a.roll_rms_deg = rot::RadToDeg(std::sqrt(r2 / n));
  a.pitch_rms_deg = rot::RadToDeg(std::sqrt(q2 / n));
  a.yaw_rms_deg = rot::RadToDeg(std::sqrt(y2 / n));
  a.pos_within_2sigma /= n;
  a.att_within_2sigma /= n;
  return a;
}

inline std::string Describe(const Accuracy& a) {
  char b[400];
  std::snprintf(b, sizeof b,
                "n %zu: pos 3D RMS %.4f m, roll %.5f pitch %.5f yaw %.5f deg RMS; within 2 sigma: "
                "N %.3f E %.3f D %.3f roll %.3f pitch %.3f yaw %.3f",
                a.n, a.pos_3d_rms_m, a.roll_rms_deg, a.pitch_rms_deg, a.yaw_rms_deg,
                a.pos_within_2sigma.x(), a.pos_within_2sigma.y(), a.pos_within_2sigma.z(),
                a.att_within_2sigma.x(), a.att_within_2sigma.y(), a.att_within_2sigma.z());
  return b;
}

}  // namespace dgkit::ins::test
