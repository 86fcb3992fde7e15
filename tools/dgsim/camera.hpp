// dgsim: camera model, control points and image measurements (docs/dgsim.md §Camera).
//
// Image coordinates in mm with y up, relative to the image centre; pixel coordinates with (0, 0)
// at the centre of the top-left pixel, rows down: col = x/pixel + (W-1)/2, row = (H-1)/2 - y/pixel.
// Australis / Fraser (1997) model, a correction added to the measured coordinates:
//   xb = x - xp, yb = y - yp, r^2 = xb^2 + yb^2
//   dx = xb (K1 r^2 + K2 r^4 + K3 r^6) + P1 (r^2 + 2 xb^2) + 2 P2 xb yb + B1 xb + B2 yb
//   dy = yb (K1 r^2 + K2 r^4 + K3 r^6) + P2 (r^2 + 2 yb^2) + 2 P1 xb yb
//   xb + dx = -c Xc / Zc,  yb + dy = -c Yc / Zc   (collinearity; camera looks along -z)
// The simulator inverts the correction by fixed-point iteration to produce measured coordinates.
#pragma once

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "scenario.hpp"
#include "trajectory.hpp"

namespace dgsim {

class CameraModel {
 public:
  explicit CameraModel(const CameraParams& p) : p_(p) {}
  // The Australis correction (dx, dy) at a measured point relative to the principal point.
  Eigen::Vector2d Correction(double xb, double yb) const;
  // Measured image coordinates (mm, y up, from the image centre) of a camera-frame point, or
  // nothing if the point is not in front of the camera (Zc < -1 m) or its ideal image lies beyond
  // 1.25 x the half-format (where the distortion polynomial no longer describes the lens).
  std::optional<Eigen::Vector2d> ProjectCamera(const Eigen::Vector3d& X_c) const;
  Eigen::Vector2d MmToPixel(const Eigen::Vector2d& xy_mm) const;
  // Inside the image area [-0.5, W-0.5] x [-0.5, H-0.5] px.
  bool InFrame(const Eigen::Vector2d& px) const;
  const CameraParams& params() const { return p_; }

 private:
  CameraParams p_;
};

struct ControlPoint {
  std::string id;
  bool is_gcp = true;
  Eigen::Vector3d p_m;         // true, m frame
  Eigen::Vector3d p_m_survey;  // as surveyed (true + sigma noise)
};

// GCPs on a jittered grid over the control field, check points over the zone; positions from
// site.layout_seed, survey noise from the noise seed.
std::vector<ControlPoint> MakeControlPoints(const Scenario& s, const Truth& truth,
                                            uint64_t noise_seed);

struct Exposure {
  int id = 0;
  int line = 0;
  double t_trigger = 0;   // scenario seconds
  double t_exposure = 0;  // mid-exposure = t_trigger + delay
  double t_hotshoe = 0;
  CameraState eop;  // at t_exposure
};

// Triggers along every line at the forward-overlap base, from half a footprint before the block
// to half a footprint after it; exposure delay with jitter from the noise seed.
std::vector<Exposure> MakeExposures(const Scenario& s, const Truth& truth, uint64_t noise_seed);

struct Measurement {
  int image_id = 0;
  size_t point = 0;  // index into the control points
  Eigen::Vector2d px, px_noisy, mm;
};

std::vector<Measurement> MakeMeasurements(const Scenario& s, const std::vector<Exposure>& ex,
                                          const std::vector<ControlPoint>& pts,
                                          uint64_t noise_seed);

}  // namespace dgsim
