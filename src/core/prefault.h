// Getting a large, freshly reserved array's memory mapped before it is written.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <vector>

#include "treesway/core/parallel.h"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace treesway {

/// Maps the pages of [begin, end) (see prefault below): a huge-page hint on the 2 MiB-aligned
/// interior, then MADV_POPULATE_WRITE. Hints only; errors are ignored.
inline void prefault_range(uintptr_t begin, uintptr_t end) {
#if defined(__linux__)
  constexpr uintptr_t kHuge = uintptr_t(2) << 20, kPage = 4096;
  if (end <= begin || end - begin < 4 * kPage) return;  // small: a few faults, not worth a system call
#if defined(MADV_HUGEPAGE)
  const uintptr_t lo = (begin + kHuge - 1) & ~(kHuge - 1), hi = end & ~(kHuge - 1);
  if (hi > lo) (void)madvise(reinterpret_cast<void*>(lo), hi - lo, MADV_HUGEPAGE);
#endif
#if defined(MADV_POPULATE_WRITE)
  const uintptr_t plo = begin & ~(kPage - 1), phi = (end + kPage - 1) & ~(kPage - 1);
  (void)madvise(reinterpret_cast<void*>(plo), phi - plo, MADV_POPULATE_WRITE);
#endif
#else
  (void)begin;
  (void)end;
#endif
}

/// A full crown's leaves and leaf mesh are tens of MB of fresh memory, and the first write to
/// each 4 KiB page takes a page fault, which cost more than writing the values: about 10-17
/// us a fault on the shared build machine's VM, a quarter to a half of the oak's generation
/// (bench/results/tree.md, runs 4-6). Call this right after `reserve`, before the first
/// write. On Linux it asks for transparent huge pages on the buffer's 2 MiB-aligned interior
/// (512 times fewer faults where THP is in `madvise` or `always` mode) and then maps the
/// capacity's pages in one call (MADV_POPULATE_WRITE, Linux 5.14) instead of one fault per
/// page. Hints only: the contents are untouched, errors (older kernels, THP off) are ignored,
/// elsewhere nothing happens, and the bytes written afterwards are the same.
template <class T, class A>
void prefault(const std::vector<T, A>& v) {
  const auto begin = reinterpret_cast<uintptr_t>(v.data());
  prefault_range(begin, begin + v.capacity() * sizeof(T));
}

/// prefault on up to `threads` threads, each mapping one 2 MiB-aligned piece: the kernel
/// zeroes the fresh pages as it maps them, at a few GB/s on the build machine's VM, which
/// for a full crown's leaf mesh (tens of MB) was a serial stretch beside parallel work.
template <class T, class A>
void prefault(const std::vector<T, A>& v, int threads) {
  constexpr uintptr_t kHuge = uintptr_t(2) << 20;
  const auto begin = reinterpret_cast<uintptr_t>(v.data()), end = begin + v.capacity() * sizeof(T);
  const size_t pieces = std::min<size_t>(size_t(std::max(1, threads)), (end - begin) / (8 * kHuge) + 1);
  if (pieces <= 1) return prefault_range(begin, end);
  // Piece boundaries on absolute 2 MiB boundaries, so each piece's huge-page interior loses
  // nothing to the cut.
  const uintptr_t step = (end - begin) / pieces;
  auto edge = [&](size_t k) {
    if (k == 0) return begin;
    if (k == pieces) return end;
    return std::min(end, (begin + k * step + kHuge - 1) & ~(kHuge - 1));
  };
  parallel_for(pieces, int(pieces), [&](size_t k0, size_t k1) {
    for (size_t k = k0; k < k1; ++k) prefault_range(edge(k), edge(k + 1));
  });
}

/// v holding n elements in fresh, mapped memory, for a builder that then writes every element
/// (on `threads` threads): cleared, reserved, prefaulted on the threads, resized. With a
/// NoZeroVector the new elements are left unwritten; a std::vector zeroes them.
template <class T, class A>
void resize_prefaulted(std::vector<T, A>& v, size_t n, int threads) {
  v.clear();
  v.reserve(n);
  prefault(v, resolve_threads(threads));
  v.resize(n);
}

/// How many threads a loop over n items uses: up to `threads` (0: all), one per `grain` items
/// at least, so a small tree is not cut into blocks that cost more to hand out than to run.
inline int threads_for(size_t n, int threads, size_t grain) {
  return int(std::max<size_t>(1, std::min<size_t>(size_t(resolve_threads(threads)), n / grain + 1)));
}

}  // namespace treesway
