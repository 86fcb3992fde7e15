// Internal to hal/: the one table between baud rates and termios speed constants, for the termios
// stream and the pty emulator.
#pragma once

#include <termios.h>

#include <array>
#include <cstdint>
#include <utility>

namespace dgkit::hal::internal {

inline constexpr std::array<std::pair<uint32_t, speed_t>, 8> kTermiosSpeeds{{
    {9600, B9600},
    {19200, B19200},
    {38400, B38400},
    {57600, B57600},
    {115200, B115200},
    {230400, B230400},
    {460800, B460800},
    {921600, B921600},
}};

// B0 for a baud rate dgkit does not support.
inline speed_t SpeedConstant(uint32_t baud) {
  for (const auto& [b, s] : kTermiosSpeeds) {
    if (b == baud) return s;
  }
  return B0;
}

// 0 for a speed constant outside the table.
inline uint32_t BaudOfSpeed(speed_t speed) {
  for (const auto& [b, s] : kTermiosSpeeds) {
    if (s == speed) return b;
  }
  return 0;
}

}  // namespace dgkit::hal::internal
