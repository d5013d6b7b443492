// Gaussian RBF network (approximation/rbf_network.hpp, rbf_training.hpp, rbf_text_format.hpp;
// docs/theory/slider-pkm.md §7, §12): fit accuracy on held-out data, normalisation round trip,
// evaluation against the formula, ridge normal equations, bit-identical save/load, rejection of
// malformed files with the right line number, invalid training arguments and parameters,
// determinism for a fixed seed.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "daectl/approximation/rbf_network.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/approximation/rbf_training.hpp"
#include "tests/support/eigen_testing.hpp"

namespace {

namespace fs = std::filesystem;
using daectl::approximation::GaussianRbf;
using daectl::approximation::RbfCentreSelection;
using daectl::approximation::RbfTrainingOptions;
using Input9 = Eigen::Matrix<double, 9, 1>;
using Compensator = GaussianRbf<9, 3, 200>;
using Net2 = GaussianRbf<2, 2, 60>;
using Small = GaussianRbf<2, 1, 3>;
using SmallDyn = GaussianRbf<2, 1, Eigen::Dynamic>;

struct Data {
  Eigen::MatrixXd x, y;
};

// --- test functions ---------------------------------------------------------------------------

/// 2 inputs on [−1, 1] × [0, 2] → (sin(1.5 x1) cos(x2), 0.5 x1² − x1 x2 + 3).
Data analytic_2d(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Data d{Eigen::MatrixXd(n, 2), Eigen::MatrixXd(n, 2)};
  for (int i = 0; i < n; ++i) {
    const double a = -1.0 + 2.0 * u(rng), b = 2.0 * u(rng);
    d.x.row(i) << a, b;
    d.y.row(i) << std::sin(1.5 * a) * std::cos(b), 0.5 * a * a - a * b + 3.0;
  }
  return d;
}

/// A smooth 9-input function resembling τ_cc + G of §7 (x = [y, z, β, ẏ, ż, β̇, ÿ, z̈, β̈]):
/// τ1 dominated by a gravity-like term ∝ y (range ≈ ±140), τ2 a large offset ≈ 768 with small
/// trigonometric and velocity-product terms, τ3 ≈ 21…26 with a polynomial in β. Sampled
/// uniformly on the §7 box with a fixed seed (same function as benchmarks/bench_rbf.cpp).
Eigen::Vector3d compensator_like(const Input9& x) {
  const double y = x(0), z = x(1), b = x(2), dy = x(3), dz = x(4), db = x(5), ay = x(6), az = x(7), ab = x(8);
  const double u = (b - M_PI / 6.0) / 0.05;
  Eigen::Vector3d t;
  t(0) = 1900.0 * y * std::cos(b - M_PI / 6.0) + 8.0 * std::sin(10.0 * z) * (1.0 + db) +
         30.0 * (az + 0.5 * ab) * std::cos(b) + 200.0 * dy * dz;
  t(1) = 768.0 + 2.5 * std::sin(15.0 * y) * std::cos(10.0 * z) + 8.0 * (ay + ab) * std::sin(b) + 30.0 * dy * dy +
         5.0 * z * db;
  t(2) = 23.5 + 2.0 * std::sin(1.5 * u) + 0.5 * ay * std::cos(20.0 * y) + 2.0 * dz * db + 0.3 * u * u;
  return t;
}

Data compensator_data(int n, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Input9 half, mid = Input9::Zero();
  half << 0.07, 0.07, 0.05, 0.1, 0.1, 0.05, 0.2, 0.2, 0.1;
  mid(2) = M_PI / 6.0;
  Data d{Eigen::MatrixXd(n, 9), Eigen::MatrixXd(n, 3)};
  for (int i = 0; i < n; ++i) {
    Input9 x;
    for (int k = 0; k < 9; ++k) x(k) = mid(k) + half(k) * u(rng);
    d.x.row(i) = x.transpose();
    d.y.row(i) = compensator_like(x).transpose();
  }
  return d;
}

/// A small trained network (2 inputs, 1 output, 3 centres) whose file is short enough to
/// mutate line by line.
Small small_network() {
  Data d{Eigen::MatrixXd(20, 2), Eigen::MatrixXd(20, 1)};
  for (int i = 0; i < 20; ++i) {
    const double a = 0.1 * i, b = std::sin(0.7 * i);
    d.x.row(i) << a, b;
    d.y(i, 0) = std::cos(a) + 0.5 * b;
  }
  RbfTrainingOptions o;
  o.width = 0.4;
  return Small::train(d.x, d.y, o);
}

std::string to_text(const Small& net) {
  std::ostringstream os;
  net.save(os);
  return os.str();
}

std::vector<std::string> split_lines(const std::string& s) {
  std::vector<std::string> lines;
  std::istringstream is(s);
  std::string l;
  while (std::getline(is, l)) lines.push_back(l);
  return lines;
}

std::string join_lines(const std::vector<std::string>& lines, std::size_t count) {
  std::string s;
  for (std::size_t i = 0; i < count && i < lines.size(); ++i) s += lines[i] + "\n";
  return s;
}

/// A stream that cannot seek (a pipe, a socket): tellg reports -1.
class UnseekableBuffer : public std::streambuf {
 public:
  explicit UnseekableBuffer(std::string text) : text_(std::move(text)) {
    setg(text_.data(), text_.data(), text_.data() + text_.size());
  }

 private:
  std::string text_;
};

/// The load error message for `text`, or "" if it loads; read through a stream that cannot
/// seek with `seekable` false.
template <class Net = Small>
std::string load_error(const std::string& text, bool seekable = true) {
  std::istringstream is(text);
  UnseekableBuffer pipe(text);
  std::istream unseekable(&pipe);
  try {
    (void)Net::load(seekable ? static_cast<std::istream&>(is) : unseekable, "x.txt");
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

::testing::AssertionResult rejected_at(const std::string& message, int line, const std::string& what) {
  const std::string prefix = "rbf file 'x.txt', line " + std::to_string(line) + ": ";
  if (message.empty()) return ::testing::AssertionFailure() << "the file was accepted";
  if (message.rfind(prefix, 0) != 0 || message.find(what) == std::string::npos) {
    return ::testing::AssertionFailure() << "message '" << message << "' does not start with '" << prefix
                                         << "' and contain '" << what << "'";
  }
  return ::testing::AssertionSuccess();
}

fs::path scratch_dir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("daectl_test_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

template <class Fn>
std::string invalid_argument_message(Fn&& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no std::invalid_argument thrown)";
}

// --- fit accuracy -----------------------------------------------------------------------------

TEST(RbfFit, TwoInputAnalyticFunctionOnHeldOutData) {
  // 1000 samples, 70/30 split, 60 centres, b = 0.5. Measured relative validation rms
  // (1.1e-4, 3.2e-4) and max |e| (1.4e-3, 5.7e-3) against ranges (1.97, 3.58). Bounds: rms ≤
  // 5e-4 and max ≤ 3e-3 of each output's range — a few times the measured values, so that
  // only a real loss of accuracy (wrong normalisation, centres or solver) fails.
  const Data d = analytic_2d(1000, 7);
  RbfTrainingOptions o;
  o.width = 0.5;
  const daectl::approximation::RbfFit<2, 2, 60> fit = daectl::approximation::fit_with_validation<2, 2, 60>(d.x, d.y, o);
  EXPECT_EQ(fit.training.num_samples, 700);
  EXPECT_EQ(fit.validation.num_samples, 300);
  const Eigen::Vector2d range = fit.validation.target_max - fit.validation.target_min;
  EXPECT_LE(fit.validation.relative_rms().maxCoeff(), 5e-4) << fit.validation.rms.transpose();
  EXPECT_LE((fit.validation.max_abs.array() / range.array()).maxCoeff(), 3e-3) << fit.validation.max_abs.transpose();
}

TEST(RbfFit, CompensatorSizedNineInputFunctionMeetsTheStatedAccuracy) {
  // §7 design: 3000 samples on the §7 box, 70/30, m = 200, b = 2, κ = 1e-8. Measured
  // validation rms ≈ (0.99, 0.066, 0.10) against output ranges ≈ (280, 6.1, 4.1), i.e.
  // relative (0.35 %, 1.1 %, 2.5 %) — the same order as §7's expected (2.2, 0.08, 0.016) on the
  // real τ_c (its τ3 is smoother than this test function). Bound: 1.5 × measured relative
  // rms per output, and the validation rms within 1.5 × the training rms (no over-fitting).
  const Data d = compensator_data(3000, 42);
  const daectl::approximation::RbfFit<9, 3, 200> fit = daectl::approximation::fit_with_validation<9, 3, 200>(d.x, d.y);
  EXPECT_EQ(fit.training.num_samples, 2100);
  EXPECT_EQ(fit.validation.num_samples, 900);
  const Eigen::Vector3d rel = fit.validation.relative_rms();
  EXPECT_LE(rel(0), 1.5 * 0.0036) << "rms " << fit.validation.rms.transpose();
  EXPECT_LE(rel(1), 1.5 * 0.011) << "rms " << fit.validation.rms.transpose();
  EXPECT_LE(rel(2), 1.5 * 0.025) << "rms " << fit.validation.rms.transpose();
  EXPECT_TRUE(((fit.validation.rms.array()) <= 1.5 * fit.training.rms.array()).all())
      << "validation " << fit.validation.rms.transpose() << " training " << fit.training.rms.transpose();
  // §12: the network reproduces its training targets to the stated rms as well.
  EXPECT_LE(fit.training.relative_rms().maxCoeff(), 1.5 * 0.025);
  RecordProperty("validation_rms", ::testing::PrintToString(std::vector<double>(
                                       fit.validation.rms.data(), fit.validation.rms.data() + 3)));
}

TEST(RbfFit, NarrowWidthsFailInNineDimensionsAsTheSpecificationWarns) {
  // §7: b = 0.35 gives a much worse fit in 9-D. Guards the default against a regression to
  // narrow widths: the b = 2 fit is at least 5× better on the gravity-like output.
  const Data d = compensator_data(3000, 42);
  RbfTrainingOptions narrow;
  narrow.width = 0.35;
  const auto wide_fit = daectl::approximation::fit_with_validation<9, 3, 200>(d.x, d.y);
  const auto narrow_fit = daectl::approximation::fit_with_validation<9, 3, 200>(d.x, d.y, narrow);
  EXPECT_GT(narrow_fit.validation.rms(0), 5.0 * wide_fit.validation.rms(0));
}

TEST(RbfFit, KMeansPlusPlusCentresAreDistinctTrainingSamplesAndFitAsWell) {
  const Data d = analytic_2d(1000, 7);
  RbfTrainingOptions o;
  o.width = 0.5;
  o.centre_selection = RbfCentreSelection::kKMeansPlusPlus;
  const daectl::approximation::RbfDataSplit s = daectl::approximation::split_train_validation(d.x, d.y);
  const Net2 net = Net2::train(s.x_train, s.y_train, o);
  std::set<std::pair<double, double>> centres;
  for (Eigen::Index j = 0; j < net.num_centres(); ++j) {
    const Eigen::Vector2d c = net.input_scaling().denormalise(net.centres().row(j).transpose());
    centres.insert({net.centres()(j, 0), net.centres()(j, 1)});
    double best = std::numeric_limits<double>::infinity();
    for (Eigen::Index i = 0; i < s.x_train.rows(); ++i) best = std::min(best, (s.x_train.row(i).transpose() - c).norm());
    EXPECT_LE(best, 1e-14) << "centre " << j << " is not a training sample";
  }
  EXPECT_EQ(centres.size(), 60u);
  const auto rep = daectl::approximation::rbf_errors(net, s.x_validation, s.y_validation);
  EXPECT_LE(rep.relative_rms().maxCoeff(), 5e-4);
}

// --- model, normalisation, solver -------------------------------------------------------------

TEST(RbfNormalisation, TrainingExtremesAreStoredAndTheMapRoundTrips) {
  const Data d = analytic_2d(300, 3);
  const Net2 net = Net2::train(d.x, d.y, {});
  EXPECT_EQ(net.input_scaling().min, Eigen::Vector2d(d.x.col(0).minCoeff(), d.x.col(1).minCoeff()));
  EXPECT_EQ(net.input_scaling().max, Eigen::Vector2d(d.x.col(0).maxCoeff(), d.x.col(1).maxCoeff()));
  EXPECT_EQ(net.output_scaling().min, Eigen::Vector2d(d.y.col(0).minCoeff(), d.y.col(1).minCoeff()));
  EXPECT_EQ(net.output_scaling().max, Eigen::Vector2d(d.y.col(0).maxCoeff(), d.y.col(1).maxCoeff()));
  double lo = 1.0, hi = 0.0;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    const Eigen::Vector2d x = d.x.row(i).transpose();
    const Eigen::Vector2d xn = net.input_scaling().normalise(x);
    lo = std::min(lo, xn.minCoeff());
    hi = std::max(hi, xn.maxCoeff());
    EXPECT_EIGEN_NEAR(net.input_scaling().denormalise(xn), x, 1e-15, 1e-15);
    const Eigen::Vector2d y = d.y.row(i).transpose();
    EXPECT_EIGEN_NEAR(net.output_scaling().denormalise(net.output_scaling().normalise(y)), y, 1e-15, 1e-15);
  }
  EXPECT_EQ(lo, 0.0);  // the extremes map exactly onto the ends of [0, 1]
  EXPECT_EQ(hi, 1.0);
  // Centres lie in the normalised box.
  EXPECT_GE(net.centres().minCoeff(), 0.0);
  EXPECT_LE(net.centres().maxCoeff(), 1.0);
}

TEST(RbfNormalisation, ConstantColumnUsesUnitRangeAndStaysFinite) {
  Data d = analytic_2d(200, 5);
  d.x.col(1).setConstant(0.25);  // a constant input
  d.y.col(1).setConstant(-3.0);  // a constant output
  const Net2 net = Net2::train(d.x, d.y, {});
  EXPECT_EQ(net.input_scaling().range()(1), 1.0);
  const Eigen::Vector2d out = net.evaluate(Eigen::Vector2d(0.3, 0.25));
  EXPECT_TRUE(out.allFinite());
  EXPECT_NEAR(out(1), -3.0, 1e-9);
}

TEST(RbfModel, EvaluateMatchesTheFormulaAndTheHiddenLayer) {
  const Small net = small_network();
  const Eigen::Vector2d x(0.73, -0.21);
  const Eigen::Vector2d xn = net.input_scaling().normalise(x);
  Eigen::Vector4d h_expected;
  for (int j = 0; j < 3; ++j) {
    const double d2 = (xn - net.centres().row(j).transpose()).squaredNorm();
    h_expected(j) = std::exp(-d2 / (2.0 * net.widths()(j) * net.widths()(j)));
  }
  h_expected(3) = 1.0;  // bias unit
  Small::HiddenVector h;
  net.hidden_layer(xn, h);
  EXPECT_EIGEN_NEAR(h, h_expected, 1e-15, 1e-14);
  const double y_norm = net.weights().col(0).dot(h_expected);
  const double y = net.output_scaling().min(0) + net.output_scaling().range()(0) * y_norm;
  EXPECT_NEAR(net.evaluate(x)(0), y, 1e-13 * (1.0 + std::abs(y)));
}

TEST(RbfModel, FixedAndDynamicNetworksAgree) {
  const Data d = compensator_data(600, 9);
  const Compensator fixed = Compensator::train(d.x, d.y, {});
  RbfTrainingOptions o;
  o.num_centres = 200;
  const GaussianRbf<9, 3, Eigen::Dynamic> dyn = GaussianRbf<9, 3, Eigen::Dynamic>::train(d.x, d.y, o);
  EXPECT_EQ(dyn.num_centres(), 200);
  EXPECT_EQ(Eigen::MatrixXd(fixed.centres()), Eigen::MatrixXd(dyn.centres()));
  EXPECT_EIGEN_NEAR(Eigen::MatrixXd(fixed.weights()), Eigen::MatrixXd(dyn.weights()), 1e-12,
                    1e-12 * fixed.weights().cwiseAbs().maxCoeff());
  for (int i = 0; i < 20; ++i) {
    const Input9 x = d.x.row(i).transpose();
    EXPECT_EIGEN_NEAR(fixed.evaluate(x), dyn.evaluate(x), 1e-12, 1e-12);
  }
}

// --- the vectorised kernel (approximation/detail/gaussian_layer_kernel.hpp) --------------------

using daectl::approximation::detail::GaussianKernelIsa;
using daectl::approximation::detail::GaussianLayerView;

/// Every form of the kernel this processor runs (the baseline always; AVX2 and AVX-512 where the
/// processor has them: the machine running the tests decides what is covered).
std::vector<GaussianKernelIsa> available_kernel_isas() {
  std::vector<GaussianKernelIsa> isas;
  for (const GaussianKernelIsa isa : {GaussianKernelIsa::kBaseline, GaussianKernelIsa::kAvx2Fma, GaussianKernelIsa::kAvx512}) {
    if (daectl::approximation::detail::gaussian_kernel_isa_available(isa)) isas.push_back(isa);
  }
  return isas;
}

/// Distance in units in the last place between a computed value and std::exp's.
double ulps_from(double value, double reference) {
  return std::abs(value - reference) / (std::nextafter(reference, 2.0 * reference + 1.0) - reference);
}

TEST(RbfKernel, ExponentialIsWithinFourUlpOfStdExpAndUnderflowsToZeroBelowMinus708) {
  // One input at x̃ = 1 and centres at 0: ‖x̃ − c‖² = 1, so h_j = exp(−1/(2 b_j²)) = exp(a_j)
  // with a_j the stored −1/(2 b_j²). m = 1003 covers every tail length of 4 and 8 lanes.
  const int m = 1003;
  std::vector<double> centres(m, 0.0), sq_norm(m, 0.0), a(m), h(m);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> wide(-720.0, 0.0), narrow(-1.0, 0.0);
  const double m2x = -2.0;
  for (const GaussianKernelIsa isa : available_kernel_isas()) {
    double worst = 0.0;
    for (int rep = 0; rep < 50; ++rep) {
      for (int j = 0; j < m; ++j) a[j] = j % 2 == 0 ? wide(rng) : narrow(rng);
      a[0] = 0.0;
      a[1] = -708.0;
      a[2] = -708.0001;
      a[3] = -1e300;
      const GaussianLayerView v{centres.data(), sq_norm.data(), a.data(), nullptr, m};
      daectl::approximation::detail::gaussian_layer_hidden<1>(v, &m2x, 1.0, h.data(), isa);
      for (int j = 0; j < m; ++j) {
        if (a[j] < -708.0) {
          EXPECT_EQ(h[j], 0.0) << "a = " << a[j] << ", isa " << static_cast<int>(isa);
        } else {
          worst = std::max(worst, ulps_from(h[j], std::exp(a[j])));
        }
      }
      EXPECT_EQ(h[0], 1.0);
    }
    EXPECT_LE(worst, 4.0) << "isa " << static_cast<int>(isa);
  }
}

TEST(RbfKernel, EveryFormAgreesWithTheScalarFormulaAndANaNStaysNaN) {
  const Data d = compensator_data(600, 9);
  RbfTrainingOptions o;
  o.num_centres = 37;  // not a multiple of 4 or 8: the tail goes through the padded pack
  const GaussianRbf<9, 3, Eigen::Dynamic> net = GaussianRbf<9, 3, Eigen::Dynamic>::train(d.x, d.y, o);
  for (int i = 0; i < 10; ++i) {
    const Input9 xn = net.input_scaling().normalise(d.x.row(i).transpose());
    Eigen::Vector3d y_ref = net.weights().row(37).transpose();
    for (int j = 0; j < 37; ++j) {
      const double d2 = (xn - net.centres().row(j).transpose()).squaredNorm();
      y_ref += net.weights().row(j).transpose() * std::exp(-d2 / (2.0 * net.widths()(j) * net.widths()(j)));
    }
    const Input9 m2x = -2.0 * xn;
    GaussianLayerView v{net.centres().data(), nullptr, nullptr, net.weights().data(), 37};
    const Eigen::VectorXd sq_norm = net.centres().rowwise().squaredNorm();
    const Eigen::VectorXd a = (-0.5 / net.widths().array().square()).matrix();
    v.centre_sq_norm = sq_norm.data();
    v.neg_half_inv_width_sq = a.data();
    for (const GaussianKernelIsa isa : available_kernel_isas()) {
      Eigen::Vector3d y;
      daectl::approximation::detail::gaussian_layer_outputs<9, 3>(v, m2x.data(), xn.squaredNorm(), y.data(), isa);
      EXPECT_EIGEN_NEAR(y, y_ref, 1e-13, 1e-13 * y_ref.cwiseAbs().maxCoeff()) << "isa " << static_cast<int>(isa);
      Eigen::VectorXd h(37);
      const Input9 nan_input = Input9::Constant(std::numeric_limits<double>::quiet_NaN());
      daectl::approximation::detail::gaussian_layer_hidden<9>(v, nan_input.data(), 0.0, h.data(), isa);
      EXPECT_TRUE(h.array().isNaN().all()) << "a NaN input must not become a plausible h; isa " << static_cast<int>(isa);
    }
  }
}

TEST(RbfModel, NonFiniteInputGivesNaNAndDefaultNetworkIsZero) {
  const Small net = small_network();
  const Eigen::Matrix<double, 1, 1> nan_out = net.evaluate(Eigen::Vector2d(std::nan(""), 0.0));
  EXPECT_TRUE(std::isnan(nan_out(0)));
  EXPECT_TRUE(std::isnan(net.evaluate(Eigen::Vector2d(0.0, std::numeric_limits<double>::infinity()))(0)));
  EXPECT_EQ(Small{}.evaluate(Eigen::Vector2d(0.3, 0.4))(0), 0.0);
  EXPECT_EQ(SmallDyn{}.evaluate(Eigen::Vector2d(0.3, 0.4))(0), 0.0);
  EXPECT_EQ(SmallDyn{}.num_centres(), 0);
}

TEST(RbfModel, ParameterConstructorValidates) {
  const Small net = small_network();
  Small::WidthVector bad_widths = net.widths();
  bad_widths(1) = -1.0;
  EXPECT_EQ(invalid_argument_message(
                [&] { Small(net.input_scaling(), net.output_scaling(), net.centres(), bad_widths, net.weights()); }),
            "GaussianRbf.widths[1] = -1: must be positive and finite");
  Small::CentreMatrix bad_centres = net.centres();
  bad_centres(0, 0) = std::nan("");
  EXPECT_EQ(invalid_argument_message(
                [&] { Small(net.input_scaling(), net.output_scaling(), bad_centres, net.widths(), net.weights()); }),
            "GaussianRbf.centres(0, 0) = nan: must be finite");
  Small::InputScaling inverted = net.input_scaling();
  std::swap(inverted.min, inverted.max);
  const std::string inverted_message = invalid_argument_message(
      [&] { Small(inverted, net.output_scaling(), net.centres(), net.widths(), net.weights()); });
  EXPECT_EQ(inverted_message.rfind("GaussianRbf.input_scaling.max[0] = 0: must be >= input_scaling.min[0] = ", 0), 0u)
      << inverted_message;
  const Small copy(net.input_scaling(), net.output_scaling(), net.centres(), net.widths(), net.weights());
  EXPECT_EQ(copy.evaluate(Eigen::Vector2d(0.4, 0.1)), net.evaluate(Eigen::Vector2d(0.4, 0.1)));
}

// A width whose square underflows would make −1/(2 b²) = −inf and every output a constant; a
// network without centres computes nothing. Both are refused (issue 15, defect 8).
TEST(RbfModel, TinyWidthsAndNoCentresAreRefused) {
  const Small net = small_network();
  Small::WidthVector tiny = net.widths();
  tiny(2) = 1e-200;
  EXPECT_EQ(invalid_argument_message(
                [&] { Small(net.input_scaling(), net.output_scaling(), net.centres(), tiny, net.weights()); }),
            "GaussianRbf.widths[2] = 1e-200: must be at least 1e-150 (1/(2 b^2) must be finite)");
  const SmallDyn::CentreMatrix no_centres(0, 2);
  const SmallDyn::WidthVector no_widths(0);
  const SmallDyn::WeightMatrix bias_only = SmallDyn::WeightMatrix::Zero(1, 1);
  EXPECT_EQ(invalid_argument_message([&] {
              SmallDyn(net.input_scaling(), net.output_scaling(), no_centres, no_widths, bias_only);
            }),
            "GaussianRbf: a network needs at least one centre, got 0");
}

TEST(RbfSolver, WeightsSolveTheRidgeNormalEquations) {
  // W = (HᵀH + κI)⁻¹ HᵀỸ. With a narrow width and a large κ the normal matrix is well
  // conditioned, so an independent LDLT solve must agree with the stacked QR closely.
  const Data d = analytic_2d(400, 11);
  RbfTrainingOptions o;
  o.width = 0.15;
  o.ridge = 1e-3;
  const Net2 net = Net2::train(d.x, d.y, o);
  Eigen::MatrixXd h(d.x.rows(), 61);
  Eigen::MatrixXd yn(d.x.rows(), 2);
  Net2::HiddenVector hi;
  for (Eigen::Index i = 0; i < d.x.rows(); ++i) {
    net.hidden_layer(net.input_scaling().normalise(d.x.row(i).transpose()), hi);
    h.row(i) = hi.transpose();
    yn.row(i) = net.output_scaling().normalise(d.y.row(i).transpose()).transpose();
  }
  Eigen::MatrixXd normal = h.transpose() * h;
  normal.diagonal().array() += o.ridge;
  const Eigen::MatrixXd w_ldlt = normal.ldlt().solve(h.transpose() * yn);
  EXPECT_EIGEN_NEAR(Eigen::MatrixXd(net.weights()), w_ldlt, 1e-10, 1e-9);
  // At the §7 setting (b = 2, κ = 1e-8) the residual of the normal equations is at round-off.
  const Data c = compensator_data(800, 4);
  const Compensator comp = Compensator::train(c.x, c.y, {});
  Eigen::MatrixXd hc(c.x.rows(), 201), ync(c.x.rows(), 3);
  Compensator::HiddenVector hh;
  for (Eigen::Index i = 0; i < c.x.rows(); ++i) {
    comp.hidden_layer(comp.input_scaling().normalise(c.x.row(i).transpose()), hh);
    hc.row(i) = hh.transpose();
    ync.row(i) = comp.output_scaling().normalise(c.y.row(i).transpose()).transpose();
  }
  Eigen::MatrixXd nc = hc.transpose() * hc;
  nc.diagonal().array() += 1e-8;
  const Eigen::MatrixXd w = comp.weights();
  const double backward = (nc * w - hc.transpose() * ync).norm() / (nc.norm() * w.norm() + (hc.transpose() * ync).norm());
  EXPECT_LE(backward, 1e-13);
}

// --- determinism and the split ----------------------------------------------------------------

TEST(RbfTraining, DeterministicForAFixedSeed) {
  const Data d = compensator_data(900, 13);
  for (RbfCentreSelection sel : {RbfCentreSelection::kRandomSubset, RbfCentreSelection::kKMeansPlusPlus}) {
    RbfTrainingOptions o;
    o.centre_selection = sel;
    o.seed = 77;
    const Compensator a = Compensator::train(d.x, d.y, o);
    const Compensator b = Compensator::train(d.x, d.y, o);
    EXPECT_EQ(a.centres(), b.centres());
    EXPECT_EQ(a.weights(), b.weights());
    o.seed = 78;
    const Compensator c = Compensator::train(d.x, d.y, o);
    EXPECT_NE(a.centres(), c.centres());
  }
}

TEST(RbfSplit, SeededPartitionOfTheSamples) {
  const Data d = analytic_2d(101, 1);
  const daectl::approximation::RbfDataSplit s = daectl::approximation::split_train_validation(d.x, d.y, 0.7, 5);
  ASSERT_EQ(s.train_indices.size(), 71u);  // round(70.7)
  ASSERT_EQ(s.validation_indices.size(), 30u);
  std::vector<Eigen::Index> all(s.train_indices);
  all.insert(all.end(), s.validation_indices.begin(), s.validation_indices.end());
  std::sort(all.begin(), all.end());
  for (Eigen::Index i = 0; i < 101; ++i) EXPECT_EQ(all[static_cast<std::size_t>(i)], i);
  for (std::size_t i = 0; i < s.train_indices.size(); ++i) {
    EXPECT_EQ(Eigen::MatrixXd(s.x_train.row(static_cast<Eigen::Index>(i))), Eigen::MatrixXd(d.x.row(s.train_indices[i])));
    EXPECT_EQ(Eigen::MatrixXd(s.y_train.row(static_cast<Eigen::Index>(i))), Eigen::MatrixXd(d.y.row(s.train_indices[i])));
  }
  const auto again = daectl::approximation::split_train_validation(d.x, d.y, 0.7, 5);
  EXPECT_EQ(again.train_indices, s.train_indices);
  const auto other = daectl::approximation::split_train_validation(d.x, d.y, 0.7, 6);
  EXPECT_NE(other.train_indices, s.train_indices);
  EXPECT_EQ(invalid_argument_message([&] { (void)daectl::approximation::split_train_validation(d.x, d.y, 1.0); }),
            "split_train_validation: train_fraction = 1: must be in (0, 1)");
  EXPECT_THROW((void)daectl::approximation::split_train_validation(d.x.topRows(1), d.y.topRows(1)),
               std::invalid_argument);
  EXPECT_THROW((void)daectl::approximation::split_train_validation(d.x, d.y.topRows(100)), std::invalid_argument);
}

// --- invalid training arguments ---------------------------------------------------------------

TEST(RbfTraining, InvalidArgumentsGiveClearErrors) {
  const Data d = analytic_2d(100, 2);
  const auto msg = [&](const Eigen::MatrixXd& x, const Eigen::MatrixXd& y, const RbfTrainingOptions& o) {
    return invalid_argument_message([&] { (void)Net2::train(x, y, o); });
  };
  const RbfTrainingOptions def;
  EXPECT_NE(msg(d.x.topRows(59), d.y.topRows(59), def).find("too few samples: 59 training samples for 60 centres"),
            std::string::npos);
  RbfTrainingOptions o = def;
  o.width = 0.0;
  EXPECT_EQ(msg(d.x, d.y, o), "RbfTrainingOptions.width = 0: must be positive and finite");
  o.width = -2.0;
  EXPECT_EQ(msg(d.x, d.y, o), "RbfTrainingOptions.width = -2: must be positive and finite");
  o = def;
  o.ridge = 0.0;
  EXPECT_NE(msg(d.x, d.y, o).find("RbfTrainingOptions.ridge"), std::string::npos);
  o = def;
  o.num_centres = 50;
  EXPECT_EQ(msg(d.x, d.y, o),
            "GaussianRbf::train: RbfTrainingOptions.num_centres = 50: must be 0 or the network's 60 centres");
  o = def;
  o.centre_widths = {1.0, 2.0};
  EXPECT_NE(msg(d.x, d.y, o).find("centre_widths has 2 entries for 60 centres"), std::string::npos);
  o.centre_widths.assign(60, 1.0);
  o.centre_widths[7] = 0.0;
  EXPECT_EQ(msg(d.x, d.y, o), "RbfTrainingOptions.centre_widths[7] = 0: must be positive and finite");

  Eigen::MatrixXd x_nan = d.x;
  x_nan(17, 1) = std::nan("");
  EXPECT_EQ(msg(x_nan, d.y, def), "GaussianRbf::train: x(17, 1) = nan: must be finite");
  Eigen::MatrixXd y_inf = d.y;
  y_inf(3, 0) = std::numeric_limits<double>::infinity();
  EXPECT_EQ(msg(d.x, y_inf, def), "GaussianRbf::train: y(3, 0) = inf: must be finite");

  EXPECT_NE(msg(d.x, d.y.topRows(99), def).find("x has 100 samples but y has 99"), std::string::npos);
  EXPECT_NE(msg(d.x, d.y.leftCols(1), def).find("y has 1 columns, the network has 2 outputs"), std::string::npos);
  const Eigen::MatrixXd x3 = Eigen::MatrixXd::Random(100, 3);
  EXPECT_NE(msg(x3, d.y, def).find("x has 3 columns, the network has 2 inputs"), std::string::npos);

  // Dynamic number of centres: num_centres is required.
  EXPECT_NE(invalid_argument_message([&] { (void)GaussianRbf<2, 2, Eigen::Dynamic>::train(d.x, d.y, def); })
                .find("RbfTrainingOptions.num_centres = 0: must be >= 1 for a dynamic number of centres"),
            std::string::npos);
  // k-means++ needs as many distinct samples as centres.
  Eigen::MatrixXd dup = d.x;
  for (Eigen::Index i = 0; i < dup.rows(); ++i) dup.row(i) = d.x.row(i % 10);
  o = def;
  o.centre_selection = RbfCentreSelection::kKMeansPlusPlus;
  EXPECT_NE(msg(dup, d.y, o).find("only 10 distinct input samples"), std::string::npos);
}

// --- save / load ------------------------------------------------------------------------------

// save_to_file writes <path>.partial and renames it: a write that fails leaves the old file as it
// was and no partial file, and the message names the path and the system's reason (issue 15,
// defect 6). A directory in the way makes the rename fail; a missing folder makes the open fail.
TEST(RbfFile, SaveIsAtomicAndNamesThePathAndTheReason) {
  const Small net = small_network();
  const fs::path dir = scratch_dir("rbf_atomic_save");
  const fs::path good = dir / "net.rbf";
  net.save_to_file(good.string());
  std::ostringstream saved;
  net.save(saved);
  EXPECT_FALSE(fs::exists(dir / "net.rbf.partial"));

  const fs::path blocked = dir / "blocked.rbf";
  fs::create_directories(blocked / "inside");  // a non-empty directory: rename() onto it fails
  std::string message;
  try {
    net.save_to_file(blocked.string());
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cannot rename '" + (dir / "blocked.rbf.partial").string() + "' to '" + blocked.string() + "'"),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("is unchanged"), std::string::npos) << message;
  EXPECT_FALSE(fs::exists(dir / "blocked.rbf.partial"));
  EXPECT_TRUE(fs::is_directory(blocked / "inside"));

  message.clear();
  try {
    net.save_to_file((dir / "no_such_folder" / "net.rbf").string());
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("cannot open '" + (dir / "no_such_folder" / "net.rbf.partial").string() + "' for writing: No such file or directory"),
            std::string::npos)
      << message;

  // The good file is untouched by the failures.
  std::ifstream in(good);
  std::stringstream back;
  back << in.rdbuf();
  EXPECT_EQ(back.str(), saved.str());
  fs::remove_all(dir);
}

TEST(RbfFile, ReloadedNetworkGivesBitIdenticalOutputs) {
  const Data d = compensator_data(3000, 42);
  const daectl::approximation::RbfDataSplit s = daectl::approximation::split_train_validation(d.x, d.y);
  const Compensator net = Compensator::train(s.x_train, s.y_train, {});
  const fs::path dir = scratch_dir("rbf_roundtrip");
  const std::string path = (dir / "compensator.rbf").string();
  net.save_to_file(path);
  const Compensator back = Compensator::load_from_file(path);
  const GaussianRbf<9, 3, Eigen::Dynamic> back_dyn = GaussianRbf<9, 3, Eigen::Dynamic>::load_from_file(path);
  // A file round trip of %.17g values is exact, so bitwise equality is the right check.
  EXPECT_EQ(back.input_scaling().min, net.input_scaling().min);
  EXPECT_EQ(back.input_scaling().max, net.input_scaling().max);
  EXPECT_EQ(back.output_scaling().min, net.output_scaling().min);
  EXPECT_EQ(back.output_scaling().max, net.output_scaling().max);
  EXPECT_EQ(back.centres(), net.centres());
  EXPECT_EQ(back.widths(), net.widths());
  EXPECT_EQ(back.weights(), net.weights());
  for (Eigen::Index i = 0; i < s.x_validation.rows(); ++i) {
    const Input9 x = s.x_validation.row(i).transpose();
    const Eigen::Vector3d a = net.evaluate(x);
    const Eigen::Vector3d b = back.evaluate(x);
    ASSERT_EQ(a, b) << "sample " << i;
    ASSERT_EQ(a, back_dyn.evaluate(x)) << "sample " << i;
  }
  // Saving the reloaded network reproduces the file byte for byte.
  std::ostringstream first, second;
  net.save(first);
  back.save(second);
  EXPECT_EQ(first.str(), second.str());
  fs::remove_all(dir);
}

TEST(RbfFile, FormatIsVersionedAndReadable) {
  const std::vector<std::string> lines = split_lines(to_text(small_network()));
  ASSERT_EQ(lines.size(), 15u);  // header, sizes, 4 extremes, widths, 3 centres, 3 weights, bias, end
  EXPECT_EQ(lines[0], "daectl-rbf 1");
  EXPECT_EQ(lines[1], "sizes 2 1 3");
  EXPECT_EQ(lines[2].rfind("input_min ", 0), 0u);
  EXPECT_EQ(lines[6].rfind("widths 0.40000000000000002 ", 0), 0u);  // %.17g of 0.4
  EXPECT_EQ(lines[7].rfind("centre 0 ", 0), 0u);
  EXPECT_EQ(lines[10].rfind("weight 0 ", 0), 0u);
  EXPECT_EQ(lines[13].rfind("bias ", 0), 0u);
  EXPECT_EQ(lines[14], "end");
  EXPECT_EQ(load_error(join_lines(lines, lines.size())), "");
  // Windows line endings and trailing blank lines are accepted.
  std::string crlf;
  for (const std::string& l : lines) crlf += l + "\r\n";
  EXPECT_EQ(load_error(crlf + "\n  \n"), "");
}

TEST(RbfFile, TruncatedFilesAreRejectedWithTheLineNumber) {
  const std::vector<std::string> lines = split_lines(to_text(small_network()));
  const std::vector<std::pair<std::size_t, std::string>> cuts = {
      {0, "expected header 'daectl-rbf 1', found end of file"},
      {1, "expected 'sizes <inputs> <outputs> <centres>', found end of file"},
      {4, "expected 'output_min' with 1 output minima, found end of file"},
      {6, "expected 'widths' with 3 widths, found end of file"},
      {8, "expected 'centre 1' with 2 centre coordinates, found end of file"},
      {12, "expected 'weight 2' with 1 weights, found end of file"},
      {13, "expected 'bias' with 1 bias weights, found end of file"},
      {14, "expected 'end', found end of file"},
  };
  for (const auto& [count, what] : cuts) {
    EXPECT_TRUE(rejected_at(load_error(join_lines(lines, count)), static_cast<int>(count) + 1, what))
        << "cut after " << count << " lines";
  }
  // Truncated inside a line: the last centre coordinate is missing (the brief's example).
  std::vector<std::string> partial(lines.begin(), lines.begin() + 9);
  partial[8] = partial[8].substr(0, partial[8].rfind(' '));
  EXPECT_TRUE(rejected_at(load_error(join_lines(partial, partial.size())), 9,
                          "expected 2 centre coordinates, found 1"));
  // Nine-input example: "expected 9 centre coordinates, found 8".
  const Data d = compensator_data(400, 1);
  std::ostringstream os;
  Compensator::train(d.x, d.y, {}).save(os);
  std::vector<std::string> big = split_lines(os.str());
  big[7] = big[7].substr(0, big[7].rfind(' '));
  EXPECT_TRUE(rejected_at(load_error<Compensator>(join_lines(big, big.size())), 8,
                          "expected 9 centre coordinates, found 8"));
}

TEST(RbfFile, MalformedContentIsRejectedWithTheLineNumber) {
  const std::vector<std::string> good = split_lines(to_text(small_network()));
  struct Case {
    std::size_t line;  // 0-based line to replace
    std::string text;
    std::string what;
  };
  const std::vector<Case> cases = {
      {0, "daectl-rbx 1", "expected magic word 'daectl-rbf', found 'daectl-rbx'"},
      {0, "daectl-rbf 2", "unsupported format version 2 (this build reads version 1)"},
      {0, "daectl-rbf one", "malformed version"},
      {1, "sizes 3 1 3", "the file has 3 inputs, this network type has 2"},
      {1, "sizes 2 2 3", "the file has 2 outputs, this network type has 1"},
      {1, "sizes 2 1 4", "the file has 4 centres, this network type has 3"},
      {1, "sizes 2 1", "expected 3 sizes (inputs, outputs, centres), found 2"},
      {1, "sizes 2 1 -3", "expected a non-negative integer number of centres, found '-3'"},
      {1, "size 2 1 3", "expected 'sizes <inputs> <outputs> <centres>', found 'size'"},
      {2, "input_min 0 abc", "expected a number for input minima 1, found 'abc'"},
      {2, "input_min 0 1.5x", "expected a number for input minima 1, found '1.5x'"},
      {3, "input_max nan 1", "input maxima 0 is not finite ('nan')"},
      {3, "input_max -100 1e300", "input maximum 0 (-100) is below the input minimum"},
      {5, "output_max inf", "output maxima 0 is not finite ('inf')"},
      {6, "widths 0.4 -0.4 0.4", "width 1 must be positive, found -0.40000000000000002"},
      {6, "widths 0.4 0.4", "expected 3 widths, found 2"},
      {6, "widths 0.4 1e-200 0.4", "width 1 must be at least 1e-150, found 9.9999999999999998e-201"},
      {8, "centre 2 0.5 0.5", "expected 'centre 1', found index 2"},
      {8, "centre x 0.5 0.5", "expected index 1 after 'centre', found 'x'"},
      {8, "centre 1 0.5 NaN", "centre coordinates 1 is not finite ('NaN')"},
      {9, "weight 2 0.5", "expected 'centre' (centre coordinates), found 'weight'"},
      {11, "weight 1 0.5 0.5", "expected 1 weights, found 2"},
      {13, "bias", "expected 1 bias weights, found 0"},
      {14, "end now", "expected 'end', found 'end now'"},
      {10, "", "expected 'weight 0' with 1 weights, found an empty line"},
  };
  for (const Case& c : cases) {
    std::vector<std::string> lines = good;
    lines[c.line] = c.text;
    EXPECT_TRUE(rejected_at(load_error(join_lines(lines, lines.size())), static_cast<int>(c.line) + 1, c.what))
        << "line " << c.line + 1 << " = '" << c.text << "'";
  }
  // Content after 'end'.
  EXPECT_TRUE(rejected_at(load_error(join_lines(good, good.size()) + "\nbias 1\n"), 17, "unexpected content after 'end'"));
  // A dynamic network reads any centre count but rejects an implausible one before allocating.
  std::vector<std::string> huge = good;
  huge[1] = "sizes 2 1 99999999999";
  EXPECT_TRUE(rejected_at(load_error<SmallDyn>(join_lines(huge, huge.size())), 2, "implausible number of centres"));
  std::vector<std::string> none = good;
  none[1] = "sizes 2 1 0";
  EXPECT_TRUE(rejected_at(load_error<SmallDyn>(join_lines(none, none.size())), 2, "a network needs at least one centre"));
  EXPECT_EQ(load_error<SmallDyn>(join_lines(good, good.size())), "");
}

TEST(RbfFile, CorruptInputCostsNeitherMemoryNorAFloodedMessage) {
  const std::vector<std::string> good = split_lines(to_text(small_network()));
  // A line without end is refused once it exceeds what a valid record of that place can hold:
  // 256 bytes in the header, not the whole (here 1 MB) input.
  const std::string endless = good[0] + "\n" + std::string(1 << 20, 'x');
  const std::string m1 = load_error(endless);
  EXPECT_TRUE(rejected_at(m1, 2, "line longer than 256 bytes")) << m1.substr(0, 300);
  EXPECT_LT(m1.size(), 300u);
  // After `sizes`, the bound is the longest record of those sizes (the widths line), so a
  // valid file still loads and a 1 MB centre line is refused without being read to its end.
  std::vector<std::string> long_centre = good;
  long_centre[7] = "centre 0 " + std::string(1 << 20, '1');
  EXPECT_TRUE(rejected_at(load_error(join_lines(long_centre, long_centre.size())), 8, "line longer than"));
  // Tokens are shown cut to 32 characters with their length, bytes outside ASCII as \xHH.
  std::vector<std::string> binary = good;
  binary[0] = std::string("\x01\xff") + "daectl-rbf" + std::string(100, 'z');
  const std::string m2 = load_error(join_lines(binary, binary.size()));
  EXPECT_NE(m2.find("found '\\x01\\xffdaectl-rbf"), std::string::npos) << m2;
  EXPECT_NE(m2.find("... (112 bytes)'"), std::string::npos) << m2;
  EXPECT_LT(m2.size(), 200u);
  // A declared centre count the rest of the file cannot hold is refused before allocating
  // (a 38-byte header claiming 10 million centres would otherwise cost about 1 GB).
  const std::string tiny = good[0] + "\nsizes 2 1 10000000\n";
  const std::string m3 = load_error<SmallDyn>(tiny);
  EXPECT_TRUE(rejected_at(m3, 2, "declares 10000000 centres but has only 0 bytes left")) << m3;
  // The same with the sizes line last and without a newline (a fuzzer finding: the stream's
  // end-of-file state made it look unseekable, and 30 bytes cost 665 MB).
  const std::string m4 = load_error<SmallDyn>(good[0] + "\nsizes 2 1 10000000");
  EXPECT_TRUE(rejected_at(m4, 2, "declares 10000000 centres but has only 0 bytes left")) << m4;
  // A stream that cannot seek has no size to check: nothing is allocated for the declared
  // count until a line holds that many numbers, so the file fails at its short widths line.
  std::vector<std::string> claimed = good;
  claimed[1] = "sizes 2 1 10000000";
  const std::string m5 = load_error<SmallDyn>(join_lines(claimed, claimed.size()), false);
  EXPECT_TRUE(rejected_at(m5, 7, "expected 10000000 widths, found 3")) << m5;
  // Through such a stream a valid file loads as from a seekable one.
  EXPECT_EQ(load_error<SmallDyn>(join_lines(good, good.size()), false), "");
}

TEST(RbfFile, FileErrorsNameThePath) {
  const fs::path dir = scratch_dir("rbf_files");
  const std::string missing = (dir / "missing.rbf").string();
  try {
    (void)Small::load_from_file(missing);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("rbf file '" + missing + "': cannot open"), std::string::npos) << e.what();
  }
  const std::string bad = (dir / "bad.rbf").string();
  {
    std::ofstream out(bad);
    out << "daectl-rbf 1\nsizes 2 1 3\n";
  }
  try {
    (void)Small::load_from_file(bad);
    ADD_FAILURE() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_EQ(std::string(e.what()), "rbf file '" + bad + "', line 3: expected 'input_min' with 2 input minima, found end of file");
  }
  EXPECT_THROW(small_network().save_to_file((dir / "no_such_dir" / "x.rbf").string()), std::runtime_error);
  fs::remove_all(dir);
}

}  // namespace
