// Ground GNSS throughput (docs/performance.md, "Ground GNSS (issue 5)"): RINEX reading and
// writing, u-blox decoding and single point positioning, in MB/s and epochs/s.
//
// Inputs: the real GEONET rover file (2.10, 120 epochs at 30 s) and its navigation file, the
// u-blox 6 capture ubx_20080526.ubx, and a one-hour 10 Hz L1 rover (36,000 epochs) synthesized
// at start-up from the real GEONET broadcast ephemerides: a receiver flying 1 km circles at 300 m
// near station 0759, pseudoranges from the measurement models plus 0.3 m noise, phase, Doppler,
// C/N0. It is written to BUILD/gnss_bench_files/hour10hz.obs so that `dgkit gnss` and rnx2rtkp
// can be timed on exactly the same file.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>

#include "dgkit/common/ubx.hpp"
#include "dgkit/gnss/constants.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/spp.hpp"
#include "dgkit/gnss/ubx_input.hpp"
#include "test_paths.hpp"

namespace {

using namespace dgkit;
using namespace dgkit::gnss;

const std::string kGeonetObs = DGKIT_DATA_DIR + "/gnss/geonet-rtk/07590920.05o";
const std::string kGeonetNav = DGKIT_DATA_DIR + "/gnss/geonet-rtk/30400920.05n";
const std::string kUbx = DGKIT_DATA_DIR + "/gnss/rtklib-ubx/ubx_20080526.ubx";

std::string ReadAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

struct HourData {
  bool ok = false;
  std::string obs_text;
  ObsData obs;
  NavStore nav;
  std::string obs_path;
};

const HourData& Hour() {
  static const HourData h = [] {
    HourData d;
    auto nav = ReadRinexNav(kGeonetNav);
    if (!nav.ok()) return d;
    d.nav = std::move(*nav);
    const Geodetic centre{35.1609 * 3.14159265358979 / 180, 139.6138 * 3.14159265358979 / 180, 300};
    const Eigen::Vector3d c_e = GeodeticToEcef(centre);
    const Eigen::Matrix3d R = [&] {
      const double sl = std::sin(centre.lat_rad), cl = std::cos(centre.lat_rad);
      const double so = std::sin(centre.lon_rad), co = std::cos(centre.lon_rad);
      Eigen::Matrix3d m;  // columns east, north, up
      m << -so, -sl * co, cl * co, co, -sl * so, cl * so, 0, cl, sl;
      return m;
    }();
    std::mt19937_64 rng(42);
    std::normal_distribution<double> code(0, 0.3), phase(0, 0.003);
    MeasurementModelOptions mo;
    mo.tropo_mapping = TropoMapping::kCosZenith;
    const GpsTime t0 = *FromGpsCalendar({2005, 4, 2, 0, 0, 0, 0});
    d.obs.header.marker_name = "HOUR10HZ";
    d.obs.header.receiver_type = "synthetic";
    d.obs.header.interval_s = 0.1;
    d.obs.header.approx_r_e_m = c_e;
    std::map<int, double> ambiguity;
    for (int k = 0; k < 36000; ++k) {
      const double ts = 0.1 * k;
      const double w = 30.0 / 1000.0;  // 30 m/s on a 1 km radius
      const Eigen::Vector3d p_enu(1000 * std::cos(w * ts), 1000 * std::sin(w * ts), 0);
      const Eigen::Vector3d v_enu(-30 * std::sin(w * ts), 30 * std::cos(w * ts), 0);
      const Eigen::Vector3d r = c_e + R * p_enu, v = R * v_enu;
      const double clk_m = kSpeedOfLight_mps * (1e-4 + 2e-8 * ts),
                   drift_mps = kSpeedOfLight_mps * 2e-8;
      ObsEpoch e;
      e.t = t0 + static_cast<int64_t>(k) * 100'000'000;
      for (int prn = 1; prn <= 32; ++prn) {
        const SatId sat{System::kGps, static_cast<uint8_t>(prn)};
        double pr = 2.2e7;
        std::optional<SatAtTransmit> tx;
        SatModel m;
        for (int it = 0; it < 3; ++it) {
          tx = SatelliteAtTransmit(d.nav, sat, e.t, pr);
          if (!tx) break;
          m = ComputeSatModel(*tx, e.t, r, d.nav, 0, mo);
          pr = m.predicted_m() + clk_m;
        }
        if (!tx || tx->state.health != 0 || m.azel.el_rad < 10 * 3.14159265358979 / 180) continue;
        SatObs so;
        so.sat = sat;
        SignalObs* s = so.FindOrAdd('1', 'C');
        const double rate = GeometricRangeRate(tx->state, r, v, m.los_e);
        s->pr_m = std::round((pr + code(rng)) * 1000) / 1000;
        if (!ambiguity.count(prn)) ambiguity[prn] = std::round(std::fmod(pr, 1e5));
        s->cp_cycles =
            std::round(((pr - 2 * m.iono_m) / kWavelengthL1_m + ambiguity[prn] + phase(rng)) *
                       1000) /
            1000;
        s->doppler_hz = std::round(-(rate + drift_mps - kSpeedOfLight_mps * tx->state.ddt_s_per_s) /
                                   kWavelengthL1_m * 1000) /
                        1000;
        s->cn0_dbhz = std::round(35 + 15 * std::sin(m.azel.el_rad));
        s->have = kHavePr | kHaveCp | kHaveDoppler | kHaveCn0;
        e.sats.push_back(so);
      }
      d.obs.epochs.push_back(std::move(e));
    }
    RinexWriteOptions wo;
    wo.date_utc = CalendarTime{2026, 1, 1, 0, 0, 0, 0};
    d.obs_text = FormatRinexObs(d.obs, wo);
    const std::string dir = DGKIT_BINARY_DIR + "/gnss_bench_files";
    std::filesystem::create_directories(dir);
    d.obs_path = dir + "/hour10hz.obs";
    std::ofstream(d.obs_path, std::ios::binary) << d.obs_text;
    std::fprintf(stderr, "synthetic one-hour 10 Hz rover: %s (%zu epochs, %.1f MB), nav %s\n",
                 d.obs_path.c_str(), d.obs.epochs.size(), d.obs_text.size() / 1e6,
                 kGeonetNav.c_str());
    d.ok = true;
    return d;
  }();
  return h;
}

void BM_ParseRinexObsGeonet(benchmark::State& state) {
  const std::string text = ReadAll(kGeonetObs);
  if (text.empty()) return state.SkipWithError("GEONET rover file missing");
  size_t epochs = 0;
  for (auto _ : state) {
    auto d = ParseRinexObs(text, "geonet");
    epochs += d->epochs.size();
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
  state.counters["epochs/s"] =
      benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseRinexObsGeonet);

void BM_ParseRinexObsHour10Hz(benchmark::State& state) {
  const HourData& h = Hour();
  if (!h.ok) return state.SkipWithError("GEONET navigation file missing");
  size_t epochs = 0;
  for (auto _ : state) {
    auto d = ParseRinexObs(h.obs_text, "hour");
    epochs += d->epochs.size();
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * h.obs_text.size()));
  state.counters["epochs/s"] =
      benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_ParseRinexObsHour10Hz)->Unit(benchmark::kMillisecond);

void BM_FormatRinexObsHour10Hz(benchmark::State& state) {
  const HourData& h = Hour();
  if (!h.ok) return state.SkipWithError("GEONET navigation file missing");
  size_t bytes = 0;
  RinexWriteOptions wo;
  wo.date_utc = CalendarTime{2026, 1, 1, 0, 0, 0, 0};
  for (auto _ : state) {
    std::string s = FormatRinexObs(h.obs, wo);
    bytes += s.size();
    benchmark::DoNotOptimize(s);
  }
  state.SetBytesProcessed(static_cast<int64_t>(bytes));
}
BENCHMARK(BM_FormatRinexObsHour10Hz)->Unit(benchmark::kMillisecond);

void BM_ParseRinexNav(benchmark::State& state) {
  const std::string text = ReadAll(kGeonetNav);
  if (text.empty()) return state.SkipWithError("GEONET navigation file missing");
  for (auto _ : state) {
    auto n = ParseRinexNav(text, "nav");
    benchmark::DoNotOptimize(n);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * text.size()));
}
BENCHMARK(BM_ParseRinexNav);

void BM_UbxToEpochsAndEphemerides(benchmark::State& state) {
  const std::string file = ReadAll(kUbx);
  if (file.empty()) return state.SkipWithError("ubx_20080526.ubx missing");
  const std::vector<uint8_t> bytes(file.begin(), file.end());
  for (auto _ : state) {
    UbxGnssDecoder dec;
    ubx::Framer f;
    f.Push(bytes, [&](const ubx::Frame& fr) { dec.AddFrame(fr.cls, fr.id, fr.payload); });
    GnssStreamData d = dec.Finish();
    benchmark::DoNotOptimize(d);
  }
  state.SetBytesProcessed(static_cast<int64_t>(state.iterations() * bytes.size()));
}
BENCHMARK(BM_UbxToEpochsAndEphemerides);

void Spp(benchmark::State& state, const ObsData& obs, const NavStore& nav) {
  SppOptions o;
  o.tropo_mapping = TropoMapping::kCosZenith;
  size_t epochs = 0, sols = 0;
  for (auto _ : state) {
    SppRunStats st;
    auto s = SolveSinglePointAll(obs, nav, o, &st);
    epochs += obs.epochs.size();
    sols += s.size();
    benchmark::DoNotOptimize(s);
  }
  state.counters["epochs/s"] =
      benchmark::Counter(static_cast<double>(epochs), benchmark::Counter::kIsRate);
  state.counters["solved"] = static_cast<double>(sols) / static_cast<double>(epochs);
}

void BM_SppGeonet(benchmark::State& state) {
  auto obs = ReadRinexObs(kGeonetObs);
  auto nav = ReadRinexNav(DGKIT_DATA_DIR + "/gnss/geonet-rtk/07590920.05n");
  if (!obs.ok() || !nav.ok()) return state.SkipWithError("GEONET files missing");
  Spp(state, *obs, *nav);
}
BENCHMARK(BM_SppGeonet)->Unit(benchmark::kMillisecond);

void BM_SppHour10Hz(benchmark::State& state) {
  const HourData& h = Hour();
  if (!h.ok) return state.SkipWithError("GEONET navigation file missing");
  Spp(state, h.obs, h.nav);
}
BENCHMARK(BM_SppHour10Hz)->Unit(benchmark::kMillisecond);

}  // namespace

BENCHMARK_MAIN();
