// dgsim: the GNSS part of a run (docs/dgsim.md §11, §9). Feeds the rover antenna path of the truth
// (Truth::Antenna, boresight = -z of the body) and the hot-shoe edges to the GNSS module
// (tools/dgsim/gnss, SimulateGnss) and writes its outputs:
//   devices/ublox.ubx         the receiver's UBX byte stream, frame after frame
//   devices/ublox_chunks.csv  when each frame arrives at the logger (UART at gnss.uart_baud)
//   base/base.obs, base.nav   the base station's RINEX 3.04 observations and navigation
//   truth/gnss_epochs.csv     per rover epoch: receiver time tag, true time, clock, satellites
//   truth/gnss.toml           base position, time shift of the ephemerides, statistics
// and returns the PPS pulses announced by TIM-TP, so that the GPIO PPS edges agree with them.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "clock.hpp"
#include "dgkit/common/error.hpp"
#include "scenario.hpp"
#include "trajectory.hpp"

namespace dgsim {

struct GnssRunSummary {
  int64_t rover_epochs = 0, base_epochs = 0;
  int64_t frames = 0, bytes = 0;
  int64_t slips = 0, outage_epochs = 0, subframes = 0;
  // The PPS pulses the receiver announced with TIM-TP (one per GPS second of the flight after the
  // first epoch), as true edge times in scenario seconds: the whole GPS second + the qErr that
  // TIM-TP reports for it. The GPIO PPS edge of that second is this + the residual jitter.
  std::vector<double> pps_t;
  std::vector<int64_t> pps_second;  // the GPS second (whole seconds since 1980-01-06) of each
};

// One row of a chunk file: `length` bytes from `offset` of the stream arrive at mono_ns.
struct ByteChunk {
  int64_t offset = 0, length = 0, mono_ns = 0;
};

// Arrival of a stream sent frame by frame over an 8N1 UART: frame i is queued at t_send[i]
// (scenario seconds) and leaves after the previous one; it arrives, whole, when its last stop bit
// is on the wire plus latency (+ jitter, never negative), read on the logger clock. mono_ns is
// made non-decreasing (a read cannot return before the previous one). Error if a frame waits
// more than `max_backlog_s` behind earlier ones (the line cannot carry the stream).
dgkit::Result<std::vector<ByteChunk>> UartChunks(const std::vector<double>& t_send,
                                                 const std::vector<int64_t>& length, int64_t baud,
                                                 double latency_s, double jitter_s,
                                                 const LoggerClock& clock, uint64_t seed,
                                                 const char* stream, double max_backlog_s);
dgkit::Status WriteChunks(const std::string& path, const std::vector<ByteChunk>& chunks);

// Runs the GNSS simulation of scenario `s` over its truth and writes the files above into
// out_dir. `hotshoe_t`: true hot-shoe edge times (scenario seconds), the TIM-TM2 events.
dgkit::Result<GnssRunSummary> RunGnss(const Scenario& s, const Truth& truth,
                                      const std::vector<double>& hotshoe_t,
                                      const LoggerClock& clock, const std::string& out_dir);

}  // namespace dgsim
