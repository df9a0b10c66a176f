// One persistent helper thread for an objective's split evaluation: an LBFGS solve evaluates the
// objective ~14 times per scan, and starting a std::thread for each evaluation cost more than the
// work it took over. Jobs run one at a time; Run() hands a job over, Wait() blocks until it ends.
// Both sides spin briefly before sleeping, because evaluations follow each other within
// microseconds inside a solve.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <mutex>
#include <thread>

namespace threedro::factors {

class WorkerThread {
 public:
  WorkerThread();
  ~WorkerThread();
  WorkerThread(const WorkerThread&) = delete;
  WorkerThread& operator=(const WorkerThread&) = delete;

  // Starts fn(context) on the worker. The previous job must have been waited for.
  void Run(void (*fn)(void*), void* context);
  // Blocks until the job started by the last Run() has finished.
  void Wait();

  // Convenience: runs callable f (kept alive by the caller until Wait()) on the worker.
  template <class F>
  void Run(F* f) {
    Run([](void* c) { (*static_cast<F*>(c))(); }, f);
  }

 private:
  void Loop();

  std::mutex mutex_;
  std::condition_variable posted_cv_, finished_cv_;
  void (*fn_)(void*) = nullptr;
  void* context_ = nullptr;
  std::atomic<std::uint64_t> posted_{0}, finished_{0};
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace threedro::factors
