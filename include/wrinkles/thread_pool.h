// A small fixed pool of worker threads for the per-frame kernels. Created once (it allocates then),
// reused every frame without allocating. The calling thread takes part in the work. After a run a
// worker spins for about 50 microseconds before it sleeps, so the runs of one frame (and of frames
// computed back to back) do not each pay for waking a thread.
#pragma once

#include <atomic>
#include <condition_variable>
#include <cstddef>
#include <mutex>
#include <thread>
#include <vector>

namespace wr {

class ThreadPool {
 public:
  // threads: total number of threads that run tasks, the caller included (0 = hardware concurrency).
  explicit ThreadPool(unsigned threads = 0);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  unsigned size() const { return unsigned(workers_.size()) + 1; }

  // Runs task(context, t, worker) for every t < task_count and returns when all are done.
  // worker < size() names the thread that runs the task (use it to pick per-thread scratch).
  // Tasks are handed out dynamically, so results must not depend on which worker ran a task.
  // Several threads may call run() on one pool: the calls take turns (each caller's tasks run to the
  // end before the next caller's start). A task must not call run() on its own pool (it would wait
  // for itself).
  using TaskFn = void (*)(void* context, size_t task, unsigned worker);
  void run(size_t task_count, TaskFn task, void* context);

  // Convenience for a callable f(size_t task, unsigned worker); no allocation.
  template <class F>
  void run(size_t task_count, F& f) {
    run(
        task_count, [](void* c, size_t t, unsigned w) { (*static_cast<F*>(c))(t, w); }, &f);
  }

 private:
  void work(unsigned worker);
  void drain(unsigned worker);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::mutex run_mutex_;  // one caller at a time
  std::condition_variable start_;
  std::condition_variable done_;
  // Written under mutex_, read by spinning threads without it (thread_pool.cpp).
  std::atomic<size_t> generation_{0};
  std::atomic<unsigned> busy_{0};
  std::atomic<bool> stop_{false};
  unsigned sleeping_ = 0;  // workers blocked on start_ (under mutex_)
  TaskFn task_ = nullptr;
  void* context_ = nullptr;
  size_t task_count_ = 0;
  std::atomic<size_t> next_{0};
};

}  // namespace wr
