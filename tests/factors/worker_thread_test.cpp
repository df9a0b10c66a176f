#include "factors/worker_thread.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <thread>
#include <vector>

namespace threedro::factors {
namespace {

// Each Run's job runs exactly once, on the worker (not the caller), and Wait returns only after it
// ended; many short jobs back to back exercise the spin and the sleep hand-over.
TEST(WorkerThread, RunsEachJobOnceOnItsOwnThread) {
  WorkerThread worker;
  std::vector<int> seen;
  std::thread::id worker_id;
  for (int i = 0; i < 2000; ++i) {
    auto job = [&] {
      seen.push_back(i);
      worker_id = std::this_thread::get_id();
    };
    worker.Run(&job);
    if (i % 500 == 0) std::this_thread::sleep_for(std::chrono::milliseconds(5));  // let it sleep
    worker.Wait();
    ASSERT_EQ(static_cast<int>(seen.size()), i + 1);
    ASSERT_EQ(seen.back(), i);
    ASSERT_NE(worker_id, std::this_thread::get_id());
  }
}

// The caller works while the worker does: both halves are done when Wait returns.
TEST(WorkerThread, OverlapsWithTheCaller) {
  WorkerThread worker;
  std::vector<double> a(100000, 1.0);
  double head = 0.0, tail = 0.0;
  auto job = [&] {
    for (size_t k = a.size() / 2; k < a.size(); ++k) tail += a[k];
  };
  worker.Run(&job);
  for (size_t k = 0; k < a.size() / 2; ++k) head += a[k];
  worker.Wait();
  EXPECT_EQ(head + tail, 100000.0);
}

TEST(WorkerThread, DestroysIdleOrAfterAJob) {
  { WorkerThread idle; }
  WorkerThread w;
  int n = 0;
  auto job = [&] { ++n; };
  w.Run(&job);
  w.Wait();
  EXPECT_EQ(n, 1);
}

}  // namespace
}  // namespace threedro::factors
