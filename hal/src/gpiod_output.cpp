#include "dgkit/hal/gpiod_output.hpp"

#include <gpiod.h>

#include <cerrno>
#include <cstring>

namespace dgkit::hal {

Result<std::unique_ptr<GpiodOutput>> GpiodOutput::Open(const std::string& chip, unsigned offset,
                                                       bool active_low,
                                                       const std::string& consumer) {
  const std::string where = chip + " line " + std::to_string(offset);
  gpiod_chip* c = gpiod_chip_open_lookup(chip.c_str());
  if (!c) return Status::Error(chip + ": open GPIO chip: " + std::strerror(errno));
  gpiod_line* line = gpiod_chip_get_line(c, offset);
  if (!line) {
    const Status st = Status::Error(where + ": " + std::strerror(errno));
    gpiod_chip_close(c);
    return st;
  }
  const int flags = active_low ? GPIOD_LINE_REQUEST_FLAG_ACTIVE_LOW : 0;
  if (gpiod_line_request_output_flags(line, consumer.c_str(), flags, 0) < 0) {
    const Status st = Status::Error(where + ": request as output: " + std::strerror(errno));
    gpiod_chip_close(c);
    return st;
  }
  return std::unique_ptr<GpiodOutput>(new GpiodOutput(c, line, where));
}

GpiodOutput::~GpiodOutput() {
  gpiod_line_set_value(line_, 0);
  gpiod_line_release(line_);
  gpiod_chip_close(chip_);
}

Status GpiodOutput::Set(bool high) {
  if (gpiod_line_set_value(line_, high ? 1 : 0) < 0) {
    return Status::Error(name_ + ": set value: " + std::strerror(errno));
  }
  return Status::Ok();
}

}  // namespace dgkit::hal
