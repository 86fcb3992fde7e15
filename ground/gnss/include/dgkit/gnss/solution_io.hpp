// Position solutions in RTKLIB's .pos text layout with ECEF coordinates (what `rnx2rtkp -e`
// writes; docs/gnss.md, "Solution files"), reading such files back (ours or RTKLIB's), a CSV of
// the solutions and the JSON summary.
#pragma once

#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/gnss/spp.hpp"

namespace dgkit::gnss {

enum class PosTimeFormat { kCalendar, kWeekTow };

struct PosWriteOptions {
  std::string program = "dgkit";
  std::vector<std::string> input_files;  // "% inp file  :" lines
  PosTimeFormat time_format = PosTimeFormat::kCalendar;
};

// Header (RTKLIB's comment lines and column titles) and one line per solution.
std::string FormatPos(const std::vector<PvtSolution>& sols, const PosWriteOptions& options = {});
Status WritePos(const std::string& path, const std::vector<PvtSolution>& sols,
                const PosWriteOptions& options = {});

// One CSV row per solution with a header row (docs/gnss.md, "Solution files": GPS week and time
// of week, ECEF, geodetic, ENU standard deviations, Q, ns, ratio, age, Doppler velocity, PDOP).
std::string FormatSolutionCsv(const std::vector<PvtSolution>& sols);
Status WriteSolutionCsv(const std::string& path, const std::vector<PvtSolution>& sols);

// One row of a .pos file with ECEF coordinates.
struct PosRecord {
  GpsTime t;
  Eigen::Vector3d r_e_m = Eigen::Vector3d::Zero();
  int q = 0, ns = 0;
  double sd[6] = {};  // sdx sdy sdz sdxy sdyz sdzx (m); the cross terms signed sqrt(|c|)
  double age_s = 0, ratio = 0;
};
// Reads an ECEF .pos file ("week tow" or "yyyy/mm/dd hh:mm:ss.sss" GPST times); errors name the
// line and field.
Result<std::vector<PosRecord>> ReadPos(const std::string& path);

// The `--json` summary of a run: epochs, solutions by quality, the mean position and the
// scatter (standard deviation per axis), mean ratio.
nlohmann::json SolutionSummaryJson(const std::vector<PvtSolution>& sols, uint64_t epochs);

}  // namespace dgkit::gnss
