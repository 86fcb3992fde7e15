// Internal to the u-blox emulator: tells whether a byte stream is between UBX frames, so that
// the emulator's answers are never spliced into the middle of a measurement frame. Follows the
// sync and length fields only (no checksum): a frame counts as delivered when its declared length
// has passed; a length above ubx::kMaxPayloadBytes is not a frame.
#pragma once

#include <cstdint>
#include <span>

#include "dgkit/common/ubx.hpp"

namespace dgkit::hal::internal {

class UbxBoundaryTracker {
 public:
  void Push(std::span<const uint8_t> data) {
    for (const uint8_t b : data) Step(b);
  }
  bool at_boundary() const { return state_ == State::kIdle; }
  void Reset() { state_ = State::kIdle; }

 private:
  enum class State { kIdle, kSync2, kHeader, kBody };
  void Step(uint8_t b) {
    switch (state_) {
      case State::kIdle:
        if (b == ubx::kSync1) state_ = State::kSync2;
        break;
      case State::kSync2:
        state_ =
            b == ubx::kSync2 ? State::kHeader : (b == ubx::kSync1 ? State::kSync2 : State::kIdle);
        header_ = 0;
        break;
      case State::kHeader:
        head_[header_++] = b;
        if (header_ == 4) {
          const size_t len = head_[2] | (head_[3] << 8);
          if (len > ubx::kMaxPayloadBytes) {
            state_ = State::kIdle;
          } else {
            remaining_ = len + 2;  // payload + checksum
            state_ = State::kBody;
          }
        }
        break;
      case State::kBody:
        if (--remaining_ == 0) state_ = State::kIdle;
        break;
    }
  }
  State state_ = State::kIdle;
  uint8_t head_[4] = {};
  int header_ = 0;
  size_t remaining_ = 0;
};

}  // namespace dgkit::hal::internal
