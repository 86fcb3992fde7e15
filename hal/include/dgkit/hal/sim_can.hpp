// A simulated CAN bus on the virtual clock (docs/hal.md, "Simulation and replay"): frames that
// arrive at known kernel receive times, and a record of what the driver wrote.
#pragma once

#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "dgkit/hal/interfaces.hpp"
#include "dgkit/hal/sim.hpp"

namespace dgkit::hal {

class SimCanBus final : public CanBus {
 public:
  // `frames` sorted by receive_time; Read returns each once virtual time has reached it, with
  // exactly that receive_time.
  SimCanBus(VirtualClock* clock, std::vector<CanFrame> frames, std::string name);
  Result<bool> Read(CanFrame* frame, int64_t timeout_ns) override;
  Status Write(const CanFrame& frame) override;
  const char* name() const override { return name_.c_str(); }
  // True when every frame has been read.
  bool exhausted() const override;

  // The interface is down while from <= now < to: reads fail ("Network is down"), and frames
  // due meanwhile are lost, as on a real bus-off or `ip link set down`.
  void DownBetween(MonoTime from, MonoTime to);
  struct Written {
    MonoTime time;
    CanFrame frame;
  };
  std::vector<Written> written() const;

 private:
  VirtualClock* clock_;
  std::vector<CanFrame> frames_;
  std::string name_;
  mutable std::mutex mu_;
  size_t next_ = 0;
  int64_t down_from_ = INT64_MAX, down_to_ = INT64_MIN;
  std::vector<Written> written_;
};

}  // namespace dgkit::hal
