// A parallel loop that one otherwise idle thread may join.
//
// On 2 cores the look-ahead worker (decode and preprocess of the next scans) is busy for part of
// each scan only. A second thread of its own for the map update would contend with it for the
// same cores; instead the worker, once its own work is done, joins whatever loop the pipeline is
// running. The owner hands out chunks from an atomic counter, so it does all of them when no
// helper comes, and the result must not depend on who ran which chunk.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <functional>
#include <mutex>

namespace threedro::core {

class SharedLoop {
 public:
  // Slot 0 is the thread that calls Run, slot 1 the helper: bodies keep per-slot scratch.
  static constexpr int kSlots = 2;
  using Body = std::function<void(int chunk, int slot)>;

  // Runs body(chunk, slot) for every chunk in [0, num_chunks) and returns when all are done,
  // including a helper's. Rethrows the first exception a body threw (on either thread).
  void Run(int num_chunks, const Body& body);

  // Helper side: runs chunks of every loop that Run starts until Stop() is called, then returns.
  // Returns at once if Stop() came first. One helper at a time.
  void HelpUntilStopped();

  // Ends the current (or next) HelpUntilStopped. The owner calls it once per HelpUntilStopped.
  void Stop();

 private:
  void RunChunks(const Body& body, int slot);

  std::mutex mutex_;
  std::condition_variable cv_;
  const Body* body_ = nullptr;  // set while Run hands out chunks
  int num_chunks_ = 0;
  std::atomic<int> next_{0};
  std::uint64_t generation_ = 0;  // counts Runs, so a helper joins each loop once
  int helpers_inside_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace threedro::core
