// dgsim GNSS orchestration: rover UBX stream and base RINEX (see gnss_sim.hpp).
#include "dgsim/gnss/gnss_sim.hpp"

#include <dgkit/common/ubx.hpp>

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>

namespace dgsim::gnss {
namespace {

constexpr uint64_t kStreamPvt = 10, kStreamPps = 11, kStreamMarks = 12;

std::string FixedRunDate(GpsTime t) {
  CalendarTime c = ToGpsCalendar(t);
  char buf[32];
  std::snprintf(buf, sizeof buf, "%04d%02d%02d %02d%02d%02d GPS", c.year, c.month, c.day, c.hour,
                c.minute, c.second);
  return buf;
}

double Pdop(const SimEpoch& ep) {
  if (ep.obs.size() < 4) return 99.99;
  Eigen::MatrixXd h(static_cast<Eigen::Index>(ep.obs.size()), 4);
  for (size_t i = 0; i < ep.obs.size(); ++i) {
    const auto& o = ep.obs[i];
    const double ce = std::cos(o.el_rad);
    h.row(static_cast<Eigen::Index>(i)) << -ce * std::sin(o.az_rad), -ce * std::cos(o.az_rad),
        -std::sin(o.el_rad), 1.0;
  }
  Eigen::Matrix4d q = (h.transpose() * h).inverse();
  return std::sqrt(q(0, 0) + q(1, 1) + q(2, 2));
}

}  // namespace

ReceiverConfig DefaultRoverReceiver() {
  ReceiverConfig c;
  c.rate_hz = 5.0;
  c.receiver_id = 1;
  c.noise.multipath_code_sigma_m = 0.10;  // airborne: few nearby reflectors
  c.noise.multipath_phase_sigma_m = 0.001;
  return c;
}

ReceiverConfig DefaultBaseReceiver() {
  ReceiverConfig c;
  c.rate_hz = 1.0;
  c.receiver_id = 2;
  c.clock.initial_bias_s = 5e-8;  // a steered geodetic receiver clock
  c.clock.initial_drift = 1e-11;
  c.clock.drift_random_walk = 1e-13;
  c.clock.bias_random_walk_s = 1e-11;
  c.clock.tag_offset_s = 0;
  c.clock.millisecond_resets = false;
  c.signal.cn0_zenith_dbhz = 50;
  c.signal.cn0_horizon_dbhz = 35;
  c.noise.code_sigma_m_at_45dbhz = 0.25;
  c.noise.code_correlation_s = 1.0;
  c.noise.phase_sigma_cyc_at_45dbhz = 0.004;
  c.noise.multipath_code_sigma_m = 0.30;
  c.noise.multipath_phase_sigma_m = 0.003;
  c.slips.random_slip_rate_per_s = 1e-5;
  c.slips.turn_slip_prob_per_s = 0;
  return c;
}

GpsTime NavSourceReference(const NavData& nav) {
  GpsTime earliest = nav.ephemerides.front().toe;
  for (const auto& e : nav.ephemerides) earliest = std::min(earliest, e.toe);
  const int64_t hour_ns = 3600 * kNsPerSecond;
  return GpsTime{(earliest.ns + hour_ns - 1) / hour_ns * hour_ns};
}

std::vector<uint8_t> GnssSimResult::RoverStream() const {
  std::vector<uint8_t> out;
  for (const auto& f : rover_frames) out.insert(out.end(), f.frame.begin(), f.frame.end());
  return out;
}

Status WriteFile(const std::string& path, const std::string& text) {
  std::ofstream f(path, std::ios::binary);
  if (!f) return Status::Error(path + ": cannot open for writing");
  f.write(text.data(), static_cast<std::streamsize>(text.size()));
  if (!f) return Status::Error(path + ": write failed");
  return Status::Ok();
}

Status WriteFile(const std::string& path, const std::vector<uint8_t>& bytes) {
  return WriteFile(path, std::string(bytes.begin(), bytes.end()));
}

Result<GnssSimResult> SimulateGnss(const GnssSimConfig& cfg, const AntennaTrajectory& rover) {
  if (!(cfg.end > cfg.start)) return Status::Error("gnss: end must be after start");
  for (const auto* rc : {&cfg.rover, &cfg.base}) {
    if (!(rc->rate_hz > 0 && rc->rate_hz <= 50))
      return Status::Error("gnss: receiver rate_hz " + std::to_string(rc->rate_hz) +
                           " outside (0, 50]");
    if (std::fabs(1e9 / rc->rate_hz - std::round(1e9 / rc->rate_hz)) > 1e-6 ||
        std::llround(1e9 / rc->rate_hz) % 1'000'000 != 0)
      return Status::Error("gnss: receiver rate_hz must give a whole-millisecond interval");
  }
  const int64_t rover_interval_ns = std::llround(1e9 / cfg.rover.rate_hz);
  int64_t pvt_interval_ns = 0;
  if (cfg.nav_pvt_rate_hz > 0) {
    pvt_interval_ns = std::llround(1e9 / cfg.nav_pvt_rate_hz);
    if (pvt_interval_ns % rover_interval_ns != 0)
      return Status::Error("gnss: nav_pvt_rate_hz must divide the rover rate");
  }
  if (cfg.simulate_base && cfg.base_r_e_m.norm() < 6.0e6)
    return Status::Error("gnss: base_r_e_m is not a position on the Earth");

  auto nav_raw = ReadRinexNav(cfg.nav_path);
  if (!nav_raw) return nav_raw.status();
  const GpsTime source =
      NavSourceReference(*nav_raw) + static_cast<int64_t>(std::llround(cfg.source_offset_s * 1e9));

  GnssSimResult res;
  res.shift = ComputeNavTimeShift(source, cfg.start);
  res.nav = ShiftNav(*nav_raw, res.shift);
  for (auto& e : res.nav.ephemerides) e = QuantizeLnav(e);
  res.nav.header = QuantizeLnavHeader(res.nav.header);
  res.nav.header.leap_seconds = GpsMinusUtcSeconds(cfg.start);
  {
    int usable = 0;
    for (int prn : NavPrns(res.nav))
      if (SelectEphemeris(res.nav, prn, cfg.start) && SelectEphemeris(res.nav, prn, cfg.end))
        ++usable;
    if (usable < 4)
      return Status::Error(cfg.nav_path + ": only " + std::to_string(usable) +
                           " satellites have ephemerides over the scenario span after the shift "
                           "(source_offset_s too large, or the span longer than the file?)");
  }
  const int leap_s = GpsMinusUtcSeconds(cfg.start);

  // ---- rover ----
  ReceiverConfig rover_cfg = cfg.rover;
  rover_cfg.atmosphere = cfg.atmosphere;
  ReceiverSimulator rx(&res.nav, rover_cfg, cfg.seed);
  rx.Start(cfg.start);
  Rng pvt_rng(StreamSeed(cfg.seed, kStreamPvt));
  Rng pps_rng(StreamSeed(cfg.seed, kStreamPps));
  Rng mark_rng(StreamSeed(cfg.seed, kStreamMarks));
  struct SatOut {
    GpsTime next_sf;
    int channel = 0;
  };
  std::map<int, SatOut> sat_out;
  std::set<int> prev_prns;
  std::vector<GpsTime> events = cfg.event_times;
  std::sort(events.begin(), events.end());
  size_t next_event = 0;
  int mark_count = 0;
  TimeMark mark;
  GpsTime last_pulse{INT64_MIN};
  GpsTime fall_true;
  bool fall_pending = false;
  // Drawn z first (Rng::Normal3 in tools/dgsim/rng.hpp says why).
  const double pvt_gm_z = pvt_rng.Normal(), pvt_gm_y = pvt_rng.Normal(),
               pvt_gm_x = pvt_rng.Normal();
  Eigen::Vector3d pvt_gm(pvt_gm_x, pvt_gm_y, pvt_gm_z);
  const double pvt_tau_s = 30.0;
  GpsTime prev_true = cfg.start - rover_interval_ns;
  const int64_t tag_off_ns = std::llround(cfg.rover.clock.tag_offset_s * 1e9);
  LnavSource lsrc;
  lsrc.nav = &res.nav;
  lsrc.gps_minus_utc_s = leap_s;

  auto emit = [&](GpsTime t, uint8_t cls, uint8_t id, const std::vector<uint8_t>& payload) {
    auto frame = ubx::EncodeFrame(cls, id, payload);
    if (!frame) return frame.status();
    res.rover_frames.push_back({t, cls, id, std::move(*frame)});
    return Status::Ok();
  };

  while (true) {
    SimEpoch ep = rx.Next(rover);
    if (ep.tag > cfg.end) break;
    ++res.stats.rover_epochs;
    res.stats.rover_observations += static_cast<int>(ep.obs.size());
    if (ep.obs.size() < 4) ++res.stats.outage_epochs;
    GpsTime t_emit = ep.t_true + 30'000'000;  // measurement output ~30 ms after the epoch
    auto next_emit = [&]() {
      t_emit = t_emit + 1'000'000;
      return t_emit;
    };
    Status st =
        cfg.receiver == UbloxGeneration::kUblox6
            ? emit(t_emit, kUbxClsRxm, kUbxIdRxmRaw, RxmRawPayload(ep))
            : emit(t_emit, kUbxClsRxm, kUbxIdRxmRawx, RxmRawxPayload(ep, leap_s, cfg.rover.noise));
    if (!st) return st;

    // Subframes: a satellite delivers each 6 s subframe it tracked from its start.
    std::set<int> now_prns;
    std::set<int> used_channels;
    for (const auto& [prn, so] : sat_out)
      if (prev_prns.count(prn)) used_channels.insert(so.channel);
    for (const auto& o : ep.obs) {
      now_prns.insert(o.prn);
      if (o.loss_of_lock && prev_prns.count(o.prn)) ++res.stats.slips;
      SatOut& so = sat_out[o.prn];
      if (!prev_prns.count(o.prn)) {
        const int64_t sig_ns = ep.t_true.ns - 75'000'000;
        so.next_sf = GpsTime{(sig_ns / (6 * kNsPerSecond) + 1) * 6 * kNsPerSecond};
        int ch = 0;
        while (used_channels.count(ch)) ++ch;
        so.channel = ch;
        used_channels.insert(ch);
      }
      while (so.next_sf + 6 * kNsPerSecond + 80'000'000 <= ep.t_true) {
        lsrc.eph = SelectEphemeris(res.nav, o.prn, so.next_sf);
        if (lsrc.eph) {
          LnavSubframe sf = BuildLnavSubframe(lsrc, so.next_sf);
          st = cfg.receiver == UbloxGeneration::kUblox6
                   ? emit(next_emit(), kUbxClsRxm, kUbxIdRxmSfrb,
                          RxmSfrbPayload(so.channel, o.prn, sf))
                   : emit(next_emit(), kUbxClsRxm, kUbxIdRxmSfrbx,
                          RxmSfrbxPayload(so.channel, o.prn, sf));
          if (!st) return st;
          ++res.stats.subframes;
        }
        so.next_sf = so.next_sf + 6 * kNsPerSecond;
      }
    }
    prev_prns = now_prns;

    // NAV-PVT: truth with a Gauss-Markov position error and white velocity noise.
    if (pvt_interval_ns > 0 && (ep.tag.ns - tag_off_ns) % pvt_interval_ns == 0) {
      const double dt = static_cast<double>(pvt_interval_ns) * 1e-9;
      const double phi = std::exp(-dt / pvt_tau_s);
      for (int i = 0; i < 3; ++i)
        pvt_gm[i] = phi * pvt_gm[i] + std::sqrt(1 - phi * phi) * pvt_rng.Normal();
      PvtSolution pvt;
      pvt.t = GpsTime{(ep.t_true.ns + 500'000) / 1'000'000 * 1'000'000};
      const Geodetic g = EcefToGeodetic(ep.antenna.r_e_m);
      const Eigen::Matrix3d r_enu = EcefToEnuRotation(g.lat_rad, g.lon_rad);
      Eigen::Vector3d err_enu(cfg.pvt_sigma_h_m * pvt_gm[0], cfg.pvt_sigma_h_m * pvt_gm[1],
                              cfg.pvt_sigma_v_m * pvt_gm[2]);
      pvt.r_e_m = ep.antenna.r_e_m + r_enu.transpose() * err_enu;
      const double dv_z = pvt_rng.Normal(), dv_y = pvt_rng.Normal(), dv_x = pvt_rng.Normal();
      const Eigen::Vector3d dv(dv_x, dv_y, dv_z);
      pvt.v_e_mps = ep.antenna.v_e_mps + cfg.pvt_sigma_vel_mps * dv;
      pvt.h_acc_m = cfg.pvt_sigma_h_m * 1.5;
      pvt.v_acc_m = cfg.pvt_sigma_v_m * 1.5;
      pvt.s_acc_mps = cfg.pvt_sigma_vel_mps * 2;
      pvt.num_sv = static_cast<int>(ep.obs.size());
      pvt.pdop = Pdop(ep);
      st = emit(next_emit(), kUbxClsNav, kUbxIdNavPvt, NavPvtPayload(pvt));
      if (!st) return st;
    }

    // TIM-TM2 at the next epoch after an edge: only the last rising and the last falling edge
    // since the previous epoch are reported (count tells how many rising edges there were). A
    // falling edge after this epoch is reported at the epoch that follows it.
    bool new_r = false, new_f = false;
    while (next_event < events.size() && events[next_event] <= ep.t_true) {
      const GpsTime rise = events[next_event];
      ++mark_count;
      mark.rising = GpsTime{rise.ns + std::llround(cfg.event_sigma_s * 1e9 * mark_rng.Normal())};
      fall_true = rise + std::llround(cfg.event_pulse_width_s * 1e9);
      mark.falling =
          GpsTime{fall_true.ns + std::llround(cfg.event_sigma_s * 1e9 * mark_rng.Normal())};
      fall_pending = true;
      new_r = true;
      ++next_event;
    }
    if (fall_pending && fall_true <= ep.t_true) {
      new_f = true;
      fall_pending = false;
    }
    if (new_r || new_f) {
      mark.count = mark_count;
      mark.new_rising = new_r;
      mark.new_falling = new_f;
      mark.acc_est_s = cfg.event_sigma_s * 2;
      st = emit(next_emit(), kUbxClsTim, kUbxIdTimTm2, TimTm2Payload(mark));
      if (!st) return st;
    }

    // TIM-TP: in the second before each pulse, at the first epoch whose message leaves at least
    // 100 ms before that pulse, it announces it (u-blox: "the timing of the next pulse"); the
    // pulse is then generated qErr off the whole second. (The epochs' output phase, ~x.03 s at
    // every rate, always leaves ~0.97 s.)
    if (cfg.tim_tp) {
      const GpsTime t_msg = t_emit + 1'000'000;
      const GpsTime pulse{(t_msg.ns / kNsPerSecond + 1) * kNsPerSecond};
      if (pulse > last_pulse && pulse - t_msg >= 100'000'000) {
        const double q = (pps_rng.Uniform() - 0.5) * cfg.pps_quantization_s;
        st = emit(next_emit(), kUbxClsTim, kUbxIdTimTp, TimTpPayload(pulse, q));
        if (!st) return st;
        res.pps_edges.push_back(GpsTime{pulse.ns + std::llround(q * 1e9)});
        res.pps_seconds.push_back(pulse);
        last_pulse = pulse;
      }
    }
    prev_true = ep.t_true;
    if (cfg.keep_epochs) res.rover_epochs.push_back(std::move(ep));
  }

  // ---- base station ----
  if (cfg.simulate_base) {
    ReceiverConfig base_cfg = cfg.base;
    base_cfg.atmosphere = cfg.atmosphere;
    ReceiverSimulator bx(&res.nav, base_cfg, cfg.seed);
    bx.Start(cfg.start);
    AntennaState base_state;
    base_state.r_e_m = cfg.base_r_e_m;
    AntennaTrajectory base_traj = [&](GpsTime) { return base_state; };
    RinexObsHeaderInfo info;
    info.approx_r_e_m = cfg.base_r_e_m;
    info.interval_s = 1.0 / cfg.base.rate_hz;
    info.run_date = FixedRunDate(cfg.start);
    std::string body;
    bool first = true;
    while (true) {
      SimEpoch ep = bx.Next(base_traj);
      if (ep.tag > cfg.end) break;
      if (first) {
        info.first_obs = ep.tag;
        first = false;
      }
      ++res.stats.base_epochs;
      body += FormatRinex3ObsEpoch(ep);
    }
    res.base_obs_rinex = FormatRinex3ObsHeader(info) + body;
    res.base_nav_rinex = FormatRinex3Nav(res.nav, "dgsim");
  }
  return res;
}

}  // namespace dgsim::gnss
