// System calibration on exact synthetic geometry (docs/calib.md §4): each method recovers the
// mounting to 1e-6 where its model is exact, the traditional bias is v_b·Δt, the paper's first
// order leaves ½·a·Δt² under acceleration and the rigorous method does not, outliers are found,
// the observability warning fires for one heading at one speed and not for opposite headings at
// two speeds, and bad input is named. The POS and the EOPs are made here from the truth (straight
// lines in the m frame, constant attitude per line), independently of the estimators.
#include <cmath>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dgkit/calib/calibrate.hpp"
#include "dgkit/common/rotation.hpp"

namespace {

using dgkit::GpsTime;
using Eigen::Matrix3d;
using Eigen::Vector3d;
namespace calib = dgkit::calib;
namespace rot = dgkit::rot;

struct Segment {
  double course_deg = 0;  // clockwise from north in m
  double speed_mps = 30;
  double accel_mps2 = 0;
  double duration_s = 60;
  double crab_deg = 2;  // body yaw − course
  Vector3d start_m = Vector3d::Zero();
};

struct Truth {
  Vector3d r_b_cam_m{0.12, -0.04, 0.18};
  Vector3d boresight_deg{1.35, 0.51, -0.28};
  double dt_s = 0.1;
  double hotshoe_latency_s = 0.002;
};

struct Synthetic {
  dgkit::pos::Trajectory traj;
  dgkit::pos::MapFrame frame{dgkit::pos::Geodetic{rot::DegToRad(23.0), rot::DegToRad(120.22), 25}};
  std::vector<calib::ImageEvent> events;
  std::vector<calib::CalibrationEop> eops;
};

constexpr int64_t kT0Ns = 800000000LL * 1000000000LL;

// The truth of segment k at time τ into it: position, velocity and attitude in m.
struct State {
  Vector3d r_m, v_m;
  Matrix3d R_b_m;
};
State SegmentState(const Segment& s, double tau) {
  const double c = rot::DegToRad(s.course_deg), y = rot::DegToRad(s.course_deg + s.crab_deg);
  const Vector3d u(std::sin(c), std::cos(c), 0);
  State st;
  st.r_m = s.start_m + u * (s.speed_mps * tau + 0.5 * s.accel_mps2 * tau * tau);
  st.v_m = u * (s.speed_mps + s.accel_mps2 * tau);
  // Body axes in ENU: forward, right, down (level flight, yawed by the crab).
  st.R_b_m.col(0) = Vector3d(std::sin(y), std::cos(y), 0);
  st.R_b_m.col(1) = Vector3d(std::cos(y), -std::sin(y), 0);
  st.R_b_m.col(2) = Vector3d(0, 0, -1);
  return st;
}

Synthetic Make(const std::vector<Segment>& segs, const Truth& tr, double trigger_every_s = 2.0) {
  Synthetic syn;
  syn.traj.source = "synthetic";
  const Matrix3d R_c_b =
      rot::NadirMountRcb() *
      rot::MatrixFromOpk({rot::DegToRad(tr.boresight_deg[0]), rot::DegToRad(tr.boresight_deg[1]),
                          rot::DegToRad(tr.boresight_deg[2])});
  int64_t seg_start_ns = kT0Ns;
  int image = 0;
  for (const auto& s : segs) {
    const int n = static_cast<int>(s.duration_s * 10);
    for (int k = 0; k <= n; ++k) {
      const double tau = k * 0.1;
      const State st = SegmentState(s, tau);
      dgkit::pos::PosSample p;
      p.t = GpsTime::FromNs(seg_start_ns + static_cast<int64_t>(k) * 100000000LL);
      p.r_e_m = syn.frame.ToEcef(st.r_m);
      const Matrix3d R_n_m = syn.frame.R_n_m(p.r_e_m);
      p.v_n_mps = R_n_m.transpose() * st.v_m;
      p.q_b_n = Eigen::Quaterniond(R_n_m.transpose() * st.R_b_m).normalized();
      if (p.q_b_n.w() < 0) p.q_b_n.coeffs() *= -1;
      syn.traj.samples.push_back(p);
    }
    for (double tau = 2.0; tau < s.duration_s - 2.0; tau += trigger_every_s) {
      calib::ImageEvent ev;
      ev.image_id = std::to_string(++image);
      ev.trigger_seq = image;
      ev.t_trigger = GpsTime::FromNs(seg_start_ns + static_cast<int64_t>(std::llround(tau * 1e9)));
      const double te = tau + tr.dt_s;
      ev.t_hotshoe = GpsTime::FromNs(
          seg_start_ns + static_cast<int64_t>(std::llround((te + tr.hotshoe_latency_s) * 1e9)));
      syn.events.push_back(ev);
      const State st = SegmentState(s, te);
      calib::CalibrationEop e;
      e.image_id = ev.image_id;
      e.C_m = st.r_m + st.R_b_m * tr.r_b_cam_m;
      e.opk = rot::OpkFromMatrix(st.R_b_m * R_c_b);
      const double sp = 0.02, sa = rot::DegToRad(0.003);
      e.cov.diagonal() << sa * sa, sa * sa, sa * sa, sp * sp, sp * sp, sp * sp;
      syn.eops.push_back(e);
    }
    seg_start_ns += static_cast<int64_t>((s.duration_s + 5) * 1e9);
  }
  return syn;
}

calib::CalibrationInput Input(const Synthetic& syn) {
  calib::CalibrationInput in;
  in.flight = "synthetic";
  in.pos_file = "synthetic.pos";
  in.events_file = "events.csv";
  in.eops_file = "eops.csv";
  in.pos = &syn.traj;
  in.frame = syn.frame;
  in.events = syn.events;
  in.eops = syn.eops;
  in.nominal.use_prior = false;
  in.nominal.r_b_cam_m = {0.1, 0, 0.2};
  return in;
}

// Four lines: opposite headings, two speeds (the calibration pattern).
std::vector<Segment> GoodPattern(double accel = 0) {
  std::vector<Segment> s(4);
  s[0] = {0, 30, accel, 60, 2, {0, -900, 300}};
  s[1] = {180, 30, accel, 60, -3, {200, 900, 300}};
  s[2] = {0, 20, accel, 80, 1, {400, -800, 300}};
  s[3] = {180, 20, accel, 80, -1, {600, 800, 300}};
  return s;
}

void ExpectMounting(const calib::MethodEstimate& m, const Truth& tr, double tol_m, double tol_deg,
                    double tol_dt_s) {
  ASSERT_TRUE(m.computed) << m.method;
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(m.r_b_cam_m[k], tr.r_b_cam_m[k], tol_m) << m.method << " lever arm " << k;
    EXPECT_NEAR(rot::RadToDeg(m.boresight_rad[k]), tr.boresight_deg[k], tol_deg)
        << m.method << " boresight " << k;
  }
  EXPECT_NEAR(m.dt_s, m.dt_estimated ? tr.dt_s : 0.0, tol_dt_s) << m.method;
}

TEST(Calibrate, EveryMethodIsExactWithoutDelay) {
  Truth tr;
  tr.dt_s = 0;
  const Synthetic syn = Make(GoodPattern(), tr);
  auto run = calib::Calibrate(Input(syn), {});
  ASSERT_TRUE(run.ok()) << run.message();
  ExpectMounting(run->methods[calib::kTraditional], tr, 1e-6, 1e-6, 0);
  ExpectMounting(run->methods[calib::kPaper], tr, 1e-6, 1e-6, 1e-6);
  ExpectMounting(run->methods[calib::kRigorous], tr, 1e-6, 1e-6, 1e-6);
  EXPECT_EQ(run->used, static_cast<int>(syn.eops.size()));
  EXPECT_FALSE(run->observability.warning) << run->observability.message;
}

TEST(Calibrate, PaperAndRigorousExactWithDelayTraditionalBiasedByVelocityTimesDelay) {
  const Truth tr;  // Δt = 0.1 s
  const Synthetic syn = Make(GoodPattern(), tr);
  auto run = calib::Calibrate(Input(syn), {});
  ASSERT_TRUE(run.ok()) << run.message();
  // Constant velocity and attitude per line: the paper's first order is exact.
  ExpectMounting(run->methods[calib::kPaper], tr, 1e-6, 1e-6, 1e-6);
  ExpectMounting(run->methods[calib::kRigorous], tr, 1e-6, 1e-6, 1e-6);
  // Traditional: each image's lever arm is r + v_b·Δt exactly (eq. 10), the mean its average.
  const auto& t = run->methods[calib::kTraditional];
  Vector3d mean_vb = Vector3d::Zero();
  const auto segs = GoodPattern();
  int count = 0;
  for (const auto& s : segs)
    for (double tau = 2.0; tau < s.duration_s - 2.0; tau += 2.0, ++count) {
      const State st = SegmentState(s, tau);
      mean_vb += st.R_b_m.transpose() * st.v_m;
    }
  mean_vb /= count;
  for (int k = 0; k < 3; ++k)
    EXPECT_NEAR(t.r_b_cam_m[k], tr.r_b_cam_m[k] + mean_vb[k] * tr.dt_s, 1e-6) << k;
  EXPECT_GT(t.r_b_cam_m[0] - tr.r_b_cam_m[0], 2.0);  // along track: ~2.5 m at 25 m/s × 0.1 s
  // Per image: the traditional lever arm minus the rigorous one is v_b·Δt.
  for (const auto& p : run->per_image) {
    const Vector3d d = p.lever_arm_b_m[calib::kTraditional] - p.lever_arm_b_m[calib::kRigorous];
    EXPECT_GT(d[0], 1.9);
    EXPECT_NEAR((p.lever_arm_b_m[calib::kRigorous] - tr.r_b_cam_m).norm(), 0, 1e-6);
  }
  // Hot-shoe: t_hotshoe − t_trigger − latency = Δt exactly.
  calib::CalibrationOptions o;
  o.hotshoe_latency_s = tr.hotshoe_latency_s;
  auto run2 = calib::Calibrate(Input(syn), o);
  ASSERT_TRUE(run2.ok());
  EXPECT_EQ(run2->hotshoe.count, static_cast<int>(syn.eops.size()));
  EXPECT_NEAR(run2->hotshoe.mean_delay_s, tr.dt_s, 1e-9);
  EXPECT_NEAR(run2->hotshoe.estimate_minus_mean_s, 0, 1e-6);
}

TEST(Calibrate, RigorousExactUnderAccelerationPaperFirstOrderIsNot) {
  const Truth tr;
  const Synthetic syn = Make(GoodPattern(0.5), tr);
  auto run = calib::Calibrate(Input(syn), {});
  ASSERT_TRUE(run.ok()) << run.message();
  ExpectMounting(run->methods[calib::kRigorous], tr, 1e-6, 1e-6, 1e-6);
  // The paper's r + v·Δt misses ½·a·Δt² = 2.5 mm along track.
  const auto& p = run->methods[calib::kPaper];
  ASSERT_TRUE(p.computed);
  EXPECT_GT(std::abs(p.r_b_cam_m[0] - tr.r_b_cam_m[0]) + std::abs(p.dt_s - tr.dt_s) * 25.0, 1e-3);
}

// The POS attitude error in the covariance (docs/calib.md §4.3): roll and pitch are a tilt common
// to the flight (τ 3600 s), which a boresight cannot tell from its own angles, so their σ stays at
// the POS's; the heading error wanders (τ 15 s) and averages over the ~300 s of images.
TEST(Calibrate, RigorousSigmaTiltIsCommonHeadingAveragesDown) {
  const Truth tr;
  Synthetic syn = Make(GoodPattern(), tr);
  const double sa = rot::DegToRad(0.03), sp = 0.001;
  Eigen::Matrix<double, 9, 9> P = Eigen::Matrix<double, 9, 9>::Zero();
  P.diagonal() << sp * sp, sp * sp, sp * sp, 0, 0, 0, sa * sa, sa * sa, sa * sa;
  for (auto& s : syn.traj.samples) s.cov = dgkit::pos::Pack(P);
  calib::CalibrationOptions wander, common;
  common.heading_correlation_s = common.att_correlation_s;
  auto a = calib::Calibrate(Input(syn), wander);
  auto b = calib::Calibrate(Input(syn), common);
  ASSERT_TRUE(a.ok()) << a.message();
  ASSERT_TRUE(b.ok()) << b.message();
  const auto& ra = a->methods[calib::kRigorous];
  const auto& rb = b->methods[calib::kRigorous];
  ExpectMounting(ra, tr, 1e-6, 1e-6, 1e-6);
  // The mapping R_mount sends the body's x, y (roll, pitch) to the boresight's φ, ω and z to κ.
  for (int k : {0, 1}) {
    EXPECT_GT(ra.sd_boresight_rad[k], 0.8 * sa) << k;
    EXPECT_LT(ra.sd_boresight_rad[k], 1.2 * sa) << k;
    EXPECT_NEAR(ra.sd_boresight_rad[k], rb.sd_boresight_rad[k], 0.02 * sa) << k;
  }
  EXPECT_GT(rb.sd_boresight_rad[2], 0.8 * sa);
  // exp(−|Δt|/15 s) over ~300 s: the variance of the mean ≈ σ²·2τ/T ≈ 0.1 σ².
  EXPECT_LT(ra.sd_boresight_rad[2], 0.5 * rb.sd_boresight_rad[2]);
  EXPECT_GT(ra.sd_boresight_rad[2], 0.15 * rb.sd_boresight_rad[2]);
}

TEST(Calibrate, ObservabilityWarnsForOneHeadingAtOneSpeed) {
  const Truth tr;
  std::vector<Segment> one(3);
  one[0] = {0, 30, 0, 60, 0, {0, -900, 300}};
  one[1] = {0, 30, 0, 60, 0, {200, -900, 300}};
  one[2] = {0, 30, 0, 60, 0, {400, -900, 300}};
  const Synthetic syn_one = Make(one, tr);
  auto run = calib::Calibrate(Input(syn_one), {});
  ASSERT_TRUE(run.ok()) << run.message();
  EXPECT_TRUE(run->observability.warning);
  // One speed: the flight alone leaves Δt unbounded (σ far above the required 1 ms).
  EXPECT_GT(run->observability.sd_dt_data_s, 1.0);
  EXPECT_GT(std::abs(run->observability.corr_dt_along_track), 0.995);
  EXPECT_GT(run->observability.variance_inflation, 100);
  EXPECT_NE(run->observability.message.find("opposite headings"), std::string::npos);
  EXPECT_NE(run->observability.message.find("two different ground speeds"), std::string::npos);
  ASSERT_FALSE(run->warnings.empty());
  // With the payload's prior on the lever arm it is still not separable by the data.
  auto in = Input(syn_one);
  in.nominal.use_prior = true;
  in.nominal.r_b_cam_m = tr.r_b_cam_m;
  in.nominal.r_b_cam_sigma_m = 0.02;
  auto run2 = calib::Calibrate(in, {});
  ASSERT_TRUE(run2.ok()) << run2.message();
  EXPECT_TRUE(run2->observability.warning);

  // Opposite headings at two speeds: separated.
  const Synthetic syn_good = Make(GoodPattern(), tr);
  auto good = calib::Calibrate(Input(syn_good), {});
  ASSERT_TRUE(good.ok());
  EXPECT_FALSE(good->observability.warning) << good->observability.message;
  // Intercept and slope of r + v·Δt at speeds 30 and 20 m/s: corr = -25/sqrt(650) = -0.981.
  EXPECT_NEAR(good->observability.corr_dt_along_track, -25 / std::sqrt(650.0), 0.01);
  EXPECT_LT(good->observability.sd_dt_data_s, 1e-3);
  // The criterion is that σ against the requirement: half of it warns, and the speed spread it
  // asks for is twice the flight's (σ(Δt) goes as 1 / spread).
  calib::CalibrationOptions strict;
  strict.required_dt_sigma_s = 0.5 * good->observability.sd_dt_data_s;
  auto tight = calib::Calibrate(Input(syn_good), strict);
  ASSERT_TRUE(tight.ok());
  EXPECT_TRUE(tight->observability.warning);
  EXPECT_NEAR(tight->observability.speed_spread_needed_mps,
              2 * tight->observability.speed_spread_mps, 1e-6);
}

TEST(Calibrate, OutlierIsRejectedAndListed) {
  const Truth tr;
  Synthetic syn = Make(GoodPattern(), tr);
  syn.eops[7].C_m += Vector3d(0.8, -0.5, 0.3);  // a wrong EOP (a mismatched image)
  auto run = calib::Calibrate(Input(syn), {});
  ASSERT_TRUE(run.ok()) << run.message();
  const auto& r = run->methods[calib::kRigorous];
  ASSERT_EQ(r.outliers.size(), 1u);
  EXPECT_EQ(r.outliers[0], syn.eops[7].image_id);
  ExpectMounting(r, tr, 1e-6, 1e-6, 1e-6);
  bool listed = false;
  for (const auto& l : run->left_out)
    listed |= l.image_id == syn.eops[7].image_id && l.reason.find("outlier") != std::string::npos;
  EXPECT_TRUE(listed);
  // The JSON carries the keys the report reads.
  const auto j = nlohmann::json::parse(calib::CalibrationJson(*run));
  EXPECT_EQ(j["methods"]["rigorous"]["outliers"][0], syn.eops[7].image_id);
  for (const char* m : {"traditional", "paper", "rigorous"}) {
    const auto& mj = j["methods"][m];
    for (const char* k : {"dt_s", "sd_dt_s", "lever_arm_b_m", "sd_lever_arm_b_m", "boresight_deg",
                          "sd_boresight_deg"})
      EXPECT_TRUE(mj.contains(k)) << m << " " << k;
  }
  EXPECT_EQ(j["methods"]["rigorous"]["correlation"].size(), 7u);
  EXPECT_EQ(j["images"]["used"], static_cast<int>(syn.eops.size()));
  EXPECT_EQ(j["per_image"].size(), syn.eops.size());
  EXPECT_EQ(j["per_image"][0]["lever_arm_b_m"]["paper"].size(), 3u);
  EXPECT_TRUE(j["observability"].contains("corr_dt_along_track"));
  EXPECT_TRUE(j["hotshoe"].contains("mean_delay_s"));
}

TEST(Calibrate, BadInputNamesTheImages) {
  const Truth tr;
  {
    Synthetic syn = Make(GoodPattern(), tr);
    auto in = Input(syn);
    in.eops[3].image_id = "X17";
    in.eops[5].image_id = "X18";
    auto run = calib::Calibrate(in, {});
    ASSERT_FALSE(run.ok());
    EXPECT_NE(run.message().find("not in the image events"), std::string::npos) << run.message();
    EXPECT_NE(run.message().find("X17, X18"), std::string::npos) << run.message();
  }
  {
    Synthetic syn = Make(GoodPattern(), tr);
    auto in = Input(syn);
    in.events[2].t_trigger = GpsTime::FromNs(kT0Ns - 50LL * 1000000000LL);
    auto run = calib::Calibrate(in, {});
    ASSERT_FALSE(run.ok());
    EXPECT_NE(run.message().find("outside the POS span"), std::string::npos) << run.message();
    EXPECT_NE(run.message().find("images " + in.events[2].image_id + " ("), std::string::npos)
        << run.message();
  }
  {
    Synthetic syn = Make(GoodPattern(), tr);
    auto in = Input(syn);
    in.eops.resize(2);
    auto run = calib::Calibrate(in, {});
    ASSERT_FALSE(run.ok());
    EXPECT_NE(run.message().find("only 2 calibration images (1, 2)"), std::string::npos)
        << run.message();
  }
  {
    // Events without EOPs are not errors: they are listed as left out.
    Synthetic syn = Make(GoodPattern(), tr);
    auto in = Input(syn);
    in.eops.erase(in.eops.begin() + 4);
    auto run = calib::Calibrate(in, {});
    ASSERT_TRUE(run.ok()) << run.message();
    ASSERT_EQ(run->left_out.size(), 1u);
    EXPECT_EQ(run->left_out[0].image_id, syn.eops[4].image_id);
    EXPECT_EQ(run->used, static_cast<int>(syn.eops.size()) - 1);
  }
}

}  // namespace
