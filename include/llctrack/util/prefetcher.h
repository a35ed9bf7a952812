// Items made one after another on a thread of their own, up to `depth`
// ahead of the one taking them (a video's next frames decoded and observed
// while the tracker works on the current one). The items come in the order
// made; an exception thrown while making one is rethrown by Next() after
// the items made before it, as a loop making them in place would.
#pragma once

#include <condition_variable>
#include <deque>
#include <exception>
#include <functional>
#include <mutex>
#include <thread>
#include <utility>

#include "llctrack/util/error.h"

namespace llctrack {

template <typename T>
class Prefetcher {
 public:
  // Makes the next item into *item; false when there are no more. Runs on
  // the prefetcher's thread only, so it needs no lock of its own, but must
  // share nothing unguarded with the taker.
  using Make = std::function<bool(T* item)>;

  // depth >= 1: items made and not yet taken.
  Prefetcher(Make make, int depth) : make_(std::move(make)), depth_(depth) {
    LLCTRACK_CHECK(depth_ >= 1);
    thread_ = std::thread([this] { Run(); });
  }
  // Stops making (after the item in hand) and joins the thread.
  ~Prefetcher() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  Prefetcher(const Prefetcher&) = delete;
  Prefetcher& operator=(const Prefetcher&) = delete;

  // The next item; false after the last. Rethrows the maker's exception.
  bool Next(T* item) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !ready_.empty() || done_; });
    if (!ready_.empty()) {
      *item = std::move(ready_.front());
      ready_.pop_front();
      lock.unlock();
      changed_.notify_all();
      return true;
    }
    if (error_) std::rethrow_exception(error_);
    return false;
  }

 private:
  void Run() {
    for (;;) {
      {
        std::unique_lock<std::mutex> lock(mutex_);
        changed_.wait(lock, [this] { return stop_ || static_cast<int>(ready_.size()) < depth_; });
        if (stop_) break;
      }
      T item;
      bool more = false;
      std::exception_ptr error;
      try {
        more = make_(&item);
      } catch (...) {
        error = std::current_exception();
      }
      {
        std::lock_guard<std::mutex> lock(mutex_);
        if (more) {
          ready_.push_back(std::move(item));
        } else {
          error_ = error;
          done_ = true;
        }
      }
      changed_.notify_all();
      if (!more) return;
    }
    std::lock_guard<std::mutex> lock(mutex_);
    done_ = true;
  }

  Make make_;
  const int depth_;
  std::mutex mutex_;
  std::condition_variable changed_;
  std::deque<T> ready_;
  bool stop_ = false;
  bool done_ = false;
  std::exception_ptr error_;
  std::thread thread_;  // last: started once the rest is built
};

}  // namespace llctrack
