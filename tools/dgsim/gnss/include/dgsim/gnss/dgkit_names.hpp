// The names of dgkit's common/ conventions that the simulator's GNSS part uses (GPS time,
// Result/Status, byte order, UBX framing). The part lives in dgsim::gnss, as the rest of the
// simulator lives in dgsim (one namespace, issue 10); these declarations keep its code reading
// as it did when it was nested in dgkit. Conventions only: no estimator of dgkit's is named here.
#pragma once

#include <dgkit/common/bytes.hpp>
#include <dgkit/common/error.hpp>
#include <dgkit/common/time.hpp>

namespace dgkit::ubx {}

namespace dgsim::gnss {

using dgkit::CalendarTime;
using dgkit::FromGpsCalendar;
using dgkit::FromWeekTow;
using dgkit::FromWeekTowSeconds;
using dgkit::GpsTime;
using dgkit::GpsToUtc;
using dgkit::GpsWeekTime;
using dgkit::kNsPerSecond;
using dgkit::kNsPerWeek;
using dgkit::kSecondsPerWeek;
using dgkit::Result;
using dgkit::Status;
using dgkit::ToGpsCalendar;
using dgkit::ToWeekTow;
namespace bytes = dgkit::bytes;
namespace ubx = dgkit::ubx;

}  // namespace dgsim::gnss
