#pragma once
/// \file
/// The offline training of the slider PKM's RBF compensator τ̂_c (docs/theory/slider-pkm.md §7):
/// `sample_compensator_targets` draws q, q̇, q̈ uniformly (fixed seed) on a box around the task
/// and evaluates τ_cc + G of a model there; `train_compensator` splits the samples 70/30, fits
/// m = 200 centres with width b = 2.0 (normalised units) and ridge κ = 1e-8, and reports the
/// training and validation errors. The network it returns is what `RbfCompensation`
/// (pkm_compensator.hpp) evaluates.
///
/// A header of its own because training instantiates the least-squares fit, which every
/// translation unit that only evaluates a compensator would otherwise compile too
/// (docs/testing.md, "Build time").

#include <Eigen/Core>

#include <cstdint>
#include <random>
#include <sstream>
#include <stdexcept>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/slider_pm3.hpp"

namespace daectl::controllers {

/// The sampling box of the training data (§7 [choice]): q, q̇, q̈ uniform on
/// centre ± half_width per coordinate.
struct CompensatorSampleBox {
  Vector3d position_centre{0.0, 0.0, 0.5235987755982988};  ///< (y, z, β) [m, m, rad]; β = π/6
  Vector3d position_half_width{0.07, 0.07, 0.05};           ///< [m, m, rad]
  Vector3d velocity_half_width{0.1, 0.1, 0.05};             ///< [m/s, m/s, rad/s]
  Vector3d acceleration_half_width{0.2, 0.2, 0.1};          ///< [m/s², m/s², rad/s²]

  /// Throws std::invalid_argument naming the field, the index and the value.
  void validate() const {
    require("CompensatorSampleBox.position_centre", position_centre, finite_number);
    require("CompensatorSampleBox.position_half_width", position_half_width, positive_finite);
    require("CompensatorSampleBox.velocity_half_width", velocity_half_width, positive_finite);
    require("CompensatorSampleBox.acceleration_half_width", acceleration_half_width, positive_finite);
  }
};

/// Training data: rows x = [q, q̇, q̈] (N × 9) and y = τ_cc + G (N × 3).
struct CompensatorSamples {
  Eigen::MatrixXd x;
  Eigen::MatrixXd y;
};

/// `count` samples drawn uniformly on `box` with a portable generator (mt19937_64, 53-bit
/// mantissas), so a seed gives the same data on every platform. Throws std::invalid_argument on
/// a bad box or count, std::domain_error naming the sample and its pose if the box leaves the
/// reachable, non-singular workspace of `model`.
inline CompensatorSamples sample_compensator_targets(const models::SliderPm3<double>& model,
                                                     const CompensatorSampleBox& box, int count,
                                                     std::uint64_t seed) {
  box.validate();
  require("sample_compensator_targets: count", count, [](double n) { return n >= 1.0; }, ">= 1");
  std::mt19937_64 rng(seed);
  auto uniform = [&rng] {  // in [-1, 1)
    return 2.0 * (static_cast<double>(rng() >> 11) * 0x1.0p-53) - 1.0;
  };
  CompensatorSamples s{Eigen::MatrixXd(count, 9), Eigen::MatrixXd(count, 3)};
  for (int k = 0; k < count; ++k) {
    Vector3d q, v, a;
    for (int i = 0; i < 3; ++i) q[i] = box.position_centre[i] + box.position_half_width[i] * uniform();
    for (int i = 0; i < 3; ++i) v[i] = box.velocity_half_width[i] * uniform();
    for (int i = 0; i < 3; ++i) a[i] = box.acceleration_half_width[i] * uniform();
    const KinematicStatus st = model.check_singularity(q);
    if (st != KinematicStatus::kOk) {
      std::ostringstream os;
      os.precision(10);
      os << "sample_compensator_targets: sample " << k << " at q = (" << q.transpose() << ") is "
         << to_string(st) << "; shrink CompensatorSampleBox";
      throw std::domain_error(os.str());
    }
    s.x.row(k) << q.transpose(), v.transpose(), a.transpose();
    s.y.row(k) = coupling_and_gravity(model, q, v, a).transpose();
  }
  return s;
}

/// Settings of `train_compensator` (§7; the defaults are the working design of docs/theory/slider-pkm.md §7).
struct CompensatorTrainingOptions {
  int num_samples = 3000;             ///< [source]
  double train_fraction = 0.7;        ///< 70 % training, 30 % validation [source]
  std::uint64_t sample_seed = 2015;   ///< seed of the samples [choice]
  std::uint64_t split_seed = 1;       ///< seed of the split [choice]
  CompensatorSampleBox box{};
  approximation::RbfTrainingOptions rbf = default_rbf();

  static approximation::RbfTrainingOptions default_rbf() {
    approximation::RbfTrainingOptions o;
    o.num_centres = 200;  // [choice] centres drawn from the training samples
    o.width = 2.0;        // [choice] common width, normalised units
    o.ridge = 1e-8;       // [choice]
    return o;
  }
};

/// Samples τ_cc + G of `model`, trains the network on 70 % and reports the errors on both parts.
inline approximation::RbfFit<9, 3, Eigen::Dynamic> train_compensator(const models::SliderPm3<double>& model,
                                                                     const CompensatorTrainingOptions& options = {}) {
  const CompensatorSamples data =
      sample_compensator_targets(model, options.box, options.num_samples, options.sample_seed);
  return approximation::fit_with_validation<9, 3, Eigen::Dynamic>(data.x, data.y, options.rbf,
                                                                  options.train_fraction, options.split_seed);
}

}  // namespace daectl::controllers
