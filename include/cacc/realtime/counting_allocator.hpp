#pragma once
/// \file
/// A counting allocator, for proving that real-time code allocates nothing: include this header
/// in exactly ONE translation unit of a program (it replaces the global operator new and delete,
/// and, outside sanitizer builds, malloc, calloc and realloc); then
/// `cacc::rt::allocations_during(f)` returns how many allocations f made. Counting costs one
/// relaxed atomic load per allocation when off.
// Our operator new is malloc underneath, so our operator delete rightly calls free.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
// <malloc.h> (realtime/thread.hpp includes it) must declare malloc before it is replaced here.
#include <malloc.h>

#include <atomic>
#include <cstdlib>
#include <new>

#ifndef CACC_SANITIZED
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
#endif

namespace cacc::rt::detail {
inline std::atomic<bool> counting{false};
inline std::atomic<long> allocations{0};
inline void note() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
/// The allocation under operator new, not counted a second time as a malloc.
inline void* raw_alloc(std::size_t n) {
#ifdef CACC_SANITIZED
  return std::malloc(n);
#else
  return __libc_malloc(n);
#endif
}
} // namespace cacc::rt::detail

// Every replaceable form of operator new funnels through note().
void* operator new(std::size_t n) {
  cacc::rt::detail::note();
  if (void* p = cacc::rt::detail::raw_alloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  cacc::rt::detail::note();
  return cacc::rt::detail::raw_alloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return ::operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
  cacc::rt::detail::note();
  const std::size_t al = std::size_t(a);
  if (void* p = std::aligned_alloc(al, (n + al - 1) / al * al)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) { return ::operator new(n, a); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { std::free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { std::free(p); }

#ifndef CACC_SANITIZED
// malloc too (ASan owns malloc in the sanitizer build, so there only operator new is counted).
extern "C" void* malloc(std::size_t n) {
  cacc::rt::detail::note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  cacc::rt::detail::note();
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  cacc::rt::detail::note();
  return __libc_realloc(p, n);
}
#endif

namespace cacc::rt {
/// Allocations made by f() (every thread's, while f runs).
template <class F>
long allocations_during(F&& f) {
  detail::allocations = 0;
  detail::counting = true;
  f();
  detail::counting = false;
  return detail::allocations.load();
}
/// Start and read a count by hand (for a loop that is not one call).
inline void start_counting_allocations() noexcept {
  detail::allocations = 0;
  detail::counting = true;
}
inline long stop_counting_allocations() noexcept {
  detail::counting = false;
  return detail::allocations.load();
}
} // namespace cacc::rt
