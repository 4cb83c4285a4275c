// Single-producer / single-consumer hand-overs between the LCM threads and the control thread.
// Lock-free and wait-free on both sides, no allocation after construction, never blocking.
#pragma once

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <stdexcept>

namespace quadctl {

constexpr std::size_t kCacheLineSize = 64;

// The latest value of a T (triple buffer). The writer always owns one buffer to fill, the reader
// one to read, and the third sits in the middle. write() fills the writer's buffer and swaps it
// with the middle one (marked fresh); read() swaps the middle one in when fresh. The reader always
// gets the newest complete value (older ones may be skipped), never a torn one.
// One writer thread and one reader thread.
template <class T>
class LatestValue {
 public:
  LatestValue() = default;
  explicit LatestValue(const T& initial) {
    for (auto& b : buffers_) b.value = initial;
  }
  LatestValue(const LatestValue&) = delete;
  LatestValue& operator=(const LatestValue&) = delete;

  // --- writer ---
  // Fill write_buffer() in place, then publish(); or write(v) for both.
  T& write_buffer() { return buffers_[back_].value; }
  void publish() {
    // release: the filled buffer is visible to the reader that picks it up; acquire: the buffer we
    // get back is one the reader has finished with.
    back_ = state_.exchange(static_cast<uint8_t>(back_ | kFresh), std::memory_order_acq_rel) & kIndex;
  }
  void write(const T& v) {
    write_buffer() = v;
    publish();
  }

  // --- reader ---
  // Copies the latest value into `out` (the initial value until the first write); returns true if
  // it is newer than the one the previous read() returned.
  bool read(T& out) {
    const bool fresh = update();
    out = buffers_[front_].value;
    return fresh;
  }
  // Takes the newest value into read_buffer() if there is one; true if so.
  bool update() {
    if (!(state_.load(std::memory_order_relaxed) & kFresh)) return false;
    front_ = state_.exchange(front_, std::memory_order_acq_rel) & kIndex;
    return true;
  }
  const T& read_buffer() const { return buffers_[front_].value; }

 private:
  static constexpr uint8_t kIndex = 0x3, kFresh = 0x4;
  struct alignas(kCacheLineSize) Buffer {
    T value{};
  };
  Buffer buffers_[3];
  alignas(kCacheLineSize) std::atomic<uint8_t> state_{1};  // middle buffer index | kFresh
  alignas(kCacheLineSize) uint8_t back_ = 0;               // writer's buffer
  alignas(kCacheLineSize) uint8_t front_ = 2;              // reader's buffer
  static_assert(std::atomic<uint8_t>::is_always_lock_free);
};

// A bounded FIFO of T between one producer and one consumer thread. try_push() never blocks:
// when the ring is full it drops the new element, counts the drop and returns false. The
// storage is allocated once, in the constructor.
template <class T>
class SpscRing {
 public:
  explicit SpscRing(std::size_t capacity)
      : capacity_(capacity), slots_(capacity ? new T[capacity] : nullptr) {
    if (capacity == 0) throw std::invalid_argument("SpscRing: capacity must be > 0");
  }
  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;

  // --- producer ---
  // count_drop = false: the caller will try again (a full ring is then no loss, not counted).
  bool try_push(const T& v, bool count_drop = true) {
    const uint64_t tail = tail_.load(std::memory_order_relaxed);
    if (tail - head_cache_ >= capacity_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail - head_cache_ >= capacity_) {
        if (count_drop) dropped_.fetch_add(1, std::memory_order_relaxed);
        return false;
      }
    }
    slots_[tail % capacity_] = v;
    tail_.store(tail + 1, std::memory_order_release);
    return true;
  }

  // --- consumer ---
  bool try_pop(T& out) {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return false;
    }
    out = slots_[head % capacity_];
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  // The oldest element without removing it (nullptr if empty); valid until the next try_pop.
  const T* front() {
    const uint64_t head = head_.load(std::memory_order_relaxed);
    if (head == tail_cache_) {
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head == tail_cache_) return nullptr;
    }
    return &slots_[head % capacity_];
  }

  // --- either side ---
  std::size_t capacity() const { return capacity_; }
  // Elements waiting (exact only when neither side is busy).
  std::size_t size_approx() const {
    return static_cast<std::size_t>(tail_.load(std::memory_order_acquire) -
                                    head_.load(std::memory_order_acquire));
  }
  uint64_t dropped() const { return dropped_.load(std::memory_order_relaxed); }
  uint64_t pushed() const { return tail_.load(std::memory_order_relaxed); }

 private:
  const std::size_t capacity_;
  std::unique_ptr<T[]> slots_;
  // Monotonic counters (never wrap in practice): element i lives in slot i % capacity.
  alignas(kCacheLineSize) std::atomic<uint64_t> head_{0};  // next to pop (consumer writes)
  alignas(kCacheLineSize) std::atomic<uint64_t> tail_{0};  // next to push (producer writes)
  alignas(kCacheLineSize) uint64_t head_cache_ = 0;        // producer's copy of head_
  std::atomic<uint64_t> dropped_{0};
  alignas(kCacheLineSize) uint64_t tail_cache_ = 0;  // consumer's copy of tail_
  static_assert(std::atomic<uint64_t>::is_always_lock_free);
};

}  // namespace quadctl
