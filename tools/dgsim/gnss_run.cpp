// dgsim: the GNSS part of a run (see gnss_run.hpp).
#include "gnss_run.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <sstream>

#include "dgsim/gnss/gnss_sim.hpp"
#include "rng.hpp"
#include "writers.hpp"

namespace dgsim {

dgkit::Result<std::vector<ByteChunk>> UartChunks(const std::vector<double>& t_send,
                                                 const std::vector<int64_t>& length, int64_t baud,
                                                 double latency_s, double jitter_s,
                                                 const LoggerClock& clock, uint64_t seed,
                                                 const char* stream, double max_backlog_s) {
  std::vector<ByteChunk> out;
  out.reserve(t_send.size());
  Rng rng(seed, stream);
  const double bit_s = 1.0 / static_cast<double>(baud);
  double line_free = -1e300;  // the line is idle from this time on
  int64_t offset = 0, prev_mono = INT64_MIN;
  for (size_t i = 0; i < t_send.size(); ++i) {
    const double start = std::max(t_send[i], line_free);
    if (start - t_send[i] > max_backlog_s) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "frame %zu (byte %lld) waits %.2f s for the line: %lld baud cannot carry the "
                    "stream",
                    i, static_cast<long long>(offset), start - t_send[i],
                    static_cast<long long>(baud));
      return dgkit::Status::Error(buf);
    }
    const double end = start + 10.0 * static_cast<double>(length[i]) * bit_s;  // 8N1
    line_free = end;
    const double lat = std::max(0.0, latency_s + rng.Normal(jitter_s));
    const int64_t mono = std::max(prev_mono, clock.MonoNs(end + lat));
    out.push_back({offset, length[i], mono});
    prev_mono = mono;
    offset += length[i];
  }
  return out;
}

dgkit::Status WriteChunks(const std::string& path, const std::vector<ByteChunk>& chunks) {
  CsvWriter w;
  dgkit::Status st = w.Open(path, "offset,length,mono_ns");
  if (!st.ok()) return st;
  for (const ByteChunk& c : chunks) w.Int(c.offset).Int(c.length).Int(c.mono_ns).EndRow();
  return w.Close();
}

namespace {

#define DGSIM_TRY(expr)         \
  do {                          \
    dgkit::Status _st = (expr); \
    if (!_st.ok()) return _st;  \
  } while (0)

std::string Vec3Toml(const Eigen::Vector3d& v) {
  return "[" + FormatDouble(v.x()) + ", " + FormatDouble(v.y()) + ", " + FormatDouble(v.z()) + "]";
}

gnss::ReceiverConfig Configure(gnss::ReceiverConfig c, const GnssParams& g, double rate_hz) {
  c.rate_hz = rate_hz;
  c.signal.elevation_mask_deg = g.elevation_mask_deg;
  c.slips.random_slip_rate_per_s = g.random_slip_rate_per_s;
  c.slips.reacquire_s = g.reacquire_s;
  return c;
}

}  // namespace

dgkit::Result<GnssRunSummary> RunGnss(const Scenario& s, const Truth& truth,
                                      const std::vector<double>& hotshoe_t,
                                      const LoggerClock& clock, const std::string& out_dir) {
  namespace fs = std::filesystem;
  const GnssParams& g = s.gnss;
  const dgkit::GpsTime start = truth.start_time();
  auto at = [&](double t) { return start + static_cast<int64_t>(std::llround(t * 1e9)); };

  gnss::GnssSimConfig c;
  c.nav_path = g.ephemeris;
  c.start = start;
  // The receiver's last epoch must measure inside the flight (its true time is up to ~1 ms after
  // its tag).
  c.end = at(std::max(0.0, truth.duration_s() - 0.01));
  c.seed = static_cast<uint64_t>(s.seed);
  c.source_offset_s = g.source_offset_s;
  c.receiver =
      g.receiver == "ublox-m8" ? gnss::UbloxGeneration::kUbloxM8 : gnss::UbloxGeneration::kUblox6;
  c.rover = Configure(gnss::DefaultRoverReceiver(), g, g.rate_hz);
  c.rover.signal.body_mask_deg = g.body_mask_deg;
  c.rover.slips.turn_tilt_deg = g.slip_tilt_deg;
  c.rover.slips.turn_slip_prob_per_s = g.slip_rate_in_turn_per_s;
  c.rover.slips.outage_tilt_deg = g.outage_tilt_deg;
  c.rover.slips.outage_max_sats = static_cast<int>(g.outage_max_sats);
  c.base = Configure(gnss::DefaultBaseReceiver(), g, g.base_rate_hz);
  c.nav_pvt_rate_hz = g.nav_pvt_rate_hz;
  c.tim_tp = g.tim_tp;
  if (g.tim_tm2)
    for (double t : hotshoe_t) c.event_times.push_back(at(t));
  const Eigen::Vector3d base_m(g.base_e_m, g.base_n_m,
                               truth.TerrainU(g.base_e_m, g.base_n_m) + g.base_antenna_height_m);
  c.base_r_e_m = truth.frames().EcefFromM(base_m);
  c.atmosphere.relative_humidity = g.relative_humidity;
  c.atmosphere.iono_scale = g.iono_scale;
  c.keep_epochs = true;

  // The rover antenna: the truth's antenna phase centre; boresight = -z of the body (FRD).
  gnss::AntennaTrajectory rover = [&](dgkit::GpsTime t) {
    const double ts = static_cast<double>(t - start) * 1e-9;
    const PointState a = truth.Antenna(ts);
    gnss::AntennaState st;
    st.r_e_m = a.r_e;
    st.v_e_mps = a.v_e;
    st.up_e = -truth.Imu(ts).R_b_e.col(2);
    return st;
  };
  auto sim = gnss::SimulateGnss(c, rover);
  if (!sim.ok())
    return dgkit::Status::Error(WhereKey(s, "gnss.ephemeris") +
                                ": key 'gnss.ephemeris': " + sim.message());
  const gnss::GnssSimResult& res = sim.value();

  GnssRunSummary sum;
  sum.rover_epochs = res.stats.rover_epochs;
  sum.base_epochs = res.stats.base_epochs;
  sum.slips = res.stats.slips;
  sum.outage_epochs = res.stats.outage_epochs;
  sum.subframes = res.stats.subframes;
  sum.frames = static_cast<int64_t>(res.rover_frames.size());

  std::error_code ec;
  fs::create_directories(fs::path(out_dir) / "base", ec);
  if (ec) return dgkit::Status::Error(out_dir + "/base: cannot create: " + ec.message());
  const std::string ddir = out_dir + "/devices/", tdir = out_dir + "/truth/";

  // ---- devices/ublox.ubx and its arrival times ----
  {
    const std::vector<uint8_t> stream = res.RoverStream();
    sum.bytes = static_cast<int64_t>(stream.size());
    DGSIM_TRY(WriteBinaryFile(ddir + "ublox.ubx", stream.data(), stream.size()));
    std::vector<double> t_send;
    std::vector<int64_t> len;
    for (const auto& f : res.rover_frames) {
      t_send.push_back(static_cast<double>(f.t_emit - start) * 1e-9);
      len.push_back(static_cast<int64_t>(f.frame.size()));
    }
    auto chunks =
        UartChunks(t_send, len, g.uart_baud, g.uart_latency_us * 1e-6, g.uart_jitter_us * 1e-6,
                   clock, static_cast<uint64_t>(s.seed), "gnss.uart", 1.0);
    if (!chunks.ok())
      return dgkit::Status::Error(WhereKey(s, "gnss.uart_baud") +
                                  ": key 'gnss.uart_baud': " + chunks.message());
    DGSIM_TRY(WriteChunks(ddir + "ublox_chunks.csv", chunks.value()));
  }

  // ---- base station RINEX ----
  DGSIM_TRY(WriteTextFile(out_dir + "/base/base.obs", res.base_obs_rinex));
  DGSIM_TRY(WriteTextFile(out_dir + "/base/base.nav", res.base_nav_rinex));

  // ---- truth: rover epochs ----
  {
    CsvWriter w;
    DGSIM_TRY(w.Open(tdir + "gnss_epochs.csv",
                     "t_tag_gps_s,t_true_gps_s,clock_bias_s,clock_drift,num_sv,outage,"
                     "loss_of_lock,tilt_deg,x_e_m,y_e_m,z_e_m"));
    for (const auto& ep : res.rover_epochs) {
      int lli = 0;
      for (const auto& o : ep.obs) lli += o.loss_of_lock ? 1 : 0;
      w.Num(ep.tag.seconds()).Num(ep.t_true.seconds()).Num(ep.clock_bias_s).Num(ep.clock_drift);
      w.Int(static_cast<int64_t>(ep.obs.size())).Int(ep.outage ? 1 : 0).Int(lli);
      w.Num(ep.tilt_rad / kDeg);
      w.Num(ep.antenna.r_e_m.x()).Num(ep.antenna.r_e_m.y()).Num(ep.antenna.r_e_m.z()).EndRow();
    }
    DGSIM_TRY(w.Close());
  }
  {
    const Geodetic bg = EarthFrames::GeodeticFromEcef(c.base_r_e_m);
    std::ostringstream t;
    t << "# dgsim GNSS truth (docs/dgsim.md §11)\n";
    t << "receiver = \"" << g.receiver << "\"\n";
    t << "rate_hz = " << FormatDouble(g.rate_hz) << "\n";
    t << "gps_minus_utc_s = " << res.nav.header.leap_seconds << "\n";
    t << "# ephemerides moved by whole_weeks * 604800 s + extra_s (docs/dgsim.md §11)\n";
    t << "nav_shift_whole_weeks = " << res.shift.whole_weeks << "\n";
    t << "nav_shift_extra_s = " << res.shift.extra_s << "\n";
    t << "rover_epochs = " << res.stats.rover_epochs << "\n";
    t << "rover_observations = " << res.stats.rover_observations << "\n";
    t << "outage_epochs = " << res.stats.outage_epochs << "  # fewer than 4 satellites\n";
    t << "slips = " << res.stats.slips << "  # loss of lock after a first lock\n";
    t << "subframes = " << res.stats.subframes << "\n";
    t << "\n[base]\n# antenna phase centre of the base station (base/base.obs)\n";
    t << "r_e_m = " << Vec3Toml(c.base_r_e_m) << "\n";
    t << "p_m = " << Vec3Toml(base_m) << "\n";
    t << "lat_deg = " << FormatDouble(bg.lat_rad / kDeg) << "\n";
    t << "lon_deg = " << FormatDouble(bg.lon_rad / kDeg) << "\n";
    t << "h_m = " << FormatDouble(bg.h_m) << "\n";
    t << "rate_hz = " << FormatDouble(g.base_rate_hz) << "\n";
    t << "epochs = " << res.stats.base_epochs << "\n";
    DGSIM_TRY(WriteTextFile(tdir + "gnss.toml", t.str()));
  }

  for (size_t i = 0; i < res.pps_edges.size(); ++i) {
    sum.pps_t.push_back(static_cast<double>(res.pps_edges[i] - start) * 1e-9);
    sum.pps_second.push_back(res.pps_seconds[i].ns / dgkit::kNsPerSecond);
  }
  return sum;
}

}  // namespace dgsim
