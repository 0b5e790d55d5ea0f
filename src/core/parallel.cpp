// The worker pool behind parallel_for (include/treesway/core/parallel.h).
//
// One job at a time. A call takes the pool with an atomic flag, posts its job and wakes as
// many workers as it has blocks beyond the first, does block 0 itself and then takes further
// blocks from the same counter as the workers. So no block waits on a worker that is slow to
// wake (this runs on loaded 2-core machines), and a call completes even with no worker at all
// (thread creation failed, or a fork()ed child, which has none of its parent's threads).
//
// Calls that cannot use the pool never wait for it, which is what rules out deadlock:
//   - a call from inside a body (nested) runs its blocks one after another on its own thread:
//     the outer call already occupies the threads, and it holds the pool;
//   - a call that finds the pool held by another thread (two Scenes stepped from two threads)
//     starts threads of its own, as every call did before the pool existed.
// The blocks are the same on every path, so the results are too.
#include "treesway/core/parallel.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <system_error>
#include <thread>
#include <vector>

namespace treesway::detail {
namespace {

// True while this thread runs a block; a parallel_for inside the body then runs inline.
thread_local bool t_in_block = false;

inline void cpu_relax() {
#if defined(__x86_64__) || defined(__i386__)
  __builtin_ia32_pause();
#elif defined(__aarch64__)
  asm volatile("yield");
#endif
}

// Set by the pool's destructor at exit. A plain atomic has no destructor, so it still reads
// correctly from static destructors that run after the pool's (those then start threads).
std::atomic<bool> g_pool_destroyed{false};

// Keeps only the exception of the lowest-numbered block, which is the one the caller rethrows
// (the others were dropped before the pool too); no per-call vector of exception_ptr.
class FirstError {
 public:
  void record(size_t k, std::exception_ptr e) {
    std::lock_guard lock(m_);
    if (!e_ || k < k_) {
      e_ = std::move(e);
      k_ = k;
    }
  }
  // Only once every block has finished.
  void rethrow() {
    if (e_) std::rethrow_exception(e_);
  }

 private:
  std::mutex m_;
  std::exception_ptr e_;
  size_t k_ = 0;
};

struct Blocks {
  size_t n, chunk, count;
  BlockBody body;
  FirstError error;

  void run(size_t k) {
    const size_t b = k * chunk;
    const bool outer = t_in_block;
    t_in_block = true;
    try {
      body.call(body.ctx, b, std::min(n, b + chunk));
    } catch (...) {
      error.record(k, std::current_exception());
    }
    t_in_block = outer;
  }
};

void run_inline(Blocks& job) {
  for (size_t k = 0; k < job.count; ++k) job.run(k);
}

// The path of every call before the pool: one new thread per block after the first.
void run_spawned(Blocks& job) {
  std::vector<std::thread> threads;
  threads.reserve(job.count - 1);
  size_t k = 1;
  try {
    for (; k < job.count; ++k) threads.emplace_back([&job, k] { job.run(k); });
  } catch (const std::system_error&) {
    // Out of threads: the caller does the blocks that got none.
  }
  job.run(0);
  for (; k < job.count; ++k) job.run(k);
  for (auto& th : threads) th.join();
}

class Pool {
 public:
  Pool() = default;
  Pool(const Pool&) = delete;
  Pool& operator=(const Pool&) = delete;

  ~Pool() {
    g_pool_destroyed.store(true);
    {
      std::lock_guard lock(m_);
      stop_ = true;
      stop_flag_.store(true);
    }
    wake_.notify_all();
    for (auto& w : workers_) {
      // exit() called from inside a body on a worker: that worker cannot join itself.
      if (w.get_id() == std::this_thread::get_id())
        w.detach();
      else
        w.join();
    }
  }

  // False when another thread's call holds the pool (a nested call never gets here).
  bool try_acquire() { return !busy_.exchange(true, std::memory_order_acquire); }

  // With the pool held: runs all blocks of `job` and returns once none is running.
  void run(Blocks& job) {
    Job j{&job};
    const size_t helpers = job.count - 1;
    grow(helpers);
    {
      std::lock_guard lock(m_);
      job_ = &j;
      ++generation_;
      posted_.store(generation_, std::memory_order_release);
    }
    if (helpers >= workers_.size()) {
      wake_.notify_all();
    } else {
      for (size_t i = 0; i < helpers; ++i) wake_.notify_one();
    }
    job.run(0);
    j.take_blocks();
    {
      // Every block is taken; those taken by workers are done once no worker is inside the
      // job. No worker can enter it after job_ is cleared, so j may then go out of scope.
      std::unique_lock lock(m_);
      job_ = nullptr;
      done_.wait(lock, [&] { return j.active == 0; });
    }
    busy_.store(false, std::memory_order_release);
  }

 private:
  struct Job {
    Blocks* blocks;
    std::atomic<size_t> next{1};  // block 0 is the caller's
    int active = 0;               // workers inside this job (guarded by m_)

    void take_blocks() {
      for (size_t k; (k = next.fetch_add(1, std::memory_order_relaxed)) < blocks->count;) blocks->run(k);
    }
  };

  // Only the holder of busy_ changes workers_ and generation_, so both can be read here
  // without m_. Workers are made on demand, up to the most blocks any call has asked for.
  void grow(size_t want) {
    while (workers_.size() < want) {
      try {
        workers_.emplace_back([this, seen = generation_] { work(seen); });
      } catch (...) {  // std::system_error (no more threads) or std::bad_alloc
        return;  // the caller and the existing workers take the blocks instead
      }
    }
  }

  // `seen`: the last generation this worker has looked at; it joins only newer jobs.
  void work(uint64_t seen) {
    std::unique_lock lock(m_);
    for (;;) {
      // A sleeping worker takes tens to hundreds of microseconds to wake on a virtual
      // machine, by which time the caller has taken its block too (the sway solver makes a
      // few calls of ~0.2 ms per step). So after a job, spin a little before sleeping: the
      // next call of the same step finds the worker awake. Costs at most kSpin of a core.
      lock.unlock();
      const auto until = std::chrono::steady_clock::now() + kSpin;
      while (posted_.load(std::memory_order_acquire) == seen && !stop_flag_.load(std::memory_order_relaxed)) {
        for (int i = 0; i < 64; ++i) cpu_relax();
        if (std::chrono::steady_clock::now() > until) break;
      }
      lock.lock();
      wake_.wait(lock, [&] { return stop_ || (job_ != nullptr && generation_ != seen); });
      if (stop_) return;
      seen = generation_;
      Job& j = *job_;
      ++j.active;
      lock.unlock();
      j.take_blocks();
      lock.lock();
      if (--j.active == 0) done_.notify_one();  // j may be gone as soon as m_ is released
    }
  }

  std::atomic<bool> busy_{false};
  std::vector<std::thread> workers_;
  std::mutex m_;
  std::condition_variable wake_;  // workers wait here for a job (or stop_)
  std::condition_variable done_;  // the caller waits here for the last worker to leave
  Job* job_ = nullptr;            // the posted job, while its caller has not finished it
  uint64_t generation_ = 0;       // counts posted jobs, so a worker joins each one once
  bool stop_ = false;
  std::atomic<uint64_t> posted_{0};    // generation_, readable without m_ (the spin)
  std::atomic<bool> stop_flag_{false};  // stop_, likewise
  static constexpr std::chrono::microseconds kSpin{200};
};

Pool& pool() {
  static Pool p;  // joined by its destructor at exit
  return p;
}

}  // namespace

void run_blocks(size_t n, size_t chunk, BlockBody body) {
  Blocks job{n, chunk, (n + chunk - 1) / chunk, body, {}};
  if (job.count <= 1) {
    job.run(0);
  } else if (t_in_block) {
    run_inline(job);
  } else if (g_pool_destroyed.load() || !pool().try_acquire()) {
    run_spawned(job);
  } else {
    pool().run(job);
  }
  job.error.rethrow();
}

}  // namespace treesway::detail
