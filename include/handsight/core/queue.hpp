#pragma once
// Bounded queue between pipeline threads.
//  - Block     : push waits for room (files: never drop a frame)
//  - DropOldest: push discards the oldest queued item (live cameras: stay current)
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <mutex>
#include <optional>

namespace handsight {

enum class OverflowPolicy { Block, DropOldest };

template <class T>
class BoundedQueue {
 public:
  BoundedQueue(size_t capacity, OverflowPolicy policy) : capacity_(capacity ? capacity : 1), policy_(policy) {}

  /// Returns false if the queue was closed (item not queued).
  bool push(T item) {
    std::unique_lock<std::mutex> lk(m_);
    if (policy_ == OverflowPolicy::Block) {
      not_full_.wait(lk, [&] { return closed_ || q_.size() < capacity_; });
    } else if (q_.size() >= capacity_) {
      q_.pop_front();
      ++dropped_;
    }
    if (closed_) return false;
    q_.push_back(std::move(item));
    not_empty_.notify_one();
    return true;
  }

  /// Waits for an item; empty optional once closed and drained.
  std::optional<T> pop() {
    std::unique_lock<std::mutex> lk(m_);
    not_empty_.wait(lk, [&] { return closed_ || !q_.empty(); });
    if (q_.empty()) return std::nullopt;
    T v = std::move(q_.front());
    q_.pop_front();
    not_full_.notify_one();
    return v;
  }

  /// No more pushes; pop() drains what is left, then returns empty.
  void close() {
    std::lock_guard<std::mutex> lk(m_);
    closed_ = true;
    not_empty_.notify_all();
    not_full_.notify_all();
  }

  int64_t dropped() const {
    std::lock_guard<std::mutex> lk(m_);
    return dropped_;
  }
  size_t size() const {
    std::lock_guard<std::mutex> lk(m_);
    return q_.size();
  }

 private:
  mutable std::mutex m_;
  std::condition_variable not_empty_, not_full_;
  std::deque<T> q_;
  size_t capacity_;
  OverflowPolicy policy_;
  bool closed_ = false;
  int64_t dropped_ = 0;
};

}  // namespace handsight
