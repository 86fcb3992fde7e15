// CRC-32C (Castagnoli; reflected polynomial 0x82F63B78, init and final XOR 0xFFFFFFFF), the
// checksum of the dgkit log format (docs/log-format.md, section 2). Check value: "123456789"
// gives 0xE3069283.
//
// Crc32c() picks at run time the fastest path this CPU has: the SSE4.2 `crc32` instruction on
// x86, else a portable slicing-by-8 table. Both paths are exposed so that tests can compare them.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>

namespace dgkit {

// CRC-32C of data, continuing from `crc`, the CRC of the bytes before (0 for none): so
// Crc32c(b, Crc32c(a)) == Crc32c(a followed by b).
uint32_t Crc32c(const uint8_t* data, size_t size, uint32_t crc = 0);
inline uint32_t Crc32c(std::span<const uint8_t> data, uint32_t crc = 0) {
  return Crc32c(data.data(), data.size(), crc);
}

// The portable slicing-by-8 path (any CPU).
uint32_t Crc32cPortable(const uint8_t* data, size_t size, uint32_t crc = 0);
// True when this CPU has the SSE4.2 crc32 instruction and Crc32c() uses it.
bool Crc32cHardwareAvailable();
// The SSE4.2 path; only call it when Crc32cHardwareAvailable(). On other CPUs it falls back to
// the portable path.
uint32_t Crc32cHardware(const uint8_t* data, size_t size, uint32_t crc = 0);

}  // namespace dgkit
