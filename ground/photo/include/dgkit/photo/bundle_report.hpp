// What a bundle adjustment reports (docs/photo.md §6): the text report of `dgkit ba`
// (OUTDIR/report.txt, laid out like a BA tool's: σ0, redundancy, per-image and per-point
// residuals, check-point differences and RMS, high correlations, what was left out) and the
// `--json` summary (docs/cli.md "dgkit ba"). In the library, not the command line, so that the
// report module and other callers get the same schema.
#pragma once

#include <string>
#include <vector>

#include "dgkit/photo/bundle.hpp"
#include "dgkit/photo/files.hpp"

namespace dgkit::photo {

// The EOPs with their standard deviations from the diagonal of each 6×6 covariance (for
// WriteEopsCsv and the report).
std::vector<EopOut> EopsWithSigmas(const BundleResult& b);

// `observations` are those given to BundleAdjust (the residuals index them); `options` too.
std::string BundleReportText(const BundleResult& b,
                             const std::vector<ImageObservation>& observations,
                             const BundleOptions& options);

// One JSON document (indent 1): sigma0, sigma0_px, redundancy, observations, unknowns,
// iterations, timings, check_points [{id, dx_m, dy_m, dz_m, rays, sd_pred_m}], check_rms_m, eops
// with their covariance, camera (with sd_ of the self-calibrated parameters), outlier_list,
// high_correlations, left_out.
std::string BundleSummaryJson(const BundleResult& b,
                              const std::vector<ImageObservation>& observations);

}  // namespace dgkit::photo
