// Every GPIO edge of a log with its GPS time from the clock model (`dgkit events`, docs/cli.md):
// the trigger, hot-shoe, PPS and other lines' gpio_events and the ADIS16488 data-ready edges (the
// imu_raw capture stamps), as the CSV calibration and users start from, and its JSON summary.
//
// Offers: ListEdges(inputs, model) → rows in time order; WriteEventsCsv(path, rows) with the
// header `source,name,seq,mono_ns,t_gps_s,sd_s` (t_gps_s exact to the ns, GPS seconds since
// 1980-01-06); EventsSummaryJson(rows, report) → edges per line, the clock fit, gaps, pairs used
// and rejected, the live clock_sync comparison, the TIM-TM2 check, warnings.
#pragma once

#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dgkit/common/error.hpp"
#include "dgkit/io/clock_model.hpp"

namespace dgkit::io {

struct EdgeRow {
  uint16_t source = 0;
  std::string name;
  uint32_t seq = 0;
  MonoTime mono;
  GpsEstimate gps;
};

struct EventsOptions {
  bool include_dr = true;  // the ADIS16488 data-ready edges (many: one per IMU sample)
};

std::vector<EdgeRow> ListEdges(const ClockInputs& inputs, const ClockModel& model,
                               const EventsOptions& options = {});
Status WriteEventsCsv(const std::string& path, const std::vector<EdgeRow>& rows);
nlohmann::json ClockReportJson(const ClockReport& report);
nlohmann::json EventsSummaryJson(const std::vector<EdgeRow>& rows, const ClockReport& report);

}  // namespace dgkit::io
