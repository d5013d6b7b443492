// Writes the valid RBF network seeds of fuzz_rbf_network with the library's own save
// (docs/testing.md, "Fuzzing"): the PKM compensator exactly as `pkm_compare --save-network`
// trains it (9 inputs, 3 outputs, 200 centres, on the default slider PKM), and small networks
// of both fuzzed sizes trained on a smooth function. Deterministic (fixed seeds).
//
//   fuzz_rbf_seeds OUT_DIR      (tests/fuzz/corpus/fuzz_rbf_network)
#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/models/slider_pm3.hpp"

namespace {

using daectl::approximation::GaussianRbf;
using daectl::approximation::RbfTrainingOptions;

/// A network of `Net`'s sizes with `m` centres fitted to a smooth function of its inputs.
template <class Net>
Net smooth_fit(int m) {
  const int n = 60;
  Eigen::MatrixXd x(n, Net::kNumInputs), y(n, Net::kNumOutputs);
  for (int i = 0; i < n; ++i) {
    for (int k = 0; k < Net::kNumInputs; ++k) x(i, k) = std::sin(0.7 * i + 1.3 * k) * (1.0 + k);
    for (int k = 0; k < Net::kNumOutputs; ++k) y(i, k) = std::cos(x.row(i).sum() + k) * (10.0 + k);
  }
  RbfTrainingOptions o;
  o.num_centres = Net::kNumCentres == Eigen::Dynamic ? m : 0;
  o.width = 1.5;
  return Net::train(x, y, o);
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: fuzz_rbf_seeds OUT_DIR\n";
    return 2;
  }
  const std::filesystem::path out = argv[1];
  std::filesystem::create_directories(out);
  auto write = [&](const auto& net, const std::string& name) {
    net.save_to_file((out / name).string());
    std::cout << "wrote " << (out / name).string() << "\n";
  };
  const daectl::models::SliderPm3<double> pkm{};
  write(daectl::controllers::train_compensator(pkm).network, "pkm_compensator_9x3x200.rbf");
  write(smooth_fit<GaussianRbf<9, 3, Eigen::Dynamic>>(1), "net_9x3x1.rbf");
  write(smooth_fit<GaussianRbf<9, 3, Eigen::Dynamic>>(4), "net_9x3x4.rbf");
  write(smooth_fit<GaussianRbf<2, 1, 3>>(3), "net_2x1x3.rbf");
  write(smooth_fit<GaussianRbf<2, 1, Eigen::Dynamic>>(5), "net_2x1x5.rbf");
  return 0;
}
