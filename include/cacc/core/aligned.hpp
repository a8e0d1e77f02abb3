#pragma once
// Buffers whose first element starts a cache line (64 bytes). Eigen's vectorised loops and
// reductions over a Map peel as many leading scalars as the buffer's address asks for, so the
// order of a float sum, and its rounding, depends on where the allocator put the memory: with two
// training threads (allocator arenas, timing) the same run gave different losses. Every training
// buffer aligned alike makes a run's numbers independent of its addresses.
#include <cstddef>
#include <new>
#include <vector>

namespace cacc {

template <class T, std::size_t Align = 64>
struct AlignedAllocator {
  using value_type = T;
  static constexpr std::align_val_t alignment{Align};
  template <class U>
  struct rebind {
    using other = AlignedAllocator<U, Align>;
  };
  AlignedAllocator() noexcept = default;
  template <class U>
  AlignedAllocator(const AlignedAllocator<U, Align>&) noexcept {}
  T* allocate(std::size_t n) { return static_cast<T*>(::operator new(n * sizeof(T), alignment)); }
  void deallocate(T* p, std::size_t) noexcept { ::operator delete(p, alignment); }
  template <class U>
  bool operator==(const AlignedAllocator<U, Align>&) const noexcept {
    return true;
  }
};

/// A std::vector on 64-byte aligned storage (the trainer's parameters, activations, gradients).
template <class T>
using Buffer = std::vector<T, AlignedAllocator<T>>;

} // namespace cacc
