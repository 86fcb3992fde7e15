// The `dgkit pos --json` summary of a loosely coupled run (docs/cli.md "dgkit pos"): the files,
// the IMU and GNSS counts, the outages bridged, the span, the alignment and the final estimates.
// In the library so that the report and other callers get the same schema.
#pragma once

#include <cstddef>
#include <string>

#include "dgkit/ins/lc_filter.hpp"
#include "dgkit/ins/tc_filter.hpp"
#include "dgkit/io/imu_series.hpp"

namespace dgkit::ins {

struct LcSummaryFiles {
  std::string pos;   // the POS written
  std::string imu;   // the IMU text file (empty: from a log)
  std::string gnss;  // the GNSS solutions
};

// One JSON document (indent 2). `gnss_solutions`: the solutions read from the file.
std::string LcSummaryJson(const LcOptions& options, const LcResult& result,
                          const io::ImuSeries& imu, size_t gnss_solutions,
                          const LcSummaryFiles& files);

// The `tc` object the tightly coupled run adds to that summary (docs/pos.md "dgkit pos"): DD
// epochs, fixed ratio, slips, fixes (one JSON object, indent 2).
std::string TcSummaryJson(const TcStats& stats);

}  // namespace dgkit::ins
