#include "dgkit/common/crc32c.hpp"

#include <array>

#if defined(__x86_64__) || defined(__i386__)
#include <nmmintrin.h>
#define DGKIT_CRC32C_X86 1
#endif

namespace dgkit {
namespace {

constexpr uint32_t kPolyReflected = 0x82F63B78u;

// Slicing-by-8 tables: kTables[0] is the classic byte table; kTables[k][b] is the CRC register
// after feeding byte b followed by k zero bytes, so 8 bytes are folded with 8 lookups.
using Tables = std::array<std::array<uint32_t, 256>, 8>;

constexpr Tables MakeTables() {
  Tables t{};
  for (uint32_t b = 0; b < 256; ++b) {
    uint32_t c = b;
    for (int i = 0; i < 8; ++i) c = (c >> 1) ^ ((c & 1u) ? kPolyReflected : 0u);
    t[0][b] = c;
  }
  for (size_t k = 1; k < 8; ++k) {
    for (uint32_t b = 0; b < 256; ++b) t[k][b] = (t[k - 1][b] >> 8) ^ t[0][t[k - 1][b] & 0xFFu];
  }
  return t;
}

constexpr Tables kTables = MakeTables();

// The register (not inverted) form of the update.
uint32_t PortableUpdate(uint32_t reg, const uint8_t* p, size_t n) {
  while (n >= 8) {
    // Little-endian assembly of the word, whatever the host order.
    const uint32_t lo = (static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 |
                         static_cast<uint32_t>(p[2]) << 16 | static_cast<uint32_t>(p[3]) << 24) ^
                        reg;
    const uint32_t hi = static_cast<uint32_t>(p[4]) | static_cast<uint32_t>(p[5]) << 8 |
                        static_cast<uint32_t>(p[6]) << 16 | static_cast<uint32_t>(p[7]) << 24;
    reg = kTables[7][lo & 0xFFu] ^ kTables[6][(lo >> 8) & 0xFFu] ^ kTables[5][(lo >> 16) & 0xFFu] ^
          kTables[4][lo >> 24] ^ kTables[3][hi & 0xFFu] ^ kTables[2][(hi >> 8) & 0xFFu] ^
          kTables[1][(hi >> 16) & 0xFFu] ^ kTables[0][hi >> 24];
    p += 8;
    n -= 8;
  }
  while (n-- > 0) reg = (reg >> 8) ^ kTables[0][(reg ^ *p++) & 0xFFu];
  return reg;
}

#if DGKIT_CRC32C_X86
__attribute__((target("sse4.2"))) uint32_t HardwareUpdate(uint32_t reg, const uint8_t* p,
                                                          size_t n) {
  // Unaligned 8-byte loads cost nothing extra on the cores that have SSE4.2; short records
  // (the common case) would lose more to an alignment prologue than they gain.
#if defined(__x86_64__)
  uint64_t reg64 = reg;
  while (n >= 8) {
    uint64_t word;
    __builtin_memcpy(&word, p, 8);  // x86 is little-endian, as the CRC's byte order wants
    reg64 = _mm_crc32_u64(reg64, word);
    p += 8;
    n -= 8;
  }
  reg = static_cast<uint32_t>(reg64);
#endif
  while (n >= 4) {
    uint32_t word;
    __builtin_memcpy(&word, p, 4);
    reg = _mm_crc32_u32(reg, word);
    p += 4;
    n -= 4;
  }
  if (n >= 2) {
    uint16_t half;
    __builtin_memcpy(&half, p, 2);
    reg = _mm_crc32_u16(reg, half);
    p += 2;
    n -= 2;
  }
  if (n > 0) reg = _mm_crc32_u8(reg, *p);
  return reg;
}

bool DetectHardware() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("sse4.2");
}
#endif

using UpdateFn = uint32_t (*)(uint32_t, const uint8_t*, size_t);

UpdateFn SelectUpdate() {
#if DGKIT_CRC32C_X86
  if (DetectHardware()) return &HardwareUpdate;
#endif
  return &PortableUpdate;
}

}  // namespace

bool Crc32cHardwareAvailable() {
#if DGKIT_CRC32C_X86
  static const bool available = DetectHardware();
  return available;
#else
  return false;
#endif
}

uint32_t Crc32c(const uint8_t* data, size_t size, uint32_t crc) {
  static const UpdateFn update = SelectUpdate();
  return ~update(~crc, data, size);
}

uint32_t Crc32cPortable(const uint8_t* data, size_t size, uint32_t crc) {
  return ~PortableUpdate(~crc, data, size);
}

uint32_t Crc32cHardware(const uint8_t* data, size_t size, uint32_t crc) {
#if DGKIT_CRC32C_X86
  if (Crc32cHardwareAvailable()) return ~HardwareUpdate(~crc, data, size);
#endif
  return Crc32cPortable(data, size, crc);
}

}  // namespace dgkit
