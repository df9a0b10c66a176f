#include "core/shared_loop.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace threedro::core {
namespace {

using namespace std::chrono_literals;

TEST(SharedLoop, WithoutAHelperTheCallerRunsEveryChunkOnce) {
  SharedLoop loop;
  std::vector<int> runs(37, 0);
  loop.Run(37, [&](int c, int slot) {
    EXPECT_EQ(slot, 0);
    ++runs[c];
  });
  for (int r : runs) EXPECT_EQ(r, 1);
  loop.Run(0, [&](int, int) { ADD_FAILURE() << "no chunks: body must not run"; });
}

TEST(SharedLoop, AHelperJoinsAndEveryChunkRunsOnce) {
  SharedLoop loop;
  std::thread helper([&] { loop.HelpUntilStopped(); });
  for (int round = 0; round < 3; ++round) {  // one HelpUntilStopped serves several loops
    std::vector<std::atomic<int>> runs(64);
    std::atomic<bool> helper_ran{false};
    loop.Run(64, [&](int c, int slot) {
      ++runs[c];
      if (slot == 1) helper_ran = true;
      // The caller's first chunk waits (bounded) for the helper: proves the helper joins.
      if (slot == 0 && c == 0) {
        const auto until = std::chrono::steady_clock::now() + 10s;
        while (!helper_ran && std::chrono::steady_clock::now() < until) {
          std::this_thread::sleep_for(100us);
        }
      }
    });
    EXPECT_TRUE(helper_ran) << "round " << round;
    for (const auto& r : runs) EXPECT_EQ(r.load(), 1);
  }
  loop.Stop();
  helper.join();
}

TEST(SharedLoop, StopBeforeHelpingReturnsAtOnceAndIsConsumed) {
  SharedLoop loop;
  loop.Stop();
  loop.HelpUntilStopped();  // returns: the stop came first
  // The stop was consumed: a new helper waits until the next Stop.
  std::atomic<bool> returned{false};
  std::thread helper([&] {
    loop.HelpUntilStopped();
    returned = true;
  });
  std::this_thread::sleep_for(20ms);
  EXPECT_FALSE(returned);
  loop.Stop();
  helper.join();
  EXPECT_TRUE(returned);
}

TEST(SharedLoop, AnExceptionOnEitherThreadReachesTheCaller) {
  SharedLoop loop;
  EXPECT_THROW(loop.Run(8,
                        [](int c, int) {
                          if (c == 3) throw std::runtime_error("chunk 3");
                        }),
               std::runtime_error);
  std::thread helper([&] { loop.HelpUntilStopped(); });
  std::atomic<bool> helper_threw{false};
  EXPECT_THROW(loop.Run(64,
                        [&](int c, int slot) {
                          if (slot == 1) {
                            helper_threw = true;
                            throw std::runtime_error("helper");
                          }
                          if (c == 0) {  // let the helper take a chunk
                            const auto until = std::chrono::steady_clock::now() + 10s;
                            while (!helper_threw && std::chrono::steady_clock::now() < until) {
                              std::this_thread::sleep_for(100us);
                            }
                          }
                        }),
               std::runtime_error);
  EXPECT_TRUE(helper_threw);
  // The loop is usable again after an error.
  std::atomic<int> n{0};
  loop.Run(10, [&](int, int) { ++n; });
  EXPECT_EQ(n.load(), 10);
  loop.Stop();
  helper.join();
}

}  // namespace
}  // namespace threedro::core
