// A u-blox receiver on USB through libusb-1.0 bulk transfers (docs/hal.md, "libusb backend"),
// the alternative to /dev/ttyACM* through TermiosStream when the cdc_acm driver is unwanted or
// missing. u-blox receivers enumerate as USB CDC-ACM devices under VID 0x1546 (PID 01a5..01a9 for
// generations 5..9): the UBX/NMEA bytes flow over the bulk IN/OUT endpoints of the CDC data
// interface. Open() finds the device, claims that interface (and the communication interface,
// detaching cdc_acm from both; the kernel driver is re-attached when the stream is closed), and
// raises DTR/RTS as cdc_acm does. A read that finds the device gone closes it; Reopen()
// enumerates again, so the receiver may come back on another bus address after an unplug.
//
// Timing: a USB full-speed receiver is polled every 1 ms, so the capture time (when the read
// returned) is good to about a millisecond; take time from PPS and TIM-TM2, never from arrival.
#pragma once

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "dgkit/hal/interfaces.hpp"

struct libusb_context;
struct libusb_device_handle;
struct libusb_config_descriptor;

namespace dgkit::hal {

inline constexpr uint16_t kUbloxUsbVendorId = 0x1546;

// Which device to open.
struct UsbDeviceSelector {
  uint16_t vendor_id = kUbloxUsbVendorId;
  uint16_t product_id = 0;  // 0: any product of the vendor
  std::string serial;       // the iSerialNumber string; empty: any
  // "usb 1546:01a8", "usb 1546:*", "usb 1546:01a8 serial 123" (for messages and name()).
  std::string Describe() const;
};

// The endpoints a CDC-ACM device carries its bytes on.
struct UsbBulkEndpoints {
  int data_interface = -1;  // class 0x0A (CDC data), or the first interface with bulk IN+OUT
  int data_alt_setting = 0;
  int control_interface = -1;  // class 0x02 (communications), -1 when there is none
  uint8_t in = 0;              // bulk IN endpoint address (bit 7 set)
  uint8_t out = 0;             // bulk OUT endpoint address
  uint16_t in_max_packet = 64;
};

// Chooses the bulk endpoints from a configuration descriptor: the CDC data interface's, else
// (vendor-specific layouts) the first interface with one bulk IN and one bulk OUT endpoint.
// Exposed for tests; the error says what the descriptor lacks.
Result<UsbBulkEndpoints> FindCdcDataEndpoints(const libusb_config_descriptor& config);

// USB devices libusb sees, "VVVV:PPPP" each (for diagnostics and the device test).
Result<std::vector<std::string>> ListUsbDevices();

class UsbBulkStream final : public ByteStream {
 public:
  static Result<std::unique_ptr<UsbBulkStream>> Open(const UsbDeviceSelector& selector);
  ~UsbBulkStream() override;
  Result<size_t> Read(std::span<uint8_t> buffer, int64_t timeout_ns, MonoTime* capture) override;
  // Bulk OUT, all of `data` or an error (1 s per transfer).
  Status Write(std::span<const uint8_t> data) override;
  // USB CDC devices have no line speed: a supported rate is accepted and ignored.
  Status SetBaud(uint32_t baud) override;
  Status Reopen() override;
  const char* name() const override { return name_.c_str(); }
  bool is_open() const { return handle_ != nullptr; }
  const UsbBulkEndpoints& endpoints() const { return endpoints_; }

 private:
  UsbBulkStream(libusb_context* context, UsbDeviceSelector selector);
  Status OpenDevice();
  void Close();
  libusb_context* context_;
  UsbDeviceSelector selector_;
  std::string name_;
  libusb_device_handle* handle_ = nullptr;
  UsbBulkEndpoints endpoints_;
  bool claimed_control_ = false;
  std::vector<uint8_t> staging_;  // a whole number of IN packets (a short buffer could overflow)
  size_t staged_begin_ = 0, staged_end_ = 0;
};

}  // namespace dgkit::hal
