// The simulated L1 C/A receiver (see receiver.hpp for the observation equations).
#include "dgsim/gnss/receiver.hpp"

#include <algorithm>
#include <cmath>
#include <set>

namespace dgsim::gnss {
namespace {

constexpr uint64_t kStreamSat = 1, kStreamClock = 2, kStreamBias = 3;

double SigmaScale(double cn0_dbhz) {
  // Thermal-noise tracking jitter goes as 1/sqrt(C/N0).
  return std::pow(10.0, (45.0 - cn0_dbhz) / 20.0);
}

}  // namespace

SignalGeometry ComputeSignalGeometry(const NavHeader& header, const LnavEphemeris& eph,
                                     GpsTime t_rx, const Eigen::Vector3d& r_rx,
                                     const Eigen::Vector3d& v_rx, const AtmosphereConfig& atm) {
  SignalGeometry g;
  const Geodetic geo = EcefToGeodetic(r_rx);
  double tau = 0.075;
  Eigen::Vector3d r_rot, v_rot;
  SatState s;
  for (int it = 0; it < 5; ++it) {
    g.t_tx = GpsTime{t_rx.ns - static_cast<int64_t>(std::llround(tau * 1e9))};
    s = EvalLnav(eph, g.t_tx);
    // The ECEF frame turns by omega_e * tau while the signal travels.
    const double th = kOmegaEarthRadPerS * tau;
    const double ct = std::cos(th), st = std::sin(th);
    r_rot = {ct * s.r_e_m.x() + st * s.r_e_m.y(), -st * s.r_e_m.x() + ct * s.r_e_m.y(),
             s.r_e_m.z()};
    v_rot = {ct * s.v_e_mps.x() + st * s.v_e_mps.y(), -st * s.v_e_mps.x() + ct * s.v_e_mps.y(),
             s.v_e_mps.z()};
    g.range_m = (r_rot - r_rx).norm();
    g.los_e = (r_rot - r_rx) / g.range_m;
    g.azel = AzimuthElevation(geo, g.los_e);
    g.iono_m = g.azel.el_rad > 0 ? atm.iono_scale * KlobucharDelayM(header, geo, g.azel, t_rx) : 0;
    g.tropo_m = TroposphereDelayM(geo, g.azel.el_rad, atm.relative_humidity);
    tau = (g.range_m + g.iono_m + g.tropo_m) / kSpeedOfLight;
  }
  g.sat_clock_m = kSpeedOfLight * (s.clock_s - eph.tgd_s);
  g.sat_clock_rate = s.clock_rate;
  g.range_rate_mps = g.los_e.dot(v_rot - v_rx);
  return g;
}

double SatelliteRangeBiasM(uint64_t seed, int prn, double sigma_m) {
  Rng r(StreamSeed(seed, kStreamBias, static_cast<uint64_t>(prn)));
  return sigma_m * r.Normal();
}

std::vector<int> NavPrns(const NavData& nav) {
  std::set<int> s;
  for (const auto& e : nav.ephemerides) s.insert(e.prn);
  return {s.begin(), s.end()};
}

ReceiverSimulator::ReceiverSimulator(const NavData* nav, ReceiverConfig config, uint64_t seed)
    : nav_(nav),
      config_(config),
      seed_(seed),
      clock_rng_(StreamSeed(seed, kStreamClock, config.receiver_id)) {
  interval_ns_ = static_cast<int64_t>(std::llround(1e9 / config_.rate_hz));
  for (int prn : NavPrns(*nav_))
    sat_bias_m_[prn] = SatelliteRangeBiasM(seed_, prn, config_.broadcast_range_error_sigma_m);
}

ReceiverSimulator::SatTrack& ReceiverSimulator::Track(int prn) {
  auto it = tracks_.find(prn);
  if (it == tracks_.end()) {
    SatTrack t;
    t.rng = Rng(StreamSeed(seed_, kStreamSat, config_.receiver_id, static_cast<uint64_t>(prn)));
    t.code_gm = t.rng.Normal();
    t.mp_code = t.rng.Normal();
    t.mp_phase = t.rng.Normal();
    it = tracks_.emplace(prn, t).first;
  }
  return it->second;
}

void ReceiverSimulator::Start(GpsTime start) {
  // Tags: integer milliseconds of receiver time on the grid k * interval + tag_offset.
  const int64_t off_ns = static_cast<int64_t>(std::llround(config_.clock.tag_offset_s * 1e9));
  int64_t k = (start.ns - off_ns + interval_ns_ - 1) / interval_ns_;
  next_tag_ = GpsTime{k * interval_ns_ + off_ns};
  start_ = next_tag_;
  started_ = false;
  bias_s_ = config_.clock.initial_bias_s;
  drift_ = config_.clock.initial_drift;
}

SimEpoch ReceiverSimulator::Next(const AntennaTrajectory& trajectory) {
  SimEpoch ep;
  ep.tag = next_tag_;
  const double dt = static_cast<double>(interval_ns_) * 1e-9;
  if (started_) {
    bias_s_ += drift_ * dt + config_.clock.bias_random_walk_s * std::sqrt(dt) * clock_rng_.Normal();
    drift_ += config_.clock.drift_random_walk * std::sqrt(dt) * clock_rng_.Normal();
    if (config_.clock.millisecond_resets) {
      if (bias_s_ > 0) bias_s_ -= 1e-3;
      if (bias_s_ <= -1e-3) bias_s_ += 1e-3;
    }
  }
  const bool first = !started_;
  started_ = true;
  next_tag_ = next_tag_ + interval_ns_;
  // True reception time on the ns grid. The measurement equations use the exact bias: the
  // geometry at a time off by < 0.5 ns is off by < 0.5 um, while rounding the bias itself
  // would add 15 cm of clock jitter between epochs (inconsistent with the Doppler).
  ep.t_true = GpsTime{ep.tag.ns - static_cast<int64_t>(std::llround(bias_s_ * 1e9))};
  const double b = bias_s_;
  ep.clock_bias_s = b;
  ep.clock_drift = drift_;
  const double t_s = static_cast<double>(ep.tag - start_) * 1e-9;

  AntennaState ant = trajectory(ep.t_true);
  ep.antenna = ant;
  const Geodetic geo = EcefToGeodetic(ant.r_e_m);
  const Eigen::Vector3d normal = EcefToEnuRotation(geo.lat_rad, geo.lon_rad).row(2).transpose();
  Eigen::Vector3d up = ant.up_e.norm() > 0.5 ? ant.up_e.normalized() : normal;
  ep.tilt_rad = std::acos(std::clamp(up.dot(normal), -1.0, 1.0));
  const auto& sig = config_.signal;
  const auto& nz = config_.noise;
  const auto& sl = config_.slips;

  struct Cand {
    int prn;
    SimObservation o;
    double ant_el;
    double rho_dot;
    double sat_clock_rate;
    double u_slip = 0, u_cyc = 0, u_amb = 0;
  };
  std::vector<Cand> cands;
  for (int prn : NavPrns(*nav_)) {
    SatTrack& tr = Track(prn);
    // Draw this epoch's random numbers in a fixed order, tracked or not (reproducible streams).
    const double w_code = tr.rng.Normal(), w_phase = tr.rng.Normal(), w_dop = tr.rng.Normal();
    const double w_mpc = tr.rng.Normal(), w_mpp = tr.rng.Normal(), w_cn0 = tr.rng.Normal();
    const double u_slip = tr.rng.Uniform(), u_cyc = tr.rng.Uniform(), u_amb = tr.rng.Uniform();
    const double phi_c = std::exp(-dt / std::max(nz.code_correlation_s, 1e-6));
    const double phi_m = std::exp(-dt / std::max(nz.multipath_correlation_s, 1e-6));
    if (!first) {
      tr.code_gm = phi_c * tr.code_gm + std::sqrt(1 - phi_c * phi_c) * w_code;
      tr.mp_code = phi_m * tr.mp_code + std::sqrt(1 - phi_m * phi_m) * w_mpc;
      tr.mp_phase = phi_m * tr.mp_phase + std::sqrt(1 - phi_m * phi_m) * w_mpp;
    }
    const LnavEphemeris* eph = SelectEphemeris(*nav_, prn, ep.t_true);
    bool visible = eph != nullptr && eph->health == 0;
    Cand c{prn, {}, 0, 0, 0};
    c.o.prn = prn;
    if (visible) {
      const SignalGeometry sg = ComputeSignalGeometry(nav_->header, *eph, ep.t_true, ant.r_e_m,
                                                      ant.v_e_mps, config_.atmosphere);
      const double rho = sg.range_m, iono = sg.iono_m, tropo = sg.tropo_m;
      const AzEl ae = sg.azel;
      const Eigen::Vector3d u = sg.los_e;
      const double ant_el = std::asin(std::clamp(u.dot(up), -1.0, 1.0));
      double cn0 = sig.cn0_horizon_dbhz + (sig.cn0_zenith_dbhz - sig.cn0_horizon_dbhz) *
                                              std::sqrt(std::max(std::sin(ant_el), 0.0));
      cn0 += sig.cn0_noise_db * w_cn0;
      visible = ae.el_rad >= sig.elevation_mask_deg * M_PI / 180 &&
                ant_el >= sig.body_mask_deg * M_PI / 180 && cn0 >= sig.min_track_cn0_dbhz;
      c.o.prn = prn;
      c.o.range_m = rho;
      c.o.iono_m = iono;
      c.o.tropo_m = tropo;
      c.o.el_rad = ae.el_rad;
      c.o.az_rad = ae.az_rad;
      c.o.cn0_dbhz = cn0;
      c.o.sat_clock_m = sg.sat_clock_m;
      c.ant_el = ant_el;
      c.rho_dot = sg.range_rate_mps;
      c.sat_clock_rate = sg.sat_clock_rate;
      const double el_cos = std::cos(ae.el_rad), c15 = std::cos(15.0 * M_PI / 180);
      const double mp_scale = el_cos * el_cos / (c15 * c15);
      const double sc = SigmaScale(cn0);
      const double common = rho + kSpeedOfLight * b - c.o.sat_clock_m + sat_bias_m_[prn];
      c.o.pseudorange_m = common + iono + tropo +
                          nz.multipath_code_sigma_m * mp_scale * tr.mp_code +
                          nz.code_sigma_m_at_45dbhz * sc * tr.code_gm;
      c.o.carrier_cycles =
          (common - iono + tropo + nz.multipath_phase_sigma_m * mp_scale * tr.mp_phase) /
              kL1WavelengthM +
          nz.phase_sigma_cyc_at_45dbhz * sc * w_phase;
      c.o.doppler_hz = -(c.rho_dot + kSpeedOfLight * (drift_ - c.sat_clock_rate)) / kL1WavelengthM +
                       nz.doppler_sigma_hz_at_45dbhz * sc * w_dop;
    }
    c.u_slip = u_slip;
    c.u_cyc = u_cyc;
    c.u_amb = u_amb;
    if (visible) cands.push_back(c);
  }
  // Partial outage in sharp turns: only the satellites highest above the antenna plane remain.
  ep.outage = ep.tilt_rad > sl.outage_tilt_deg * M_PI / 180;
  if (ep.outage && static_cast<int>(cands.size()) > sl.outage_max_sats) {
    std::stable_sort(cands.begin(), cands.end(),
                     [](const Cand& a, const Cand& b2) { return a.ant_el > b2.ant_el; });
    cands.resize(static_cast<size_t>(std::max(sl.outage_max_sats, 0)));
    std::sort(cands.begin(), cands.end(),
              [](const Cand& a, const Cand& b2) { return a.prn < b2.prn; });
  }
  std::set<int> seen;
  const bool turning = ep.tilt_rad > sl.turn_tilt_deg * M_PI / 180;
  for (Cand& c : cands) {
    SatTrack& tr = Track(c.prn);
    seen.insert(c.prn);
    if (!tr.tracking) {
      if (t_s < tr.reacquire_at_s) continue;  // still re-acquiring
      tr.tracking = true;
      tr.new_lock = true;
      tr.lock_time_s = 0;
      // A new lock: the phase starts near code/lambda, offset by a random integer.
      tr.ambiguity_cycles =
          std::round(2 * c.o.iono_m / kL1WavelengthM) + std::floor(c.u_amb * 200.0) - 100.0;
    } else {
      double p_slip = sl.random_slip_rate_per_s * dt + (turning ? sl.turn_slip_prob_per_s * dt : 0);
      if (c.u_slip < p_slip) {
        // Slip size: uniform in +-[1, max_slip_cycles] cycles.
        const double v = c.u_cyc * 2 * sl.max_slip_cycles;  // [0, 2 max)
        int n = 1 + static_cast<int>(std::fmod(v, sl.max_slip_cycles));
        if (v >= sl.max_slip_cycles) n = -n;
        tr.ambiguity_cycles += n;
        tr.new_lock = true;
        tr.lock_time_s = 0;
      } else {
        tr.lock_time_s += dt;
      }
    }
    c.o.carrier_cycles += tr.ambiguity_cycles;
    c.o.loss_of_lock = tr.new_lock;
    c.o.lock_time_s = tr.lock_time_s;
    tr.new_lock = false;
    ep.obs.push_back(c.o);
  }
  // Satellites that were tracked and are now gone lose lock and need time to come back.
  for (auto& [prn, tr] : tracks_) {
    if (tr.tracking && !seen.count(prn)) {
      tr.tracking = false;
      tr.reacquire_at_s = t_s + sl.reacquire_s;
    }
  }
  prev_time_s_ = t_s;
  return ep;
}

}  // namespace dgsim::gnss
