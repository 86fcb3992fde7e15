// CRC-32C against published test vectors (the CRC catalogue's check value and RFC 3720
// appendix B.4) and a bit-by-bit reference, on both the portable and the SSE4.2 path.
#include "dgkit/common/crc32c.hpp"

#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <string_view>
#include <vector>

namespace dgkit {
namespace {

// The definition itself, one bit at a time (docs/log-format.md, section 2).
uint32_t BitwiseCrc32c(const uint8_t* p, size_t n) {
  uint32_t crc = 0xFFFFFFFFu;
  for (size_t i = 0; i < n; ++i) {
    crc ^= p[i];
    for (int k = 0; k < 8; ++k) crc = (crc >> 1) ^ ((crc & 1u) ? 0x82F63B78u : 0u);
  }
  return crc ^ 0xFFFFFFFFu;
}

using CrcFn = uint32_t (*)(const uint8_t*, size_t, uint32_t);

struct Path {
  const char* name;
  CrcFn fn;
};

class Crc32cPaths : public ::testing::TestWithParam<Path> {
 protected:
  void SetUp() override {
    if (GetParam().fn == &Crc32cHardware && !Crc32cHardwareAvailable()) {
      GTEST_SKIP() << "this CPU has no SSE4.2 crc32 instruction";
    }
  }
  uint32_t Crc(const std::vector<uint8_t>& v, uint32_t init = 0) {
    return GetParam().fn(v.data(), v.size(), init);
  }
};

TEST_P(Crc32cPaths, CheckValue) {
  const std::string_view s = "123456789";
  EXPECT_EQ(GetParam().fn(reinterpret_cast<const uint8_t*>(s.data()), s.size(), 0), 0xE3069283u);
}

TEST_P(Crc32cPaths, Rfc3720Vectors) {
  std::vector<uint8_t> v(32, 0x00);
  EXPECT_EQ(Crc(v), 0x8A9136AAu);
  std::fill(v.begin(), v.end(), 0xFF);
  EXPECT_EQ(Crc(v), 0x62A8AB43u);
  for (int i = 0; i < 32; ++i) v[i] = static_cast<uint8_t>(i);
  EXPECT_EQ(Crc(v), 0x46DD794Eu);
  for (int i = 0; i < 32; ++i) v[i] = static_cast<uint8_t>(31 - i);
  EXPECT_EQ(Crc(v), 0x113FDB5Cu);
}

TEST_P(Crc32cPaths, EmptyInput) {
  EXPECT_EQ(GetParam().fn(nullptr, 0, 0), 0u);
  EXPECT_EQ(GetParam().fn(nullptr, 0, 0x12345678u), 0x12345678u);
}

TEST_P(Crc32cPaths, MatchesBitwiseAtEveryLengthAndAlignment) {
  std::mt19937 rng(12345);
  std::vector<uint8_t> buf(4096 + 16);
  for (auto& b : buf) b = static_cast<uint8_t>(rng());
  for (size_t align = 0; align < 8; ++align) {
    for (size_t n = 0; n <= 300; ++n) {
      ASSERT_EQ(GetParam().fn(buf.data() + align, n, 0), BitwiseCrc32c(buf.data() + align, n))
          << "length " << n << " alignment " << align;
    }
  }
  EXPECT_EQ(GetParam().fn(buf.data() + 3, 4096, 0), BitwiseCrc32c(buf.data() + 3, 4096));
}

TEST_P(Crc32cPaths, ContinuationEqualsWhole) {
  std::mt19937 rng(777);
  std::vector<uint8_t> buf(1000);
  for (auto& b : buf) b = static_cast<uint8_t>(rng());
  const uint32_t whole = BitwiseCrc32c(buf.data(), buf.size());
  for (size_t split : {0, 1, 7, 8, 18, 500, 999, 1000}) {
    const uint32_t a = GetParam().fn(buf.data(), split, 0);
    EXPECT_EQ(GetParam().fn(buf.data() + split, buf.size() - split, a), whole) << split;
  }
}

INSTANTIATE_TEST_SUITE_P(
    Crc32c, Crc32cPaths,
    ::testing::Values(Path{"portable", &Crc32cPortable}, Path{"hardware", &Crc32cHardware},
                      Path{"dispatch",
                           [](const uint8_t* p, size_t n, uint32_t c) { return Crc32c(p, n, c); }}),
    [](const auto& info) { return std::string(info.param.name); });

#if defined(__x86_64__) || defined(__i386__)
TEST(Crc32c, HardwareDetectionMatchesCpu) {
  __builtin_cpu_init();
  EXPECT_EQ(Crc32cHardwareAvailable(), static_cast<bool>(__builtin_cpu_supports("sse4.2")));
}
#endif

}  // namespace
}  // namespace dgkit
