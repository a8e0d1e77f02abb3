#pragma once
/// \file
/// Gaussian-process regression for Bayesian optimisation (Rasmussen & Williams 2006, Alg. 2.1):
/// a Matern 5/2 kernel with one length scale per dimension (ARD), a signal variance and a noise
/// term, hyper-parameters fitted by maximising the log marginal likelihood; expected improvement
/// and upper-confidence-bound acquisitions.
#include "cacc/core/error.hpp"
#include "cacc/core/random.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

namespace cacc::tune {

struct GpHyper {
  std::vector<double> length; ///< per dimension
  double signal = 1.0;        ///< signal variance
  double noise = 1e-2;        ///< noise variance
};

/// k(a, b) = signal (1 + sqrt5 r + 5/3 r^2) exp(-sqrt5 r), r^2 = sum_d ((a_d - b_d) / l_d)^2.
inline double matern52(const double* a, const double* b, const GpHyper& h) {
  double r2 = 0;
  for (std::size_t d = 0; d < h.length.size(); ++d) {
    const double t = (a[d] - b[d]) / h.length[d];
    r2 += t * t;
  }
  const double r = std::sqrt(5.0 * r2);
  return h.signal * (1.0 + r + r * r / 3.0) * std::exp(-r);
}

/// Points as rows, each row contiguous.
using Points = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

/// A zero-mean GP conditioned on (X, y) with given hyper-parameters.
class GaussianProcess {
public:
  GaussianProcess(Points X, Eigen::VectorXd y, GpHyper h)
      : X_(std::move(X)), y_(std::move(y)), h_(std::move(h)) {
    if (X_.rows() != y_.size() || X_.rows() == 0) throw Error("gp: no data, or X and y differ");
    if (std::size_t(X_.cols()) != h_.length.size()) throw Error("gp: one length scale per column");
    const Eigen::Index n = X_.rows();
    Eigen::MatrixXd K(n, n);
    for (Eigen::Index i = 0; i < n; ++i)
      for (Eigen::Index j = 0; j <= i; ++j)
        K(i, j) = K(j, i) =
            matern52(X_.row(i).data(), X_.row(j).data(), h_) + (i == j ? h_.noise : 0.0);
    llt_.compute(K);
    if (llt_.info() != Eigen::Success)
      throw Error("gp: the kernel matrix is not positive definite");
    alpha_ = llt_.solve(y_);
  }

  /// log p(y | X, hyper) = -y^T alpha / 2 - sum log L_ii - n/2 log 2 pi.
  double log_marginal_likelihood() const {
    const Eigen::MatrixXd L = llt_.matrixL();
    return -0.5 * y_.dot(alpha_) - L.diagonal().array().log().sum() -
           0.5 * double(y_.size()) * std::log(2.0 * M_PI);
  }

  /// Posterior mean and standard deviation of the latent function at x (no noise added).
  std::pair<double, double> predict(const std::vector<double>& x) const {
    const Eigen::Index n = X_.rows();
    Eigen::VectorXd k(n);
    for (Eigen::Index i = 0; i < n; ++i) k[i] = matern52(X_.row(i).data(), x.data(), h_);
    const double mean = k.dot(alpha_);
    const Eigen::VectorXd v = llt_.matrixL().solve(k);
    const double var = std::max(0.0, h_.signal - v.squaredNorm());
    return {mean, std::sqrt(var)};
  }
  const GpHyper& hyper() const { return h_; }

private:
  Points X_;
  Eigen::VectorXd y_;
  GpHyper h_;
  Eigen::LLT<Eigen::MatrixXd> llt_;
  Eigen::VectorXd alpha_;
};

/// A GP on standardised targets with hyper-parameters that maximise the log marginal likelihood:
/// coordinate search in log space (length scales in [1e-2, 1e2], signal in [1e-2, 1e2], noise in
/// [1e-6, 1]), from a few starting points; predictions back in the targets' units.
class FittedGp {
public:
  FittedGp(const std::vector<std::vector<double>>& xs, const std::vector<double>& ys,
           std::uint64_t seed = 1) {
    if (xs.empty() || xs.size() != ys.size()) throw Error("gp: no data, or X and y differ");
    const std::size_t n = xs.size(), d = xs.front().size();
    Points X{Eigen::Index(n), Eigen::Index(d)};
    Eigen::VectorXd y{Eigen::Index(n)};
    for (std::size_t i = 0; i < n; ++i) {
      if (xs[i].size() != d) throw Error("gp: points of different dimensions");
      for (std::size_t k = 0; k < d; ++k) X(Eigen::Index(i), Eigen::Index(k)) = xs[i][k];
      y[Eigen::Index(i)] = ys[i];
    }
    mean_ = y.mean();
    const double var = n > 1 ? (y.array() - mean_).square().sum() / double(n - 1) : 0.0;
    scale_ = var > 1e-12 ? std::sqrt(var) : 1.0;
    const Eigen::VectorXd z = (y.array() - mean_) / scale_;

    // theta = log(l_1..l_d, signal, noise)
    const std::size_t m = d + 2;
    std::vector<double> lo(m, std::log(1e-2)), hi(m, std::log(1e2));
    lo[d + 1] = std::log(1e-6), hi[d + 1] = 0.0;
    auto hyper_of = [&](const std::vector<double>& t) {
      GpHyper h;
      for (std::size_t k = 0; k < d; ++k) h.length.push_back(std::exp(t[k]));
      h.signal = std::exp(t[d]), h.noise = std::exp(t[d + 1]);
      return h;
    };
    auto lml = [&](const std::vector<double>& t) {
      try {
        return GaussianProcess(X, z, hyper_of(t)).log_marginal_likelihood();
      } catch (const Error&) {
        return -std::numeric_limits<double>::infinity();
      }
    };
    Rng rng(seed);
    std::vector<double> best_t;
    double best = -std::numeric_limits<double>::infinity();
    for (int start = 0; start < 6; ++start) {
      std::vector<double> t(m);
      for (std::size_t k = 0; k < m; ++k)
        t[k] = start == 0 ? (k < d    ? std::log(0.5)
                             : k == d ? 0.0
                                      : std::log(1e-2))
                          : rng.uniform(lo[k], hi[k]);
      double f = lml(t);
      for (double step = 1.0; step > 1e-3; step *= 0.5) {
        for (bool moved = true; moved;) {
          moved = false;
          for (std::size_t k = 0; k < m; ++k)
            for (double dir : {-1.0, 1.0}) {
              std::vector<double> u = t;
              u[k] = std::clamp(u[k] + dir * step, lo[k], hi[k]);
              const double g = lml(u);
              if (g > f + 1e-12) t = u, f = g, moved = true;
            }
        }
      }
      if (f > best) best = f, best_t = t;
    }
    if (!std::isfinite(best)) throw Error("gp: no hyper-parameters fit the data");
    gp_.emplace(X, z, hyper_of(best_t));
    lml_ = best;
  }

  /// Mean and standard deviation in the targets' units.
  std::pair<double, double> predict(const std::vector<double>& x) const {
    const auto [m, s] = gp_->predict(x);
    return {mean_ + scale_ * m, scale_ * s};
  }
  const GpHyper& hyper() const { return gp_->hyper(); }
  /// The log marginal likelihood of the standardised targets at the fitted hyper-parameters.
  double log_marginal_likelihood() const { return lml_; }

private:
  std::optional<GaussianProcess> gp_;
  double mean_ = 0, scale_ = 1, lml_ = 0;
};

/// Expected improvement over `best` for maximisation: (mu - best - xi) Phi(z) + sd phi(z).
inline double expected_improvement(double mu, double sd, double best, double xi = 0.0) {
  if (sd <= 0) return std::max(0.0, mu - best - xi);
  const double z = (mu - best - xi) / sd;
  const double Phi = 0.5 * std::erfc(-z / std::sqrt(2.0));
  const double phi = std::exp(-0.5 * z * z) / std::sqrt(2.0 * M_PI);
  return (mu - best - xi) * Phi + sd * phi;
}

/// Upper confidence bound: mu + kappa sd.
inline double upper_confidence_bound(double mu, double sd, double kappa = 2.0) {
  return mu + kappa * sd;
}

} // namespace cacc::tune
