#pragma once
/// \file
/// Gaussian radial-basis-function network with stored min–max normalisation: the network type
/// and its evaluation (docs/theory/slider-pkm.md §7, (22)–(23)). Training is in
/// rbf_training.hpp, the text file format in rbf_text_format.hpp: the network's `train`,
/// `save` and `load` members call into those headers, so include the header of what you call.
///
/// **Model.** For an input x ∈ ℝⁿ (n = `NumInputs`) the network evaluates
/// \f[
///   \tilde x_k = \frac{x_k - x_{k,\min}}{r_k},\qquad
///   h_j = \exp\!\Big(-\frac{\lVert \tilde x - c_j\rVert^2}{2 b_j^2}\Big),\ j = 1\dots m,\qquad
///   h_{m+1} = 1,
/// \f]
/// \f[
///   \tilde y = W^T H,\qquad y_i = y_{i,\min} + s_i\,\tilde y_i ,
/// \f]
/// with H = [h_1 … h_m, 1]ᵀ and W ∈ ℝ^{(m+1)×p} (p = `NumOutputs`).
/// - r_k = x_{k,max} − x_{k,min} and s_i = y_{i,max} − y_{i,min} are the ranges of the training
///   set; a zero range (a constant column) is replaced by 1 so that the map stays invertible.
///   Inputs outside the training box are *not* clamped (the Gaussians extrapolate smoothly to
///   the bias).
/// - Centres c_j live in normalised input units, [0, 1]ⁿ for training samples.
/// - Widths b_j are per centre; training uses one common width (default 2.0, §7).
/// - **Bias unit**: the last row of W multiplies a constant hidden unit h_{m+1} = 1. With wide
///   Gaussians the hidden units are nearly collinear with a constant, and a separate constant
///   unit lets the network represent an output offset (e.g. τ_c2 ≈ 765…772 in §7) without
///   large cancelling weights.
///
/// **Evaluation** (`evaluate`, `const noexcept`, no heap): normalise; then, four centres at a
/// time, the squared distances ‖c_j‖² − 2 c_jᵀx̃ + ‖x̃‖² (‖c_j‖² precomputed), h_j by a
/// vectorised exponential, and the accumulation of Wᵀ H (detail/gaussian_layer_kernel.hpp: what
/// it computes, its accuracy, and how it uses AVX2 + FMA where the processor has them without
/// asking for a compiler flag); de-normalise. A non-finite input returns an all-NaN output
/// explicitly (the clamp of the distance at 0 must not turn NaN into a plausible number).
/// Measured: benchmarks/bench_rbf.cpp and docs/performance.md.
///
/// **Fixed vs. dynamic number of centres.** `NumCentres` is a compile-time size (the
/// compensator: `GaussianRbf<9, 3, 200>`) or `Eigen::Dynamic`. The fixed form is the default
/// for controllers (docs/design.md P7): the network is a plain value of ≈ 21 kB at 9/3/200 with no
/// heap at all, so copying it into a controller, or a controller into a closed loop, never
/// allocates, and sizes are checked when compiling. `Eigen::Dynamic` is supported for tools
/// that choose m at run time (tuning sweeps, loading a file of unknown size) and for networks
/// too large to live comfortably on the stack: a fixed network occupies ≈ 8·m·(n + p + 3)
/// bytes, and Eigen rejects at compile time any fixed member above EIGEN_STACK_ALLOCATION_LIMIT
/// (128 kB; the m × n centre matrix is the largest, so m ≤ ≈ 1800 at n = 9). Its storage is
/// allocated once at training or loading; `evaluate` still never allocates: it works on the
/// parameters in place with a fixed number of registers, the same code path as the fixed form.
/// Both forms give bit-identical results for the same parameters.
///
/// Online adaptation of W (§6.4, off by default) needs the hidden vector: `hidden_layer`
/// returns H for a normalised input; the weights of a network are immutable, so an adaptive
/// controller keeps its own Ŵ as explicit state (docs/design.md P3).

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <iosfwd>
#include <limits>
#include <stdexcept>
#include <string>

#include "daectl/core/scalar.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/approximation/detail/gaussian_layer_kernel.hpp"

namespace daectl::approximation {

struct RbfTrainingOptions;  // rbf_training.hpp

namespace detail {
// The implementations behind GaussianRbf::train (rbf_training.hpp) and save/load
// (rbf_text_format.hpp), which use only the network's public interface. An "incomplete type"
// error naming one of them means that its header is not included.
template <class Network>
struct RbfTraining;
template <class Network>
struct RbfTextFormat;
}  // namespace detail

/// Per-column min–max normalisation to [0, 1]; a zero range is replaced by 1.
template <int N>
struct MinMaxScaling {
  Vector<double, N> min = Vector<double, N>::Zero();
  Vector<double, N> max = Vector<double, N>::Ones();

  /// max − min, with 0 replaced by 1.
  [[nodiscard]] Vector<double, N> range() const noexcept {
    const Vector<double, N> r = max - min;
    return (r.array() > 0.0).select(r, Vector<double, N>::Ones());
  }
  [[nodiscard]] Vector<double, N> normalise(const Eigen::Ref<const Vector<double, N>>& x) const noexcept {
    return ((x - min).array() / range().array()).matrix();
  }
  [[nodiscard]] Vector<double, N> denormalise(const Eigen::Ref<const Vector<double, N>>& xn) const noexcept {
    return min + (xn.array() * range().array()).matrix();
  }
};

/// Gaussian RBF network x ∈ ℝ^NumInputs → y ∈ ℝ^NumOutputs with NumCentres Gaussian units
/// plus a bias unit (see the file documentation). An immutable value: build it with `train`
/// (approximation/rbf_training.hpp), `load`/`load_from_file` (approximation/rbf_text_format.hpp)
/// or the validating parameter constructor. A default-constructed network evaluates to zero
/// everywhere.
template <int NumInputs, int NumOutputs, int NumCentres>
class GaussianRbf {
  static_assert(NumInputs >= 1 && NumOutputs >= 1, "GaussianRbf needs at least one input and one output");
  static_assert(NumCentres >= 1 || NumCentres == Eigen::Dynamic,
                "NumCentres must be positive or Eigen::Dynamic");
  // The kernel reads c_j(k) at k·m + j and W(j, i) at i·(m + 1) + j: column-major storage (a
  // single row is the same layout either way).
  static_assert(!Matrix<double, NumCentres, NumInputs>::IsRowMajor || NumCentres == 1, "centres must be column-major");

 public:
  static constexpr int kNumInputs = NumInputs;
  static constexpr int kNumOutputs = NumOutputs;
  static constexpr int kNumCentres = NumCentres;
  static constexpr int kNumHidden = NumCentres == Eigen::Dynamic ? Eigen::Dynamic : NumCentres + 1;

  using InputVector = Vector<double, NumInputs>;
  using OutputVector = Vector<double, NumOutputs>;
  using CentreMatrix = Matrix<double, NumCentres, NumInputs>;  ///< row j = c_jᵀ (normalised)
  using WidthVector = Vector<double, NumCentres>;              ///< b_j
  using WeightMatrix = Matrix<double, kNumHidden, NumOutputs>; ///< W; row m is the bias row
  using HiddenVector = Vector<double, kNumHidden>;             ///< H = [h_1 … h_m, 1]
  using InputScaling = MinMaxScaling<NumInputs>;
  using OutputScaling = MinMaxScaling<NumOutputs>;

  GaussianRbf() {
    if constexpr (NumCentres == Eigen::Dynamic) {
      centres_.resize(0, NumInputs);
      widths_.resize(0);
      weights_.setZero(1, NumOutputs);
    } else {
      centres_.setZero();
      widths_.setOnes();
      weights_.setZero();
    }
    set_derived();
  }

  /// From parameters (validated; throws std::invalid_argument): finite values, min ≤ max,
  /// b_j > 0, consistent m for `Eigen::Dynamic`.
  GaussianRbf(const InputScaling& input_scaling, const OutputScaling& output_scaling, const CentreMatrix& centres,
              const WidthVector& widths, const WeightMatrix& weights)
      : input_scaling_(input_scaling),
        output_scaling_(output_scaling),
        centres_(centres),
        widths_(widths),
        weights_(weights) {
    validate_parameters();
    set_derived();
  }

  [[nodiscard]] Eigen::Index num_centres() const noexcept { return centres_.rows(); }
  [[nodiscard]] const InputScaling& input_scaling() const noexcept { return input_scaling_; }
  [[nodiscard]] const OutputScaling& output_scaling() const noexcept { return output_scaling_; }
  [[nodiscard]] const CentreMatrix& centres() const noexcept { return centres_; }
  [[nodiscard]] const WidthVector& widths() const noexcept { return widths_; }
  [[nodiscard]] const WeightMatrix& weights() const noexcept { return weights_; }

  /// y = denormalise(Wᵀ H(normalise(x))). No heap, no throw; all-NaN if x is not finite.
  ///
  /// Accuracy: the squared distances use ‖c‖² − 2cᵀx̃ + ‖x̃‖² (clamped at 0), whose absolute
  /// rounding error is ≈ ε(‖c‖² + ‖x̃‖²) ≈ 1e-15 on the unit cube; h_j then has a relative
  /// error ≈ 1e-15/(2b²), negligible for any width b ≳ 1e-4 in normalised units. It halves the
  /// distance cost against the direct form (measured: 0.26 vs 0.52 µs at 9/200).
  [[nodiscard]] OutputVector evaluate(const Eigen::Ref<const InputVector>& x) const noexcept {
    if (!x.allFinite()) return OutputVector::Constant(std::numeric_limits<double>::quiet_NaN());
    const InputVector xn = input_scaling_.normalise(x);
    const InputVector m2x = -2.0 * xn;
    OutputVector acc;
    detail::gaussian_layer_outputs<NumInputs, NumOutputs>(layer_view(), m2x.data(), xn.squaredNorm(), acc.data());
    return output_scaling_.denormalise(acc);
  }

  /// Hidden vector H = [h_1 … h_m, 1] of a *normalised* input x̃ (for online weight laws).
  /// `h` must have m + 1 entries. No heap, no throw.
  void hidden_layer(const Eigen::Ref<const InputVector>& x_normalised, Eigen::Ref<HiddenVector> h) const noexcept {
    const Eigen::Index m = num_centres();
    const InputVector m2x = -2.0 * x_normalised;
    detail::gaussian_layer_hidden<NumInputs>(layer_view(), m2x.data(), x_normalised.squaredNorm(), h.data());
    h(m) = 1.0;
  }

  /// Trains on N samples (rows of x: N × NumInputs, y: N × NumOutputs). Allocates; throws
  /// std::invalid_argument on bad sizes, too few samples (N < max(m, 2)), non-finite data,
  /// invalid options, or fewer distinct samples than centres. Needs rbf_training.hpp.
  [[nodiscard]] static GaussianRbf train(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                         const Eigen::Ref<const Eigen::MatrixXd>& y,
                                         const RbfTrainingOptions& options) {
    return detail::RbfTraining<GaussianRbf>::train(x, y, options);
  }
  /// `train` with the default `RbfTrainingOptions`. Needs rbf_training.hpp.
  [[nodiscard]] static GaussianRbf train(const Eigen::Ref<const Eigen::MatrixXd>& x,
                                         const Eigen::Ref<const Eigen::MatrixXd>& y) {
    return detail::RbfTraining<GaussianRbf>::train(x, y);
  }

  /// Writes the version-1 text format. Throws std::runtime_error if the stream fails. Needs
  /// rbf_text_format.hpp, like the three below.
  void save(std::ostream& out) const { detail::RbfTextFormat<GaussianRbf>::save(*this, out); }
  /// Writes the text format to `path` (overwriting). Throws std::runtime_error naming the path.
  void save_to_file(const std::string& path) const { detail::RbfTextFormat<GaussianRbf>::save_to_file(*this, path); }
  /// Reads the text format; `name` is used in error messages. Throws std::runtime_error
  /// "rbf file '<name>', line <k>: …" on any malformed, truncated or mismatching content.
  [[nodiscard]] static GaussianRbf load(std::istream& in, const std::string& name = "<stream>") {
    return detail::RbfTextFormat<GaussianRbf>::load(in, name);
  }
  /// `load` from a file; errors name the path.
  [[nodiscard]] static GaussianRbf load_from_file(const std::string& path) {
    return detail::RbfTextFormat<GaussianRbf>::load_from_file(path);
  }

 private:
  /// The parameters as the kernel reads them (column-major, centres along the rows).
  [[nodiscard]] detail::GaussianLayerView layer_view() const noexcept {
    detail::GaussianLayerView v;
    v.centres = centres_.data();
    v.centre_sq_norm = centre_sq_norm_.data();
    v.neg_half_inv_width_sq = neg_half_inv_width_sq_.data();
    v.weights = weights_.data();
    v.num_centres = num_centres();
    return v;
  }

  /// Throws std::invalid_argument("GaussianRbf.<member> = <value>: must be …") or, for
  /// inconsistent sizes, naming the sizes.
  void validate_parameters() const {
    require("GaussianRbf.input_scaling.min", input_scaling_.min, finite_number);
    require("GaussianRbf.input_scaling.max", input_scaling_.max, finite_number);
    require("GaussianRbf.output_scaling.min", output_scaling_.min, finite_number);
    require("GaussianRbf.output_scaling.max", output_scaling_.max, finite_number);
    require("GaussianRbf.centres", centres_, finite_number);
    require("GaussianRbf.weights", weights_, finite_number);
    require_ordered("input_scaling", input_scaling_);
    require_ordered("output_scaling", output_scaling_);
    if (widths_.size() != centres_.rows() || weights_.rows() != centres_.rows() + 1) {
      throw std::invalid_argument("GaussianRbf: " + std::to_string(centres_.rows()) +
                                  " centres need as many widths (found " + std::to_string(widths_.size()) +
                                  ") and one more weight row (found " + std::to_string(weights_.rows()) + ")");
    }
    if (centres_.rows() < 1) throw std::invalid_argument("GaussianRbf: a network needs at least one centre, got 0");
    require("GaussianRbf.widths", widths_, positive_finite);
    // −1/(2 b²) must be finite: b² may not underflow (b ≥ 1e-150; any useful width is ≫ that).
    require("GaussianRbf.widths", widths_, [](double b) { return b >= 1e-150; },
            "at least 1e-150 (1/(2 b^2) must be finite)");
  }

  /// scaling.max[k] ≥ scaling.min[k] for every k.
  template <int N>
  static void require_ordered(const std::string& name, const MinMaxScaling<N>& scaling) {
    for (Eigen::Index k = 0; k < scaling.min.size(); ++k) {
      const double lo = scaling.min(k);
      const std::string index = std::string("[").append(std::to_string(k)).append("]");  // not "[" + s: GCC 12 -Wrestrict
      require("GaussianRbf." + name + ".max" + index, scaling.max(k), [lo](double hi) { return hi >= lo; },
              ">= " + name + ".min" + index + " = " + format_number(lo));
    }
  }

  void set_derived() {
    neg_half_inv_width_sq_ = (-0.5 / widths_.array().square()).matrix();
    centre_sq_norm_ = centres_.rowwise().squaredNorm();
  }

  InputScaling input_scaling_{};
  OutputScaling output_scaling_{};
  CentreMatrix centres_;
  WidthVector widths_;
  WeightMatrix weights_;
  WidthVector neg_half_inv_width_sq_;  ///< −1/(2 b_j²), derived from widths_
  WidthVector centre_sq_norm_;         ///< ‖c_j‖², derived from centres_
};

}  // namespace daectl::approximation
