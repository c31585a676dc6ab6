#pragma once
/// @file slot_ring.hpp
/// A bounded single-producer/single-consumer ring of variable-length messages
/// in fixed-size slots, for the tick loop's side of the live server.
///
/// All storage (slots x slot_bytes) is allocated once in the constructor. The
/// producer claims the next free slot, writes the payload straight into it and
/// commits; only the bytes written are copied, never the whole slot. Neither
/// side allocates, locks or waits: a full ring makes try_claim() return
/// nullptr, and the caller counts the loss. Ordering as in io/spsc_ring.hpp
/// (Lamport's queue: the producer publishes with a release store of head_, the
/// consumer frees with a release store of tail_).

#include <atomic>
#include <bit>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <memory>
#include <stdexcept>

namespace bb::live {

class SlotRing {
 public:
  struct Header {
    std::uint32_t channel = 0;
    std::uint32_t size = 0;       ///< payload bytes
    std::uint64_t time_ns = 0;    ///< the producer's receive/log time
  };

  /// @param min_slots rounded up to a power of two, in [1, 2^20]
  /// @param payload_bytes largest payload one slot holds, in [1, 2^24]
  /// @throws std::invalid_argument outside those ranges
  SlotRing(std::size_t min_slots, std::size_t payload_bytes) : payload_bytes_(payload_bytes) {
    if (min_slots == 0 || min_slots > (std::size_t{1} << 20))
      throw std::invalid_argument("SlotRing: slot count must be in [1, 2^20]");
    if (payload_bytes == 0 || payload_bytes > (std::size_t{1} << 24))
      throw std::invalid_argument("SlotRing: slot payload must be in [1, 2^24] bytes");
    slots_ = std::bit_ceil(min_slots);
    mask_ = slots_ - 1;
    stride_ = (sizeof(Header) + payload_bytes + 15) / 16 * 16;
    storage_ = std::make_unique<unsigned char[]>(stride_ * slots_);
  }

  [[nodiscard]] std::size_t slots() const { return slots_; }
  [[nodiscard]] std::size_t payload_bytes() const { return payload_bytes_; }

  /// Producer: the payload area (payload_bytes() long) of the next free slot,
  /// or nullptr when the ring is full. Call commit() to publish it.
  unsigned char* try_claim() noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    if (head - cached_tail_ >= slots_) {
      cached_tail_ = tail_.load(std::memory_order_acquire);
      if (head - cached_tail_ >= slots_) return nullptr;
    }
    return slot(head) + sizeof(Header);
  }

  /// Producer: publishes the slot returned by the last try_claim().
  /// `size` must be <= payload_bytes().
  void commit(std::uint32_t channel, std::uint32_t size, std::uint64_t time_ns) noexcept {
    const std::uint64_t head = head_.load(std::memory_order_relaxed);
    const Header h{channel, size, time_ns};
    std::memcpy(slot(head), &h, sizeof h);
    head_.store(head + 1, std::memory_order_release);
  }

  /// Consumer: the oldest message, or false when empty. The pointers stay
  /// valid until pop().
  bool front(Header& header, const unsigned char*& payload) noexcept {
    const std::uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == cached_head_) {
      cached_head_ = head_.load(std::memory_order_acquire);
      if (tail == cached_head_) return false;
    }
    const unsigned char* s = slot(tail);
    std::memcpy(&header, s, sizeof header);
    payload = s + sizeof(Header);
    return true;
  }

  /// Consumer: frees the slot front() returned.
  void pop() noexcept { tail_.store(tail_.load(std::memory_order_relaxed) + 1, std::memory_order_release); }

  [[nodiscard]] std::size_t size() const {
    return static_cast<std::size_t>(head_.load(std::memory_order_acquire) - tail_.load(std::memory_order_acquire));
  }

 private:
  unsigned char* slot(std::uint64_t index) const noexcept { return storage_.get() + (index & mask_) * stride_; }

  static constexpr std::size_t kLine = 64;
  std::size_t payload_bytes_ = 0;
  std::size_t slots_ = 0;
  std::size_t mask_ = 0;
  std::size_t stride_ = 0;
  std::unique_ptr<unsigned char[]> storage_;
  alignas(kLine) std::atomic<std::uint64_t> head_{0};
  std::uint64_t cached_tail_ = 0;
  alignas(kLine) std::atomic<std::uint64_t> tail_{0};
  std::uint64_t cached_head_ = 0;
};

}  // namespace bb::live
