#pragma once
/// @file spsc_ring.hpp
/// A bounded single-producer/single-consumer ring buffer of trivially copyable
/// values. All storage is allocated once in the constructor; try_push() and
/// try_pop() never allocate, lock or wait, so the producer side can sit inside
/// a real-time loop. One thread may push and one other thread may pop.
///
/// Indices grow monotonically (64-bit: no wrap in practice); slot = index mod
/// capacity with a power-of-two capacity. The producer publishes a slot with a
/// release store of `head_`, the consumer frees it with a release store of
/// `tail_` (Lamport's queue with C++11 acquire/release ordering).

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>

namespace bb {

template <class T>
class SpscRing {
  static_assert(std::is_trivially_copyable_v<T>, "SpscRing holds trivially copyable values");

 public:
  /// @param min_capacity number of slots wanted; rounded up to a power of two.
  /// @throws std::invalid_argument if min_capacity is 0 or above 2^30.
  explicit SpscRing(std::size_t min_capacity) {
    if (min_capacity == 0 || min_capacity > (std::size_t{1} << 30))
      throw std::invalid_argument("SpscRing: capacity must be in [1, 2^30]");
    capacity_ = std::bit_ceil(min_capacity);
    mask_ = capacity_ - 1;
    slots_ = std::make_unique<T[]>(capacity_);
  }

  [[nodiscard]] std::size_t capacity() const { return capacity_; }

  /// Producer: copies `v` in; false (and nothing changed) when the ring is full.
  bool try_push(const T& v) {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= capacity_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= capacity_) return false;
    }
    slots_[static_cast<std::size_t>(head & mask_)] = v;
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  /// Consumer: moves the oldest value to `out`; false when the ring is empty.
  bool try_pop(T& out) {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    out = slots_[static_cast<std::size_t>(tail & mask_)];
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  /// Either side: number of values in the ring at some instant during the call.
  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }

 private:
  static constexpr std::size_t kLine = 64;  // keep the two indices on separate cache lines
  std::size_t capacity_ = 0;
  std::size_t mask_ = 0;
  std::unique_ptr<T[]> slots_;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};  // written by the producer
  std::uint64_t cached_tail_ = 0;                      // producer's copy of tail_
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};  // written by the consumer
  std::uint64_t cached_head_ = 0;                      // consumer's copy of head_
};

}  // namespace bb
