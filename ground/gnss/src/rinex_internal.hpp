// Internal: helpers shared by the RINEX observation and navigation code (rinex_obs.cpp).
#pragma once

#include <optional>
#include <string>

#include "dgkit/common/error.hpp"
#include "dgkit/common/time.hpp"
#include "dgkit/gnss/rinex.hpp"

namespace dgkit::gnss::internal {

// `content` cut or padded to 60 columns, then the label, then '\n'.
std::string HeaderLine(const std::string& content, const char* label);
std::string PgmRunByDate(const RinexWriteOptions& options);
Result<std::string> ReadWholeFile(const std::string& path);
Status WriteWholeFile(const std::string& path, const std::string& text);
// GPS time of calendar fields in the GPST scale; nullopt when invalid.
std::optional<GpsTime> GpsFromFields(int year, int month, int day, int hour, int minute,
                                     double second);

}  // namespace dgkit::gnss::internal
