// A lock-free single-producer single-consumer queue of fixed capacity: how a 1 kHz control
// loop hands its events (CollisionPipeline's CollisionEvent) to a thread that logs, publishes or
// plots them, without a lock, an allocation or a system call on the loop's side. One thread
// pushes, one other thread pops; neither ever waits for the other.
#pragma once

#include <array>
#include <atomic>
#include <cstddef>
#include <utility>

namespace proprio {

/// A ring of Capacity − 1 usable slots (one stays empty to tell full from empty).
/// @tparam T the element: copy-assignable; a type without heap members (CollisionEvent) keeps
///   push() allocation-free
/// @tparam Capacity the number of slots, a power of two ≥ 2
template <typename T, std::size_t Capacity>
class SpscQueue {
  static_assert(Capacity >= 2 && (Capacity & (Capacity - 1)) == 0,
                "SpscQueue: Capacity must be a power of two of at least 2");

 public:
  /// The producer: copies `value` in. Wait-free.
  /// @param value the element
  /// @return false when the queue is full (the element is dropped: count it, see dropped())
  bool push(const T& value) noexcept(noexcept(std::declval<T&>() = value)) {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    const std::size_t next = (head + 1) & (Capacity - 1);
    if (next == tail_.load(std::memory_order_acquire)) {
      dropped_.fetch_add(1, std::memory_order_relaxed);
      return false;
    }
    slots_[head] = value;
    head_.store(next, std::memory_order_release);
    return true;
  }
  /// The consumer: moves the oldest element out. Wait-free.
  /// @param[out] value the element, when there was one
  /// @return false when the queue was empty
  bool pop(T& value) noexcept(noexcept(value = std::declval<T&>())) {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_.load(std::memory_order_acquire)) return false;
    value = slots_[tail];
    tail_.store((tail + 1) & (Capacity - 1), std::memory_order_release);
    return true;
  }
  /// @return whether it holds nothing (a snapshot: the other thread may change it)
  bool empty() const noexcept {
    return head_.load(std::memory_order_acquire) == tail_.load(std::memory_order_acquire);
  }
  /// @return how many pushes found it full
  std::size_t dropped() const noexcept { return dropped_.load(std::memory_order_relaxed); }
  /// @return the most elements it holds at once
  static constexpr std::size_t capacity() { return Capacity - 1; }

 private:
  std::array<T, Capacity> slots_{};
  // Each index on its own cache line: the producer writes head_, the consumer tail_.
  alignas(64) std::atomic<std::size_t> head_{0};
  alignas(64) std::atomic<std::size_t> tail_{0};
  alignas(64) std::atomic<std::size_t> dropped_{0};
};

}  // namespace proprio
