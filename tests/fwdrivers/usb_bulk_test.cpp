// The libusb bulk backend (hal/usb_bulk.hpp): what runs without a device (libusb, enumeration,
// endpoint choice from descriptors, the "no such device" message) and a device test that skips
// with the reason when no u-blox is on the USB.
#include "dgkit/hal/usb_bulk.hpp"

#include <gtest/gtest.h>
#include <libusb-1.0/libusb.h>

#include <algorithm>
#include <chrono>

namespace dgkit::hal {
namespace {

libusb_endpoint_descriptor Endpoint(uint8_t address, uint8_t type, uint16_t max_packet) {
  libusb_endpoint_descriptor e{};
  e.bLength = LIBUSB_DT_ENDPOINT_SIZE;
  e.bDescriptorType = LIBUSB_DT_ENDPOINT;
  e.bEndpointAddress = address;
  e.bmAttributes = type;
  e.wMaxPacketSize = max_packet;
  return e;
}

libusb_interface_descriptor Interface(uint8_t number, uint8_t cls,
                                      const std::vector<libusb_endpoint_descriptor>& eps) {
  libusb_interface_descriptor d{};
  d.bLength = LIBUSB_DT_INTERFACE_SIZE;
  d.bDescriptorType = LIBUSB_DT_INTERFACE;
  d.bInterfaceNumber = number;
  d.bInterfaceClass = cls;
  d.bNumEndpoints = static_cast<uint8_t>(eps.size());
  d.endpoint = eps.data();
  return d;
}

// A configuration of interfaces that each have one alternate setting.
struct Config {
  std::vector<std::vector<libusb_endpoint_descriptor>> endpoints;
  std::vector<libusb_interface_descriptor> alts;
  std::vector<libusb_interface> interfaces;
  libusb_config_descriptor config{};

  Config(const std::vector<std::pair<uint8_t, std::vector<libusb_endpoint_descriptor>>>& spec) {
    endpoints.reserve(spec.size());
    for (const auto& s : spec) endpoints.push_back(s.second);
    for (size_t i = 0; i < spec.size(); ++i) {
      alts.push_back(Interface(static_cast<uint8_t>(i), spec[i].first, endpoints[i]));
    }
    for (const libusb_interface_descriptor& a : alts) interfaces.push_back({&a, 1});
    config.bNumInterfaces = static_cast<uint8_t>(interfaces.size());
    config.interface = interfaces.data();
  }
};

TEST(UsbBulk, CdcAcmLayoutOfAUbloxReceiver) {
  // As a u-blox M8 enumerates: interface 0 communications (interrupt IN 0x83), interface 1 CDC
  // data (bulk IN 0x81, bulk OUT 0x01), full speed, 64-byte packets.
  Config c({{0x02, {Endpoint(0x83, LIBUSB_TRANSFER_TYPE_INTERRUPT, 8)}},
            {0x0A,
             {Endpoint(0x81, LIBUSB_TRANSFER_TYPE_BULK, 64),
              Endpoint(0x01, LIBUSB_TRANSFER_TYPE_BULK, 64)}}});
  auto ep = FindCdcDataEndpoints(c.config);
  ASSERT_TRUE(ep.ok()) << ep.message();
  EXPECT_EQ(ep->data_interface, 1);
  EXPECT_EQ(ep->control_interface, 0);
  EXPECT_EQ(ep->in, 0x81);
  EXPECT_EQ(ep->out, 0x01);
  EXPECT_EQ(ep->in_max_packet, 64);
}

TEST(UsbBulk, PrefersTheCdcDataInterfaceOverOtherBulkInterfaces) {
  // A vendor interface with bulk endpoints first (e.g. a debug port), the CDC data one after.
  Config c({{0xFF,
             {Endpoint(0x84, LIBUSB_TRANSFER_TYPE_BULK, 512),
              Endpoint(0x04, LIBUSB_TRANSFER_TYPE_BULK, 512)}},
            {0x02, {Endpoint(0x83, LIBUSB_TRANSFER_TYPE_INTERRUPT, 8)}},
            {0x0A,
             {Endpoint(0x02, LIBUSB_TRANSFER_TYPE_BULK, 64),
              Endpoint(0x82, LIBUSB_TRANSFER_TYPE_BULK, 64)}}});
  auto ep = FindCdcDataEndpoints(c.config);
  ASSERT_TRUE(ep.ok()) << ep.message();
  EXPECT_EQ(ep->data_interface, 2);
  EXPECT_EQ(ep->control_interface, 1);
  EXPECT_EQ(ep->in, 0x82);
  EXPECT_EQ(ep->out, 0x02);
}

TEST(UsbBulk, FallsBackToAVendorBulkPairAndRejectsADescriptorWithoutOne) {
  Config vendor({{0xFF,
                  {Endpoint(0x81, LIBUSB_TRANSFER_TYPE_BULK, 512),
                   Endpoint(0x02, LIBUSB_TRANSFER_TYPE_BULK, 512)}}});
  auto ep = FindCdcDataEndpoints(vendor.config);
  ASSERT_TRUE(ep.ok()) << ep.message();
  EXPECT_EQ(ep->data_interface, 0);
  EXPECT_EQ(ep->control_interface, -1);
  EXPECT_EQ(ep->in_max_packet, 512);

  Config in_only({{0x0A, {Endpoint(0x81, LIBUSB_TRANSFER_TYPE_BULK, 64)}},
                  {0x03, {Endpoint(0x82, LIBUSB_TRANSFER_TYPE_INTERRUPT, 8)}}});
  auto bad = FindCdcDataEndpoints(in_only.config);
  ASSERT_FALSE(bad.ok());
  EXPECT_EQ(bad.message(), "no interface with a bulk IN and a bulk OUT endpoint (2 interfaces)");
}

TEST(UsbBulk, LibusbInitialisesAndEnumerates) {
  auto list = ListUsbDevices();
  ASSERT_TRUE(list.ok()) << list.message();
  for (const std::string& d : *list) {
    EXPECT_EQ(d.size(), 9u) << d;  // "vvvv:pppp"
    EXPECT_EQ(d[4], ':') << d;
  }
}

TEST(UsbBulk, AnAbsentDeviceIsNoSuchDeviceNamingVidPid) {
  auto list = ListUsbDevices();
  ASSERT_TRUE(list.ok()) << list.message();
  UsbDeviceSelector sel;
  sel.product_id = 0xfffe;  // no u-blox product has this id
  ASSERT_EQ(std::count(list->begin(), list->end(), "1546:fffe"), 0);
  auto s = UsbBulkStream::Open(sel);
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message(), "usb 1546:fffe: no such device (0 matching VID:PID 1546:fffe among " +
                             std::to_string(list->size()) + " USB devices)");
  sel.serial = "XYZ";
  auto by_serial = UsbBulkStream::Open(sel);
  ASSERT_FALSE(by_serial.ok());
  EXPECT_EQ(by_serial.message().rfind("usb 1546:fffe serial XYZ: no such device", 0), 0u)
      << by_serial.message();
  EXPECT_EQ(sel.Describe(), "usb 1546:fffe serial XYZ");
  EXPECT_EQ(UsbDeviceSelector{}.Describe(), "usb 1546:*");
}

// Device test: a u-blox receiver on USB answers a MON-VER poll over the bulk endpoints.
TEST(UsbBulkDevice, UbloxAnswersMonVerOverBulkEndpoints) {
  auto list = ListUsbDevices();
  ASSERT_TRUE(list.ok()) << list.message();
  const bool present = std::any_of(list->begin(), list->end(),
                                   [](const std::string& d) { return d.rfind("1546:", 0) == 0; });
  if (!present) {
    GTEST_SKIP() << "no u-blox receiver (USB VID 1546) attached; libusb sees " << list->size()
                 << " USB devices";
  }
  auto s = UsbBulkStream::Open(UsbDeviceSelector{});
  ASSERT_TRUE(s.ok()) << s.message();
  const uint8_t mon_ver_poll[] = {0xB5, 0x62, 0x0A, 0x04, 0x00, 0x00, 0x0E, 0x34};
  ASSERT_TRUE((*s)->Write(mon_ver_poll).ok());
  std::vector<uint8_t> got;
  std::vector<uint8_t> buf(4096);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(3);
  const uint8_t header[] = {0xB5, 0x62, 0x0A, 0x04};
  bool found = false;
  while (!found && std::chrono::steady_clock::now() < deadline) {
    MonoTime capture;
    auto n = (*s)->Read(buf, 200'000'000, &capture);
    ASSERT_TRUE(n.ok()) << n.message();
    got.insert(got.end(), buf.begin(), buf.begin() + static_cast<ptrdiff_t>(*n));
    found = std::search(got.begin(), got.end(), std::begin(header), std::end(header)) != got.end();
  }
  EXPECT_TRUE(found) << "no MON-VER answer in 3 s; " << got.size() << " bytes read";
}

}  // namespace
}  // namespace dgkit::hal
