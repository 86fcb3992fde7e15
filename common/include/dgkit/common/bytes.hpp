// Reading and writing fixed-width integers and IEEE floats at byte positions, little- or
// big-endian, without alignment assumptions or undefined behaviour. One place for this in dgkit.
#pragma once

#include <bit>
#include <cstdint>
#include <cstring>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

namespace dgkit::bytes {

template <typename T>
concept Scalar = std::is_arithmetic_v<T>;

// Value of type T stored little-endian at p.
template <Scalar T>
T LoadLE(const uint8_t* p) {
  using U = std::conditional_t<
      sizeof(T) == 1, uint8_t,
      std::conditional_t<sizeof(T) == 2, uint16_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  U u = 0;
  for (size_t i = 0; i < sizeof(T); ++i) u |= static_cast<U>(static_cast<U>(p[i]) << (8 * i));
  return std::bit_cast<T>(u);
}

// Value of type T stored big-endian at p.
template <Scalar T>
T LoadBE(const uint8_t* p) {
  using U = std::conditional_t<
      sizeof(T) == 1, uint8_t,
      std::conditional_t<sizeof(T) == 2, uint16_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  U u = 0;
  for (size_t i = 0; i < sizeof(T); ++i) u = static_cast<U>((u << 8) | p[i]);
  return std::bit_cast<T>(u);
}

template <Scalar T>
void StoreLE(uint8_t* p, T value) {
  using U = std::conditional_t<
      sizeof(T) == 1, uint8_t,
      std::conditional_t<sizeof(T) == 2, uint16_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  U u = std::bit_cast<U>(value);
  for (size_t i = 0; i < sizeof(T); ++i) p[i] = static_cast<uint8_t>(u >> (8 * i));
}

template <Scalar T>
void StoreBE(uint8_t* p, T value) {
  using U = std::conditional_t<
      sizeof(T) == 1, uint8_t,
      std::conditional_t<sizeof(T) == 2, uint16_t,
                         std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>>;
  U u = std::bit_cast<U>(value);
  for (size_t i = 0; i < sizeof(T); ++i) p[sizeof(T) - 1 - i] = static_cast<uint8_t>(u >> (8 * i));
}

// Appends value little-endian to out.
template <Scalar T>
void AppendLE(std::vector<uint8_t>& out, T value) {
  const size_t n = out.size();
  out.resize(n + sizeof(T));
  StoreLE(out.data() + n, value);
}

// Lower-case hex of the bytes, no separators ("b562...").
std::string ToHex(std::span<const uint8_t> data);

}  // namespace dgkit::bytes
