#pragma once
// The Delta-robot tracking scenario shared by delta_backstepping, delta_dsc_smc and
// delta_compare: options, plant and reference set-up, one closed-loop run writing CSV, and
// the metrics table (docs/examples.md defines every column and metric).

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include "common/cli.hpp"
#include "common/program.hpp"
#include "harness/delta_csv.hpp"
#include "daectl/analysis/delta_tracking_metrics.hpp"
#include "daectl/io/metrics_table.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/sim/closed_loop.hpp"
#include "daectl/sim/loop_metrics.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace daectl::examples {

// DeltaPath, DeltaReference and delta_csv_schema live in the harness library (src/harness/delta_csv.hpp),
// so that the `daectl` program writes exactly these programs' columns.
using harness::DeltaPath;
using harness::DeltaReference;
using harness::delta_csv_schema;

struct DeltaOptions {
  std::string out = "out";
  double duration = 10.0;
  std::uint64_t seed = 1;
  double noise = 0.5;  // white-noise σ on the motor torques [N·m]; 0 removes every disturbance
  double mismatch = 0.0;
  bool sinusoid = false;
  std::string trajectory = "figure8";
  std::string start = "small";
  std::string mode = "sampled";
  std::string restart = "shift";
  double sample_period = 1e-3;
  double rtol = 1e-8;
  double transient = 1.0;
  double settle_band = 1e-2;
  double amplitude_x = 0.2;  // figure-eight amplitudes [m]
  double amplitude_y = 0.1;
  double radius = 0.3;       // circle radius [m]
  double omega = 0.0;        // 0: the path's default (π rad/s figure-eight, 2π rad/s circle)
  double z0 = -0.7;          // [m]
  std::uint64_t output_every = 1;  // CSV row every k samples (metrics always use every sample)
  double torque_limit = 0.0;       // |u_i| <= limit in the controllers [N·m]; 0: no limit

  void register_options(OptionParser& p) {
    p.add("out", "DIR", "output directory for the CSV files", &out);
    p.add("duration", "SECONDS", "simulated time", &duration);
    p.add("seed", "N", "seed of the white-noise disturbance", &seed);
    p.add("noise", "NM", "white-noise torque disturbance sigma per motor [N m]; 0 removes every disturbance", &noise);
    p.add("mismatch", "FRACTION", "plant masses and inertias scaled by 1 + FRACTION against the controller's model", &mismatch);
    p.add_flag("sinusoid", "add the sinusoidal disturbance of Nguyen2018 NOISE*(sin 20t, cos 20t, sin 20t) on all six coordinates", &sinusoid);
    p.add_choice("trajectory", "reference path", &trajectory, {"figure8", "circle"});
    p.add_choice("start", "initial pose: small (P_d(0) + (1, -1, 0.5) cm) or large ((0.31, -0.01, -0.695) m)", &start, {"small", "large"});
    p.add_choice("mode", "controller timing", &mode, {"sampled", "continuous"});
    p.add_choice("restart", "IDA at each sample: shift its history by the input jump, continue blindly, or re-initialize", &restart,
                 {"shift", "continue", "reinit"});
    p.add("sample-period", "SECONDS", "control sample period Ts", &sample_period);
    p.add("rtol", "TOL", "IDA relative tolerance", &rtol);
    p.add("transient", "SECONDS", "metrics 'after the transient' start at this time", &transient);
    p.add("settle-band", "RAD", "settling band on the joint error (inf-norm)", &settle_band);
    p.add("amplitude-x", "M", "figure-eight x amplitude", &amplitude_x);
    p.add("amplitude-y", "M", "figure-eight y amplitude", &amplitude_y);
    p.add("radius", "M", "circle radius", &radius);
    p.add("omega", "RAD_PER_S", "path angular frequency; 0 = pi for the figure-eight, 2 pi for the circle", &omega);
    p.add("z0", "M", "height of the path plane", &z0);
    p.add("output-every", "K", "write a CSV row every K samples (and at the end); metrics use every sample", &output_every);
    p.add("torque-limit", "NM", "saturate each motor torque to |u_i| <= NM in the controllers [N m] (run it sampled); 0: no limit",
          &torque_limit);
  }

  /// Exits 2 with a message when a value is out of range (command-line mistakes).
  void validate_or_exit(const OptionParser& p) const {
    auto fail = [&](const std::string& msg) {
      std::cerr << "error: " << msg << "\n\n";
      p.print_usage(std::cerr);
      std::exit(2);
    };
    if (!(duration > 0.0)) fail("--duration must be positive");
    if (!(sample_period > 0.0)) fail("--sample-period must be positive");
    if (!(noise >= 0.0)) fail("--noise must be non-negative");
    if (!(mismatch > -1.0)) fail("--mismatch must be greater than -1");
    if (!(rtol > 0.0 && rtol < 1.0)) fail("--rtol must be in (0, 1)");
    if (!(transient >= 0.0)) fail("--transient must be non-negative");
    if (!(settle_band > 0.0)) fail("--settle-band must be positive");
    if (output_every < 1) fail("--output-every must be at least 1");
    if (!(torque_limit >= 0.0)) fail("--torque-limit must be non-negative (0: no limit)");
    const double samples = duration / sample_period;
    if (std::abs(samples - std::round(samples)) > 1e-9 * samples) fail("--duration must be a whole number of sample periods");
  }

  /// The controllers' `torque_limit` gain: +inf (off) unless --torque-limit is set.
  [[nodiscard]] double torque_limit_gain() const {
    return torque_limit > 0.0 ? torque_limit : std::numeric_limits<double>::infinity();
  }

  [[nodiscard]] sim::LoopSettings loop_settings() const {
    sim::LoopSettings s;
    s.duration = duration;
    s.sample_period = sample_period;
    s.mode = mode == "continuous" ? sim::ControllerMode::kContinuous : sim::ControllerMode::kSampled;
    s.restart = restart == "reinit"     ? sim::RestartPolicy::kReinitialize
                : restart == "continue" ? sim::RestartPolicy::kContinue
                                        : sim::RestartPolicy::kShiftHistory;
    s.ida.relative_tolerance = rtol;  // everything else: the library's defaults
    return s;
  }

  /// The reference path; throws std::invalid_argument for invalid path parameters.
  [[nodiscard]] DeltaPath path() const {
    constexpr double kPi = 3.14159265358979323846;
    if (trajectory == "circle") return DeltaPath(trajectories::Circle(radius, omega != 0.0 ? omega : 2.0 * kPi, z0));
    return DeltaPath(trajectories::FigureEight(amplitude_x, amplitude_y, omega != 0.0 ? omega : kPi, z0));
  }

  [[nodiscard]] sim::Disturbances<6> disturbances() const {
    sim::Disturbances<6> d;
    if (noise > 0.0) {
      d.noise = WhiteNoise<6>((Vector<double, 6>() << noise, noise, noise, 0, 0, 0).finished(), seed);
      if (sinusoid) {
        // 0.5·[sin 20t, cos 20t, sin 20t, sin 20t, cos 20t, sin 20t] (docs/theory/delta-robot.md §17), scaled to NOISE.
        const double half_pi = 1.5707963267948966;
        d.smooth.add(Vector<double, 6>::Constant(noise), 20.0,
                     (Vector<double, 6>() << 0, half_pi, 0, 0, half_pi, 0).finished());
      }
    }
    return d;
  }
};

/// Plant and controller model: the controller keeps the nominal parameters; the plant's masses
/// and inertias are scaled by 1 + mismatch (docs/theory/delta-robot.md §17).
struct DeltaSetup {
  models::DeltaRobotd controller_model;
  models::DeltaRobotd plant;
  DeltaReference reference;
  Vector<double, 6> s0;  // initial coordinates [θ; P]
};

inline DeltaSetup make_delta_setup(const DeltaOptions& o) {
  const models::DeltaRobotd nominal{};
  const models::DeltaRobotd plant(nominal.params().with_inertia_scale(1.0 + o.mismatch));
  DeltaReference reference(nominal, o.path());
  const Vector3d p_start = o.start == "large" ? Vector3d(0.31, -0.01, -0.695)
                                              : Vector3d(reference.at(0.0).cartesian.position + Vector3d(0.01, -0.01, 0.005));
  Vector<double, 6> s0;
  s0.head<3>() = models::inverse_kinematics(nominal, p_start);
  s0.tail<3>() = p_start;
  return DeltaSetup{nominal, plant, reference, s0};
}

/// One run's name (the metrics table's column, the CSV's `controller` cell) and its metrics.
struct DeltaRun {
  std::string controller;
  analysis::MetricSet metrics;
};

/// Runs one controller on the scenario, writes `<out>/<file_stem>.csv` and returns the metrics
/// (analysis::DeltaTrackingMetrics, then sim::append_loop_metrics). Throws on failure; the CSV
/// then stays as `<file>.csv.partial`.
template <class Controller>
DeltaRun run_delta(const std::string& name, const std::string& file_stem, const Controller& controller,
                   const DeltaSetup& setup, const DeltaOptions& o) {
  using Sample = typename sim::ClosedLoop<models::DeltaRobotd, Controller, DeltaReference>::Sample;
  const std::string path = (std::filesystem::path(o.out) / (file_stem + ".csv")).string();
  io::SampleCsvWriter<Sample> csv(path, delta_csv_schema<Sample>(o.torque_limit));
  const sim::LoopSettings settings = o.loop_settings();
  analysis::DeltaTrackingMetrics tracking({.start_time = settings.start_time,
                                           .transient = o.transient,
                                           .settle_band = o.settle_band,
                                           .sample_period = o.sample_period});
  auto observer = [&](const Sample& s) {
    tracking.add(s);  // with the reference sample the controller followed
    const bool last = s.t >= settings.start_time + o.duration - 0.5 * o.sample_period;
    if (static_cast<std::uint64_t>(s.index) % o.output_every == 0 || last) csv.write(s);
  };
  const sim::LoopResult result =
      sim::simulate(setup.plant, controller, setup.reference, setup.s0, Vector<double, 6>::Zero(), o.disturbances(),
                    settings, observer);
  csv.commit();
  analysis::MetricSet metrics = tracking.metrics();
  sim::append_loop_metrics(metrics, result);
  return {name, std::move(metrics)};
}

/// The metrics of the runs, one column (CSV row) per controller.
inline io::MetricsTable delta_metrics_table(const std::vector<DeltaRun>& runs) {
  io::MetricsTable table("controller");
  for (const DeltaRun& run : runs) table.add_run(run.controller, run.metrics);
  return table;
}

inline std::string format_number(double v) {
  std::ostringstream os;
  os << v;
  return os.str();
}

/// Table with one column per controller.
inline void print_delta_table(std::ostream& os, const std::vector<DeltaRun>& runs, const DeltaOptions& o) {
  os << "Delta robot, " << o.trajectory << ", " << o.duration << " s, Ts = " << o.sample_period * 1e3 << " ms ("
     << o.mode << ", " << o.restart << "), noise sigma = " << o.noise << " N m" << (o.sinusoid ? " + sinusoid" : "")
     << ", seed " << o.seed << ", mismatch " << o.mismatch << ", start " << o.start
     << (o.torque_limit > 0.0 ? ", torque limit " + format_number(o.torque_limit) + " N m" : std::string())
     << "\nmetrics 'after' are over t >= " << o.transient << " s; settling band " << o.settle_band << " rad\n\n";
  delta_metrics_table(runs).print(os, 30, 16);
}

/// Metrics as CSV: a `controller` column (the controller's name) then the metrics.
inline void write_delta_metrics_csv(const std::string& path, const std::vector<DeltaRun>& runs) {
  delta_metrics_table(runs).write_csv(path);
}

}  // namespace daectl::examples
