// The Delta key tables (src/harness/delta_schema.hpp) and the value formatting of
// src/harness/key_table.hpp.
#include "harness/delta_schema.hpp"

#include <charconv>
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "daectl/core/disturbance.hpp"
#include "daectl/version.hpp"

namespace daectl::harness {

std::string format_real(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, ec == std::errc() ? end : buf);
  if (s.find_first_of(".eE") == std::string::npos) s += ".0";
  return s;
}

std::string format_value(const Value& v) {
  struct Visitor {
    std::string operator()(double d) const { return format_real(d); }
    std::string operator()(std::int64_t i) const { return std::to_string(i); }
    std::string operator()(bool b) const { return b ? "true" : "false"; }
    std::string operator()(const std::string& s) const {
      std::string out = "\"";
      for (char c : s) {
        if (c == '"' || c == '\\') out += '\\';
        out += c;
      }
      return out + "\"";
    }
    std::string operator()(const std::vector<double>& a) const {
      std::string out = "[";
      for (std::size_t i = 0; i < a.size(); ++i) out += (i ? ", " : "") + format_real(a[i]);
      return out + "]";
    }
  };
  return std::visit(Visitor{}, v);
}

namespace {

using E = DeltaExperiment;
using K = Key<E>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr Range kPositive{0.0, kInf, false, false};         // (0, +inf)
constexpr Range kNonNegative{0.0, kInf, true, false};       // [0, +inf)
constexpr Range kFinite{-kInf, kInf, false, false};         // (-inf, +inf)
constexpr Range kPositiveOrInf{0.0, kInf, false, true};     // (0, +inf]

// ref(e, item) returns a reference to the field; the const overload of get reads through it.
template <class Ref>
K real(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
  return K{std::move(name), ValueType::kReal, 1, std::move(unit), range, {}, std::move(doc),
           [ref](const E& e, std::size_t i) { return Value(ref(const_cast<E&>(e), i)); },
           [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = std::get<double>(v); }};
}

template <class Ref>
K integer(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
  using T = std::remove_reference_t<decltype(ref(std::declval<E&>(), 0))>;
  return K{std::move(name), ValueType::kInteger, 1, std::move(unit), range, {}, std::move(doc),
           [ref](const E& e, std::size_t i) { return Value(static_cast<std::int64_t>(ref(const_cast<E&>(e), i))); },
           [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = static_cast<T>(std::get<std::int64_t>(v)); }};
}

template <class Ref>
K boolean(std::string name, std::string doc, Ref ref) {
  return K{std::move(name), ValueType::kBoolean, 1, "", {}, {}, std::move(doc),
           [ref](const E& e, std::size_t i) { return Value(static_cast<bool>(ref(const_cast<E&>(e), i))); },
           [ref](E& e, std::size_t i, const Value& v) { ref(e, i) = std::get<bool>(v); }};
}

template <int N, class Ref>
K vector(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
  return K{std::move(name), ValueType::kRealVector, N, std::move(unit), range, {}, std::move(doc),
           [ref](const E& e, std::size_t i) {
             const auto& x = ref(const_cast<E&>(e), i);
             return Value(std::vector<double>(x.data(), x.data() + N));
           },
           [ref](E& e, std::size_t i, const Value& v) {
             const auto& a = std::get<std::vector<double>>(v);
             auto& x = ref(e, i);
             for (int j = 0; j < N; ++j) x(j) = a[static_cast<std::size_t>(j)];
           }};
}

template <class Enum, class Ref>
K choice(std::string name, std::string doc, std::vector<std::pair<std::string, Enum>> options, Ref ref) {
  std::vector<std::string> names;
  for (const auto& o : options) names.push_back(o.first);
  return K{std::move(name), ValueType::kChoice, 1, "", {}, std::move(names), std::move(doc),
           [ref, options](const E& e, std::size_t i) {
             for (const auto& o : options) {
               if (o.second == ref(const_cast<E&>(e), i)) return Value(o.first);
             }
             return Value(std::string("?"));
           },
           [ref, options](E& e, std::size_t i, const Value& v) {
             for (const auto& o : options) {
               if (o.first == std::get<std::string>(v)) ref(e, i) = o.second;
             }
           }};
}

#define DAECTL_FIELD(expr) [](E & e, std::size_t) -> auto& { return expr; }
#define DAECTL_ITEM(expr) [](E & e, std::size_t i) -> auto& { return e.sinusoids[i].expr; }

Schema<E> build() {
  Schema<E> s;
  s.model = "delta";
  s.doc = "3-RUS Delta robot (models/delta_robot.hpp): 6 coordinates s = [theta1..3, x, y, z], 3 motor torques";

  // --- the top level: the run itself
  Section<E> top{"", "experiment", "", "the run: name, duration, sampling", {}};
  Kind<E> run_kind{"run", "", {}};
  run_kind.keys.push_back(K{"name", ValueType::kString, 1, "", {}, {},
                            "the run's name: <out>/<name>.csv and the metrics row (letters, digits, _)",
                            [](const E& e, std::size_t) { return Value(e.name); },
                            [](E& e, std::size_t, const Value& v) { e.name = std::get<std::string>(v); }});
  run_kind.keys.push_back(real("duration_s", "s", kPositive, "simulated time, a whole number of sample periods",
                               DAECTL_FIELD(e.duration)));
  run_kind.keys.push_back(real("sample_period_s", "s", kPositive, "control sample period Ts (controller and noise hold)",
                               DAECTL_FIELD(e.sample_period)));
  run_kind.keys.push_back(choice<LoopMode>("mode",
                                           "sampled: zero-order hold at Ts; continuous: the law runs inside the DAE residual",
                                           {{"sampled", LoopMode::kSampled}, {"continuous", LoopMode::kContinuous}},
                                           DAECTL_FIELD(e.mode)));
  run_kind.keys.push_back(K{"daectl_version", ValueType::kString, 1, "", {}, {},
                            "the library version that wrote a resolved scenario (informational; any value is accepted)",
                            [](const E&, std::size_t) { return Value(std::string(DAECTL_VERSION_STRING)); },
                            [](E&, std::size_t, const Value&) {}});
  top.kinds.push_back(std::move(run_kind));
  s.sections.push_back(std::move(top));

  // --- plant
  Section<E> plant{"plant", "model", "model", "the simulated robot and the controller's model of it", {}};
  Kind<E> delta{"delta", "Delta robot (DeltaRobotParams); the controller uses these parameters, the plant scales its masses and inertias by 1 + mismatch", {}};
  delta.keys = {
      real("mismatch", "", Range{-1.0, kInf, false, false},
           "plant masses and inertias = (1 + mismatch) x the controller's model (0.2: +20 %)", DAECTL_FIELD(e.mismatch)),
      choice<DeltaStartPose>("start_pose", "initial pose at rest: small = P_d(0) + (1, -1, 0.5) cm, large = (0.31, -0.01, -0.695) m",
                             {{"small", DeltaStartPose::kSmall}, {"large", DeltaStartPose::kLarge}}, DAECTL_FIELD(e.start)),
      real("upper_arm_length_m", "m", kPositive, "L1", DAECTL_FIELD(e.model.upper_arm_length)),
      real("forearm_length_m", "m", kPositive, "L2", DAECTL_FIELD(e.model.forearm_length)),
      real("base_radius_m", "m", kPositive, "R, motor axis distance from the centre", DAECTL_FIELD(e.model.base_radius)),
      real("platform_radius_m", "m", kNonNegative, "r", DAECTL_FIELD(e.model.platform_radius)),
      real("upper_arm_mass_kg", "kg", kNonNegative, "m1, uniform rod", DAECTL_FIELD(e.model.upper_arm_mass)),
      real("forearm_end_mass_kg", "kg", kNonNegative, "m_b, at each end of each forearm", DAECTL_FIELD(e.model.forearm_end_mass)),
      real("platform_mass_kg", "kg", kNonNegative, "m_P", DAECTL_FIELD(e.model.platform_mass)),
      real("upper_arm_inertia_kg_m2", "kg m^2", kNonNegative, "I1y about the motor axis", DAECTL_FIELD(e.model.upper_arm_inertia)),
      real("gravity_m_per_s2", "m/s^2", kNonNegative, "g", DAECTL_FIELD(e.model.gravity)),
  };
  plant.kinds.push_back(std::move(delta));
  s.sections.push_back(std::move(plant));

  // --- controller
  Section<E> controller{"controller", "controller", "kind", "the control law and its gains", {}};
  Kind<E> bc{"backstepping", "backstepping (controllers::BacksteppingGains, docs/theory/delta-robot.md §12)", {}};
  bc.keys = {
      vector<3>("c1_per_s", "1/s", kPositive, "first-surface gain c1", DAECTL_FIELD(e.backstepping.c1)),
      vector<3>("c2_per_s", "1/s", kPositive, "second-surface gain c2", DAECTL_FIELD(e.backstepping.c2)),
      real("torque_limit_Nm", "N m", kPositiveOrInf, "|u_i| <= limit; inf: no limit (run it sampled: the limit is a kink)",
           DAECTL_FIELD(e.backstepping.torque_limit)),
  };
  bc.select = [](E& e) { e.controller = DeltaControllerKind::kBackstepping; };
  bc.selected = [](const E& e) { return e.controller == DeltaControllerKind::kBackstepping; };
  Kind<E> dsc{"dsc_smc", "dynamic-surface sliding mode (controllers::DscSmcGains, docs/theory/delta-robot.md §13)", {}};
  dsc.keys = {
      vector<3>("c1_per_s", "1/s", kPositive, "first-surface gain c1", DAECTL_FIELD(e.dsc_smc.c1)),
      vector<3>("c2_per_s", "1/s", kPositive, "sliding-surface gain c2", DAECTL_FIELD(e.dsc_smc.c2)),
      vector<3>("lambda1_per_s", "1/s", kPositive, "sliding-surface slope lambda1", DAECTL_FIELD(e.dsc_smc.lambda1)),
      real("filter_time_constant_s", "s", kPositive, "first-order filter time constant T", DAECTL_FIELD(e.dsc_smc.filter_time_constant)),
      vector<3>("disturbance_bound_rad_per_s2", "rad/s^2", kPositive, "B = (beta1, beta2, beta3)",
                DAECTL_FIELD(e.dsc_smc.disturbance_bound)),
      real("epsilon", "", kPositive, "epsilon of Young's inequality", DAECTL_FIELD(e.dsc_smc.epsilon)),
      real("torque_limit_Nm", "N m", kPositiveOrInf, "|u_i| <= limit; inf: no limit (run it sampled: the limit is a kink)",
           DAECTL_FIELD(e.dsc_smc.torque_limit)),
      boolean("boundary_layer_sign", "use beta_i sat(sigma_i/phi) instead of beta_i^2 sigma_i/(2 epsilon)",
              DAECTL_FIELD(e.dsc_smc.boundary_layer_sign)),
      real("boundary_layer_width_rad_per_s", "rad/s", kPositive, "phi (checked even when boundary_layer_sign is false)",
           DAECTL_FIELD(e.dsc_smc.boundary_layer_width)),
  };
  dsc.select = [](E& e) { e.controller = DeltaControllerKind::kDscSmc; };
  dsc.selected = [](const E& e) { return e.controller == DeltaControllerKind::kDscSmc; };
  controller.kinds.push_back(std::move(bc));
  controller.kinds.push_back(std::move(dsc));
  s.sections.push_back(std::move(controller));

  // --- reference
  Section<E> reference{"reference", "reference", "kind", "the Cartesian path; the joint reference follows by IK", {}};
  Kind<E> eight{"figure_eight", "x = ax sin(omega t), y = ay sin(2 omega t), z = z0 (trajectories::FigureEight)", {}};
  eight.keys = {
      real("amplitude_x_m", "m", kFinite, "ax", DAECTL_FIELD(e.figure_eight.amplitude_x)),
      real("amplitude_y_m", "m", kFinite, "ay", DAECTL_FIELD(e.figure_eight.amplitude_y)),
      real("omega_rad_per_s", "rad/s", kPositive, "path angular frequency", DAECTL_FIELD(e.figure_eight.omega)),
      real("z0_m", "m", kFinite, "height of the path plane", DAECTL_FIELD(e.figure_eight.z0)),
  };
  eight.select = [](E& e) { e.reference = DeltaReferenceKind::kFigureEight; };
  eight.selected = [](const E& e) { return e.reference == DeltaReferenceKind::kFigureEight; };
  Kind<E> circle{"circle", "circle of the radius about the z axis at z0 (trajectories::Circle)", {}};
  circle.keys = {
      real("radius_m", "m", kPositive, "radius", DAECTL_FIELD(e.circle.radius)),
      real("omega_rad_per_s", "rad/s", kPositive, "angular frequency (2 pi: one lap per second)", DAECTL_FIELD(e.circle.omega)),
      real("z0_m", "m", kFinite, "height of the path plane", DAECTL_FIELD(e.circle.z0)),
  };
  circle.select = [](E& e) { e.reference = DeltaReferenceKind::kCircle; };
  circle.selected = [](const E& e) { return e.reference == DeltaReferenceKind::kCircle; };
  reference.kinds.push_back(std::move(eight));
  reference.kinds.push_back(std::move(circle));
  s.sections.push_back(std::move(reference));

  // --- disturbances
  Section<E> noise{"disturbance.white_noise", "disturbance", "", "white noise drawn once per sample and held", {}};
  Kind<E> white{"white_noise", "Gaussian white noise per coordinate (WhiteNoise); all sigma 0: none", {}};
  white.keys = {
      vector<6>("sigma", "N m (theta1..3), N (x, y, z)", kNonNegative, "standard deviation per coordinate of s = [theta1..3, x, y, z]",
                DAECTL_FIELD(e.noise_sigma)),
      integer("seed", "", Range{0.0, 9.2233720368547758e18, true, false}, "seed of the noise generator", DAECTL_FIELD(e.seed)),
  };
  noise.kinds.push_back(std::move(white));
  s.sections.push_back(std::move(noise));

  Section<E> sinusoid{"disturbance.sinusoid", "disturbance", "", "smooth sinusoids, one [[disturbance.sinusoid]] table each", {}};
  Kind<E> sine{"sinusoid", "a_i sin(omega t + phi_i) on coordinate i of s = [theta1..3, x, y, z] (SinusoidalDisturbance term)", {}};
  sine.keys = {
      vector<6>("amplitude", "N m (theta1..3), N (x, y, z)", kFinite, "amplitude per coordinate", DAECTL_ITEM(amplitude)),
      real("frequency_rad_per_s", "rad/s", kNonNegative, "angular frequency omega", DAECTL_ITEM(angular_frequency)),
      vector<6>("phase_rad", "rad", kFinite, "phase per coordinate (pi/2: a cosine)", DAECTL_ITEM(phase)),
  };
  sinusoid.kinds.push_back(std::move(sine));
  sinusoid.repeated = true;
  sinusoid.max_items = static_cast<std::size_t>(SinusoidalDisturbance<6>::kMaxTerms);
  sinusoid.items = [](const E& e) { return e.sinusoids.size(); };
  sinusoid.resize = [](E& e, std::size_t n) { e.sinusoids.resize(n); };
  s.sections.push_back(std::move(sinusoid));

  // --- integrator, output, metrics
  Section<E> integrator{"integrator", "experiment", "", "IDA (everything not listed: the library's defaults)", {}};
  Kind<E> ida{"ida", "", {}};
  ida.keys = {
      real("rtol", "", Range{0.0, 1.0, false, false}, "IDA relative tolerance; the absolute tolerances follow from it",
           DAECTL_FIELD(e.rtol)),
      choice<RestartKind>("restart", "at each sample: shift the BDF history by the input jump, continue blindly, or re-initialize",
                          {{"shift", RestartKind::kShift}, {"continue", RestartKind::kContinue}, {"reinit", RestartKind::kReinit}},
                          DAECTL_FIELD(e.restart)),
  };
  integrator.kinds.push_back(std::move(ida));
  s.sections.push_back(std::move(integrator));

  Section<E> output{"output", "experiment", "", "the per-sample CSV", {}};
  Kind<E> csv{"csv", "", {}};
  csv.keys = {integer("every", "samples", Range{1.0, 9.2233720368547758e18, true, false},
                      "a CSV row every k samples and at the end (metrics use every sample)", DAECTL_FIELD(e.output_every))};
  output.kinds.push_back(std::move(csv));
  s.sections.push_back(std::move(output));

  Section<E> metrics{"metrics", "experiment", "", "the tracking metrics", {}};
  Kind<E> tracking{"tracking", "", {}};
  tracking.keys = {
      real("transient_s", "s", kNonNegative, "the 'after the transient' metrics use t >= transient_s", DAECTL_FIELD(e.transient)),
      real("settle_band_rad", "rad", kPositive, "band on the joint error (inf-norm) of the settling time", DAECTL_FIELD(e.settle_band)),
  };
  metrics.kinds.push_back(std::move(tracking));
  s.sections.push_back(std::move(metrics));
  return s;
}

#undef DAECTL_FIELD
#undef DAECTL_ITEM

}  // namespace

const Schema<DeltaExperiment>& delta_schema() {
  static const Schema<DeltaExperiment> schema = build();
  return schema;
}

}  // namespace daectl::harness
