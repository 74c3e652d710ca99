#include "wrinkles/thread_pool.h"

#include <algorithm>
#include <chrono>

namespace wr {

namespace {

// Polls ready() for about 50 microseconds; true as soon as it holds. Waking a thread that sleeps
// on a condition variable takes tens of microseconds on a virtual machine, as long as a whole
// 100k-triangle frame.
template <class Ready>
bool spin_until(Ready ready) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
  for (unsigned i = 1;; ++i) {
    if (ready()) return true;
    if (i % 64 == 0 && std::chrono::steady_clock::now() > until) return false;
#if (defined(__x86_64__) || defined(__i386__)) && (defined(__GNUC__) || defined(__clang__))
    __builtin_ia32_pause();
#elif defined(__aarch64__) && (defined(__GNUC__) || defined(__clang__))
    __asm__ __volatile__("yield");
#endif
  }
}

}  // namespace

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

// The task fields are written before generation_ is incremented (under mutex_, so a release), and a
// worker reads them after it sees the new generation (an acquire), spinning or woken.
void ThreadPool::work(unsigned worker) {
  size_t seen = 0;
  for (;;) {
    auto started = [&] {
      return stop_.load(std::memory_order_acquire) || generation_.load(std::memory_order_acquire) != seen;
    };
    if (!spin_until(started)) {
      std::unique_lock lock(mutex_);
      ++sleeping_;
      start_.wait(lock, started);
      --sleeping_;
    }
    if (stop_.load(std::memory_order_acquire)) return;
    seen = generation_.load(std::memory_order_acquire);
    drain(worker);
    if (busy_.fetch_sub(1, std::memory_order_acq_rel) == 1) {
      std::lock_guard lock(mutex_);  // so that run() cannot miss the notification
      done_.notify_one();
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
  bool wake = false;
  {
    std::lock_guard lock(mutex_);
    task_ = task;
    context_ = context;
    task_count_ = task_count;
    next_.store(0, std::memory_order_relaxed);
    busy_.store(unsigned(workers_.size()), std::memory_order_relaxed);
    generation_.fetch_add(1, std::memory_order_release);
    wake = sleeping_ > 0;
  }
  if (wake) start_.notify_all();
  drain(0);
  auto done = [&] { return busy_.load(std::memory_order_acquire) == 0; };
  if (spin_until(done)) return;
  std::unique_lock lock(mutex_);
  done_.wait(lock, done);
}

}  // namespace wr
