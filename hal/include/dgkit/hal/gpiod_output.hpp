// A GPIO output line through libgpiod 1.6 (v1 uAPI), e.g. the camera trigger (docs/hal.md).
#pragma once

#include <memory>
#include <string>

#include "dgkit/hal/interfaces.hpp"

struct gpiod_chip;
struct gpiod_line;

namespace dgkit::hal {

class GpiodOutput final : public GpioOutput {
 public:
  // chip: a name ("gpiochip0"), a path, a number or a label (gpiod_chip_open_lookup). The line
  // is requested as an output driven inactive (low, or high when active_low) from the start.
  static Result<std::unique_ptr<GpiodOutput>> Open(const std::string& chip, unsigned offset,
                                                   bool active_low, const std::string& consumer);
  ~GpiodOutput() override;
  // high = active (the physical level is inverted when active_low).
  Status Set(bool high) override;
  const char* name() const override { return name_.c_str(); }

 private:
  GpiodOutput(gpiod_chip* chip, gpiod_line* line, std::string name)
      : chip_(chip), line_(line), name_(std::move(name)) {}
  gpiod_chip* chip_;
  gpiod_line* line_;
  std::string name_;
};

}  // namespace dgkit::hal
