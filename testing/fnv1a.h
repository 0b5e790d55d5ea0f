// FNV-1a, 64 bit, over raw bytes: the hash the tests and benchmarks pin generated and simulated
// data with (tests/determinism_test.cpp, tests/sway_lod_test.cpp, bench/tree_hash.cpp). Pinned
// values depend on exactly which bytes go in, so the two ways of adding a vector stay distinct.
#pragma once

#include <cstddef>
#include <cstdint>
#include <type_traits>
#include <vector>

namespace treesway::hashtest {

struct Fnv1a {
  static constexpr uint64_t kOffsetBasis = 14695981039346656037ull;
  static constexpr uint64_t kPrime = 1099511628211ull;

  uint64_t h = kOffsetBasis;

  void add(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * kPrime;
  }

  /// The elements' bytes only. T must have no padding, or the hash reads indeterminate bytes.
  template <class T, class A>
  void add_elements(const std::vector<T, A>& v) {
    static_assert(std::is_trivially_copyable_v<T>, "hashed as raw bytes");
    add(v.data(), v.size() * sizeof(T));
  }

  /// The element count (as 64 bits) and then the elements' bytes: vectors that split the same
  /// bytes differently hash differently.
  template <class T, class A>
  void add_sized(const std::vector<T, A>& v) {
    const uint64_t n = v.size();
    add(&n, sizeof n);
    add_elements(v);
  }
};

}  // namespace treesway::hashtest
