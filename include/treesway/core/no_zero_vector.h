// A std::vector whose new elements are default-initialised rather than value-initialised: for
// trivial types (floats, glm vectors, MeshVertex) resize() leaves them unwritten instead of
// zero-filling them. For arrays that a builder sizes and then writes in full, in parallel
// blocks: the zero-fill was a serial pass over tens of MB (bench/results/tree.md run 7).
#pragma once

#include <memory>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace treesway {

/// std::allocator, except that construct(p) with no arguments default-initialises (`new (p) T`).
template <class T, class Base = std::allocator<T>>
struct NoZeroAllocator : Base {
  template <class U>
  struct rebind {
    using other = NoZeroAllocator<U, typename std::allocator_traits<Base>::template rebind_alloc<U>>;
  };
  using Base::Base;
  NoZeroAllocator() = default;
  template <class U, class B>
  NoZeroAllocator(const NoZeroAllocator<U, B>& other) noexcept : Base(other) {}
  template <class U>
  void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
    ::new (static_cast<void*>(p)) U;
  }
  template <class U, class... Args>
  void construct(U* p, Args&&... args) {
    std::allocator_traits<Base>::construct(static_cast<Base&>(*this), p, std::forward<Args>(args)...);
  }
};

/// A vector whose resize(n) leaves new elements of a trivial T indeterminate (resize(n, T{})
/// zeroes them). Everything else is std::vector's.
template <class T>
using NoZeroVector = std::vector<T, NoZeroAllocator<T>>;

}  // namespace treesway
