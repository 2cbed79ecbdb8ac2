#pragma once
// Lock-free single-producer single-consumer ring, the way telemetry leaves the control loop.
#include <array>
#include <atomic>
#include <cstddef>
#include <type_traits>

namespace juggler::hal {

/// Fixed-capacity ring of trivially copyable `T`. `push` is called by one producer thread (the
/// loop) and never blocks or allocates: when full it drops the item and counts it. `pop` is called
/// by one consumer thread.
template <typename T, std::size_t Capacity>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>);
  static_assert((Capacity & (Capacity - 1)) == 0, "capacity must be a power of two");

 public:
  /// Producer only. Returns false (and counts a drop) when the ring is full.
  bool push(const T& item) noexcept {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_.load(std::memory_order_acquire) == Capacity) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head & (Capacity - 1)] = item;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Producer only. True when a push now would drop (a lossless producer waits on this).
  [[nodiscard]] bool full() const noexcept {
    return head_.load(std::memory_order_relaxed) - tail_.load(std::memory_order_acquire) ==
           Capacity;
  }

  /// Consumer only. Returns false when empty.
  bool pop(T& out) noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    out = slots_[tail & (Capacity - 1)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Items dropped because the consumer fell behind. Any thread.
  [[nodiscard]] std::size_t dropped() const noexcept {
    return dropped_.load(std::memory_order_relaxed);
  }

 private:
  std::array<T, Capacity> slots_{};
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  std::atomic<std::size_t> dropped_{0};
};

}  // namespace juggler::hal
