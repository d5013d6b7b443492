// The slider-PKM experiment built from the library's own types and run. examples/pkm_compare.cpp
// runs through here too (it maps its flags onto PkmExperiments), so a scenario describing one of
// its runs reproduces that run's CSV and metrics.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "daectl/analysis/slider_pkm_tracking_metrics.hpp"
#include "daectl/approximation/rbf_text_format.hpp"
#include "daectl/controllers/decoupled_ntsmc.hpp"
#include "daectl/controllers/pkm_compensator.hpp"
#include "daectl/controllers/pkm_compensator_training.hpp"
#include "daectl/controllers/pkm_smc.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "harness/pkm_csv.hpp"
#include "harness/pkm_experiment.hpp"

namespace daectl::harness {
namespace {

using Model = models::SliderPm3<double>;
using controllers::DecoupledNtsmc;
using controllers::NoCompensation;
using controllers::PkmSmc;
using controllers::RbfCompensation;

std::string quoted(const std::string& s) { return "\"" + s + "\""; }

PkmPath path(const PkmExperiment& e) {
  PkmPath p;
  if (e.reference == PkmReferenceKind::kCircle) p.circle.emplace(e.circle);
  else p.square.emplace(e.square);
  return p;
}

/// pkm_compare's loop: the run's settings with a small first step, a high step budget and
/// absolute tolerances tightened to the PKM's scale (≈ rtol × 10 mm).
sim::LoopSettings loop_settings(const PkmExperiment& e) {
  sim::LoopSettings s = e.run.loop_settings();
  s.ida.initial_step = 1e-6;
  s.ida.max_steps_per_call = 100000;
  s.tolerances.position = 1e-10;
  s.tolerances.velocity = 1e-8;
  return s;
}

analysis::SliderPkmTrackingMetricSettings metric_settings(const PkmExperiment& e, const sim::LoopSettings& s) {
  return {.start_time = s.start_time, .transient = e.transient};
}

/// The measured pose at the test-point times of the square, interpolated linearly between the
/// two samples around each, summed per point over the laps.
class TestPointRecorder {
 public:
  TestPointRecorder(const trajectories::PkmSquare* square, double duration) : square_(square) {
    if (square_ == nullptr) return;
    const int laps = square_->params().laps;
    for (int lap = 0; lap < laps; ++lap) {
      for (const auto& tp : square_->test_points()) {
        const double t = lap * square_->lap_duration() + tp.time;
        if (t <= duration + 1e-12) times_.emplace_back(t, &tp);
      }
    }
    sums_.assign(square_->test_points().size(), Vector3d::Zero());
    counts_.assign(square_->test_points().size(), 0);
  }
  void add(double t, const Vector3d& q) {
    if (square_ == nullptr) return;
    while (next_ < times_.size() && times_[next_].first <= t + 1e-12) {
      const double tp = times_[next_].first;
      Vector3d qi = q;
      if (have_prev_ && t > t_prev_) qi = q_prev_ + (q - q_prev_) * ((tp - t_prev_) / (t - t_prev_));
      const auto m = static_cast<std::size_t>(times_[next_].second - square_->test_points().data());
      sums_[m] += qi - times_[next_].second->position;
      ++counts_[m];
      ++next_;
    }
    have_prev_ = true;
    t_prev_ = t;
    q_prev_ = q;
  }
  /// One entry per test point (empty without a square): the mean over the laps that passed it.
  [[nodiscard]] std::vector<PkmTestPointError> errors() const {
    std::vector<PkmTestPointError> out;
    if (square_ == nullptr) return out;
    for (std::size_t m = 0; m < sums_.size(); ++m) {
      const trajectories::PkmSquareTestPoint& tp = square_->test_points()[m];
      out.push_back({.label = std::string(tp.label),
                     .desired = tp.position,
                     .time_in_lap = tp.time,
                     .passes = counts_[m],
                     .mean_error = counts_[m] > 0 ? Vector3d(sums_[m] / counts_[m])
                                                  : Vector3d::Constant(std::numeric_limits<double>::quiet_NaN()),
                     .paper = tp.paper});
    }
    return out;
  }

 private:
  const trajectories::PkmSquare* square_;
  std::vector<std::pair<double, const trajectories::PkmSquareTestPoint*>> times_;
  std::size_t next_ = 0;
  std::vector<Vector3d> sums_;
  std::vector<int> counts_;
  bool have_prev_ = false;
  double t_prev_ = 0.0;
  Vector3d q_prev_ = Vector3d::Zero();
};

template <class Controller>
PkmRunResult run_with(const Controller& controller, const Model& plant, const PkmPath& reference, const Vector3d& q0,
                      const PkmExperiment& e, const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  using Sample = typename sim::ClosedLoop<Model, Controller, PkmPath>::Sample;
  io::SampleCsvWriter<PkmRow<Sample>> csv(csv_path.string(), pkm_csv_schema<Sample>());
  const sim::LoopSettings settings = loop_settings(e);
  analysis::SliderPkmTrackingMetrics tracking(metric_settings(e, settings));
  TestPointRecorder points(reference.square ? &*reference.square : nullptr, e.run.duration);
  const auto every = static_cast<std::uint64_t>(e.run.output_every);
  auto observer = [&](const Sample& s) {
    tracking.add(s);  // with the reference sample the controller followed
    points.add(s.t, s.q);
    if (static_cast<std::uint64_t>(s.index) % every == 0 || e.run.is_last_sample(s.t, settings.start_time)) {
      const auto terms =
          controller.terms(s.t, typename Controller::Measurement{s.q, s.v, {}}, s.controller_state, s.reference);
      csv.write(PkmRow<Sample>{s, plant.input_matrix(s.q) * s.u, terms.sliding});
    }
    return monitor ? monitor(s.t) : sim::LoopDecision::kContinue;
  };
  const sim::LoopResult result =
      sim::simulate(plant, controller, reference, q0, Vector3d::Zero(), e.disturbance.build(), settings, observer);
  if (result.stopped_by_observer) throw RunInterrupted(result.final_time);  // the CSV stays .partial
  csv.commit();
  PkmRunResult r{tracking.metrics(), points.errors()};
  sim::append_loop_metrics(r.metrics, result);
  return r;
}

/// Niu2015 §5's pose (0.015 m, 0.035 m, 0.518 rad) or the path's start; the run starts there at rest.
Vector3d start_pose(const PkmExperiment& e, const PkmPath& reference) {
  return e.start == PkmStartPose::kNiu2015 ? Model::reference_initial_pose() : reference.evaluate(0.0).position;
}

std::string describe_pose(const Vector3d& q) {
  std::ostringstream os;
  os.precision(6);
  os << "(" << q[0] << " m, " << q[1] << " m, " << q[2] << " rad)";
  return os.str();
}

/// The reference's start and the start pose lie in the model's regular workspace (the run
/// would otherwise fail at its first sample).
void check_start(const PkmExperiment& e) {
  const Model nominal(e.model);
  const PkmPath reference = path(e);
  const Vector3d qd0 = reference.evaluate(0.0).position;
  if (const KinematicStatus st = nominal.check_singularity(qd0); st != KinematicStatus::kOk) {
    throw std::invalid_argument(std::string("reference.kind = \"") +
                                (e.reference == PkmReferenceKind::kCircle ? "circle" : "square") +
                                "\": the path starts at q_d(0) = " + describe_pose(qd0) + ", where the plant's model reports " +
                                std::string(to_string(st)));
  }
  const Vector3d q0 = start_pose(e, reference);
  if (const KinematicStatus st = nominal.check_singularity(q0); st != KinematicStatus::kOk) {
    throw std::invalid_argument(std::string("plant.start_pose = \"") +
                                (e.start == PkmStartPose::kNiu2015 ? "niu2015" : "path_start") + "\": the run starts at q0 = " +
                                describe_pose(q0) + ", where the plant's model reports " + std::string(to_string(st)));
  }
}

template <class Controller>
constexpr bool can_run_continuous() {
  return sim::ClosedLoop<Model, Controller, PkmPath>::kCanRunContinuous;
}

/// Everything but the network file.
void validate_values(const PkmExperiment& e) {
  e.run.validate();
  e.model.validate();
  if (!(e.mismatch > -1.0) || !std::isfinite(e.mismatch)) {
    throw std::invalid_argument("plant.mismatch = " + std::to_string(e.mismatch) + ": must be finite and greater than -1");
  }
  (void)Model(e.model.with_inertia_scale(1.0 + e.mismatch));
  const bool dntsmc = e.controller == PkmControllerKind::kDntsmc;
  if (dntsmc) e.dntsmc.validate();
  else e.smc.validate();
  if (e.compensator == PkmCompensatorKind::kAdaptiveRbf && !dntsmc) {
    throw std::invalid_argument(
        "compensator.kind = \"adaptive_rbf\" needs controller.kind = \"dntsmc\", got controller.kind = \"smc\" "
        "(the SMC has no adapted compensator state; use compensator.kind = \"rbf\" or \"none\")");
  }
  if (e.compensator == PkmCompensatorKind::kAdaptiveRbf) {
    require("compensator.adapt_rate", e.adapt_rate, non_negative_finite);
    require("compensator.leakage_per_s", e.adapt_leakage, non_negative_finite);
  }
  if (e.reference == PkmReferenceKind::kCircle) e.circle.validate();
  else (void)trajectories::PkmSquare(e.square);
  const sim::LoopSettings s = loop_settings(e);
  s.validate();
  static_assert(!can_run_continuous<DecoupledNtsmc<RbfCompensation>>() && !can_run_continuous<PkmSmc<RbfCompensation>>(),
                "the mode check below assumes the PKM laws run sampled only");
  if (e.run.mode == LoopMode::kContinuous) {
    throw std::invalid_argument(std::string(R"(mode = "continuous": controller.kind = ")") + (dntsmc ? "dntsmc" : "smc") +
                                R"(" runs sampled only (its switching term is not smooth); use mode = "sampled")");
  }
  metric_settings(e, s).validate();
  (void)e.disturbance.build();  // the library checks σ, amplitudes, frequencies and phases
  check_start(e);
}

/// The network fits the compensator (the adaptive one needs exactly its centre count).
void check_network(const PkmExperiment& e, const controllers::CompensatorNetwork& network) {
  if (e.compensator != PkmCompensatorKind::kAdaptiveRbf) return;
  if (network.num_centres() != kPkmAdaptiveCentres) {
    throw std::invalid_argument("compensator.kind = \"adaptive_rbf\" needs a network of " +
                                std::to_string(kPkmAdaptiveCentres) + " centres, compensator.network_file = " +
                                quoted(e.network_file) + " has " + std::to_string(network.num_centres()));
  }
}

PkmRunResult run_checked(const PkmExperiment& e, const controllers::CompensatorNetwork* network,
                         const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  const Model nominal(e.model);
  const Model plant(e.model.with_inertia_scale(1.0 + e.mismatch));
  const PkmPath reference = path(e);
  const Vector3d q0 = start_pose(e, reference);
  auto go = [&](const auto& controller) { return run_with(controller, plant, reference, q0, e, csv_path, monitor); };
  if (e.controller == PkmControllerKind::kDntsmc) {
    switch (e.compensator) {
      case PkmCompensatorKind::kRbf:
        return go(DecoupledNtsmc<RbfCompensation>(nominal, RbfCompensation(*network), e.dntsmc));
      case PkmCompensatorKind::kNone:
        return go(DecoupledNtsmc<NoCompensation>(nominal, NoCompensation{}, e.dntsmc));
      case PkmCompensatorKind::kAdaptiveRbf:
        return go(DecoupledNtsmc<PkmAdaptiveRbf>(nominal, PkmAdaptiveRbf(*network, e.adapt_rate, e.adapt_leakage), e.dntsmc));
    }
  }
  if (e.compensator == PkmCompensatorKind::kNone) return go(PkmSmc<NoCompensation>(nominal, NoCompensation{}, e.smc));
  return go(PkmSmc<RbfCompensation>(nominal, RbfCompensation(*network), e.smc));
}

}  // namespace

controllers::CompensatorNetwork load_compensator_network(const std::string& file) {
  if (file.empty()) throw std::invalid_argument("compensator.network_file = \"\": names no file");
  try {
    return controllers::CompensatorNetwork::load_from_file(file);
  } catch (const std::exception& ex) {
    throw std::invalid_argument("compensator.network_file = " + quoted(file) + ": " + ex.what());
  }
}

approximation::RbfFit<9, 3, Eigen::Dynamic> train_compensator_network(const PkmExperiment& e) {
  return controllers::train_compensator(Model(e.model));
}

controllers::CompensatorNetwork compensator_network(const PkmExperiment& e) {
  if (!e.network_file.empty()) return load_compensator_network(e.network_file);
  return train_compensator_network(e).network;
}

void validate(const PkmExperiment& e) {
  validate_values(e);
  if (e.uses_network() && !e.network_file.empty()) check_network(e, load_compensator_network(e.network_file));
}

PkmRunResult run_time_series(const PkmExperiment& e, const controllers::CompensatorNetwork& network,
                             const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  validate_values(e);
  if (e.uses_network()) check_network(e, network);
  return run_checked(e, &network, csv_path, monitor);
}

PkmRunResult run_time_series(const PkmExperiment& e, const std::filesystem::path& csv_path, const RunMonitor& monitor) {
  validate_values(e);
  if (!e.uses_network()) return run_checked(e, nullptr, csv_path, monitor);
  const controllers::CompensatorNetwork network = compensator_network(e);
  check_network(e, network);
  return run_checked(e, &network, csv_path, monitor);
}

void write_test_points_csv(const std::vector<PkmTestPointError>& points, const std::filesystem::path& path) {
  io::MetricsTable table("point");
  for (const PkmTestPointError& p : points) {
    analysis::MetricSet m;
    m.add("time_in_lap_s", p.time_in_lap)
        .add("y_d_m", p.desired[0])
        .add("z_d_m", p.desired[1])
        .add("beta_d_rad", p.desired[2])
        .add("passes", p.passes, analysis::MetricKind::kCount)
        .add("error_y_m", p.mean_error[0])
        .add("error_z_m", p.mean_error[1])
        .add("error_beta_rad", p.mean_error[2]);
    for (const auto& [who, controller] : {std::pair{"smc", trajectories::PaperController::kSmc},
                                          std::pair{"dntsmc", trajectories::PaperController::kDntsmc}}) {
      const Vector3d paper = trajectories::paper_error(p.paper, controller).to_si();
      const std::string prefix = std::string("paper_") + who + "_error_";
      m.add(prefix + "y_m", paper[0]).add(prefix + "z_m", paper[1]).add(prefix + "beta_rad", paper[2]);
    }
    table.add_run(p.label, std::move(m));
  }
  table.write_csv(path.string());
}

analysis::MetricSet run(const PkmExperiment& e, const std::filesystem::path& out_dir, const RunMonitor& monitor) {
  PkmRunResult r = run_time_series(e, out_dir / (e.run.name + ".csv"), monitor);
  if (!r.test_points.empty()) write_test_points_csv(r.test_points, out_dir / (e.run.name + "_test_points.csv"));
  io::MetricsTable table("controller");
  table.add_run(e.run.name, r.metrics);
  table.write_csv((out_dir / "metrics.csv").string());
  return std::move(r.metrics);
}

}  // namespace daectl::harness
