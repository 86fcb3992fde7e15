// Faults on a schedule for `dglogd --replay --faults FILE` (docs/dglogd.md, "Replay faults"):
// the soak test's device unplugs, UART garbage, PPS loss and a nearly full disk, injected into
// the simulated HAL at virtual times, so that a long replay exercises the daemon's recovery paths
// exactly as in flight.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/firmware/replay.hpp"

namespace dgkit::firmware {

struct ReplayFault {
  enum class Kind {
    kGnssUnplug,   // the u-blox stream: reads fail and reopen fails for duration_s
    kGnssGarbage,  // `bytes` random bytes (seeded) arrive on the u-blox stream at at_s
    kPpsLost,      // no PPS edge in [at_s, at_s + duration_s)
    kDiskLow,      // the log directory reports free_mb free for duration_s
  };
  Kind kind = Kind::kGnssUnplug;
  double at_s = 0;        // seconds after the input's first event (ReplayInput::start + 3 s)
  double duration_s = 0;  // unplug, pps_lost, disk_low
  uint64_t bytes = 0;     // garbage
  uint64_t seed = 1;      // garbage
  uint64_t free_mb = 0;   // disk_low
  int line = 0;           // where it is in the file (messages)

  MonoTime from(MonoTime origin) const;
  MonoTime to(MonoTime origin) const;
};

const char* ReplayFaultName(ReplayFault::Kind k);

// Reads the schedule: an array of tables `[[fault]]` with `kind` and the keys of that kind.
// Errors name the file, the line and the key.
Result<std::vector<ReplayFault>> LoadReplayFaults(const std::string& path);

// The time origin of at_s: the input's first event (the replay's virtual clock starts 3 s
// before it, the pre-roll).
MonoTime ReplayFaultOrigin(const ReplayInput& input);

// Applies what changes the input itself (pps_lost removes the PPS edges of its window from every
// line whose role is "pps"); returns how many edges each fault removed, in schedule order.
std::vector<uint64_t> ApplyInputFaults(const std::vector<ReplayFault>& faults, ReplayInput* input);

// `bytes` pseudo-random bytes from `seed` (SplitMix64), for kGnssGarbage.
std::vector<uint8_t> GarbageBytes(uint64_t bytes, uint64_t seed);

}  // namespace dgkit::firmware
