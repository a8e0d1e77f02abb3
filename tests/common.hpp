#pragma once
// Shared helpers: networks against the PyTorch fixtures in tests/reference.
#include "cacc/cacc.hpp"
#include "common/files.hpp"
#include "thesis_data.hpp"

#include <boost/test/unit_test.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace cacc::test {

struct Reference {
  std::size_t n = 0;
  std::vector<float> x, y, logits;
};

inline Reference load_reference(const std::string& name) {
  h5::File f = h5::File::open(fixture(name + ".io.h5"));
  Reference r;
  auto x = h5::read_array<float>(f.id(), "x", f.path());
  auto y = h5::read_array<float>(f.id(), "y", f.path());
  r.n = x.dims[0];
  r.x = std::move(x.data);
  r.y = std::move(y.data);
  if (h5::exists(f.id(), "logits"))
    r.logits = h5::read_array<float>(f.id(), "logits", f.path()).data;
  return r;
}

inline float max_abs_diff(const std::vector<float>& a, const std::vector<float>& b) {
  BOOST_REQUIRE_EQUAL(a.size(), b.size());
  float m = 0;
  for (std::size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(a[i] - b[i]));
  return m;
}

/// Runs the fixture's inputs through Net (from its model file) and returns the outputs.
template <class Seq, class Backend>
std::vector<float> run_model(const Weights& w, const std::vector<float>& x) {
  auto net = make_network<Seq, Backend>(w);
  const std::size_t n = x.size() / Seq::input_shape::size;
  std::vector<float> y(n * Seq::output_shape::size);
  BOOST_REQUIRE_EQUAL(net->forward_batch(x, y), n);
  return y;
}

/// Compares Net's outputs with PyTorch's on the named fixture, for the scalar reference, the
/// default SIMD backend and any further backends (e.g. the AVX2 and SSE fallbacks).
template <class Seq, class... MoreBackends>
void check_against_reference(const std::string& name, float tol = 1e-4f) {
  const auto model = io::load_model(fixture(name + ".model.h5"), Seq::topology());
  const auto ref = load_reference(name);
  const auto scalar = run_model<Seq, Scalar>(model.weights, ref.x);
  const auto simd = run_model<Seq, DefaultBackend>(model.weights, ref.x);
  BOOST_TEST(max_abs_diff(scalar, ref.y) <= tol, name << " scalar vs PyTorch");
  BOOST_TEST(max_abs_diff(simd, ref.y) <= tol, name << " simd vs PyTorch");
  BOOST_TEST(max_abs_diff(simd, scalar) <= tol, name << " simd vs scalar");
  (
      [&] {
        const auto y = run_model<Seq, MoreBackends>(model.weights, ref.x);
        BOOST_TEST(max_abs_diff(y, ref.y) <= tol,
                   name << " " << MoreBackends::arch::name() << " vs PyTorch");
      }(),
      ...);
}

/// The narrower instruction sets this build can also run (the same kernels, other tiles).
#if XSIMD_WITH_AVX2
using Avx2Backend = Simd<xsimd::avx2>;
#endif
using Sse2Backend = Simd<xsimd::sse2>;

/// The same Sequential without its last layer (to compare logits before a Softmax).
template <class Seq, class Idx>
struct drop_last_impl;
template <class In, class... Ls, std::size_t... Is>
struct drop_last_impl<Sequential<In, Ls...>, std::index_sequence<Is...>> {
  using type = Sequential<In, typename Sequential<In, Ls...>::template layer<Is>...>;
};
template <class Seq>
using drop_last = typename drop_last_impl<Seq, std::make_index_sequence<Seq::depth - 1>>::type;

/// Logits (outputs before the final Softmax) against PyTorch's, both backends.
template <class Seq>
void check_logits(const std::string& name, float tol = 1e-4f) {
  using Head = drop_last<Seq>;
  auto model = io::load_model(fixture(name + ".model.h5"), Seq::topology());
  model.weights.layers.pop_back();
  const auto ref = load_reference(name);
  BOOST_REQUIRE(!ref.logits.empty());
  BOOST_TEST(max_abs_diff(run_model<Head, Scalar>(model.weights, ref.x), ref.logits) <= tol);
  BOOST_TEST(max_abs_diff(run_model<Head, DefaultBackend>(model.weights, ref.x), ref.logits) <=
             tol);
}

} // namespace cacc::test
