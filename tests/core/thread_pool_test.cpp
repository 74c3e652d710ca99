#include "wrinkles/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <vector>

namespace wr {
namespace {

TEST(ThreadPool, RunsEveryTaskExactlyOnceAcrossManyRounds) {
  for (unsigned threads : {1u, 2u, 5u}) {
    ThreadPool pool(threads);
    EXPECT_EQ(pool.size(), threads);
    std::vector<std::atomic<int>> hits(257);
    for (int round = 0; round < 200; ++round) {
      auto task = [&](size_t t, unsigned worker) {
        EXPECT_LT(worker, threads);
        hits[t].fetch_add(1);
      };
      pool.run(hits.size(), task);
    }
    for (auto& h : hits) EXPECT_EQ(h.load(), 200);
  }
}

TEST(ThreadPool, ZeroTasksReturnAtOnce) {
  ThreadPool pool(3);
  int calls = 0;
  auto task = [&](size_t, unsigned) { ++calls; };
  pool.run(0, task);
  EXPECT_EQ(calls, 0);
}

}  // namespace
}  // namespace wr
