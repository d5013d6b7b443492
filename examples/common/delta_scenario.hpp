#pragma once
// The Delta-robot tracking scenario shared by delta_backstepping, delta_dsc_smc and
// delta_compare: their options, mapped onto the harness's DeltaExperiment (one implementation
// with `daectl run`), one run writing CSV, and the metrics table (docs/examples.md defines
// every column and metric).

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
#include "daectl/analysis/metric_set.hpp"
#include "daectl/io/metrics_table.hpp"
#include "harness/delta_experiment.hpp"
#include "harness/stop_signal.hpp"

namespace daectl::examples {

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
    // What the flags cannot check alone (an unreachable start, a path outside the workspace):
    // the harness's validation, the same `daectl check` runs.
    for (const harness::DeltaControllerKind kind : {harness::DeltaControllerKind::kBackstepping, harness::DeltaControllerKind::kDscSmc}) {
      try {
        harness::validate(experiment(kind, "run"));
      } catch (const std::exception& e) {
        fail(std::string("the options describe an experiment the library refuses: ") + e.what());
      }
    }
  }

  /// The experiment these options describe for one controller (src/harness/delta_experiment.hpp):
  /// what `daectl run` runs for the equivalent scenario file, so the programs and the harness
  /// are one implementation. `name` is the run's name (the metrics table's column).
  [[nodiscard]] harness::DeltaExperiment experiment(harness::DeltaControllerKind controller, std::string name) const {
    harness::DeltaExperiment e;
    e.run.name = std::move(name);
    e.mismatch = mismatch;
    e.start = start == "large" ? harness::DeltaStartPose::kLarge : harness::DeltaStartPose::kSmall;
    e.controller = controller;
    // The controllers' torque limit: +inf (off) unless --torque-limit is set.
    const double limit = torque_limit > 0.0 ? torque_limit : std::numeric_limits<double>::infinity();
    e.backstepping.torque_limit = limit;
    e.dsc_smc.torque_limit = limit;
    constexpr double kPi = 3.14159265358979323846;
    if (trajectory == "circle") {
      e.reference = harness::DeltaReferenceKind::kCircle;
      e.circle = {.radius = radius, .omega = omega != 0.0 ? omega : 2.0 * kPi, .z0 = z0};
    } else {
      e.reference = harness::DeltaReferenceKind::kFigureEight;
      e.figure_eight = {.amplitude_x = amplitude_x, .amplitude_y = amplitude_y, .omega = omega != 0.0 ? omega : kPi,
                        .z0 = z0};
    }
    e.disturbance.noise_sigma = (Vector<double, 6>() << noise, noise, noise, 0, 0, 0).finished();  // 0: no disturbance at all
    e.disturbance.seed = seed;
    if (noise > 0.0 && sinusoid) {
      // 0.5·[sin 20t, cos 20t, sin 20t, sin 20t, cos 20t, sin 20t] (docs/theory/delta-robot.md §17), scaled to NOISE.
      const double half_pi = 1.5707963267948966;
      e.disturbance.sinusoids.push_back({.amplitude = Vector<double, 6>::Constant(noise),
                             .angular_frequency = 20.0,
                             .phase = (Vector<double, 6>() << 0, half_pi, 0, 0, half_pi, 0).finished()});
    }
    e.run.duration = duration;
    e.run.sample_period = sample_period;
    e.run.mode = mode == "continuous" ? harness::LoopMode::kContinuous : harness::LoopMode::kSampled;
    e.run.restart = restart == "reinit"     ? harness::RestartKind::kReinit
                : restart == "continue" ? harness::RestartKind::kContinue
                                        : harness::RestartKind::kShift;
    e.run.rtol = rtol;
    e.run.output_every = static_cast<std::int64_t>(output_every);
    e.transient = transient;
    e.settle_band = settle_band;
    return e;
  }
};

/// One run's name (the metrics table's column, the CSV's `controller` cell) and its metrics.
struct DeltaRun {
  std::string controller;
  analysis::MetricSet metrics;
};

/// Runs one controller on the scenario through the harness (harness::run_time_series), writes
/// `<out>/<file_stem>.csv` and returns the metrics. Throws on failure; the CSV then stays as
/// `<file>.csv.partial`.
inline DeltaRun run_delta(const std::string& name, const std::string& file_stem, harness::DeltaControllerKind controller,
                          const DeltaOptions& o) {
  const std::filesystem::path csv = std::filesystem::path(o.out) / (file_stem + ".csv");
  return {name, harness::run_time_series(o.experiment(controller, name), csv, harness::stop_on_signal())};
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
