#include "factors/worker_thread.hpp"

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#endif

namespace threedro::factors {
namespace {

// About 20-50 us of polling: long enough to catch the next evaluation of a solve, short enough
// not to hold a core (the machine may have only two) while the caller does something else.
constexpr int kSpinIterations = 4000;

inline void CpuRelax() {
#if defined(__x86_64__) || defined(__i386__)
  _mm_pause();
#else
  std::this_thread::yield();
#endif
}

}  // namespace

WorkerThread::WorkerThread() : thread_([this] { Loop(); }) {}

WorkerThread::~WorkerThread() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stop_.store(true, std::memory_order_release);
  }
  posted_cv_.notify_one();
  thread_.join();
}

void WorkerThread::Run(void (*fn)(void*), void* context) {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    fn_ = fn;
    context_ = context;
    posted_.fetch_add(1, std::memory_order_release);
  }
  posted_cv_.notify_one();
}

void WorkerThread::Wait() {
  const std::uint64_t target = posted_.load(std::memory_order_relaxed);
  for (int i = 0; i < kSpinIterations; ++i) {
    if (finished_.load(std::memory_order_acquire) == target) return;
    CpuRelax();
  }
  std::unique_lock<std::mutex> lock(mutex_);
  finished_cv_.wait(lock, [&] { return finished_.load(std::memory_order_acquire) == target; });
}

void WorkerThread::Loop() {
  std::uint64_t seen = 0;
  for (;;) {
    bool ready = false;
    for (int i = 0; i < kSpinIterations && !ready; ++i) {
      ready =
          posted_.load(std::memory_order_acquire) != seen || stop_.load(std::memory_order_acquire);
      if (!ready) CpuRelax();
    }
    void (*fn)(void*);
    void* context;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      posted_cv_.wait(lock, [&] {
        return posted_.load(std::memory_order_acquire) != seen ||
               stop_.load(std::memory_order_acquire);
      });
      if (posted_.load(std::memory_order_acquire) == seen) return;  // stop, nothing pending
      seen = posted_.load(std::memory_order_acquire);
      fn = fn_;
      context = context_;
    }
    fn(context);
    {
      std::lock_guard<std::mutex> lock(mutex_);
      finished_.store(seen, std::memory_order_release);
    }
    finished_cv_.notify_one();
  }
}

}  // namespace threedro::factors
