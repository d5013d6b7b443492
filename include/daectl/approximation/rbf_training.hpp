#pragma once
/// \file
/// Training of the Gaussian RBF network (rbf_network.hpp) on samples, the seeded split into
/// training and validation sets, and the fit errors (docs/theory/slider-pkm.md §7).
///
/// **Training** (`GaussianRbf::train`, may allocate and throw; symbols as in rbf_network.hpp):
/// - normalisation extremes are the column-wise min/max of the *training* samples;
/// - centres are m distinct training samples, as §7 requires, chosen with a fixed seed:
///   by default a uniformly random subset (partial Fisher–Yates,
///   `RbfCentreSelection::kRandomSubset`); optionally by k-means++ seeding (D² sampling,
///   Arthur & Vassilvitskii 2007, no Lloyd iterations, `kKMeansPlusPlus`). With the wide
///   Gaussians of §7 (b = 2 on the unit cube) the two give the same accuracy within ≈ 10 %
///   (measured on the 9-input test function, 3 seeds; the uniform subset was slightly better,
///   since D² sampling favours the corners of the box), so the simpler one is the default;
///   k-means++ helps with narrow widths or clustered data. Both use `std::mt19937_64` (whose
///   sequence the C++ standard fixes) with hand-written unbiased integer and [0, 1) draws, so
///   the centres are the same on every platform and standard library;
/// - weights solve the ridge problem min_W ‖H W − Ỹ‖²_F + κ‖W‖²_F, i.e.
///   W = (HᵀH + κI)⁻¹HᵀỸ (the bias row is penalised like the others; κ = 1e-8 is far below
///   any useful weight scale). It is solved by a Householder QR of the stacked matrix
///   [H; √κ I] rather than by a Cholesky/LDLT of HᵀH + κI. With b = 2 in 9-D the hidden
///   columns are nearly collinear: measured on the 9-input test set (N = 2100, m = 200)
///   σ_max(H) ≈ 540, σ_min(H) ≈ 1e-4, cond(H) ≈ 5e6. Forming HᵀH squares that to ≈ 3e13
///   (κ = 1e-8 is of the order of σ_min², so it barely helps), leaving ≈ 3 significant digits
///   in an LDLT solve, and wider widths or more centres push it past 1e16. The stacked QR
///   works with cond([H; √κ I]) ≤ cond(H) and is backward stable for the ridge problem. (On that
///   set both solvers happen to give the same validation error; QR is the margin.) The QR is
///   a plain unblocked Householder loop over the augmented matrix [H Ỹ; √κ I 0], so Qᵀ is
///   never formed. Its cost, ≈ 2(N + m)(m + 1)² flops, is ≈ 0.2 GFlop for
///   N = 2100, m = 200. κ must be positive (use e.g. 1e-14 for an essentially unregularised fit).
/// Measured (benchmarks/bench_rbf.cpp, -O2, this shared 2-core machine): training on 2100
/// samples ≈ 21–35 ms.
///
/// | quantity | default | unit | source |
/// |---|---|---|---|
/// | m (compensator) | 200 | – | §7 [choice] |
/// | common width b | 2.0 | normalised input | §7 [choice] (b = 0.35 fails in 9-D) |
/// | ridge κ | 1e-8 | – | §7 [choice] |
/// | split | 70 % / 30 % | – | §7 [source] |

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/approximation/detail/householder_least_squares.hpp"
#include "daectl/approximation/detail/random_sampling.hpp"
#include "daectl/approximation/detail/rbf_parameters.hpp"
#include "daectl/approximation/rbf_network.hpp"
#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::approximation {

/// How training picks the centres among the training samples.
enum class RbfCentreSelection {
  kRandomSubset,    ///< a uniformly random subset of the samples (partial Fisher–Yates) [default]
  kKMeansPlusPlus,  ///< k-means++ seeding (D² sampling) of distinct samples
};

/// Options of `GaussianRbf::train`.
struct RbfTrainingOptions {
  /// Number of centres. Required (≥ 1) for `Eigen::Dynamic`; for a fixed `NumCentres` leave it
  /// 0 or set it equal to `NumCentres`.
  int num_centres = 0;
  double width = 2.0;   ///< common width b > 0 [normalised input units]
  /// Optional per-centre widths b_j > 0 (size m); overrides `width` when not empty.
  std::vector<double> centre_widths{};
  double ridge = 1e-8;  ///< κ > 0 (it makes the least-squares problem well posed)
  std::uint64_t seed = 1;  ///< seed of the centre selection
  RbfCentreSelection centre_selection = RbfCentreSelection::kRandomSubset;

  /// Throws std::invalid_argument("RbfTrainingOptions.<field> = <value>: must be …").
  void validate() const {
    require("RbfTrainingOptions.num_centres", num_centres, [](double k) { return k >= 0.0; }, ">= 0");
    require("RbfTrainingOptions.width", width, positive_finite);
    require("RbfTrainingOptions.centre_widths", centre_widths, positive_finite);
    require("RbfTrainingOptions.ridge", ridge, positive_finite);
  }
};

namespace detail {

/// `GaussianRbf::train`, on the network's public interface.
template <class Network>
struct RbfTraining {
  static Network train(const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y,
                       const RbfTrainingOptions& options = {}) {
    const std::string fn = "GaussianRbf::train";
    options.validate();
    Eigen::Index m = Network::kNumCentres;
    if constexpr (Network::kNumCentres == Eigen::Dynamic) {
      require(fn + ": RbfTrainingOptions.num_centres", options.num_centres, [](double k) { return k >= 1.0; },
              ">= 1 for a dynamic number of centres");
      m = options.num_centres;
    } else {
      require(fn + ": RbfTrainingOptions.num_centres", options.num_centres,
              [](double k) { return k == 0.0 || k == Network::kNumCentres; },
              "0 or the network's " + std::to_string(Network::kNumCentres) + " centres");
    }
    if (x.cols() != Network::kNumInputs) {
      throw std::invalid_argument(fn + ": x has " + std::to_string(x.cols()) + " columns, the network has " +
                                  std::to_string(Network::kNumInputs) + " inputs");
    }
    if (y.cols() != Network::kNumOutputs) {
      throw std::invalid_argument(fn + ": y has " + std::to_string(y.cols()) + " columns, the network has " +
                                  std::to_string(Network::kNumOutputs) + " outputs");
    }
    if (x.rows() != y.rows()) {
      throw std::invalid_argument(fn + ": x has " + std::to_string(x.rows()) + " samples but y has " +
                                  std::to_string(y.rows()));
    }
    const Eigen::Index n = x.rows();
    if (n < std::max<Eigen::Index>(m, 2)) {
      throw std::invalid_argument(fn + ": too few samples: " + std::to_string(n) + " training samples for " +
                                  std::to_string(m) + " centres (need at least max(centres, 2))");
    }
    if (!options.centre_widths.empty() && static_cast<Eigen::Index>(options.centre_widths.size()) != m) {
      throw std::invalid_argument(fn + ": RbfTrainingOptions.centre_widths has " +
                                  std::to_string(options.centre_widths.size()) + " entries for " + std::to_string(m) +
                                  " centres");
    }
    require(fn + ": x", x, finite_number);
    require(fn + ": y", y, finite_number);

    RbfParameters<Network> p(m);
    p.input_scaling.min = x.colwise().minCoeff().transpose();
    p.input_scaling.max = x.colwise().maxCoeff().transpose();
    p.output_scaling.min = y.colwise().minCoeff().transpose();
    p.output_scaling.max = y.colwise().maxCoeff().transpose();
    const typename Network::InputVector in_range = p.input_scaling.range();
    const typename Network::OutputVector out_range = p.output_scaling.range();
    const Eigen::MatrixXd xn =
        (x.rowwise() - p.input_scaling.min.transpose()).array().rowwise() / in_range.transpose().array();
    const Eigen::MatrixXd yn =
        (y.rowwise() - p.output_scaling.min.transpose()).array().rowwise() / out_range.transpose().array();

    std::mt19937_64 rng(options.seed);
    const std::vector<Eigen::Index> idx = options.centre_selection == RbfCentreSelection::kRandomSubset
                                              ? random_subset(n, m, rng)
                                              : kmeans_plus_plus_seeding(xn, m, rng);
    if (static_cast<Eigen::Index>(idx.size()) < m) {
      throw std::invalid_argument(fn + ": the training set has only " + std::to_string(idx.size()) +
                                  " distinct input samples, fewer than the " + std::to_string(m) +
                                  " centres requested");
    }
    for (Eigen::Index j = 0; j < m; ++j) {
      p.centres.row(j) = xn.row(idx[static_cast<std::size_t>(j)]);
      p.widths(j) = options.centre_widths.empty() ? options.width : options.centre_widths[static_cast<std::size_t>(j)];
    }
    // The hidden layer of the chosen centres and widths (zero weights so far).
    const Network hidden = p.network();

    // Stacked ridge system [H; √κ I] W = [Ỹ; 0], solved as least squares by a Householder QR of
    // the augmented matrix [H Ỹ; √κ I 0].
    const Eigen::Index cols = m + 1;
    Eigen::MatrixXd ab = Eigen::MatrixXd::Zero(n + cols, cols + Network::kNumOutputs);
    typename Network::HiddenVector h;
    h.resize(cols);
    for (Eigen::Index i = 0; i < n; ++i) {
      const typename Network::InputVector xi = xn.row(i).transpose();
      hidden.hidden_layer(xi, h);
      ab.row(i).head(cols) = h.transpose();
    }
    ab.topRightCorner(n, Network::kNumOutputs) = yn;
    ab.bottomLeftCorner(cols, cols).diagonal().setConstant(std::sqrt(options.ridge));
    householder_least_squares(ab, cols, p.weights);
    if (!p.weights.allFinite()) {
      throw std::runtime_error(fn + ": the least-squares weights are not finite");
    }
    return p.network();
  }
};

}  // namespace detail

/// Training and validation sets of a split (rows are samples).
struct RbfDataSplit {
  Eigen::MatrixXd x_train, y_train;
  Eigen::MatrixXd x_validation, y_validation;
  std::vector<Eigen::Index> train_indices, validation_indices;  ///< rows of the original data
};

/// Seeded random split of the rows of (x, y): round(train_fraction · N) training samples, the
/// rest for validation (both non-empty). Deterministic for a fixed seed (portable generator).
[[nodiscard]] inline RbfDataSplit split_train_validation(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                         const Eigen::Ref<const Eigen::MatrixXd>& y,
                                                         double train_fraction = 0.7, std::uint64_t seed = 1) {
  if (x.rows() != y.rows()) {
    throw std::invalid_argument("split_train_validation: x has " + std::to_string(x.rows()) + " samples but y has " +
                                std::to_string(y.rows()));
  }
  require("split_train_validation: train_fraction", train_fraction, open_unit_interval);
  const Eigen::Index n = x.rows();
  const auto n_train = static_cast<Eigen::Index>(std::llround(train_fraction * static_cast<double>(n)));
  if (n_train < 1 || n_train >= n) {
    throw std::invalid_argument("split_train_validation: " + std::to_string(n) + " samples cannot be split into " +
                                "non-empty training and validation sets at fraction " + format_number(train_fraction));
  }
  std::mt19937_64 rng(seed);
  const std::vector<Eigen::Index> perm = detail::random_permutation(n, rng);
  RbfDataSplit s;
  s.train_indices.assign(perm.begin(), perm.begin() + n_train);
  s.validation_indices.assign(perm.begin() + n_train, perm.end());
  s.x_train.resize(n_train, x.cols());
  s.y_train.resize(n_train, y.cols());
  s.x_validation.resize(n - n_train, x.cols());
  s.y_validation.resize(n - n_train, y.cols());
  for (Eigen::Index i = 0; i < n_train; ++i) {
    s.x_train.row(i) = x.row(s.train_indices[static_cast<std::size_t>(i)]);
    s.y_train.row(i) = y.row(s.train_indices[static_cast<std::size_t>(i)]);
  }
  for (Eigen::Index i = 0; i < n - n_train; ++i) {
    s.x_validation.row(i) = x.row(s.validation_indices[static_cast<std::size_t>(i)]);
    s.y_validation.row(i) = y.row(s.validation_indices[static_cast<std::size_t>(i)]);
  }
  return s;
}

/// Fit errors of a network on a data set, per output, in output units.
template <int NumOutputs>
struct RbfErrorReport {
  Eigen::Index num_samples = 0;
  Vector<double, NumOutputs> rms = Vector<double, NumOutputs>::Zero();      ///< root-mean-square error
  Vector<double, NumOutputs> max_abs = Vector<double, NumOutputs>::Zero();  ///< maximum |error|
  Vector<double, NumOutputs> target_min = Vector<double, NumOutputs>::Zero();  ///< of the targets
  Vector<double, NumOutputs> target_max = Vector<double, NumOutputs>::Zero();  ///< of the targets

  /// rms_i / (target range_i), the accuracy relative to the spread of each output.
  [[nodiscard]] Vector<double, NumOutputs> relative_rms() const {
    const Vector<double, NumOutputs> r = target_max - target_min;
    return (rms.array() / (r.array() > 0.0).select(r, Vector<double, NumOutputs>::Ones()).array()).matrix();
  }
};

/// Errors of `net` on the samples (rows of x, y), per output.
template <int NumInputs, int NumOutputs, int NumCentres>
[[nodiscard]] RbfErrorReport<NumOutputs> rbf_errors(const GaussianRbf<NumInputs, NumOutputs, NumCentres>& net,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& x,
                                                    const Eigen::Ref<const Eigen::MatrixXd>& y) {
  if (x.cols() != NumInputs || y.cols() != NumOutputs || x.rows() != y.rows() || x.rows() == 0) {
    throw std::invalid_argument("rbf_errors: expected x (N x " + std::to_string(NumInputs) + ") and y (N x " +
                                std::to_string(NumOutputs) + ") with N >= 1, found x " + std::to_string(x.rows()) +
                                "x" + std::to_string(x.cols()) + " and y " + std::to_string(y.rows()) + "x" +
                                std::to_string(y.cols()));
  }
  RbfErrorReport<NumOutputs> rep;
  rep.num_samples = x.rows();
  rep.target_min = y.colwise().minCoeff().transpose();
  rep.target_max = y.colwise().maxCoeff().transpose();
  Vector<double, NumOutputs> sq = Vector<double, NumOutputs>::Zero();
  for (Eigen::Index i = 0; i < x.rows(); ++i) {
    const Vector<double, NumInputs> xi = x.row(i).transpose();
    const Vector<double, NumOutputs> e = net.evaluate(xi) - y.row(i).transpose();
    sq += e.cwiseAbs2();
    rep.max_abs = rep.max_abs.cwiseMax(e.cwiseAbs());
  }
  rep.rms = (sq / static_cast<double>(x.rows())).cwiseSqrt();
  return rep;
}

/// A trained network with its errors on the training and on the held-out validation samples.
template <int NumInputs, int NumOutputs, int NumCentres>
struct RbfFit {
  GaussianRbf<NumInputs, NumOutputs, NumCentres> network;
  RbfErrorReport<NumOutputs> training;
  RbfErrorReport<NumOutputs> validation;
};

/// Splits (x, y) (`train_fraction`, `split_seed`), trains on the training part and reports the
/// errors on both parts (§7: 70 % / 30 %).
template <int NumInputs, int NumOutputs, int NumCentres>
[[nodiscard]] RbfFit<NumInputs, NumOutputs, NumCentres> fit_with_validation(
    const Eigen::Ref<const Eigen::MatrixXd>& x, const Eigen::Ref<const Eigen::MatrixXd>& y,
    const RbfTrainingOptions& options = {}, double train_fraction = 0.7, std::uint64_t split_seed = 1) {
  const RbfDataSplit s = split_train_validation(x, y, train_fraction, split_seed);
  RbfFit<NumInputs, NumOutputs, NumCentres> fit{
      GaussianRbf<NumInputs, NumOutputs, NumCentres>::train(s.x_train, s.y_train, options), {}, {}};
  fit.training = rbf_errors(fit.network, s.x_train, s.y_train);
  fit.validation = rbf_errors(fit.network, s.x_validation, s.y_validation);
  return fit;
}

}  // namespace daectl::approximation
