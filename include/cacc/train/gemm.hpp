#pragma once
/// \file
/// The three matrix products of training (row-major, contiguous): C = A B, C += A^T B and
/// C = A B^T, on Eigen's GEMM.
///
/// They are function templates behind plain pointers so that a program can compile them once:
/// Eigen's GEMM kernels take several seconds to compile, and every translation unit that trains
/// a network would compile them again. Under CACC_TRAIN_EXTERN a translation unit sees
/// declarations only, and no Eigen (train/instantiate.hpp).
#include <cstddef>

namespace cacc::train {

/// C (m x n) = A (m x k) B (k x n).
template <class T>
void gemm_nn(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n);
/// C (m x n) += A^T B, with A (k x m) and B (k x n).
template <class T>
void gemm_tn_add(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n);
/// C (m x n) = A (m x k) B^T, with B (n x k).
template <class T>
void gemm_nt(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n);

} // namespace cacc::train

#define CACC_TRAIN_GEMM_INSTANTIATE(T)                                                             \
  template void cacc::train::gemm_nn<T>(const T*, const T*, T*, std::size_t, std::size_t,          \
                                        std::size_t);                                              \
  template void cacc::train::gemm_tn_add<T>(const T*, const T*, T*, std::size_t, std::size_t,      \
                                            std::size_t);                                          \
  template void cacc::train::gemm_nt<T>(const T*, const T*, T*, std::size_t, std::size_t,          \
                                        std::size_t);

#ifndef CACC_TRAIN_EXTERN
#include <Eigen/Core>

namespace cacc::train {
namespace detail {
template <class T>
using RowMajorMap = Eigen::Map<Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
template <class T>
using ConstRowMajorMap =
    Eigen::Map<const Eigen::Matrix<T, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;
inline Eigen::Index ix(std::size_t n) { return Eigen::Index(n); }
} // namespace detail

template <class T>
void gemm_nn(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n) {
  using namespace detail;
  RowMajorMap<T>(c, ix(m), ix(n)).noalias() =
      ConstRowMajorMap<T>(a, ix(m), ix(k)) * ConstRowMajorMap<T>(b, ix(k), ix(n));
}

template <class T>
void gemm_tn_add(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n) {
  using namespace detail;
  RowMajorMap<T>(c, ix(m), ix(n)).noalias() +=
      ConstRowMajorMap<T>(a, ix(k), ix(m)).transpose() * ConstRowMajorMap<T>(b, ix(k), ix(n));
}

template <class T>
void gemm_nt(const T* a, const T* b, T* c, std::size_t m, std::size_t k, std::size_t n) {
  using namespace detail;
  RowMajorMap<T>(c, ix(m), ix(n)).noalias() =
      ConstRowMajorMap<T>(a, ix(m), ix(k)) * ConstRowMajorMap<T>(b, ix(n), ix(k)).transpose();
}

} // namespace cacc::train
#endif
