// Divergence-free carrier smoothing of GPS L1 pseudoranges (docs/gnss.md, "Divergence-free code
// smoothing"): a Hatch filter whose phase prediction is corrected for the ionosphere change seen
// in the L1 - L2 phase, so it does not drift from the code as single-frequency smoothing does.
// Used on a base station's observations before differencing (RtkOptions::base_code_smoothing_s).
#pragma once

#include <cstdint>

#include "dgkit/gnss/obs.hpp"

namespace dgkit::gnss {

struct CodeSmoothingOptions {
  double time_constant_s = 100.0;  // the filter length N = max(1, round(this / interval))
  double max_jump_m = 20.0;        // |raw code - prediction| beyond this restarts the filter
  double max_gap_intervals = 2.5;  // a longer gap since the satellite's last epoch restarts it
};

struct CodeSmoothingStats {
  uint64_t smoothed = 0;          // pseudoranges replaced by a value averaged over >= 2 epochs
  uint64_t restarts = 0;          // filter (re)starts: first epoch, slip flag, gap, jump
  uint64_t jumps = 0;             // of which: code more than max_jump_m from the prediction
  uint64_t single_frequency = 0;  // GPS L1 codes left as they are: no L1 or L2 phase
  int window = 0;                 // N used
};

// True when at least one GPS satellite-epoch has both L1 and L2 phase.
bool HasGpsL1L2Phase(const ObsData& obs);

// Replaces in place the pseudorange of each GPS satellite's first L1 signal with a code (the
// signal positioning uses, SatObs::FirstWithPr('1')) by its divergence-free smoothed value, when
// that signal has phase and the satellite has L2 phase (its first L2 signal with phase). The
// interval is the median epoch spacing of `obs`. Epochs must be in time order.
CodeSmoothingStats SmoothL1CodeDivergenceFree(ObsData* obs,
                                              const CodeSmoothingOptions& options = {});

}  // namespace dgkit::gnss
