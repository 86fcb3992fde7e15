#include "dgkit/firmware/devices.hpp"

#include <cctype>
#include "dgkit/firmware/adis16488_driver.hpp"
#include "dgkit/firmware/gpio_driver.hpp"
#include "dgkit/firmware/serial_imu_driver.hpp"
#include "dgkit/firmware/ublox_driver.hpp"

#include "dgkit/hal/gpiod_output.hpp"
#include "dgkit/hal/real.hpp"
#include "dgkit/hal/sim_gpio.hpp"
#include "dgkit/hal/ublox_emulator.hpp"
#include "dgkit/hal/usb_bulk.hpp"

namespace dgkit::firmware {

namespace {

template <typename T>
T* Keep(Devices* d, std::unique_ptr<T> p) {
  T* raw = p.get();
  d->owned.push_back(std::shared_ptr<T>(std::move(p)));
  return raw;
}

}  // namespace

std::optional<hal::UsbDeviceSelector> ParseUsbDeviceSpec(const std::string& spec) {
  if (spec.rfind("usb:", 0) != 0) return std::nullopt;
  // usb:VVVV[:PPPP[:SERIAL]], hexadecimal ids.
  hal::UsbDeviceSelector sel;
  std::vector<std::string> parts;
  size_t start = 4;
  for (;;) {
    const size_t colon = spec.find(':', start);
    parts.push_back(spec.substr(start, colon == std::string::npos ? colon : colon - start));
    if (colon == std::string::npos || parts.size() == 3) {
      if (colon != std::string::npos) parts.back() = spec.substr(start);
      break;
    }
    start = colon + 1;
  }
  const auto hex16 = [](const std::string& t, uint16_t* v) {
    if (t.empty() || t.size() > 4) return false;
    for (char c : t) {
      if (!std::isxdigit(static_cast<unsigned char>(c))) return false;
    }
    *v = static_cast<uint16_t>(std::stoul(t, nullptr, 16));
    return true;
  };
  if (!hex16(parts[0], &sel.vendor_id)) return std::nullopt;
  if (parts.size() > 1 && parts[1] != "*" && !hex16(parts[1], &sel.product_id)) {
    return std::nullopt;
  }
  if (parts.size() > 2) {
    if (parts[2].empty()) return std::nullopt;
    sel.serial = parts[2];
  }
  return sel;
}

Result<Devices> OpenRealDevices(const DaemonConfig& config) {
  Devices d;
  if (config.imu) {
    const ImuConfig& imu = *config.imu;
    if (imu.model == ImuModel::kAdis16488) {
      auto spi = hal::SpidevBus::Open(imu.spi_device, static_cast<uint32_t>(imu.spi_speed_hz));
      if (!spi.ok()) return Status::Error("imu: " + spi.status().message());
      d.imu_spi = Keep(&d, std::move(*spi));
      const hal::GpioLineConfig line{0, static_cast<unsigned>(imu.dr_line), true, false, false};
      auto dr = hal::GpiodEdgeEvents::Open(imu.dr_chip, {&line, 1}, "dglogd-imu-dr");
      if (!dr.ok()) return Status::Error("imu data ready: " + dr.status().message());
      d.imu_data_ready = Keep(&d, std::move(*dr));
    } else {
      auto s = hal::TermiosStream::Open(imu.serial_device, static_cast<uint32_t>(imu.serial_baud));
      if (!s.ok()) return Status::Error("imu: " + s.status().message());
      d.imu_serial = Keep(&d, std::move(*s));
    }
  }
  if (config.gnss) {
    const GnssConfig& g = *config.gnss;
    if (const auto usb = ParseUsbDeviceSpec(g.device)) {
      auto s = hal::UsbBulkStream::Open(*usb);
      if (!s.ok()) return Status::Error("gnss: " + s.status().message());
      d.gnss = Keep(&d, std::move(*s));
    } else {
      auto s = hal::TermiosStream::Open(g.device, static_cast<uint32_t>(g.initial_baud));
      if (!s.ok()) return Status::Error("gnss: " + s.status().message());
      d.gnss = Keep(&d, std::move(*s));
    }
  }
  for (const GpioConfig& g : config.gpio) {
    const hal::GpioLineConfig line{static_cast<uint16_t>(g.line), static_cast<unsigned>(g.line),
                                   g.edge != EdgeSelect::kFalling, g.edge != EdgeSelect::kRising,
                                   g.active_low};
    auto e = hal::GpiodEdgeEvents::Open(g.chip, {&line, 1}, "dglogd-" + g.name);
    if (!e.ok()) return Status::Error("gpio '" + g.name + "': " + e.status().message());
    d.gpio[g.name] = Keep(&d, std::move(*e));
  }
  if (config.trigger_output) {
    const TriggerOutputConfig& t = *config.trigger_output;
    auto o = hal::GpiodOutput::Open(t.chip, static_cast<unsigned>(t.line), false, "dglogd-trigger");
    if (!o.ok()) return Status::Error("trigger_output: " + o.status().message());
    d.trigger_output = Keep(&d, std::move(*o));
  }
  if (config.can) {
    auto c = hal::SocketCanBus::Open(config.can->interface);
    if (!c.ok()) return Status::Error("can: " + c.status().message());
    d.can = Keep(&d, std::move(*c));
  }
  return d;
}

DaemonConfig ReplayConfig(const ReplayInput& input, const std::string& out_dir) {
  DaemonConfig c;
  c.path = "<replay of " + input.path + ">";
  c.logger.output_dir = out_dir;
  c.logger.host = "replay";
  c.logger.check_devices = false;
  c.logger.status_socket = "";
  if (input.has_serial_imu) {
    ImuConfig imu;
    imu.model = ImuModel::kSerial;
    imu.source = 1;
    imu.serial_device = "serial-imu-sim";
    imu.serial_baud = input.serial_imu_baud;
    imu.layout = input.serial_imu_layout;
    c.imu = imu;
  }
  if (input.has_imu) {
    ImuConfig imu;
    imu.model = ImuModel::kAdis16488;
    imu.source = 1;
    imu.spi_device = "adis16488-emulator";
    imu.dec_rate = input.dec_rate;
    imu.spi_speed_hz = 4'000'000;
    imu.spi_stall_us = 5;
    c.imu = imu;
  }
  if (input.has_gnss) {
    GnssConfig g;
    g.source = 2;
    g.model = input.gnss_model == "ublox6" ? GnssModel::kUblox6 : GnssModel::kUblox8;
    g.device = "ublox-emulator";
    g.baud = 115'200;
    g.rate_hz = 10;
    c.gnss = g;
  }
  uint16_t next = 3;
  for (const ReplayLine& l : input.lines) {
    GpioConfig g;
    g.name = l.name;
    g.role = l.role == "pps"       ? GpioRole::kPps
             : l.role == "trigger" ? GpioRole::kTrigger
             : l.role == "hotshoe" ? GpioRole::kHotshoe
                                   : GpioRole::kOther;
    g.source = next++;
    g.chip = "sim";
    g.line = l.line_id;
    c.gpio.push_back(g);
  }
  c.resolved_json = ConfigToJson(c);
  return c;
}

Result<Devices> MakeReplayDevices(ReplayInput& input, hal::VirtualClock* clock,
                                  const DaemonConfig& config) {
  Devices d;
  if (config.imu && config.imu->model == ImuModel::kSerial) {
    if (!input.has_serial_imu) {
      return Status::Error(input.path + ": the replay input has no serial IMU stream");
    }
    d.imu_serial = Keep(&d, std::make_unique<hal::SimByteStream>(
                                clock, std::move(input.serial_imu_chunks), "serial-imu-sim"));
  } else if (config.imu) {
    if (!input.has_imu) return Status::Error(input.path + ": the replay input has no ADIS16488");
    d.imu_spi = Keep(&d, std::make_unique<hal::Adis16488Emulator>(
                             clock, std::move(input.adis_samples), input.adis_identity));
    d.imu_data_ready = Keep(
        &d, std::make_unique<hal::SimEdgeEvents>(clock, std::move(input.data_ready), "imu-dr"));
  }
  if (config.gnss) {
    if (!input.has_gnss)
      return Status::Error(input.path + ": the replay input has no u-blox stream");
    hal::UbloxEmulatorOptions o = config.gnss->model == GnssModel::kUblox6
                                      ? hal::UbloxEmulatorOptions::Ublox6()
                                      : hal::UbloxEmulatorOptions::UbloxM8();
    o.initial_baud = static_cast<uint32_t>(config.gnss->initial_baud);
    auto dev = std::make_shared<hal::SimUbloxDevice>(clock, o, "ublox-emulator");
    dev->Play(hal::ChunksSource(std::move(input.gnss_chunks)));
    d.gnss = dev->stream();
    d.owned.push_back(dev);
  }
  for (const GpioConfig& g : config.gpio) {
    for (ReplayLine& l : input.lines) {
      if (l.name == g.name) {
        d.gpio[g.name] =
            Keep(&d, std::make_unique<hal::SimGpioLine>(clock, std::move(l.events), l.name));
      }
    }
    if (!d.gpio.count(g.name)) {
      return Status::Error(input.path + ": no edges of gpio line '" + g.name + "' (" +
                           GpioRoleName(g.role) + ")");
    }
  }
  return d;
}

Result<std::vector<std::unique_ptr<Driver>>> BuildDrivers(const DaemonConfig& config,
                                                          Devices& devices) {
  std::vector<std::unique_ptr<Driver>> drivers;
  if (config.imu) {
    const ImuConfig& imu = *config.imu;
    if (imu.model == ImuModel::kSerial) {
      SerialImuDriverOptions o;
      o.source = imu.source;
      o.layout_path = imu.layout;
      o.baud = static_cast<uint32_t>(imu.serial_baud);
      drivers.push_back(std::make_unique<SerialImuDriver>(o, devices.imu_serial));
    } else {
      Adis16488DriverOptions o;
      o.source = imu.source;
      o.dec_rate = static_cast<uint16_t>(imu.dec_rate);
      o.dr_pin = static_cast<uint8_t>(imu.dr_pin);
      o.timing.speed_hz = static_cast<uint32_t>(imu.spi_speed_hz);
      o.timing.stall_us = static_cast<uint16_t>(imu.spi_stall_us);
      drivers.push_back(
          std::make_unique<Adis16488Driver>(o, devices.imu_spi, devices.imu_data_ready));
    }
  }
  if (config.gnss) {
    drivers.push_back(
        std::make_unique<UbloxDriver>(UbloxDriverOptionsFromConfig(*config.gnss), devices.gnss));
  }
  for (const GpioConfig& g : config.gpio) {
    hal::EdgeEvents* events = devices.gpio.count(g.name) ? devices.gpio.at(g.name) : nullptr;
    if (!events) return Status::Error(config.path + ": gpio '" + g.name + "' has no device");
    drivers.push_back(std::make_unique<GpioInputDriver>(
        GpioInputOptionsFromConfig(g, static_cast<uint16_t>(g.line)), events));
  }
  if (config.trigger_output) {
    if (!devices.trigger_output) {
      return Status::Error(config.path + ": trigger_output has no device");
    }
    drivers.push_back(std::make_unique<TriggerOutputDriver>(
        TriggerOutputOptionsFromConfig(*config.trigger_output,
                                       static_cast<uint16_t>(config.trigger_output->line)),
        devices.trigger_output));
  }
  if (config.can) {
    if (!devices.can) return Status::Error(config.path + ": can has no device");
    drivers.push_back(std::make_unique<CanDriver>(CanOptionsFromConfig(*config.can), devices.can));
  }
  return drivers;
}

}  // namespace dgkit::firmware
