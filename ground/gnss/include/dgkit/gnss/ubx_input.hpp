// u-blox raw data into observation epochs and navigation data (docs/gnss.md, "From u-blox
// raw data"): RXM-RAW (u-blox 6) and RXM-RAWX (u-blox 8+) give epochs, RXM-SFRB and RXM-SFRBX give
// GPS LNAV ephemerides and the Klobuchar/UTC parameters. Input is a plain UBX capture or the
// gnss_raw records of a dgkit log. Damaged input is skipped, counted and reported; it is never
// fatal (only an unreadable file is).
#pragma once

#include <cstdint>
#include <span>
#include <string>
#include <unordered_map>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/gnss/lnav.hpp"
#include "dgkit/gnss/nav_store.hpp"
#include "dgkit/gnss/obs.hpp"

namespace dgkit::gnss {

struct UbxDecodeStats {
  // Byte stream (plain capture) or log.
  uint64_t bytes = 0;
  uint64_t frames = 0;           // UBX frames with a good checksum
  uint64_t checksum_errors = 0;  // frame candidates whose checksum failed (skipped)
  uint64_t garbage_bytes = 0;    // bytes outside good frames (NMEA, noise, damaged frames)
  uint64_t truncated_tail_bytes = 0;
  uint64_t log_records_not_ubx = 0;  // gnss_raw records that do not hold one whole UBX frame
  uint64_t log_other_source = 0;     // gnss_raw records of another source (not decoded)
  uint64_t log_damaged_ranges = 0;
  // Messages.
  uint64_t rxm_raw = 0, rxm_rawx = 0, rxm_sfrb = 0, rxm_sfrbx = 0;
  uint64_t decode_errors = 0;  // RXM frames whose payload did not decode (wrong length ...)
  uint64_t epochs = 0;
  uint64_t epochs_duplicate = 0;     // same time tag as the previous epoch (dropped)
  uint64_t epochs_out_of_order = 0;  // earlier than the previous epoch (dropped)
  uint64_t unknown_satellites = 0;   // measurements of a satellite number we do not map
  uint64_t signals_dropped = 0;      // beyond kMaxSignals for one satellite
  uint64_t sbas_subframes = 0;       // SBAS messages in RXM-SFRB (not decoded)
  uint64_t other_subframes = 0;      // RXM-SFRBX of other systems or signals (not decoded)
  // GPS subframes received before any measurement epoch: their 10-bit week was resolved from
  // the computer's clock (UbxDecodeOptions::week_reference), as RTKLIB does.
  uint64_t subframes_dated_by_clock = 0;
  LnavStats lnav;
};

struct UbxDecodeOptions {
  // Log input: the gnss_raw source id to decode; -1 takes the first source met.
  int log_source = -1;
  // Plain capture: skip leading '#' lines (gpsd's test logs start with them).
  bool skip_leading_comments = true;
  // The time that resolves the 10-bit GPS week of subframes received before any measurement
  // epoch (a capture of subframes alone): any time within ±512 weeks (±9.8 years) of the data.
  // Zero: the computer's clock when decoding starts.
  GpsTime week_reference{};
};

struct GnssStreamData {
  ObsData obs;
  NavStore nav;
  UbxDecodeStats stats;
  // One line per problem found, naming the file and place ("FILE: byte N: ..."), in order.
  std::vector<std::string> problems;
  int log_source = -1;  // the source decoded (log input)
};

// Incremental decoder: feed UBX frames in stream order, then Finish().
class UbxGnssDecoder {
 public:
  explicit UbxGnssDecoder(const UbxDecodeOptions& options = {});
  // One whole frame's class, id and payload (the checksum already verified).
  void AddFrame(uint8_t cls, uint8_t id, std::span<const uint8_t> payload);
  // Moves the data out; call once, at the end.
  GnssStreamData Finish();
  GnssStreamData& data() { return data_; }

 private:
  void AddRaw(std::span<const uint8_t> payload);
  void AddRawx(std::span<const uint8_t> payload);
  void AddSfrb(std::span<const uint8_t> payload);
  void AddSfrbx(std::span<const uint8_t> payload);
  bool AcceptTime(GpsTime t);
  // The receiver time for a subframe: the latest epoch's time tag, or the week reference.
  GpsTime SubframeTime();
  void AddEpoch(ObsEpoch&& epoch);

  struct TrackState {
    GpsTime last_t;
    bool had_phase = false;
    uint16_t locktime_ms = 0;
    bool sub_half_cycle = false;
  };
  GnssStreamData data_;
  LnavDecoder lnav_;
  GpsTime last_epoch_t_;
  GpsTime week_reference_;
  std::unordered_map<int, TrackState> tracks_;  // by sat index * 256 + band * 16 + attr slot
};

// A plain UBX capture. Error only when the file cannot be read; damaged frames are counted.
Result<GnssStreamData> ReadUbxFile(const std::string& path, const UbxDecodeOptions& options = {});
// The gnss_raw records of a dgkit log (run directories and/or segment files).
Result<GnssStreamData> ReadGnssLog(const std::vector<std::string>& paths,
                                   const UbxDecodeOptions& options = {});
// Any observation input by its kind: a directory or *.dglog file is a dgkit log, a file whose
// first line is a RINEX header line is a RINEX observation file (no navigation data then),
// anything else a plain UBX capture. `kind` receives "log", "rinex" or "ubx".
Result<GnssStreamData> ReadObservationInput(const std::string& path,
                                            const UbxDecodeOptions& options = {},
                                            std::string* kind = nullptr);
// A short multi-line text of the counters (for the CLI's stderr report).
std::string FormatUbxDecodeStats(const UbxDecodeStats& stats);
// The counters as a JSON object (names as in the struct).
nlohmann::json UbxDecodeStatsToJson(const UbxDecodeStats& stats);
// The `dgkit rinex --json` summary (docs/cli.md "dgkit rinex"): the input and its kind, the files
// written, the epoch and ephemeris counts, whether Klobuchar coefficients were found, the
// counters and the problems.
nlohmann::json RinexConversionSummaryJson(const std::string& input, const std::string& kind,
                                          const std::string& obs_file, const std::string& nav_file,
                                          const GnssStreamData& data);

}  // namespace dgkit::gnss
