#include "wrinkles/thread_pool.h"

#include <algorithm>

namespace wr {

ThreadPool::ThreadPool(unsigned threads) {
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  workers_.reserve(threads - 1);
  for (unsigned w = 1; w < threads; ++w) workers_.emplace_back([this, w] { work(w); });
}

ThreadPool::~ThreadPool() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  start_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void ThreadPool::drain(unsigned worker) {
  for (;;) {
    const size_t t = next_.fetch_add(1, std::memory_order_relaxed);
    if (t >= task_count_) return;
    task_(context_, t, worker);
  }
}

void ThreadPool::work(unsigned worker) {
  size_t seen = 0;
  for (;;) {
    {
      std::unique_lock lock(mutex_);
      start_.wait(lock, [&] { return stop_ || generation_ != seen; });
      if (stop_) return;
      seen = generation_;
    }
    drain(worker);
    {
      std::lock_guard lock(mutex_);
      if (--busy_ == 0) done_.notify_one();
    }
  }
}

void ThreadPool::run(size_t task_count, TaskFn task, void* context) {
  if (workers_.empty() || task_count <= 1) {
    for (size_t t = 0; t < task_count; ++t) task(context, t, 0);
    return;
  }
  // Callers take turns: the pool has one set of task slots (and worker 0 is the caller).
  std::lock_guard turn(run_mutex_);
  {
    std::lock_guard lock(mutex_);
    task_ = task;
    context_ = context;
    task_count_ = task_count;
    next_.store(0, std::memory_order_relaxed);
    busy_ = unsigned(workers_.size());
    ++generation_;
  }
  start_.notify_all();
  drain(0);
  std::unique_lock lock(mutex_);
  done_.wait(lock, [&] { return busy_ == 0; });
}

}  // namespace wr
