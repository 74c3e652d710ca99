#include "wrinkles/thread_pool.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <future>
#include <thread>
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

TEST(ThreadPool, SeveralCallersTakeTurns) {
  // Two threads share one 3-thread pool, 300 rounds each of 97 tasks with their own counters (an
  // engine's animation and cloth jobs). This used to hang: the second caller overwrote the first's
  // task slots. A watchdog turns a hang into a failure instead of a stuck test run.
  ThreadPool pool(3);
  std::vector<std::atomic<int>> a(97), b(97);
  auto caller = [&](std::vector<std::atomic<int>>& hits) {
    for (int round = 0; round < 300; ++round) {
      auto task = [&](size_t t, unsigned worker) {
        EXPECT_LT(worker, 3u);
        volatile unsigned spin = 0;  // long enough for the two callers' rounds to overlap
        for (unsigned k = 0; k < 4000; ++k) spin = spin + k;
        hits[t].fetch_add(1);
      };
      pool.run(hits.size(), task);
    }
  };
  auto both = std::async(std::launch::async, [&] {
    std::thread first(caller, std::ref(a)), second(caller, std::ref(b));
    first.join();
    second.join();
  });
  if (both.wait_for(std::chrono::seconds(60)) != std::future_status::ready) {
    std::fprintf(stderr, "ThreadPool.SeveralCallersTakeTurns: still running after 60 s (a hang)\n");
    std::abort();
  }
  for (auto& h : a) EXPECT_EQ(h.load(), 300);
  for (auto& h : b) EXPECT_EQ(h.load(), 300);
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
