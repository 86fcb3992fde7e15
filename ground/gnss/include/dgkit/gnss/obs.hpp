// Observation data (docs/gnss.md, "Observations"): one epoch of one receiver holds, per
// satellite, up to kMaxSignals signals, each with its pseudorange, carrier phase, Doppler and
// C/N0 and the RINEX loss-of-lock flags of the phase. Epochs are contiguous in a vector; a
// satellite's signals are inline (no allocation per satellite).
//
// Conventions:
//   - ObsEpoch::t is the receiver's time tag in GPS time (it contains the receiver clock error:
//     u-blox 6 timing receivers tag at x.999 s). Nothing here corrects it.
//   - Units: pseudorange m, phase cycles (positive with decreasing range, as RINEX), Doppler Hz
//     (positive for an approaching satellite), C/N0 dB-Hz.
//   - A signal is named by its RINEX 3 band and attribute ("1C" = L1 C/A, "2W" = L2 semi-
//     codeless); RINEX 2 types map onto these (docs/gnss.md, "RINEX 2 observation types").
//   - `have` says which of the four observables are present; an absent value is 0.
#pragma once

#include <array>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "dgkit/common/time.hpp"
#include "dgkit/gnss/sat.hpp"

namespace dgkit::gnss {

// RINEX loss-of-lock indicator bits of a phase observation.
inline constexpr uint8_t kLliSlip = 0x01;       // lost lock since the previous epoch: slip possible
inline constexpr uint8_t kLliHalfCycle = 0x02;  // RINEX 3: half-cycle ambiguity possible
inline constexpr uint8_t kLliBoc = 0x04;        // RINEX 3: Galileo BOC tracking of an MBOC signal

// Bits of SignalObs::have.
inline constexpr uint8_t kHavePr = 0x01;
inline constexpr uint8_t kHaveCp = 0x02;
inline constexpr uint8_t kHaveDoppler = 0x04;
inline constexpr uint8_t kHaveCn0 = 0x08;

struct SignalObs {
  char band = '1';  // RINEX 3 band digit: '1' L1/E1/B1C, '2' L2/B1I, '5' L5/E5a, '7' E5b/B2I ...
  char attr = 'C';  // RINEX 3 tracking mode attribute: 'C' C/A, 'W' Z-tracking, 'X' data+pilot
  uint8_t have = 0;
  uint8_t lli = 0;  // kLli* bits, of the phase
  uint8_t ssi = 0;  // RINEX signal strength indicator 1..9 as read from a file, 0 if none
  double pr_m = 0;
  double cp_cycles = 0;
  double doppler_hz = 0;
  double cn0_dbhz = 0;

  bool has_pr() const { return have & kHavePr; }
  bool has_cp() const { return have & kHaveCp; }
  bool has_doppler() const { return have & kHaveDoppler; }
  bool has_cn0() const { return have & kHaveCn0; }
  // Carrier frequency of this band for `sys` (GPS/QZSS/SBAS/Galileo/BeiDou); 0 when unknown
  // (GLONASS FDMA needs the channel number: ObsHeader::glonass_fcn).
  double frequency_hz(System sys, int glonass_fcn = 0) const;
};

inline constexpr int kMaxSignals = 6;

struct SatObs {
  SatId sat;
  uint8_t num_signals = 0;
  std::array<SignalObs, kMaxSignals> signals{};

  // The signal with this band and attribute, or nullptr.
  const SignalObs* Find(char band, char attr) const;
  SignalObs* Find(char band, char attr);
  // The signal with this band and attribute, added if absent; nullptr when kMaxSignals are used.
  SignalObs* FindOrAdd(char band, char attr);
  // The first signal of `band` that has a pseudorange (in stored order), or nullptr. Readers
  // store signals in the order of the file's observation types, so this is the file's first
  // code of the band ("C1C" before "C1W").
  const SignalObs* FirstWithPr(char band) const;
  SignalObs* FirstWithPr(char band);
};

struct ObsEpoch {
  GpsTime t;               // receiver time tag
  uint8_t flag = 0;        // RINEX epoch flag: 0 ok, 1 power failure between the previous epoch
  double rcv_clock_s = 0;  // receiver clock offset from the file (RINEX, optional), else 0
  std::vector<SatObs> sats;

  const SatObs* Find(SatId sat) const;
};

struct ObsHeader {
  double rinex_version = 0;  // of the file read; 0 for data from a receiver stream
  std::string marker_name;
  std::string marker_number;
  std::string marker_type;
  std::string observer, agency;
  std::string receiver_number, receiver_type, receiver_version;
  std::string antenna_number, antenna_type;
  Eigen::Vector3d approx_r_e_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d antenna_delta_hen_m = Eigen::Vector3d::Zero();  // height, east, north
  double interval_s = 0;                                          // 0 when unknown
  // RINEX 3 observation codes per system ("C1C", "L1C", ...), as the file lists them.
  std::map<System, std::vector<std::string>> obs_types;
  std::map<int, int> glonass_fcn;  // slot -> frequency channel number (-7..6)
  std::vector<std::string> comments;
};

struct ObsData {
  ObsHeader header;
  std::vector<ObsEpoch> epochs;
};

// The nominal epoch interval (s): the median spacing of the first 201 epochs; 0 with fewer than
// two epochs.
double MedianEpochInterval_s(const ObsData& obs);

// Observation code helpers: 'C' pseudorange, 'L' phase, 'D' Doppler, 'S' C/N0; "C1C" ->
// {'C', '1', 'C'}.
inline std::string ObsCode(char type, const SignalObs& s) {
  return std::string{type, s.band, s.attr};
}

}  // namespace dgkit::gnss
