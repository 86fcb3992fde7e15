#include "dgkit/common/bytes.hpp"

#include <gtest/gtest.h>

namespace dgkit::bytes {
namespace {

TEST(Bytes, LittleAndBigEndianLoads) {
  const uint8_t b[8] = {0x01, 0x02, 0x03, 0x04, 0x05, 0x06, 0x07, 0x88};
  EXPECT_EQ(LoadLE<uint16_t>(b), 0x0201);
  EXPECT_EQ(LoadBE<uint16_t>(b), 0x0102);
  EXPECT_EQ(LoadLE<uint32_t>(b), 0x04030201u);
  EXPECT_EQ(LoadLE<uint64_t>(b), 0x8807060504030201ull);
  EXPECT_EQ(LoadLE<int8_t>(b + 7), static_cast<int8_t>(0x88));
  EXPECT_EQ(LoadBE<int16_t>(b + 6), 0x0788);
}

TEST(Bytes, FloatsRoundTrip) {
  uint8_t b[8];
  StoreLE(b, 3.25);
  EXPECT_EQ(LoadLE<double>(b), 3.25);
  StoreBE(b, -1.5f);
  EXPECT_EQ(LoadBE<float>(b), -1.5f);
  // IEEE 754: 1.0f is 0x3f800000.
  StoreLE(b, 1.0f);
  EXPECT_EQ(LoadLE<uint32_t>(b), 0x3f800000u);
}

TEST(Bytes, AppendAndHex) {
  std::vector<uint8_t> v;
  AppendLE<uint16_t>(v, 0x62b5);
  AppendLE<int32_t>(v, -2);
  EXPECT_EQ(ToHex(v), "b562feffffff");
}

}  // namespace
}  // namespace dgkit::bytes
