// parallel_for on the worker pool: the blocks are the documented ones at any thread count,
// exceptions reach the caller, and nested, concurrent and back-to-back calls neither deadlock
// nor lose work. A lost wakeup would hang rather than fail, so tests/CMakeLists.txt gives this
// program a short ctest TIMEOUT.
#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <numeric>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "treesway/core/parallel.h"

using namespace treesway;

namespace {

using Block = std::pair<size_t, size_t>;

// The documented split: t = min(threads, n) blocks of ceil(n / t), stopping when nothing is
// left (n = 5, threads = 4: chunk 2, so [0,2) [2,4) [4,5) and no fourth block).
std::vector<Block> expected_blocks(size_t n, int threads) {
  std::vector<Block> out;
  if (n == 0) return out;
  const size_t t = std::min<size_t>(size_t(std::max(1, threads)), n);
  const size_t chunk = (n + t - 1) / t;
  for (size_t b = 0; b < n; b += chunk) out.emplace_back(b, std::min(n, b + chunk));
  return out;
}

std::vector<Block> blocks_of(size_t n, int threads) {
  std::mutex m;
  std::vector<Block> seen;
  parallel_for(n, threads, [&](size_t b, size_t e) {
    std::lock_guard lock(m);
    seen.emplace_back(b, e);
  });
  std::sort(seen.begin(), seen.end());
  return seen;
}

// Every index of [0, n) visited exactly once.
void expect_covered_once(size_t n, int threads) {
  std::unique_ptr<std::atomic<int>[]> hits(new std::atomic<int>[n + 1]);
  for (size_t i = 0; i <= n; ++i) hits[i] = 0;
  parallel_for(n, threads, [&](size_t b, size_t e) {
    ASSERT_LE(b, e);
    ASSERT_LE(e, n);
    for (size_t i = b; i < e; ++i) hits[i].fetch_add(1);
  });
  for (size_t i = 0; i < n; ++i) ASSERT_EQ(hits[i].load(), 1) << "index " << i << " n=" << n << " threads=" << threads;
}

const std::vector<size_t> kSizes = {0, 1, 2, 3, 4, 5, 7, 8, 9, 63, 64, 65, 100, 1000, 1001, 4097};

std::vector<int> thread_counts() {
  const int hw = resolve_threads(0);
  return {-3, 0, 1, 2, 3, 4, 5, 7, 8, 16, hw, hw + 1, hw + 3, 2 * hw + 5};
}

// The sum 0 + 1 + ... + (n - 1), computed in blocks.
uint64_t blocked_sum(size_t n, int threads) {
  std::atomic<uint64_t> sum{0};
  parallel_for(n, threads, [&](size_t b, size_t e) {
    uint64_t s = 0;
    for (size_t i = b; i < e; ++i) s += i;
    sum.fetch_add(s);
  });
  return sum.load();
}

uint64_t triangle(size_t n) { return n == 0 ? 0 : uint64_t(n) * (n - 1) / 2; }

}  // namespace

TEST(ResolveThreads, PositiveAsAskedZeroIsHardware) {
  EXPECT_EQ(resolve_threads(1), 1);
  EXPECT_EQ(resolve_threads(7), 7);
  EXPECT_GE(resolve_threads(0), 1);
  EXPECT_GE(resolve_threads(-2), 1);
}

TEST(ParallelFor, CoversEveryIndexExactlyOnce) {
  for (size_t n : kSizes)
    for (int t : thread_counts()) expect_covered_once(n, t);
}

TEST(ParallelFor, BlocksAreTheDocumentedOnes) {
  for (size_t n : kSizes)
    for (int t : thread_counts()) EXPECT_EQ(blocks_of(n, t), expected_blocks(n, t)) << "n=" << n << " threads=" << t;
  // Spot checks of the formula itself.
  EXPECT_EQ(expected_blocks(5, 4), (std::vector<Block>{{0, 2}, {2, 4}, {4, 5}}));
  EXPECT_EQ(expected_blocks(10, 3), (std::vector<Block>{{0, 4}, {4, 8}, {8, 10}}));
  EXPECT_EQ(expected_blocks(3, 8), (std::vector<Block>{{0, 1}, {1, 2}, {2, 3}}));
  EXPECT_TRUE(expected_blocks(0, 4).empty());
}

TEST(ParallelFor, SameBlocksOnRepeatedCalls) {
  // Timing decides which thread runs a block, never what the blocks are.
  for (int rep = 0; rep < 200; ++rep) ASSERT_EQ(blocks_of(1001, 3), expected_blocks(1001, 3));
}

TEST(ParallelFor, CallerRunsTheFirstBlock) {
  const auto me = std::this_thread::get_id();
  for (int t : {2, 3, 8}) {
    std::thread::id first;
    parallel_for(100, t, [&](size_t b, size_t) {
      if (b == 0) first = std::this_thread::get_id();
    });
    EXPECT_EQ(first, me);
  }
}

TEST(ParallelFor, AcceptsConstFunctorsAndFunctions) {
  struct Counter {
    std::atomic<size_t>* total;
    void operator()(size_t b, size_t e) const { total->fetch_add(e - b); }
  };
  std::atomic<size_t> total{0};
  const Counter c{&total};
  parallel_for(100, 4, c);
  parallel_for(100, 4, Counter{&total});
  EXPECT_EQ(total.load(), 200u);

  static std::atomic<size_t> fn_total{0};
  struct F {
    static void add(size_t b, size_t e) { fn_total.fetch_add(e - b); }
  };
  parallel_for(50, 3, F::add);
  EXPECT_EQ(fn_total.load(), 50u);
}

TEST(ParallelFor, ExceptionFromCallerBlockReachesCaller) {
  std::atomic<int> ran{0};
  try {
    parallel_for(100, 4, [&](size_t b, size_t) {
      ran.fetch_add(1);
      if (b == 0) throw std::runtime_error("block 0");
    });
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_STREQ(e.what(), "block 0");
  }
  EXPECT_EQ(ran.load(), 4);  // every block still ran
  EXPECT_EQ(blocked_sum(10000, 4), triangle(10000));
}

TEST(ParallelFor, ExceptionFromWorkerBlockReachesCaller) {
  for (int rep = 0; rep < 50; ++rep) {
    try {
      parallel_for(100, 4, [&](size_t b, size_t) {
        if (b == 75) throw std::runtime_error("last block");
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "last block");
    }
  }
  EXPECT_EQ(blocked_sum(10000, 4), triangle(10000));
  expect_covered_once(1001, 3);
}

TEST(ParallelFor, FirstBlocksExceptionWins) {
  // Whatever order the blocks finish in, the lowest-numbered block's exception is rethrown.
  for (int rep = 0; rep < 50; ++rep) {
    try {
      parallel_for(8, 8, [&](size_t b, size_t) {
        if (b % 2 == 1) throw std::runtime_error("block " + std::to_string(b));
      });
      FAIL() << "no exception";
    } catch (const std::runtime_error& e) {
      EXPECT_STREQ(e.what(), "block 1");
    }
  }
  try {
    parallel_for(8, 8, [&](size_t b, size_t) {
      if (b == 0) throw 42;  // not an std::exception
      throw std::runtime_error("later block");
    });
    FAIL() << "no exception";
  } catch (int v) {
    EXPECT_EQ(v, 42);
  }
  EXPECT_EQ(blocked_sum(4097, 8), triangle(4097));
}

TEST(ParallelFor, NestedCallsComplete) {
  // Each outer block runs an inner parallel_for from whichever thread it is on (the caller or
  // a pool worker); each inner block one more level.
  constexpr size_t kOuter = 8, kInner = 300;
  std::vector<uint64_t> sums(kOuter * kInner, 0);
  parallel_for(kOuter, 4, [&](size_t ob, size_t oe) {
    for (size_t o = ob; o < oe; ++o) {
      parallel_for(kInner, 3, [&](size_t ib, size_t ie) {
        for (size_t i = ib; i < ie; ++i) sums[o * kInner + i] = blocked_sum(i, 2);
      });
    }
  });
  for (size_t o = 0; o < kOuter; ++o)
    for (size_t i = 0; i < kInner; ++i) ASSERT_EQ(sums[o * kInner + i], triangle(i));
  // An exception in a nested block surfaces through both calls.
  EXPECT_THROW(parallel_for(4, 4,
                            [&](size_t, size_t) {
                              parallel_for(4, 4, [&](size_t b, size_t) {
                                if (b == 3) throw std::runtime_error("inner");
                              });
                            }),
               std::runtime_error);
  EXPECT_EQ(blocked_sum(1000, 2), triangle(1000));
}

TEST(ParallelFor, CallFromAnotherThreadWhileThePoolIsBusy) {
  // A body that starts a thread of its own which calls parallel_for, and waits for it: the
  // new thread finds the pool taken and must not wait for it.
  std::atomic<uint64_t> inner{0};
  parallel_for(4, 2, [&](size_t b, size_t) {
    if (b != 0) return;
    std::thread th([&] { inner = blocked_sum(10000, 3); });
    th.join();
  });
  EXPECT_EQ(inner.load(), triangle(10000));
}

TEST(ParallelFor, ConcurrentCallersGetTheirOwnResults) {
  for (int callers : {2, 3, 4}) {
    std::vector<int> bad(size_t(callers), 0);
    std::vector<std::thread> ths;
    for (int c = 0; c < callers; ++c) {
      ths.emplace_back([&, c] {
        for (int it = 0; it < 1500; ++it) {
          const size_t n = size_t(1 + (it * 37 + c * 11) % 3000);
          const int t = 2 + (it + c) % 3;
          std::vector<uint32_t> v(n, 0);
          parallel_for(n, t, [&](size_t b, size_t e) {
            for (size_t i = b; i < e; ++i) v[i] += uint32_t(i) * 3u + uint32_t(c);
          });
          for (size_t i = 0; i < n; ++i)
            if (v[i] != uint32_t(i) * 3u + uint32_t(c)) ++bad[size_t(c)];
          if (blocked_sum(n, t) != triangle(n)) ++bad[size_t(c)];
        }
      });
    }
    for (auto& th : ths) th.join();
    for (int c = 0; c < callers; ++c) EXPECT_EQ(bad[size_t(c)], 0) << "caller " << c << " of " << callers;
  }
}

TEST(ParallelFor, TenThousandBackToBackCalls) {
  // Short, empty-ish bodies back to back are where a lost wakeup or a worker joining the
  // wrong call would show; every call must see all of its blocks.
  std::atomic<uint64_t> blocks{0};
  for (int it = 0; it < 10000; ++it) {
    std::atomic<int> here{0};
    parallel_for(2, 2, [&](size_t, size_t) { here.fetch_add(1); });
    ASSERT_EQ(here.load(), 2) << "call " << it;
    blocks += uint64_t(here.load());
  }
  EXPECT_EQ(blocks.load(), 20000u);
  for (int it = 0; it < 10000; ++it) ASSERT_EQ(blocked_sum(64, 1 + it % 5), triangle(64)) << "call " << it;
}
