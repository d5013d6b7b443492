// Private to daectl (a detail/ header, not API): the parameter set of an RBF network under construction.
#pragma once
/// \file
/// The parameters of a `GaussianRbf` (rbf_network.hpp) as training and loading fill them in,
/// before the validating constructor makes the network of them.

#include <Eigen/Core>

namespace daectl::approximation::detail {

template <class Network>
struct RbfParameters {
  typename Network::InputScaling input_scaling{};
  typename Network::OutputScaling output_scaling{};
  typename Network::CentreMatrix centres;
  typename Network::WidthVector widths;
  typename Network::WeightMatrix weights;

  /// Sized for m centres, every entry zero (scalings [0, 1]).
  explicit RbfParameters(Eigen::Index m) {
    centres.setZero(m, Network::kNumInputs);
    widths.setZero(m);
    weights.setZero(m + 1, Network::kNumOutputs);
  }

  /// The network (validates; throws std::invalid_argument).
  [[nodiscard]] Network network() const { return Network(input_scaling, output_scaling, centres, widths, weights); }
};

}  // namespace daectl::approximation::detail
