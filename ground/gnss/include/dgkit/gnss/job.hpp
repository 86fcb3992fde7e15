// One GNSS positioning job as `dgkit gnss` runs it (docs/gnss.md, docs/cli.md "dgkit gnss"): the
// rover (and base) observations read, the navigation data merged, the Klobuchar source chosen,
// the base position resolved (given, the RINEX header, or the mean of the base's single point
// solutions), the solutions computed, and the JSON summary of the run. The command line only
// parses options into GnssJobOptions and writes the files; the report module can build the same
// summary from a job.
#pragma once

#include <functional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json_fwd.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/progress.hpp"
#include "dgkit/gnss/rtk.hpp"
#include "dgkit/gnss/solution_io.hpp"
#include "dgkit/gnss/spp.hpp"
#include "dgkit/gnss/ubx_input.hpp"

namespace dgkit::gnss {

enum class GnssJobMode { kSingle, kDgps, kKinematic, kStatic };
enum class BasePositionFrom { kGiven, kRinexHeader, kSinglePointMean };

// The option spellings of the command line, echoed in the summary's "options" object exactly as
// the user gave them (the numbers that feed SppOptions/RtkOptions are taken from those structs).
struct GnssJobEcho {
  std::string mode = "single";
  double elmask_deg = 15.0;
  std::string iono = "brdc", tropo = "saas", tropo_map = "niell", weight = "elevation";
  std::string freq = "l1";
  std::string par = "drop";
};

struct GnssJobOptions {
  GnssJobMode mode = GnssJobMode::kSingle;
  std::string rover;             // RINEX observation file, UBX capture or log directory
  std::vector<std::string> nav;  // RINEX navigation files, merged in order
  std::string base;              // differential modes only
  BasePositionFrom base_position_from = BasePositionFrom::kGiven;
  Eigen::Vector3d base_r_e_m = Eigen::Vector3d::Zero();  // kGiven
  UbxDecodeOptions ubx;
  SppOptions spp;
  RtkOptions rtk;  // differential modes; its spp and elevation mask are set from `spp`
  GnssJobEcho echo;
};

struct GnssJobResult {
  std::vector<PvtSolution> solutions;
  SppRunStats spp_stats;    // single mode; epochs also set in differential modes
  RtkRunStats rtk_stats;    // differential modes
  std::string rover_kind;   // "log", "rinex" or "ubx"
  std::string iono_source;  // where the Klobuchar coefficients came from; empty: nowhere
  Eigen::Vector3d base_r_e_m = Eigen::Vector3d::Zero();  // the base position used
  UbxDecodeStats rover_stats;
  std::vector<std::string> problems;  // the rover input's salvage report
};

bool IsDifferential(GnssJobMode mode);

// Notes for the user as the job goes (input problems, the Klobuchar source, how the base position
// was found), one line each, without the program prefix. May be empty.
using GnssNoteFn = std::function<void(const std::string&)>;

// Errors name the file and the reason (unreadable input, no epochs, no ephemerides, no base
// position in the RINEX header, no single point solution of the base).
Result<GnssJobResult> RunGnssJob(const GnssJobOptions& options, const GnssNoteFn& note = {},
                                 const ProgressFn& progress = {});

// The `--json` summary (docs/cli.md "dgkit gnss"): SolutionSummaryJson plus the inputs, the
// options, the failure counters, and for differential modes the base and the RTK counters.
// `pos_file` is the .pos file written.
nlohmann::json GnssJobSummaryJson(const GnssJobOptions& options, const GnssJobResult& result,
                                  const std::string& pos_file);

}  // namespace dgkit::gnss
