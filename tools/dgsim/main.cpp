// dgsim: the flight simulator (issue 3). Usage and outputs: docs/dgsim.md.
//   dgsim --preset NAME | --scenario FILE [--seed N] --out DIR
// Exit codes: 0 ok, 1 bad scenario or output error, 2 usage.
#include <cstdio>
#include <string>

#include <CLI/CLI.hpp>

#include "scenario.hpp"
#include "simulate.hpp"

int main(int argc, char** argv) {
  CLI::App app{"dgsim: simulated UAV flight, truth and device streams (docs/dgsim.md)"};
  std::string preset, scenario_file, out;
  int64_t seed = -1;
  bool list = false;
  auto* p = app.add_option("--preset", preset, "preset name (--list-presets)");
  auto* f = app.add_option("--scenario", scenario_file, "scenario TOML file");
  p->excludes(f);
  app.add_option("--seed", seed, "noise seed (overrides the scenario's)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", out, "output directory");
  app.add_flag("--list-presets", list, "print the preset names and exit");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e) == 0 ? 0 : 2;
  }
  if (list) {
    for (const auto& n : dgsim::PresetNames()) std::printf("%s\n", n.c_str());
    return 0;
  }
  if ((preset.empty() && scenario_file.empty()) || out.empty()) {
    std::fprintf(stderr,
                 "dgsim: usage: dgsim --preset NAME | --scenario FILE [--seed N] --out DIR\n");
    return 2;
  }
  dgkit::Result<dgsim::Scenario> sc =
      scenario_file.empty() ? dgsim::Preset(preset) : dgsim::LoadScenarioFile(scenario_file);
  if (!sc.ok()) {
    std::fprintf(stderr, "%s\n", sc.message().c_str());
    return scenario_file.empty() ? 2 : 1;
  }
  dgsim::Scenario s = sc.value();
  if (seed >= 0) s.seed = seed;
  if (scenario_file.empty()) {
    dgkit::Status st = dgsim::ValidateScenario(s, "preset " + preset);
    if (!st.ok()) {
      std::fprintf(stderr, "%s\n", st.message().c_str());
      return 1;
    }
  }
  auto r = dgsim::Run(s, out);
  if (!r.ok()) {
    std::fprintf(stderr, "%s\n", r.message().c_str());
    return 1;
  }
  const auto& m = r.value();
  std::fprintf(stderr,
               "dgsim: %s: %.1f s of flight, %d lines (max bank %.1f deg), %lld IMU samples, "
               "%lld images, %lld image measurements, %lld GPIO edges, %lld GNSS epochs "
               "(%lld with < 4 satellites, %lld slips), %lld UBX frames -> %s\n",
               s.name.c_str(), m.duration_s, m.lines, m.max_bank_deg,
               static_cast<long long>(m.imu_samples), static_cast<long long>(m.exposures),
               static_cast<long long>(m.measurements), static_cast<long long>(m.edges),
               static_cast<long long>(m.gnss_epochs), static_cast<long long>(m.gnss_outage_epochs),
               static_cast<long long>(m.gnss_slips), static_cast<long long>(m.gnss_frames),
               out.c_str());
  return 0;
}
