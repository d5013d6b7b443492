// The slider-PKM key tables (src/harness/pkm_schema.hpp).
#include "harness/pkm_schema.hpp"

#include <array>
#include <cstddef>
#include <string>
#include <utility>
#include <vector>

#include "harness/common_sections.hpp"
#include "harness/key_builders.hpp"

namespace daectl::harness {

namespace {

using E = PkmExperiment;
using B = KeyBuilder<E>;
using controllers::CompensatorAcceleration;
using controllers::IntermediateRate;

/// A std::array<double, N> field (SliderPm3Params' per-chain and per-slider values) as a real
/// array key of N entries, each checked against `range`.
template <std::size_t N, class Ref>
Key<E> array(std::string name, std::string unit, Range range, std::string doc, Ref ref) {
  return Key<E>{std::move(name), ValueType::kRealVector, static_cast<int>(N), std::move(unit), range, {}, std::move(doc),
                [ref](const E& e, std::size_t i) {
                  const std::array<double, N>& a = ref(const_cast<E&>(e), i);
                  return Value(std::vector<double>(a.begin(), a.end()));
                },
                [ref](E& e, std::size_t i, const Value& v) {
                  const auto& a = std::get<std::vector<double>>(v);
                  std::array<double, N>& x = ref(e, i);
                  for (std::size_t j = 0; j < N; ++j) x[j] = a[j];
                }};
}

/// The law's acceleration input of the compensator (DntsmcGains or PkmSmcGains).
Key<E> compensator_acceleration(bool dntsmc) {
  const std::string doc = "acceleration input of the compensator: q''_d, or the measured acceleration of the previous sample";
  if (dntsmc) {
    return B::choice<CompensatorAcceleration>(
        "compensator_acceleration", doc,
        {{"desired", CompensatorAcceleration::kDesired}, {"delayed_measured", CompensatorAcceleration::kDelayedMeasured}},
        DAECTL_FIELD(e.dntsmc.compensator_acceleration));
  }
  return B::choice<CompensatorAcceleration>(
      "compensator_acceleration", doc,
      {{"desired", CompensatorAcceleration::kDesired}, {"delayed_measured", CompensatorAcceleration::kDelayedMeasured}},
      DAECTL_FIELD(e.smc.compensator_acceleration));
}

Key<E> network_file() {
  return B::string("network_file",
                   "the trained network (GaussianRbf text, as pkm_compare --save-network writes; relative to the working "
                   "directory); \"\": train it on the plant's model",
                   DAECTL_FIELD(e.network_file));
}

Schema<E> build() {
  Schema<E> s;
  s.model = "slider_pkm";
  s.doc = "redundantly actuated 3-DOF slider PKM (models/slider_pm3.hpp): q = [y, z, beta], 4 slider forces";

  s.sections.push_back(run_section<E>());

  // --- plant
  Section<E> plant{"plant", "model", "model", "the simulated manipulator and the controller's model of it", {}};
  Kind<E> pkm{"slider_pkm",
              "slider PKM (SliderPm3Params, Niu2015 parameters); the controller uses these parameters, the plant scales "
              "every mass and I_p by 1 + mismatch",
              {}};
  pkm.keys = {
      B::real("mismatch", "", Range{-1.0, kInf, false, false},
              "plant masses and inertia = (1 + mismatch) x the controller's model (0.2: +20 %)", DAECTL_FIELD(e.mismatch)),
      B::choice<PkmStartPose>("start_pose",
                              "initial pose, at rest: niu2015 = (0.015 m, 0.035 m, 0.518 rad) of Niu2015 section 5, "
                              "path_start = q_d(0) of the reference",
                              {{"niu2015", PkmStartPose::kNiu2015}, {"path_start", PkmStartPose::kPathStart}},
                              DAECTL_FIELD(e.start)),
      B::real("platform_mass_kg", "kg", kPositive, "m_p, centre of mass at O'", DAECTL_FIELD(e.model.platform_mass)),
      B::real("platform_inertia_kg_m2", "kg m^2", kPositive, "I_p about P1P2", DAECTL_FIELD(e.model.platform_inertia)),
      array<3>("leg_masses_kg", "kg", kNonNegative, "m_l1..3, homogeneous legs", DAECTL_FIELD(e.model.leg_masses)),
      array<4>("slider_masses_kg", "kg", kNonNegative, "m_b1..4 (slider 4 carries slider 3 along Y)",
               DAECTL_FIELD(e.model.slider_masses)),
      array<3>("leg_lengths_m", "m", kPositive, "L1..3", DAECTL_FIELD(e.model.leg_lengths)),
      array<3>("platform_offsets_m", "m", kNonNegative, "r1..3 (r3 > 0: beta is actuated through leg 3)",
               DAECTL_FIELD(e.model.platform_offsets)),
      array<3>("base_offsets_m", "m", kNonNegative, "R1..3", DAECTL_FIELD(e.model.base_offsets)),
      B::real("gravity_m_per_s2", "m/s^2", kNonNegative, "g", DAECTL_FIELD(e.model.gravity)),
      B::real("singularity_tolerance", "", Range{0.0, 1.0, false, false},
              "threshold on the dimensionless singularity measures", DAECTL_FIELD(e.model.singularity_tolerance)),
  };
  plant.kinds.push_back(std::move(pkm));
  s.sections.push_back(std::move(plant));

  // --- controller
  Section<E> controller{"controller", "controller", "kind", "the control law and its gains (sampled only)", {}};
  Kind<E> dntsmc{"dntsmc",
                 "decoupled nonsingular terminal sliding mode (controllers::DntsmcGains, docs/theory/slider-pkm.md "
                 "section 6); the defaults are the working set",
                 {}};
  dntsmc.keys = {
      B::vector<3>("lambda", "m^(1-gamma)/s (rad for beta)", kPositive, "surface gain lambda_i of s_i = de_i + lambda_i sig^gamma_i(e_i - z_i)",
                   DAECTL_FIELD(e.dntsmc.lambda)),
      B::vector<3>("gamma", "", kPositive, "terminal exponent gamma_i (the paper prints 9/7; finite time needs < 1)",
                   DAECTL_FIELD(e.dntsmc.gamma)),
      B::vector<2>("intermediate_bound_m", "m", kNonNegative, "zu1, zu2: bounds of the intermediate variables z1 (on y), z2 (on z)",
                   DAECTL_FIELD(e.dntsmc.intermediate_bound)),
      B::vector<2>("boundary_layer", "m/s, rad/s", kPositive, "Phi_z1 (of s2), Phi_z2 (of s3) in z_i = zu_i sat(s/Phi_zi)",
                   DAECTL_FIELD(e.dntsmc.boundary_layer)),
      B::vector<3>("k_per_s", "1/s", kPositive, "reaching-law gain k_i", DAECTL_FIELD(e.dntsmc.k)),
      B::vector<3>("switching_gain_per_s2", "1/s^2", kNonNegative,
                   "k_wi of the term k_wi |rho_i| sgn(s_i) (rho: the leaky integral of s_i)", DAECTL_FIELD(e.dntsmc.switching_gain)),
      B::vector<3>("integral_leak_per_s", "1/s", Range{-kInf, 0.0, false, true}, "k_fi <= 0 of d(rho_i)/dt = k_fi rho_i + s_i",
                   DAECTL_FIELD(e.dntsmc.integral_leak)),
      B::vector<3>("adaptation_rate_per_s", "1/s", kNonNegative, "sigma_i of the disturbance estimate, d(d_hat_i)/dt = -sigma_i s_i",
                   DAECTL_FIELD(e.dntsmc.adaptation_rate)),
      B::real("singular_floor_m", "m (rad for beta)", kPositive, "floor of |e - z| before the power gamma - 1 (gamma < 1)",
              DAECTL_FIELD(e.dntsmc.singular_floor)),
      B::real("singular_gain_limit_per_s", "1/s", kPositiveOrInf, "clamp of lambda gamma |e - z|^(gamma - 1) (gamma < 1); inf: none",
              DAECTL_FIELD(e.dntsmc.singular_gain_limit)),
      B::choice<IntermediateRate>("intermediate_rate",
                                  "dz/dt of the intermediate variables: neglected, first-order filtered, or the back "
                                  "difference of the last sample",
                                  {{"neglect", IntermediateRate::kNeglect},
                                   {"filtered", IntermediateRate::kFiltered},
                                   {"back_difference", IntermediateRate::kBackDifference}},
                                  DAECTL_FIELD(e.dntsmc.intermediate_rate)),
      B::real("rate_filter_time_constant_s", "s", kPositive, "T_f of intermediate_rate = \"filtered\"",
              DAECTL_FIELD(e.dntsmc.rate_filter_time_constant)),
      compensator_acceleration(true),
  };
  select_by(dntsmc, &E::controller, PkmControllerKind::kDntsmc);
  Kind<E> smc{"smc",
              "conventional sliding mode, the paper's baseline (controllers::PkmSmcGains, docs/theory/slider-pkm.md "
              "section 8); s_i = de_i + lambda_i e_i",
              {}};
  smc.keys = {
      B::vector<3>("lambda_per_s", "1/s", kPositive, "surface gain lambda_i", DAECTL_FIELD(e.smc.lambda)),
      B::vector<3>("k_per_s", "1/s", kPositive, "reaching-law gain k_i", DAECTL_FIELD(e.smc.k)),
      B::vector<3>("switching_gain_m_per_s2", "m/s^2 (rad/s^2 for beta)", kNonNegative, "k_wi of the switching term k_wi sw(s_i)",
                   DAECTL_FIELD(e.smc.switching_gain)),
      B::real("boundary_layer_m_per_s", "m/s (rad/s for beta)", kNonNegative,
              "phi: 0 switches with sgn(s), > 0 with sat(s/phi)", DAECTL_FIELD(e.smc.boundary_layer)),
      compensator_acceleration(false),
  };
  select_by(smc, &E::controller, PkmControllerKind::kSmc);
  controller.kinds.push_back(std::move(dntsmc));
  controller.kinds.push_back(std::move(smc));
  s.sections.push_back(std::move(controller));

  // --- compensator
  Section<E> compensator{"compensator", "compensator", "kind",
                         "the estimate of the cross-coupling forces and gravity, tau_cc + G, that the law adds", {}};
  Kind<E> rbf{"rbf",
              "Gaussian RBF network of (q, dq, ddq) (controllers::RbfCompensation, section 7): 200 centres, width 2, "
              "trained on 2100 samples of the model (controllers::train_compensator's defaults) or loaded",
              {}};
  rbf.keys = {network_file()};
  select_by(rbf, &E::compensator, PkmCompensatorKind::kRbf);
  Kind<E> none{"none", "no compensation (the paper's \"DNTSMC without compensator\")", {}};
  select_by(none, &E::compensator, PkmCompensatorKind::kNone);
  Kind<E> adaptive{"adaptive_rbf",
                   "the RBF network with the online weight law of eq. 38 (controllers::AdaptiveRbfCompensation<200>, "
                   "weights in the controller's state); controller.kind = \"dntsmc\" only",
                   {}};
  adaptive.keys = {
      network_file(),
      B::real("adapt_rate", "", kNonNegative,
              "Gamma of dW/dt = Gamma H (r * s)^T - nu (W - W0) (normalised weights; pkm_compare --adapt-rate)",
              DAECTL_FIELD(e.adapt_rate)),
      B::real("leakage_per_s", "1/s", kNonNegative, "nu, the leakage towards the trained weights W0 (0: none)",
              DAECTL_FIELD(e.adapt_leakage)),
  };
  select_by(adaptive, &E::compensator, PkmCompensatorKind::kAdaptiveRbf);
  compensator.kinds.push_back(std::move(rbf));
  compensator.kinds.push_back(std::move(none));
  compensator.kinds.push_back(std::move(adaptive));
  s.sections.push_back(std::move(compensator));

  // --- reference
  Section<E> reference{"reference", "reference", "kind", "the task-space path q_d(t) = [y_d, z_d, beta_d]", {}};
  Kind<E> circle{"circle",
                 "y = y_c + A sin(omega t), z = z_c + A cos(omega t), beta = beta0 (trajectories::PkmCircle, the "
                 "paper's simulation)",
                 {}};
  circle.keys = {
      B::real("amplitude_m", "m", kNonNegative, "radius A", DAECTL_FIELD(e.circle.amplitude)),
      B::real("omega_rad_per_s", "rad/s", kFinite, "angular frequency (pi/2: 4 s a lap; the sign sets the direction)",
              DAECTL_FIELD(e.circle.omega)),
      B::real("beta_rad", "rad", kFinite, "constant tilt beta0", DAECTL_FIELD(e.circle.beta)),
      B::real("centre_y_m", "m", kFinite, "y_c", DAECTL_FIELD(e.circle.centre_y)),
      B::real("centre_z_m", "m", kFinite, "z_c", DAECTL_FIELD(e.circle.centre_z)),
  };
  select_by(circle, &E::reference, PkmReferenceKind::kCircle);
  Kind<E> square{"square",
                 "the experiment's square through the 16 Table 1 test points: rest-to-rest minimum-jerk edges, "
                 "counter-clockwise from P1 (trajectories::PkmSquare); on it daectl run also writes "
                 "<name>_test_points.csv",
                 {}};
  square.keys = {
      B::real("side_m", "m", kPositive, "edge length (Table 1: 80 mm)", DAECTL_FIELD(e.square.side)),
      B::real("centre_y_m", "m", kFinite, "y_c", DAECTL_FIELD(e.square.centre_y)),
      B::real("centre_z_m", "m", kFinite, "z_c", DAECTL_FIELD(e.square.centre_z)),
      B::real("beta_rad", "rad", kFinite, "constant tilt beta_d", DAECTL_FIELD(e.square.beta)),
      B::real("max_speed_m_per_s", "m/s", kPositive, "bound on every edge's peak speed", DAECTL_FIELD(e.square.max_speed)),
      B::real("max_acceleration_m_per_s2", "m/s^2", kPositive, "bound on every edge's peak acceleration",
              DAECTL_FIELD(e.square.max_acceleration)),
      B::integer("laps", "", Range{1.0, 2147483647.0, true, true}, "laps back to back (a lap: 6.708 s by default)",
                 DAECTL_FIELD(e.square.laps)),
      B::real("lap_pause_s", "s", kNonNegative, "rest at P1 between two laps", DAECTL_FIELD(e.square.lap_pause)),
  };
  select_by(square, &E::reference, PkmReferenceKind::kSquare);
  reference.kinds.push_back(std::move(circle));
  reference.kinds.push_back(std::move(square));
  s.sections.push_back(std::move(reference));

  // --- disturbances, integrator, output
  add_disturbance_integrator_output<E, 3>(s, "tau_d on q = [y, z, beta]", "N (y, z), N m (beta)");

  Section<E> metrics{"metrics", "experiment", "", "the tracking metrics", {}};
  Kind<E> tracking{"tracking", "", {}};
  tracking.keys = {
      B::real("transient_s", "s", kNonNegative, "errors and the force 'after the transient' use t >= transient_s",
              DAECTL_FIELD(e.transient)),
  };
  metrics.kinds.push_back(std::move(tracking));
  s.sections.push_back(std::move(metrics));
  return s;
}

}  // namespace

const Schema<PkmExperiment>& pkm_schema() {
  static const Schema<PkmExperiment> schema = build();
  return schema;
}

}  // namespace daectl::harness
