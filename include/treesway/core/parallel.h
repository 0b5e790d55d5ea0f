// A deterministic parallel-for: the range [0, n) is cut into `threads` contiguous blocks of
// fixed size, so which indices form a block never depends on timing. Work that writes only to
// its own indices therefore gives bit-identical results at any thread count.
//
// The blocks run on a persistent pool of worker threads (src/core/parallel.cpp) rather than on
// threads made for each call: the sway solver calls this several times per step (once per
// tree level, once for the leaves), and creating and joining threads cost 20-50 us a call.
// Which thread runs which block is up to timing; the blocks themselves are not.
#pragma once

#include <algorithm>
#include <cstddef>
#include <thread>

namespace treesway {

/// Number of threads to use when the user asked for `requested` (0 = all hardware threads).
inline int resolve_threads(int requested) {
  if (requested > 0) return requested;
  const unsigned hw = std::thread::hardware_concurrency();
  return hw == 0 ? 1 : static_cast<int>(hw);
}

namespace detail {

// The body, type-erased so the pool can live in one .cpp (one pool per process, even when the
// library is a shared object) instead of being instantiated per Body.
struct BlockBody {
  void (*call)(void* ctx, size_t begin, size_t end);
  void* ctx;
};

// Runs blocks [k * chunk, min(n, (k + 1) * chunk)) for k = 0 .. ceil(n / chunk) - 1, block 0
// on the calling thread; rethrows the exception of the lowest-numbered block that threw.
void run_blocks(size_t n, size_t chunk, BlockBody body);

}  // namespace detail

/// Calls body(begin, end) on disjoint blocks covering [0, n) using up to `threads` threads.
/// The blocks are t = min(threads, n) pieces of ceil(n / t) indices (the last one shorter, and
/// fewer than t when the rounding leaves nothing for the last), whatever the machine or load.
/// The calling thread does the first block. An exception in any block is rethrown here (the
/// first block's before the second's, and so on); every block runs even when one throws.
/// Safe to call from several threads at once and from inside a body (nested calls). Blocks
/// may run one after another on one thread, so a body must never wait for another block.
template <class Body>
void parallel_for(size_t n, int threads, Body&& body) {
  const size_t t = std::min<size_t>(static_cast<size_t>(std::max(1, threads)), n);
  if (t <= 1) {
    if (n > 0) body(size_t{0}, n);
    return;
  }
  // A local lambda gives one object type to erase whatever Body is (a const functor, a
  // function reference).
  auto call = [&body](size_t b, size_t e) { body(b, e); };
  using Call = decltype(call);
  detail::run_blocks(n, (n + t - 1) / t,
                     {[](void* ctx, size_t b, size_t e) { (*static_cast<Call*>(ctx))(b, e); }, &call});
}

}  // namespace treesway
