// Inference allocates nothing: every global allocation is counted while forward runs.
#define BOOST_TEST_MODULE allocation
// Our operator new is malloc underneath, so our operator delete rightly calls free.
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
#include "common.hpp"

#include <atomic>
#include <cstdlib>
#include <new>

#ifndef CACC_SANITIZED
extern "C" void* __libc_malloc(std::size_t);
extern "C" void* __libc_calloc(std::size_t, std::size_t);
extern "C" void* __libc_realloc(void*, std::size_t);
#endif

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
void note() {
  if (counting.load(std::memory_order_relaxed)) allocations.fetch_add(1);
}
/// The allocation under operator new, not counted a second time as a malloc.
void* raw_alloc(std::size_t n) {
#ifdef CACC_SANITIZED
  return std::malloc(n);
#else
  return __libc_malloc(n);
#endif
}
} // namespace

// Every replaceable form of operator new funnels through note().
void* operator new(std::size_t n) {
  note();
  if (void* p = raw_alloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n) { return ::operator new(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return raw_alloc(n ? n : 1);
}
void* operator new[](std::size_t n, const std::nothrow_t& t) noexcept {
  return ::operator new(n, t);
}
void* operator new(std::size_t n, std::align_val_t a) {
  note();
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
  note();
  return __libc_malloc(n);
}
extern "C" void* calloc(std::size_t n, std::size_t m) {
  note();
  return __libc_calloc(n, m);
}
extern "C" void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
#endif

using namespace cacc;

using ThesisNetwork = Network<models::ThesisNet>;
static_assert(noexcept(std::declval<ThesisNetwork&>().forward(
    std::declval<std::span<const float, 3072>>(), std::declval<std::span<float, 3>>())));
static_assert(noexcept(std::declval<ThesisNetwork&>().forward_batch(
    std::declval<std::span<const float>>(), std::declval<std::span<float>>())));

template <class F>
long allocations_during(F&& f) {
  allocations = 0;
  counting = true;
  f();
  counting = false;
  return allocations.load();
}

BOOST_AUTO_TEST_SUITE(allocation)

BOOST_AUTO_TEST_CASE(the_counter_counts) {
  BOOST_TEST(allocations_during([] {
               int* p = new int(1);
               asm volatile("" : : "r"(p) : "memory"); // keep the compiler from eliding it
               delete p;
             }) == 1);
  BOOST_TEST(allocations_during([] { std::vector<float> v(100); }) == 1);
}

BOOST_AUTO_TEST_CASE(forward_allocates_nothing) {
  using Net = models::ThesisNet;
  const auto m = io::load_model(test::fixture("thesis_net.model.h5"), Net::topology());
  auto net = make_network<Net>(m.weights);
  auto scalar = make_network<Net, Scalar>(m.weights);
  const auto ref = test::load_reference("thesis_net");
  std::vector<float> y(ref.n * 3);
  std::array<float, 3> one{};
  const long n = allocations_during([&] {
    for (int r = 0; r < 10; ++r) {
      net->forward(std::span<const float, 3072>(ref.x.data(), 3072), one);
      net->forward_batch(ref.x, y);
    }
    scalar->forward(std::span<const float, 3072>(ref.x.data(), 3072), one);
  });
  BOOST_TEST(n == 0);
  BOOST_TEST(std::abs(one[0] - ref.y[0]) < 1e-4f); // and it computed something real
}

BOOST_AUTO_TEST_SUITE_END()
