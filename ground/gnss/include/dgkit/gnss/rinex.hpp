// RINEX observation and GPS navigation files (docs/gnss.md, "RINEX"): writers of version 3.04,
// readers of versions 2.10/2.11 and 3.00-3.05. A malformed line is an error
// "FILE:LINE: field 'NAME': reason"; nothing is guessed.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/gnss/nav_store.hpp"
#include "dgkit/gnss/obs.hpp"

namespace dgkit::gnss {

struct RinexWriteOptions {
  std::string program = "dgkit";  // PGM / RUN BY / DATE
  std::string run_by;
  // The file creation date written in the header (UTC); the current time when unset. Tests set
  // it for reproducible output.
  std::optional<CalendarTime> date_utc;
  // Comment lines added after the header's first two lines (each cut to 60 characters).
  std::vector<std::string> comments;
};

// Observation file, RINEX 3.04. Observation types per system come from the data: for each
// signal present (ordered by band, then attribute) C, L, D, S where at least one value exists.
// Values that do not fit F14.3 are written blank (counted in *values_dropped when given).
std::string FormatRinexObs(const ObsData& data, const RinexWriteOptions& options = {},
                           uint64_t* values_dropped = nullptr);
Status WriteRinexObs(const std::string& path, const ObsData& data,
                     const RinexWriteOptions& options = {});

// GPS navigation file, RINEX 3.04: IONOSPHERIC CORR (GPSA/GPSB), TIME SYSTEM CORR (GPUT) and
// LEAP SECONDS when known, then every ephemeris ordered by toc and satellite.
std::string FormatRinexNav(const NavStore& nav, const RinexWriteOptions& options = {});
Status WriteRinexNav(const std::string& path, const NavStore& nav,
                     const RinexWriteOptions& options = {});

// Readers. `name` is used in error messages in place of a path.
Result<ObsData> ParseRinexObs(std::string_view text, const std::string& name);
Result<ObsData> ReadRinexObs(const std::string& path);
// GPS navigation data of a RINEX 2 GPS navigation file or a RINEX 3 GPS/mixed navigation file
// (records of other systems are skipped).
Result<NavStore> ParseRinexNav(std::string_view text, const std::string& name);
Result<NavStore> ReadRinexNav(const std::string& path);

// The whole file as a string (error "PATH: reason").
Result<std::string> ReadTextFile(const std::string& path);

}  // namespace dgkit::gnss
