// `dgkit rinex LOG_DIR|FILE.ubx -o DIR [--marker NAME] [--source N] [--json FILE]`: RINEX 3.04
// observation and GPS navigation files from a dgkit log or a plain u-blox capture
// (docs/gnss.md, docs/cli.md). Damaged input is skipped, counted and reported on stderr; the
// exit code is 1 only when the input cannot be read or holds no GNSS data, 2 on usage errors.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "cli/commands.hpp"
#include "cli/json_out.hpp"
#include "dgkit/gnss/rinex.hpp"
#include "dgkit/gnss/spp.hpp"
#include "dgkit/gnss/ubx_input.hpp"

namespace dgkit::cli {

namespace {

struct RinexArgs {
  std::string input;
  std::string out_dir;
  std::string marker;
  std::string json_path;
  int source = -1;
};

std::string StemOf(const std::string& path) {
  std::filesystem::path p(path);
  if (p.filename().empty()) p = p.parent_path();  // "dir/"
  std::string stem = p.stem().string();
  return stem.empty() ? std::string("dgkit") : stem;
}

int RunRinex(const RinexArgs& args) {
  gnss::UbxDecodeOptions opt;
  opt.log_source = args.source;
  std::string kind;
  auto data = gnss::ReadObservationInput(args.input, opt, &kind);
  if (!data.ok()) {
    std::fprintf(stderr, "dgkit rinex: %s\n", data.message().c_str());
    return kExitBadInput;
  }
  if (kind == "rinex") {
    std::fprintf(stderr, "dgkit rinex: %s: already a RINEX file (give a log or a UBX capture)\n",
                 args.input.c_str());
    return kExitBadInput;
  }
  for (const std::string& p : data->problems) std::fprintf(stderr, "dgkit rinex: %s\n", p.c_str());
  if (data->obs.epochs.empty() && data->nav.size() == 0) {
    std::fprintf(stderr, "dgkit rinex: %s: no GNSS observations or ephemerides found\n",
                 args.input.c_str());
    return kExitBadInput;
  }
  std::error_code ec;
  std::filesystem::create_directories(args.out_dir, ec);
  if (ec) {
    std::fprintf(stderr, "dgkit rinex: %s: %s\n", args.out_dir.c_str(), ec.message().c_str());
    return kExitBadInput;
  }
  const std::string stem = StemOf(args.input);
  gnss::ObsData& obs = data->obs;
  obs.header.marker_name = args.marker.empty() ? stem : args.marker;
  // Approximate position: the median single-point solution, when the data allow one.
  gnss::SppOptions spp_opt;
  if (auto approx = gnss::ApproximatePosition(obs, data->nav, spp_opt)) {
    obs.header.approx_r_e_m = *approx;
  }
  gnss::RinexWriteOptions w;
  w.program = std::string("dgkit ") + DGKIT_VERSION;
  w.comments.push_back("source: " + std::filesystem::path(args.input).filename().string());
  const std::string obs_path = (std::filesystem::path(args.out_dir) / (stem + ".obs")).string();
  const std::string nav_path = (std::filesystem::path(args.out_dir) / (stem + ".nav")).string();
  if (Status st = gnss::WriteRinexObs(obs_path, obs, w); !st.ok()) {
    std::fprintf(stderr, "dgkit rinex: %s\n", st.message().c_str());
    return kExitBadInput;
  }
  if (Status st = gnss::WriteRinexNav(nav_path, data->nav, w); !st.ok()) {
    std::fprintf(stderr, "dgkit rinex: %s\n", st.message().c_str());
    return kExitBadInput;
  }
  if (!JsonToStdout(args.json_path))
    std::printf("%s: %zu epochs\n%s: %zu GPS ephemerides%s\n", obs_path.c_str(), obs.epochs.size(),
                nav_path.c_str(), data->nav.size(),
                data->nav.iono.valid ? ", Klobuchar coefficients" : "");
  const gnss::UbxDecodeStats& s = data->stats;
  std::fprintf(stderr, "dgkit rinex: %s (%s):\n%s", args.input.c_str(), kind.c_str(),
               gnss::FormatUbxDecodeStats(s).c_str());
  if (!WriteJsonOutput(
          "rinex", args.json_path,
          gnss::RinexConversionSummaryJson(args.input, kind, obs_path, nav_path, *data)))
    return kExitBadInput;
  return kExitOk;
}

}  // namespace

void AddRinexCommand(CLI::App& app, int* exit_code) {
  auto args = std::make_shared<RinexArgs>();
  CLI::App* cmd = app.add_subcommand(
      "rinex", "RINEX 3.04 observation and navigation files from a dgkit log or a UBX capture");
  cmd->add_option("INPUT", args->input, "a log directory, a .dglog segment or a UBX capture")
      ->required();
  cmd->add_option("-o,--output", args->out_dir, "output directory (created if missing)")
      ->required();
  cmd->add_option("--marker", args->marker, "MARKER NAME (default: the input's name)");
  cmd->add_option("--source", args->source,
                  "log input: the gnss_raw source id to convert (default: the first one met)");
  AddJsonOption(cmd, &args->json_path);
  cmd->callback([args, exit_code]() { *exit_code = RunRinex(*args); });
}

}  // namespace dgkit::cli
