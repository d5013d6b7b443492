// Private to daectl (a detail/ header, not API): seeded sampling for RBF training.
#pragma once
/// \file
/// Portable random draws and the seeded samplers of the RBF training (rbf_training.hpp).
///
/// `std::mt19937_64`'s sequence is fixed by the C++ standard, but the algorithms of
/// `std::uniform_int_distribution` and friends are not; the draws below are written out, so a
/// seed selects the same centres and the same split on every platform and standard library.

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <random>
#include <utility>
#include <vector>

namespace daectl::approximation::detail {

/// Unbiased integer in [0, n) from the raw 64-bit generator (rejection of the 2^64 mod n
/// lowest values).
inline std::uint64_t uniform_index(std::mt19937_64& rng, std::uint64_t n) {
  const std::uint64_t threshold = (0 - n) % n;  // 2^64 mod n
  for (;;) {
    const std::uint64_t r = rng();
    if (r >= threshold) return r % n;
  }
}

/// Uniform double in [0, 1) with 53 random bits.
inline double uniform_unit(std::mt19937_64& rng) { return static_cast<double>(rng() >> 11) * 0x1.0p-53; }

/// m distinct indices of 0 … n − 1, a uniformly random subset in the order drawn (the first m
/// steps of a Fisher–Yates shuffle). Needs m ≤ n.
inline std::vector<Eigen::Index> random_subset(Eigen::Index n, Eigen::Index m, std::mt19937_64& rng) {
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  std::vector<Eigen::Index> chosen;
  chosen.reserve(static_cast<std::size_t>(m));
  for (Eigen::Index i = 0; i < m; ++i) {
    const auto k = static_cast<Eigen::Index>(uniform_index(rng, static_cast<std::uint64_t>(n - i)));
    std::swap(perm[static_cast<std::size_t>(i)], perm[static_cast<std::size_t>(i + k)]);
    chosen.push_back(perm[static_cast<std::size_t>(i)]);
  }
  return chosen;
}

/// 0 … n − 1 in a uniformly random order (Fisher–Yates from the last element).
inline std::vector<Eigen::Index> random_permutation(Eigen::Index n, std::mt19937_64& rng) {
  std::vector<Eigen::Index> perm(static_cast<std::size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) perm[static_cast<std::size_t>(i)] = i;
  for (Eigen::Index i = n - 1; i > 0; --i) {
    const auto k = static_cast<std::size_t>(uniform_index(rng, static_cast<std::uint64_t>(i + 1)));
    std::swap(perm[static_cast<std::size_t>(i)], perm[k]);
  }
  return perm;
}

/// k-means++ seeding (D² sampling, Arthur & Vassilvitskii 2007, no Lloyd iterations) of m
/// distinct rows of x: the first uniformly, each next one with probability ∝ D², the squared
/// distance to the nearest row chosen so far. Returns fewer than m indices when x has fewer
/// distinct rows (every remaining D² is 0).
inline std::vector<Eigen::Index> kmeans_plus_plus_seeding(const Eigen::MatrixXd& x, Eigen::Index m,
                                                          std::mt19937_64& rng) {
  const Eigen::Index n = x.rows();
  std::vector<Eigen::Index> chosen;
  chosen.reserve(static_cast<std::size_t>(m));
  if (m == 0) return chosen;
  Eigen::VectorXd d2 = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  auto next = static_cast<Eigen::Index>(uniform_index(rng, static_cast<std::uint64_t>(n)));
  for (Eigen::Index c = 0; c < m; ++c) {
    chosen.push_back(next);
    if (c + 1 == m) break;
    const Eigen::RowVectorXd centre = x.row(next);
    d2 = d2.cwiseMin((x.rowwise() - centre).rowwise().squaredNorm());
    const double total = d2.sum();
    if (!(total > 0.0)) break;  // only c + 1 distinct rows
    const double target = uniform_unit(rng) * total;
    double acc = 0.0;
    next = -1;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (d2(i) > 0.0) {
        acc += d2(i);
        next = i;  // last sample with positive weight (guards round-off at the end)
        if (acc > target) break;
      }
    }
  }
  return chosen;
}

}  // namespace daectl::approximation::detail
