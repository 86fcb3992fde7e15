// Issue 11 must-show 4 (clock model) and the IMU input, on the real chain: dgsim (smoke-based
// scenarios) → dglogd --replay → `dgkit events` / ReadImuFromLog → compared with dgsim's truth
// (truth/edges.csv, truth/exposures.csv, truth/imu.toml, devices/imu_*.csv). The figures are
// printed (and recorded as test properties) for docs/accuracy.md.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "cli_runner.hpp"
#include "dgkit/common/adis16488.hpp"
#include "dgkit/common/log_reader.hpp"
#include "dgkit/common/log_writer.hpp"
#include "dgkit/io/clock_model.hpp"
#include "dgkit/io/imu_log.hpp"
#include "test_paths.hpp"

namespace dgkit::io {
namespace {

namespace fs = std::filesystem;
using testing::RunCommand;

std::string Bin(const std::string& rel) {
  return DGKIT_BINARY_DIR + "/" + rel;
}

std::string Tmp(const std::string& name) {
  const fs::path p =
      fs::temp_directory_path() / ("dgkit_clock_" + std::to_string(getpid()) + "_" + name);
  fs::remove_all(p);
  fs::create_directories(p);
  return p.string();
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  for (std::string f; std::getline(ss, f, ',');) out.push_back(f);
  return out;
}

struct Table {
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
  size_t Col(const std::string& n) const {
    for (size_t i = 0; i < header.size(); ++i)
      if (header[i] == n) return i;
    ADD_FAILURE() << "no column " << n;
    return 0;
  }
};

Table ReadCsv(const std::string& path) {
  Table t;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  std::string line;
  if (std::getline(f, line)) t.header = Split(line);
  while (std::getline(f, line))
    if (!line.empty()) t.rows.push_back(Split(line));
  return t;
}

// GPS seconds "S.FFFFFFFFF" as integer ns (exact; the truth CSVs are shortest doubles: parsed
// through long double, ~0.1 us of their own rounding).
int64_t ParseGpsNs(const std::string& s) {
  const auto dot = s.find('.');
  if (dot != std::string::npos && s.size() - dot - 1 == 9) {
    return std::stoll(s.substr(0, dot)) * kNsPerSecond + std::stoll(s.substr(dot + 1));
  }
  return std::llround(std::stold(s) * 1e9L);
}

// A simulated flight and its replayed log (removed with the test).
struct Flight {
  std::string dir, sim, log;
  Flight() = default;
  Flight(const Flight&) = delete;
  Flight(Flight&& o) noexcept
      : dir(std::move(o.dir)), sim(std::move(o.sim)), log(std::move(o.log)) {
    o.dir.clear();
  }
  ~Flight() {
    if (!dir.empty()) fs::remove_all(dir);
  }
};

Flight MakeFlight(const std::string& name, const std::string& scenario_body) {
  Flight f;
  const std::string dir = Tmp(name);
  f.dir = dir;
  const std::string scen = dir + "/scenario.toml";
  std::ofstream(scen) << scenario_body;
  f.sim = dir + "/sim";
  f.log = dir + "/log";
  auto r = RunCommand(Bin("tools/dgsim"), {"--scenario", scen, "--seed", "11", "--out", f.sim});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  auto p = RunCommand(Bin("firmware/dglogd"), {"--replay", f.sim, "--out", f.log});
  EXPECT_EQ(p.exit_code, 0) << p.err;
  return f;
}

struct EdgeErrors {
  double rms_us = 0, max_us = 0, mean_us = 0;
  size_t n = 0;
  double sd_mean_us = 0;  // mean of the reported sd_s
};

// `dgkit events` on the log; trigger and hot-shoe rows against truth/edges.csv.
EdgeErrors RunEvents(const Flight& f, const std::vector<std::string>& extra, nlohmann::json* json,
                     std::string* err = nullptr) {
  const std::string csv = f.log + "/../events.csv", js = f.log + "/../events.json";
  std::vector<std::string> args = {"events", f.log, "-o", csv, "--json", js};
  args.insert(args.end(), extra.begin(), extra.end());
  auto r = RunCommand(Bin("ground/dgkit"), args);
  EXPECT_EQ(r.exit_code, 0) << r.err;
  if (err) *err = r.err;
  std::ifstream jf(js);
  if (json) *json = nlohmann::json::parse(jf, nullptr, false);
  const Table truth = ReadCsv(f.sim + "/truth/edges.csv");
  std::map<std::pair<std::string, int64_t>, int64_t> t_true;
  for (const auto& row : truth.rows) {
    t_true[{row[truth.Col("line")], std::stoll(row[truth.Col("seq")])}] =
        ParseGpsNs(row[truth.Col("t_event_gps_s")]);
  }
  const Table ev = ReadCsv(csv);
  EXPECT_EQ(ev.header,
            (std::vector<std::string>{"source", "name", "seq", "mono_ns", "t_gps_s", "sd_s"}));
  EdgeErrors e;
  double s2 = 0, s1 = 0, sd = 0;
  for (const auto& row : ev.rows) {
    const std::string& name = row[1];
    if (name != "trigger" && name != "hotshoe") continue;
    auto it = t_true.find({name, std::stoll(row[2])});
    EXPECT_NE(it, t_true.end()) << name << " " << row[2];
    if (it == t_true.end()) continue;
    const double d_us = static_cast<double>(ParseGpsNs(row[4]) - it->second) * 1e-3;
    EXPECT_TRUE(std::isfinite(std::stod(row[5])));
    s2 += d_us * d_us;
    s1 += d_us;
    sd += std::stod(row[5]) * 1e6;
    e.max_us = std::max(e.max_us, std::abs(d_us));
    ++e.n;
  }
  if (e.n) {
    e.rms_us = std::sqrt(s2 / static_cast<double>(e.n));
    e.mean_us = s1 / static_cast<double>(e.n);
    e.sd_mean_us = sd / static_cast<double>(e.n);
  }
  return e;
}

void Print(const std::string& what, const EdgeErrors& e) {
  std::printf(
      "[clock] %s: %zu trigger+hotshoe edges, RMS %.3f us, mean %.3f us, max %.3f us, "
      "mean sd_s %.3f us\n",
      what.c_str(), e.n, e.rms_us, e.mean_us, e.max_us, e.sd_mean_us);
  ::testing::Test::RecordProperty(what + "_rms_us", std::to_string(e.rms_us));
}

const char* kSmokeBase = "preset = \"smoke\"\n[camera]\ntrigger_interval_s = 0.5\n";

TEST(ClockChain, TriggerAndHotShoeWithinBarUnderDefaultJitter) {
  const Flight f = MakeFlight("default", kSmokeBase);
  nlohmann::json js;
  const EdgeErrors e = RunEvents(f, {}, &js);
  Print("default_gpio_jitter_2us", e);
  ASSERT_GT(e.n, 100u);
  EXPECT_LE(e.rms_us, 2.3);
  // The summary says what the fit used.
  ASSERT_TRUE(js.is_object());
  EXPECT_EQ(js["clock"]["source"], "pps");
  EXPECT_GT(js["clock"]["pairs_used"].get<int>(), 100);
  EXPECT_EQ(js["clock"]["gaps"].size(), 0u);
  EXPECT_GT(js["clock"]["live_clock_sync"]["compared"].get<int>(), 100);
  EXPECT_EQ(js["clock"]["live_clock_sync"]["label_mismatch"].get<int>(), 0);
  std::printf(
      "[clock] default: residual RMS %.1f ns, live clock_sync vs model RMS %.1f ns max %.1f ns\n",
      js["clock"]["residual_rms_ns"].get<double>(),
      js["clock"]["live_clock_sync"]["rms_ns"].get<double>(),
      js["clock"]["live_clock_sync"]["max_ns"].get<double>());
}

TEST(ClockChain, TriggerAndHotShoeWithinOneMicrosecondWithoutGpioJitter) {
  const Flight f =
      MakeFlight("nojitter", std::string(kSmokeBase) + "[clock]\ngpio_jitter_us = 0.0\n");
  const EdgeErrors e = RunEvents(f, {}, nullptr);
  Print("gpio_jitter_0", e);
  ASSERT_GT(e.n, 100u);
  EXPECT_LE(e.rms_us, 1.0);
}

TEST(ClockChain, PpsLineExtraLatencyGivenOrSeenFromTimTm2) {
  const Flight f =
      MakeFlight("pps15", std::string(kSmokeBase) + "[clock]\npps_extra_latency_us = 15.0\n");
  // Not given: 15 us off, and the TIM-TM2 check says so.
  std::string err;
  const EdgeErrors none = RunEvents(f, {}, nullptr, &err);
  Print("pps_extra_15us_not_given", none);
  EXPECT_GT(none.rms_us, 10.0);
  EXPECT_NE(err.find("TIM-TM2"), std::string::npos) << err;
  // Given by the user.
  const EdgeErrors given = RunEvents(f, {"--pps-latency-us", "15"}, nullptr);
  Print("pps_extra_15us_given", given);
  EXPECT_LE(given.rms_us, 2.3);
  // Seen by the model: estimated from the receiver's TIM-TM2 times of the hot-shoe edges.
  nlohmann::json js;
  const EdgeErrors tm2 = RunEvents(f, {"--pps-latency-us", "tm2"}, &js);
  Print("pps_extra_15us_from_tm2", tm2);
  EXPECT_LE(tm2.rms_us, 2.3);
  EXPECT_EQ(js["clock"]["pps_latency_source"], "tim-tm2");
  EXPECT_NEAR(js["clock"]["pps_extra_latency_ns"].get<double>(), 15000.0, 1500.0);
}

TEST(ClockChain, PpsLineExtraLatencyWithoutGpioJitterWithinOneMicrosecond) {
  const Flight f = MakeFlight(
      "pps15nojitter",
      std::string(kSmokeBase) + "[clock]\npps_extra_latency_us = 15.0\ngpio_jitter_us = 0.0\n");
  const EdgeErrors given = RunEvents(f, {"--pps-latency-us", "15"}, nullptr);
  Print("pps_extra_15us_given_jitter_0", given);
  EXPECT_LE(given.rms_us, 1.0);
  const EdgeErrors tm2 = RunEvents(f, {"--pps-latency-us", "tm2"}, nullptr);
  Print("pps_extra_15us_from_tm2_jitter_0", tm2);
  EXPECT_LE(tm2.rms_us, 1.0);
}

TEST(ClockChain, WithoutPpsFallsBackToReceiveTimesWithAWarning) {
  const Flight f = MakeFlight("nopps", kSmokeBase);
  std::string err;
  nlohmann::json js;
  const EdgeErrors e = RunEvents(f, {"--no-pps"}, &js, &err);
  Print("no_pps_fallback", e);
  EXPECT_NE(err.find("no usable PPS"), std::string::npos) << err;
  EXPECT_EQ(js["clock"]["source"], "gnss_receive_times");
  // What that costs (docs/accuracy.md): tens of ms, and the sd_s says so.
  EXPECT_GT(e.rms_us, 1000.0);
  EXPECT_LT(e.rms_us, 200000.0);
  EXPECT_GT(e.sd_mean_us, 10000.0);
}

// truth/imu.toml: the first sample time and the true period.
struct ImuTruth {
  int64_t first_ns = 0;
  double period_s = 0;
};
ImuTruth ReadImuToml(const std::string& path) {
  ImuTruth t;
  std::ifstream f(path);
  EXPECT_TRUE(f.good()) << path;
  for (std::string line; std::getline(f, line);) {
    auto eq = line.find('=');
    if (eq == std::string::npos) continue;
    std::string key = line.substr(0, eq);
    key.erase(key.find_last_not_of(" ") + 1);
    std::string val = line.substr(eq + 1);
    val.erase(0, val.find_first_not_of(" "));
    if (key == "first_sample_t_gps_s") t.first_ns = ParseGpsNs(val);
    if (key == "true_period_s") t.period_s = std::stod(val);
  }
  EXPECT_GT(t.period_s, 0) << path;
  return t;
}

void CheckImu(const Flight& f, const std::string& device_csv, const ImuReadOptions& opt,
              double bar_us, const std::string& what) {
  auto clock = ClockModel::FromLog({f.log});
  ASSERT_TRUE(clock.ok()) << clock.message();
  ImuReadReport rep;
  auto s = ReadImuFromLog({f.log}, *clock, opt, &rep);
  ASSERT_TRUE(s.ok()) << s.message();
  const ImuTruth truth = ReadImuToml(f.sim + "/truth/imu.toml");
  const Table dev = ReadCsv(f.sim + "/devices/" + device_csv);
  ASSERT_EQ(s->samples.size(), dev.rows.size());
  EXPECT_TRUE(s->gaps.empty());
  double s2 = 0, mx = 0, inc = 0;
  for (size_t k = 0; k < s->samples.size(); ++k) {
    const ImuSample& x = s->samples[k];
    const double t_true_ns =
        static_cast<double>(truth.first_ns) + static_cast<double>(k) * truth.period_s * 1e9;
    const double d = (static_cast<double>(x.t.ns) - t_true_ns) * 1e-3;
    ASSERT_TRUE(std::isfinite(d));
    s2 += d * d;
    mx = std::max(mx, std::abs(d));
    const auto& row = dev.rows[k];
    for (int a = 0; a < 3; ++a) {
      const double dth = std::stod(row[dev.Col(std::string("dtheta_") + "xyz"[a] + "_rad")]);
      const double dv = std::stod(row[dev.Col(std::string("dv_") + "xyz"[a] + "_mps")]);
      inc = std::max(
          {inc, std::abs(x.dtheta_b_rad[a] - dth) / 1e-9, std::abs(x.dv_b_mps[a] - dv) / 1e-7});
    }
  }
  const double rms = std::sqrt(s2 / static_cast<double>(s->samples.size()));
  std::printf(
      "[imu] %s: %zu samples at %.3f Hz, time vs truth RMS %.3f us max %.3f us, raw "
      "timing residual RMS %.2f us, max increment difference %.3g LSB-units\n",
      what.c_str(), s->samples.size(), s->nominal_rate_hz, rms, mx,
      rep.timing_residual_rms_ns * 1e-3, inc);
  EXPECT_LE(mx, bar_us);
  // The σ the reader states covers the error (conservatively: it includes one edge's noise).
  std::printf("[imu] %s: stated time sd median %.3f us, max %.3f us\n", what.c_str(),
              rep.time_sd_s_median * 1e6, rep.time_sd_s_max * 1e6);
  EXPECT_TRUE(std::isfinite(rep.time_sd_s_max));
  EXPECT_LE(rms, rep.time_sd_s_median * 1e6);
  // Increments equal to the device CSV after scaling (differences in units of 1e-9 rad and
  // 1e-7 m/s: the decoding's rounding only).
  EXPECT_LT(inc, 1e-3);
  for (size_t k = 1; k < s->samples.size(); ++k) {
    ASSERT_GT(s->samples[k].t, s->samples[k - 1].t);
    ASSERT_NEAR(s->samples[k].dt_s, truth.period_s, 1e-7);
  }
}

TEST(ImuFromLog, AdisSamplesAtTheirTrueTimesWithTheDeviceIncrements) {
  const Flight f = MakeFlight("adis", kSmokeBase);
  CheckImu(f, "imu_adis16488.csv", {}, 3.0, "ADIS16488 205 Hz");
}

TEST(ImuFromLog, SerialMmqgSamplesAtTheirTrueTimesWithTheDeviceIncrements) {
  const Flight f = MakeFlight("mmqg",
                              "preset = \"smoke\"\n[imu]\nmodel = \"MMQ-G\"\n"
                              "bias_corr_min_s = 0.003\ngyro_quant_rad = 1e-8\n"
                              "accel_quant_mps = 1e-6\n");
  // The arrival latency as the scenario defines it: output delay 100 us + 34 bytes at 460800
  // baud (737.8 us) + read latency 200 us, less the GPIO latency (8 us) the clock model's time
  // scale carries.
  ImuReadOptions opt;
  opt.serial_latency_us = 100 + 340.0 / 460800 * 1e6 + 200 - 8;
  CheckImu(f, "imu_mmqg.csv", opt, 10.0, "MMQ-G 200 Hz");
}

// A copy of a log with records dropped or changed: edit(record, &capture, &payload) → keep.
template <typename Edit>
void RewriteLog(const std::string& src, const std::string& dst, Edit edit) {
  auto r = log::LogReader::Open({src});
  ASSERT_TRUE(r.ok()) << r.message();
  log::WriterOptions wo;
  wo.directory = dst;
  wo.metadata_json = r->header().metadata_json;
  wo.start_mono = r->header().start_mono;
  wo.sync = false;
  auto w = log::LogWriter::Open(wo);
  ASSERT_TRUE(w.ok()) << w.message();
  log::Record rec;
  while (r->Next(&rec)) {
    MonoTime capture = rec.capture;
    std::vector<uint8_t> payload(rec.payload.begin(), rec.payload.end());
    if (!edit(rec, &capture, &payload)) continue;
    ASSERT_TRUE(w->Append(rec.type, rec.flags, rec.source, capture, payload).ok());
  }
  ASSERT_TRUE(w->Close().ok());
}

TEST(BadInput, PpsGapsOutliersImuGapsAndTimeGoingBackwardsAreReportedNeverNaN) {
  const Flight f = MakeFlight("bad", kSmokeBase);
  const std::string bad = f.dir + "/badlog";
  std::map<uint16_t, int> seen;
  uint16_t pps_source = 0, imu_source = 0;
  {
    auto r = log::LogReader::Open({f.log});
    ASSERT_TRUE(r.ok());
    auto meta = log::ParseMetadata(r->header().metadata_json);
    ASSERT_TRUE(meta.ok());
    for (const auto& s : (*meta)["sources"]) {
      if (s.value("role", std::string()) == "pps") pps_source = s["source"];
      if (s.value("type", std::string()) == "imu_raw") imu_source = s["source"];
    }
  }
  ASSERT_NE(pps_source, 0);
  ASSERT_NE(imu_source, 0);
  RewriteLog(f.log, bad,
             [&](const log::Record& rec, MonoTime* capture, std::vector<uint8_t>* payload) {
               if (rec.type == log::RecordType::kGpioEvent && rec.source == pps_source) {
                 const int k = ++seen[pps_source];
                 if (k >= 50 && k < 70) return false;  // 20 pulses missing
                 if (k == 90) {                        // one edge 5 ms late (a missed interrupt)
                   auto e = log::GpioEvent::Decode(*payload);
                   e->kernel_time.ns += 5'000'000;
                   *payload = e->Encode();
                 }
               }
               if (rec.type == log::RecordType::kImuRaw && rec.source == imu_source) {
                 const int k = ++seen[imu_source];
                 if (k >= 1000 && k < 1010) return false;   // 10 samples lost
                 if (k == 2000) capture->ns -= 20'000'000;  // captured 20 ms too early: backwards
               }
               return true;
             });
  // The clock: the gap and the outlier reported; the triggers still within the bar.
  Flight g;
  g.sim = f.sim;
  g.log = bad;
  nlohmann::json js;
  std::string err;
  const EdgeErrors e = RunEvents(g, {}, &js, &err);
  Print("pps_gap_20s_and_outlier", e);
  EXPECT_LE(e.rms_us, 2.3);
  ASSERT_EQ(js["clock"]["gaps"].size(), 1u);
  EXPECT_EQ(js["clock"]["gaps"][0]["missing_pulses"], 20);
  EXPECT_GE(js["clock"]["pairs_rejected"]["gross"].get<int>(), 1);
  EXPECT_NE(err.find("PPS gap"), std::string::npos) << err;
  // The IMU: the gap found by the counter, the backwards capture reported, no NaN.
  auto clock = ClockModel::FromLog({bad});
  ASSERT_TRUE(clock.ok()) << clock.message();
  ImuReadReport rep;
  auto s = ReadImuFromLog({bad}, *clock, {}, &rep);
  ASSERT_TRUE(s.ok()) << s.message();
  ASSERT_EQ(s->gaps.size(), 1u);
  EXPECT_EQ(s->gaps[0].missing, 10u);
  EXPECT_NEAR((s->gaps[0].t_end - s->gaps[0].t_begin) * 1e-9, 11 / 205.0, 1e-5);
  EXPECT_EQ(rep.time_backwards, 1u);
  EXPECT_GE(rep.flagged, 2u);
  EXPECT_FALSE(rep.warnings.empty());
  const ImuTruth truth = ReadImuToml(f.sim + "/truth/imu.toml");
  double mx = 0;
  for (size_t i = 0; i < s->samples.size(); ++i) {
    const ImuSample& x = s->samples[i];
    ASSERT_TRUE(std::isfinite(x.dt_s) && x.dt_s > 0) << i;
    ASSERT_TRUE(x.dtheta_b_rad.allFinite() && x.dv_b_mps.allFinite()) << i;
    if (i > 0) {
      ASSERT_GT(x.t, s->samples[i - 1].t) << i;
    }
    // Every sample still at its true time (index k skips the 10 lost).
    const size_t k = i < 999 ? i : i + 10;
    const double d = static_cast<double>(x.t.ns) - (static_cast<double>(truth.first_ns) +
                                                    static_cast<double>(k) * truth.period_s * 1e9);
    mx = std::max(mx, std::abs(d) * 1e-3);
  }
  std::printf("[imu] with a 10-sample gap and a capture 20 ms backwards: max time error %.3f us\n",
              mx);
  EXPECT_LT(mx, 3.0);
}

TEST(ImuFromLog, RatesTimesDtWhenTheDeltaRegistersAreZeroAndTheRotationApplied) {
  const Flight f = MakeFlight("rates", kSmokeBase);
  const std::string zeroed = f.dir + "/zeroed";
  // The same log with DELTANG/DELTVEL read as zero (a device or read order without them).
  RewriteLog(f.log, zeroed, [&](const log::Record& rec, MonoTime*, std::vector<uint8_t>* payload) {
    if (rec.type == log::RecordType::kImuRaw &&
        payload->size() == 4 + adis16488::kSampleByteCount) {
      for (size_t w = adis16488::word::kDeltaAngleOut; w < adis16488::word::kDeltaVelOut + 6; ++w) {
        (*payload)[4 + 2 * w] = 0;
        (*payload)[4 + 2 * w + 1] = 0;
      }
    }
    return true;
  });
  auto clock = ClockModel::FromLog({zeroed});
  ASSERT_TRUE(clock.ok()) << clock.message();
  ImuReadOptions opt;
  opt.R_sens_b << 1, 0, 0, 0, -1, 0, 0, 0, -1;  // sensor axes x fwd, y left, z up → FRD
  ImuReadReport rep;
  auto s = ReadImuFromLog({zeroed}, *clock, opt, &rep);
  ASSERT_TRUE(s.ok()) << s.message();
  bool warned = false;
  for (const std::string& w : rep.warnings) warned |= w.find("rates x dt") != std::string::npos;
  EXPECT_TRUE(warned);
  const Table dev = ReadCsv(f.sim + "/devices/imu_adis16488.csv");
  ASSERT_EQ(s->samples.size(), dev.rows.size());
  double worst_w = 0, worst_f = 0;
  for (size_t k = 0; k < s->samples.size(); ++k) {
    const ImuSample& x = s->samples[k];
    for (int a = 0; a < 3; ++a) {
      const double sign = a == 0 ? 1 : -1;
      const double w = std::stod(dev.rows[k][dev.Col(std::string("w_") + "xyz"[a] + "_rps")]);
      const double fm = std::stod(dev.rows[k][dev.Col(std::string("f_") + "xyz"[a] + "_mps2")]);
      worst_w = std::max(worst_w, std::abs(x.dtheta_b_rad[a] / x.dt_s - sign * w));
      worst_f = std::max(worst_f, std::abs(x.dv_b_mps[a] / x.dt_s - sign * fm));
    }
  }
  std::printf("[imu] rates x dt: max |dtheta/dt - R w| %.3g rad/s, |dv/dt - R f| %.3g m/s2\n",
              worst_w, worst_f);
  // The rate registers' own LSBs (0.02/65536 deg/s, 0.8/65536 mg): the decoding is exact.
  EXPECT_LT(worst_w, 1e-9);
  EXPECT_LT(worst_f, 1e-9);
}

}  // namespace
}  // namespace dgkit::io

namespace dgkit::io {
namespace {

TEST(EventsCli, BadInputAndUsageExitCodes) {
  const std::string dir = Tmp("cli");
  // No such log: exit 1, one line naming it.
  auto r = RunCommand(Bin("ground/dgkit"), {"events", dir + "/nothing", "-o", dir + "/e.csv"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  ASSERT_EQ(r.err_lines().size(), 1u) << r.err;
  EXPECT_NE(r.err.find(dir + "/nothing"), std::string::npos) << r.err;
  // A log with no PPS and no GNSS: no clock at all, exit 1 naming the log.
  {
    log::WriterOptions wo;
    wo.directory = dir + "/log";
    wo.metadata_json =
        R"({"sources":[{"source":3,"type":"gpio_event","name":"trigger","role":"trigger"}]})";
    wo.sync = false;
    auto w = log::LogWriter::Open(wo);
    ASSERT_TRUE(w.ok()) << w.message();
    log::GpioEvent e;
    e.line = 1;
    e.kernel_time = MonoTime{5'000'000'000};
    e.line_seqno = 1;
    ASSERT_TRUE(w->Append(log::RecordType::kGpioEvent, 0, 3, e.kernel_time, e.Encode()).ok());
    ASSERT_TRUE(w->Close().ok());
  }
  r = RunCommand(Bin("ground/dgkit"), {"events", dir + "/log", "-o", dir + "/e.csv"});
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_NE(r.err.find("no clock"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(dir + "/log"), std::string::npos) << r.err;
  // A latency that is neither a number nor tm2: usage.
  r = RunCommand(Bin("ground/dgkit"),
                 {"events", dir + "/log", "-o", dir + "/e.csv", "--pps-latency-us", "abc"});
  EXPECT_EQ(r.exit_code, 2) << r.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace dgkit::io
