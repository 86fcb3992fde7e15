// A bounded single-producer / single-consumer ring of fixed-size slots (design guide, "Firmware
// shape"): one device thread pushes, the writer thread pops, no locks and no allocation after
// construction. A push into a full ring fails and is counted (the record is lost and the loss is
// logged by the caller as a ring overflow: nothing is lost silently).
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <type_traits>

namespace dgkit::firmware {

template <typename T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "slots are copied as plain bytes");

 public:
  // capacity is rounded up to a power of two (>= 2).
  explicit SpscRing(size_t capacity) {
    size_t c = 2;
    while (c < capacity) c <<= 1;
    mask_ = c - 1;
    slots_ = std::make_unique<T[]>(c);
  }

  size_t capacity() const { return mask_ + 1; }

  // Producer side. False (and counted) when the ring is full.
  bool TryPush(const T& value) {
    T* slot = PrepareSlot();
    if (!slot) return false;
    *slot = value;
    Commit();
    return true;
  }

  // Producer side, in place: the slot the next push fills, or nullptr (counted) when full. Fill
  // it, then Commit(). Avoids building the element elsewhere and copying it in.
  T* PrepareSlot() {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ > mask_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ > mask_) {
        overflows_.fetch_add(1, std::memory_order_relaxed);
        return nullptr;
      }
    }
    return &slots_[head & mask_];
  }
  void Commit() {
    head_.store(head_.load(std::memory_order_relaxed) + 1, std::memory_order_release);
  }

  // Consumer side: the oldest element, without removing it; nullptr when empty.
  const T* Front() {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) return nullptr;
    }
    return &slots_[tail & mask_];
  }
  // Consumer side: removes the element Front() returned.
  void Pop() { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  bool TryPop(T* out) {
    const T* f = Front();
    if (!f) return false;
    *out = *f;
    Pop();
    return true;
  }

  // Pushes that failed because the ring was full (any thread may read it).
  uint64_t overflows() const { return overflows_.load(std::memory_order_relaxed); }
  // Elements currently queued (approximate while the other side runs).
  size_t size() const {
    return static_cast<size_t>(head_.load(std::memory_order_acquire) -
                               tail_.load(std::memory_order_acquire));
  }

 private:
  static constexpr size_t kLine = 64;  // keep the two sides' indices on separate cache lines
  alignas(kLine) std::atomic<uint64_t> head_{0};
  uint64_t tail_cache_ = 0;  // producer's copy of tail_
  alignas(kLine) std::atomic<uint64_t> tail_{0};
  uint64_t head_cache_ = 0;  // consumer's copy of head_
  alignas(kLine) std::atomic<uint64_t> overflows_{0};
  size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
};

}  // namespace dgkit::firmware
