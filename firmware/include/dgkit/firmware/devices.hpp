// The HAL devices behind dglogd's drivers, and the drivers built from the config over them
// (docs/dglogd.md, "Run"). The payload opens real devices from the config; replay builds the
// simulated HAL from a ReplayInput on a virtual clock. BuildDrivers is the same for both: the
// drivers never know which HAL they talk to.
#pragma once

#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "dgkit/common/error.hpp"
#include "dgkit/firmware/config.hpp"
#include "dgkit/firmware/driver.hpp"
#include "dgkit/firmware/replay.hpp"
#include "dgkit/hal/interfaces.hpp"
#include "dgkit/hal/sim.hpp"
#include "dgkit/hal/usb_bulk.hpp"

namespace dgkit::firmware {

struct Devices {
  hal::SpiBus* imu_spi = nullptr;
  hal::EdgeEvents* imu_data_ready = nullptr;
  hal::ByteStream* imu_serial = nullptr;
  hal::ByteStream* gnss = nullptr;
  std::map<std::string, hal::EdgeEvents*> gpio;  // by the config's gpio name
  hal::GpioOutput* trigger_output = nullptr;
  hal::CanBus* can = nullptr;
  std::vector<std::shared_ptr<void>> owned;  // keeps the objects above alive
};

// `usb:VVVV[:PPPP|*[:SERIAL]]` (hex ids): a u-blox on USB through libusb instead of a tty node
// (gnss.device); nullopt when `spec` is not of that form.
std::optional<hal::UsbDeviceSelector> ParseUsbDeviceSpec(const std::string& spec);

// Opens every device the config names. The message names the device and the reason.
Result<Devices> OpenRealDevices(const DaemonConfig& config);

// The simulated HAL over `input` on `clock` (both must outlive the devices).
Result<Devices> MakeReplayDevices(ReplayInput& input, hal::VirtualClock* clock,
                                  const DaemonConfig& config);

// The configuration a replay runs with: the sources the input holds, the default source ids
// (imu 1, gnss 2, gpio lines from 3 in the input's order), output into `out_dir`.
DaemonConfig ReplayConfig(const ReplayInput& input, const std::string& out_dir);

Result<std::vector<std::unique_ptr<Driver>>> BuildDrivers(const DaemonConfig& config,
                                                          Devices& devices);

}  // namespace dgkit::firmware
