#include <libusb.h>

#include <algorithm>
#include <cstdio>
#include <cstring>

#include "dgkit/hal/real.hpp"
#include "dgkit/hal/usb_bulk.hpp"

namespace dgkit::hal {
namespace {

constexpr uint8_t kClassCommunications = 0x02;
constexpr uint8_t kClassCdcData = 0x0A;
constexpr uint8_t kCdcSetControlLineState = 0x22;
constexpr uint16_t kDtrRts = 0x0003;
// bmRequestType of a class request to an interface, host to device (USB 2.0 §9.3).
constexpr uint8_t kClassInterfaceOut = 0x21;
constexpr unsigned kWriteTimeoutMs = 1000;
constexpr size_t kStagingPackets = 64;

std::string UsbError(int rc) {
  return std::string(libusb_strerror(static_cast<libusb_error>(rc)));
}

std::string Hex4(uint16_t v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "%04x", v);
  return buf;
}

// The device is gone or unusable until it is opened again.
bool IsGone(int rc) {
  return rc == LIBUSB_ERROR_NO_DEVICE || rc == LIBUSB_ERROR_IO || rc == LIBUSB_ERROR_PIPE ||
         rc == LIBUSB_ERROR_NOT_FOUND;
}

struct DeviceList {
  libusb_device** devices = nullptr;
  ssize_t count = 0;
  ~DeviceList() {
    if (devices) libusb_free_device_list(devices, 1);
  }
};

}  // namespace

std::string UsbDeviceSelector::Describe() const {
  std::string s = "usb " + Hex4(vendor_id) + ":" + (product_id ? Hex4(product_id) : "*");
  if (!serial.empty()) s += " serial " + serial;
  return s;
}

Result<UsbBulkEndpoints> FindCdcDataEndpoints(const libusb_config_descriptor& config) {
  UsbBulkEndpoints ep;
  int fallback = -1;
  UsbBulkEndpoints fallback_ep;
  for (int i = 0; i < config.bNumInterfaces; ++i) {
    const libusb_interface& iface = config.interface[i];
    for (int a = 0; a < iface.num_altsetting; ++a) {
      const libusb_interface_descriptor& alt = iface.altsetting[a];
      if (alt.bInterfaceClass == kClassCommunications && ep.control_interface < 0) {
        ep.control_interface = alt.bInterfaceNumber;
      }
      uint8_t in = 0, out = 0;
      uint16_t in_mps = 0;
      for (int e = 0; e < alt.bNumEndpoints; ++e) {
        const libusb_endpoint_descriptor& d = alt.endpoint[e];
        if ((d.bmAttributes & LIBUSB_TRANSFER_TYPE_MASK) != LIBUSB_TRANSFER_TYPE_BULK) continue;
        if ((d.bEndpointAddress & LIBUSB_ENDPOINT_DIR_MASK) == LIBUSB_ENDPOINT_IN) {
          if (!in) {
            in = d.bEndpointAddress;
            in_mps = d.wMaxPacketSize;
          }
        } else if (!out) {
          out = d.bEndpointAddress;
        }
      }
      if (!in || !out) continue;
      UsbBulkEndpoints found;
      found.data_interface = alt.bInterfaceNumber;
      found.data_alt_setting = alt.bAlternateSetting;
      found.in = in;
      found.out = out;
      found.in_max_packet = in_mps ? in_mps : 64;
      if (alt.bInterfaceClass == kClassCdcData && ep.data_interface < 0) {
        const int control = ep.control_interface;
        ep = found;
        ep.control_interface = control;
      } else if (fallback < 0) {
        fallback = alt.bInterfaceNumber;
        fallback_ep = found;
      }
    }
  }
  if (ep.data_interface >= 0) return ep;
  if (fallback >= 0) {
    fallback_ep.control_interface = ep.control_interface;
    return fallback_ep;
  }
  return Status::Error("no interface with a bulk IN and a bulk OUT endpoint (" +
                       std::to_string(config.bNumInterfaces) + " interfaces)");
}

Result<std::vector<std::string>> ListUsbDevices() {
  libusb_context* ctx = nullptr;
  if (const int rc = libusb_init(&ctx); rc != 0) {
    return Status::Error("usb: libusb_init: " + UsbError(rc));
  }
  std::vector<std::string> out;
  {
    DeviceList list;
    list.count = libusb_get_device_list(ctx, &list.devices);
    if (list.count < 0) {
      const Status st =
          Status::Error("usb: list devices: " + UsbError(static_cast<int>(list.count)));
      libusb_exit(ctx);
      return st;
    }
    for (ssize_t i = 0; i < list.count; ++i) {
      libusb_device_descriptor d{};
      if (libusb_get_device_descriptor(list.devices[i], &d) == 0) {
        out.push_back(Hex4(d.idVendor) + ":" + Hex4(d.idProduct));
      }
    }
  }
  libusb_exit(ctx);
  return out;
}

UsbBulkStream::UsbBulkStream(libusb_context* context, UsbDeviceSelector selector)
    : context_(context), selector_(std::move(selector)), name_(selector_.Describe()) {}

Result<std::unique_ptr<UsbBulkStream>> UsbBulkStream::Open(const UsbDeviceSelector& selector) {
  libusb_context* ctx = nullptr;
  if (const int rc = libusb_init(&ctx); rc != 0) {
    return Status::Error(selector.Describe() + ": libusb_init: " + UsbError(rc));
  }
  std::unique_ptr<UsbBulkStream> s(new UsbBulkStream(ctx, selector));
  if (Status st = s->OpenDevice(); !st.ok()) return st;
  return s;
}

UsbBulkStream::~UsbBulkStream() {
  Close();
  libusb_exit(context_);
}

void UsbBulkStream::Close() {
  if (!handle_) return;
  // Releasing with auto-detach on re-attaches cdc_acm (the device is a ttyACM again).
  libusb_release_interface(handle_, endpoints_.data_interface);
  if (claimed_control_) libusb_release_interface(handle_, endpoints_.control_interface);
  claimed_control_ = false;
  libusb_close(handle_);
  handle_ = nullptr;
  staged_begin_ = staged_end_ = 0;
}

Status UsbBulkStream::OpenDevice() {
  Close();
  DeviceList list;
  list.count = libusb_get_device_list(context_, &list.devices);
  if (list.count < 0) {
    return Status::Error(name_ + ": list devices: " + UsbError(static_cast<int>(list.count)));
  }
  size_t candidates = 0;
  std::string last_error;
  for (ssize_t i = 0; i < list.count; ++i) {
    libusb_device* dev = list.devices[i];
    libusb_device_descriptor d{};
    if (libusb_get_device_descriptor(dev, &d) != 0) continue;
    if (d.idVendor != selector_.vendor_id) continue;
    if (selector_.product_id != 0 && d.idProduct != selector_.product_id) continue;
    ++candidates;
    const std::string where = "usb " + Hex4(d.idVendor) + ":" + Hex4(d.idProduct) + " (bus " +
                              std::to_string(libusb_get_bus_number(dev)) + " address " +
                              std::to_string(libusb_get_device_address(dev)) + ")";
    libusb_device_handle* h = nullptr;
    if (const int rc = libusb_open(dev, &h); rc != 0) {
      last_error =
          where + ": open: " + UsbError(rc) +
          (rc == LIBUSB_ERROR_ACCESS ? " (udev rule 99-dglogd.rules gives plugdev access)" : "");
      continue;
    }
    if (!selector_.serial.empty()) {
      char serial[128] = {};
      const int n =
          d.iSerialNumber
              ? libusb_get_string_descriptor_ascii(
                    h, d.iSerialNumber, reinterpret_cast<unsigned char*>(serial), sizeof serial - 1)
              : -1;
      if (n < 0 || selector_.serial != std::string(serial, static_cast<size_t>(n))) {
        libusb_close(h);
        continue;
      }
    }
    libusb_config_descriptor* config = nullptr;
    if (const int rc = libusb_get_active_config_descriptor(dev, &config); rc != 0) {
      last_error = where + ": read configuration descriptor: " + UsbError(rc);
      libusb_close(h);
      continue;
    }
    Result<UsbBulkEndpoints> ep = FindCdcDataEndpoints(*config);
    libusb_free_config_descriptor(config);
    if (!ep.ok()) {
      last_error = where + ": " + ep.message();
      libusb_close(h);
      continue;
    }
    // Detach cdc_acm on claim, re-attach on release. Where libusb cannot (not Linux), detach
    // by hand.
    const bool auto_detach = libusb_set_auto_detach_kernel_driver(h, 1) == 0;
    auto claim = [&](int iface) -> int {
      if (!auto_detach && libusb_kernel_driver_active(h, iface) == 1) {
        libusb_detach_kernel_driver(h, iface);
      }
      return libusb_claim_interface(h, iface);
    };
    if (const int rc = claim(ep->data_interface); rc != 0) {
      last_error =
          where + ": claim interface " + std::to_string(ep->data_interface) + ": " + UsbError(rc);
      libusb_close(h);
      continue;
    }
    if (ep->data_alt_setting != 0) {
      libusb_set_interface_alt_setting(h, ep->data_interface, ep->data_alt_setting);
    }
    handle_ = h;
    endpoints_ = *ep;
    claimed_control_ = ep->control_interface >= 0 && ep->control_interface != ep->data_interface &&
                       claim(ep->control_interface) == 0;
    if (claimed_control_) {
      // DTR and RTS up, as cdc_acm does on open; a receiver that ignores it loses nothing.
      libusb_control_transfer(h, kClassInterfaceOut, kCdcSetControlLineState, kDtrRts,
                              static_cast<uint16_t>(ep->control_interface), nullptr, 0,
                              kWriteTimeoutMs);
    }
    staging_.assign(size_t{endpoints_.in_max_packet} * kStagingPackets, 0);
    staged_begin_ = staged_end_ = 0;
    name_ = selector_.Describe();
    return Status::Ok();
  }
  if (!last_error.empty()) return Status::Error(last_error);
  const std::string vidpid =
      Hex4(selector_.vendor_id) + ":" + (selector_.product_id ? Hex4(selector_.product_id) : "*");
  return Status::Error(selector_.Describe() + ": no such device (" + std::to_string(candidates) +
                       " matching VID:PID " + vidpid + " among " + std::to_string(list.count) +
                       " USB devices)");
}

Status UsbBulkStream::Reopen() {
  return OpenDevice();
}

Status UsbBulkStream::SetBaud(uint32_t baud) {
  if (!IsSupportedBaud(baud)) {
    return Status::Error(name_ + ": unsupported baud rate " + std::to_string(baud));
  }
  return Status::Ok();
}

Result<size_t> UsbBulkStream::Read(std::span<uint8_t> buffer, int64_t timeout_ns,
                                   MonoTime* capture) {
  if (!handle_) return Status::Error(name_ + ": device not open");
  if (staged_begin_ == staged_end_) {
    int transferred = 0;
    // libusb: 0 means no timeout, so wait at least 1 ms.
    const unsigned timeout_ms =
        static_cast<unsigned>(std::max<int64_t>(1, (timeout_ns + 999'999) / 1'000'000));
    const int rc =
        libusb_bulk_transfer(handle_, endpoints_.in, staging_.data(),
                             static_cast<int>(staging_.size()), &transferred, timeout_ms);
    *capture = MonotonicNow();
    if (rc != 0 && rc != LIBUSB_ERROR_TIMEOUT && rc != LIBUSB_ERROR_INTERRUPTED) {
      const Status st = Status::Error(name_ + ": bulk read: " + UsbError(rc));
      if (IsGone(rc) || rc == LIBUSB_ERROR_OVERFLOW) Close();
      if (transferred <= 0) return st;
    }
    staged_begin_ = 0;
    staged_end_ = static_cast<size_t>(std::max(0, transferred));
  } else {
    *capture = MonotonicNow();
  }
  const size_t n = std::min(buffer.size(), staged_end_ - staged_begin_);
  std::memcpy(buffer.data(), staging_.data() + staged_begin_, n);
  staged_begin_ += n;
  return n;
}

Status UsbBulkStream::Write(std::span<const uint8_t> data) {
  if (!handle_) return Status::Error(name_ + ": device not open");
  size_t done = 0;
  while (done < data.size()) {
    int transferred = 0;
    const int rc =
        libusb_bulk_transfer(handle_, endpoints_.out, const_cast<uint8_t*>(data.data() + done),
                             static_cast<int>(data.size() - done), &transferred, kWriteTimeoutMs);
    if (transferred > 0) done += static_cast<size_t>(transferred);
    if (rc == 0) continue;
    if (rc == LIBUSB_ERROR_TIMEOUT && transferred > 0) continue;
    const Status st = Status::Error(name_ + ": bulk write: " + UsbError(rc));
    if (IsGone(rc)) Close();
    return st;
  }
  return Status::Ok();
}

}  // namespace dgkit::hal
