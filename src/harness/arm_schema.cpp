// The arm-on-the-wall key tables (src/harness/arm_schema.hpp).
#include "harness/arm_schema.hpp"

#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "harness/common_sections.hpp"
#include "harness/key_builders.hpp"

namespace daectl::harness {

namespace {

using E = ArmExperiment;
using B = KeyBuilder<E>;

constexpr Range kExponent{0.5, 1.0, false, false};  // (1/2, 1)

Schema<E> build() {
  Schema<E> s;
  s.model = "arm_on_wall";
  s.doc = "two-link planar arm sliding on an inclined wall (models/planar_arm.hpp, InclinedWall; docs/theory/arm-on-wall.md): "
          "2 joint angles q = [q1, q2], 1 contact constraint, 2 joint torques";

  s.sections.push_back(run_section<E>());

  // --- plant
  Section<E> plant{"plant", "model", "model", "the simulated arm, the wall and the start", {}};
  Kind<E> arm{"arm_on_wall",
              "two-link arm (PlanarArmParams<2>, ParraVega2001 Table I by default) on the wall through (x_w, 0) at slope "
              "theta_w (InclinedWall); the controller uses these parameters, the plant scales its link masses and COM "
              "inertias by 1 + mismatch",
              {}};
  arm.keys = {
      B::real("mismatch", "", Range{-1.0, kInf, false, false},
              "plant link masses and COM inertias = (1 + mismatch) x the controller's model (0.2: +20 %)",
              DAECTL_FIELD(e.mismatch)),
      B::real("wall_slope_rad", "rad", Range{0.0, std::numbers::pi, false, false},
              "slope angle theta_w of the wall (docs/theory/arm-on-wall.md §4)", DAECTL_FIELD(e.wall_slope)),
      B::real("wall_x_m", "m", kFinite, "x_w, where the wall crosses y = 0 (it must pass within the arm's reach)",
              DAECTL_FIELD(e.wall_x)),
      B::real("start_offset_m", "m", kFinite,
              "start at rest on the wall this far up it from X_d(0), along (-cos theta_w, sin theta_w)",
              DAECTL_FIELD(e.start_offset)),
      B::vector<2>("link_mass_kg", "kg", kNonNegative, "m_i", DAECTL_FIELD(e.model.link_mass)),
      B::vector<2>("link_length_m", "m", kPositive, "l_i", DAECTL_FIELD(e.model.link_length)),
      B::vector<2>("com_distance_m", "m", kFinite, "lc_i, joint i to the centre of mass of link i", DAECTL_FIELD(e.model.com_distance)),
      B::vector<2>("com_inertia_kg_m2", "kg m^2", kPositive, "I_i about the centre of mass", DAECTL_FIELD(e.model.com_inertia)),
      B::vector<2>("joint_damping_Nm_s_per_rad", "N m s/rad", kNonNegative, "viscous joint friction B0_i",
                   DAECTL_FIELD(e.model.joint_damping)),
      B::real("gravity_m_per_s2", "m/s^2", kNonNegative, "g, along -y", DAECTL_FIELD(e.model.gravity)),
  };
  plant.kinds.push_back(std::move(arm));
  s.sections.push_back(std::move(plant));

  // --- controller
  Section<E> controller{"controller", "controller", "kind", "the control law and its gains", {}};
  Kind<E> tsm{"tsm_force_position",
              "terminal-sliding position/force control (controllers::TsmForcePositionGains, docs/theory/arm-on-wall.md "
              "§5-§6); defaults: Set C, the continuous set; the sampled runs use Set S (kd = 100, smoothing 0)",
              {}};
  tsm.keys = {
      B::vector<2>("kd", "N m (s/rad)^c", kPositive, "K_d of -K_d sig^c(S) per joint (Set C 350, Set S 100)",
                   DAECTL_FIELD(e.gains.kd)),
      B::real("k1", "", kPositive, "K1 of S_vp = S_qp + K1 sigma_p", DAECTL_FIELD(e.gains.k1)),
      B::real("k2", "", kPositive, "K2 of S_vF = S_qF + K2 sigma_F and of K2 tanh(mu S_qF)", DAECTL_FIELD(e.gains.k2)),
      B::real("alpha", "", kPositive, "alpha of S_p = dq_I error + alpha sig^r(q_I error)", DAECTL_FIELD(e.gains.alpha)),
      B::real("beta", "", kPositive, "beta of the force part beta J_phi^T [dF - S_dF + K2 sigma_F] of dq_r",
              DAECTL_FIELD(e.gains.beta)),
      B::real("eta", "", kPositive, "eta of eta sig^d(S_vF)", DAECTL_FIELD(e.gains.eta)),
      B::real("r", "", kExponent, "position terminal exponent r of sig^r(q_I error)", DAECTL_FIELD(e.gains.r)),
      B::real("c", "", kExponent, "exponent c of sig^c(S)", DAECTL_FIELD(e.gains.c)),
      B::real("d", "", kExponent, "exponent d of sig^d(S_vF)", DAECTL_FIELD(e.gains.d)),
      B::choice<controllers::DesiredSurface>(
          "desired_surface", "desired surfaces S_dp, S_dF (§6.3): o4 S_d = S(t0) exp(-kappa (t - t0)), o2 dS_d = -b sig^a(S_d)",
          {{"o4", controllers::DesiredSurface::kExponential}, {"o2", controllers::DesiredSurface::kTerminal}},
          DAECTL_FIELD(e.gains.desired_surface)),
      B::real("kappa_p_per_s", "1/s", kPositive, "o4 decay rate kappa_p of S_dp", DAECTL_FIELD(e.gains.kappa_p)),
      B::real("kappa_f_per_s", "1/s", kPositive, "o4 decay rate kappa_f of S_dF", DAECTL_FIELD(e.gains.kappa_f)),
      B::real("terminal_exponent", "", kExponent, "o2 exponent a", DAECTL_FIELD(e.gains.terminal_exponent)),
      B::real("terminal_rate_p", "(rad/s)^(1-a)/s", kPositive, "o2 rate b of S_dp", DAECTL_FIELD(e.gains.terminal_rate_p)),
      B::real("terminal_rate_f", "(N m^2 s)^(1-a)/s", kPositive, "o2 rate b of S_dF", DAECTL_FIELD(e.gains.terminal_rate_f)),
      B::real("epsilon", "", kPositive, "widths of the seven sat_epsilon of the robust term", DAECTL_FIELD(e.gains.epsilon)),
      B::real("mu", "", kPositive, "slope mu of K2 tanh(mu S_qF)", DAECTL_FIELD(e.gains.mu)),
      B::real("sigma_slope", "", kPositiveOrInf,
              "slope k_sigma of the switching integrators dsigma = tanh(k_sigma S_q); inf: sgn (sampled runs with a "
              "measured force want k_sigma Ts <= 0.5)",
              DAECTL_FIELD(e.gains.sigma_slope)),
      B::choice<int>("dependent_joint", "the dependent joint D of the partition q = [q_D; q_I] (§5)",
                     {{"shoulder", 0}, {"elbow", 1}}, DAECTL_FIELD(e.gains.dependent_joint)),
      B::choice<controllers::ParameterEstimate>(
          "estimate", "nominal: Theta_hat = 1.1 Theta, Theta* = 0.1 |Theta|; literal: Theta_hat = 0, Theta* = 1.1 |Theta| "
                      "(the robust term alone)",
          {{"nominal", controllers::ParameterEstimate::kNominal}, {"literal", controllers::ParameterEstimate::kLiteral}},
          DAECTL_FIELD(e.gains.estimate)),
      B::real("smoothing_position_rad", "rad", kNonNegative,
              "width delta of the regularized sig^r(q_I error); 0: the exact power (Set S)",
              DAECTL_FIELD(e.gains.smoothing_position)),
      B::real("smoothing_velocity_rad_per_s", "rad/s", kNonNegative, "width delta of the regularized sig^c(S); 0: exact",
              DAECTL_FIELD(e.gains.smoothing_velocity)),
      B::real("smoothing_force_Nm2_s", "N m^2 s", kNonNegative, "width delta of the regularized sig^d(S_vF); 0: exact",
              DAECTL_FIELD(e.gains.smoothing_force)),
      B::choice<ArmForceMeasurement>(
          "force_measurement",
          "the force the law reads (§9.1): consistent (solved with U_k); sample (measured at t_k before U_k acts) and "
          "previous (the previous sample's reading) need mode = \"sampled\"",
          {{"consistent", ArmForceMeasurement::kConsistent},
           {"sample", ArmForceMeasurement::kAtSample},
           {"previous", ArmForceMeasurement::kPreviousSample}},
          DAECTL_FIELD(e.force_measurement)),
  };
  controller.kinds.push_back(std::move(tsm));
  s.sections.push_back(std::move(controller));

  // --- reference
  Section<E> reference{"reference", "reference", "kind", "the desired motion and contact force; joint references by IK",
                       {}};
  Kind<E> wall_path{"wall_path",
                    "x_d = x0 - A sin(omega t) on the wall, lambda_d = lambda0 + lambda1 cos(omega_lambda t) "
                    "(trajectories::WallTrajectory, docs/theory/arm-on-wall.md §7)",
                    {}};
  wall_path.keys = {
      B::real("x0_m", "m", kFinite, "centre x0 of the stroke along x", DAECTL_FIELD(e.reference.path.x0)),
      B::real("amplitude_m", "m", kNonNegative, "A", DAECTL_FIELD(e.reference.path.amplitude)),
      B::real("omega_rad_per_s", "rad/s", kFinite, "omega of the stroke", DAECTL_FIELD(e.reference.path.omega)),
      B::real("force_offset_Nm2", "N m^2", kFinite, "lambda0 of the desired contact multiplier",
              DAECTL_FIELD(e.reference.path.force_offset)),
      B::real("force_amplitude_Nm2", "N m^2", kFinite, "lambda1", DAECTL_FIELD(e.reference.path.force_amplitude)),
      B::real("force_omega_rad_per_s", "rad/s", kFinite, "omega_lambda", DAECTL_FIELD(e.reference.path.force_omega)),
      B::boolean("on_wall",
                 "true: y_d = tan(theta_w) (x_w - x_d), exactly on the wall; false: y_d = y0 + B sin(omega t) as printed "
                 "in ParraVega2001 §6",
                 DAECTL_FIELD(e.reference.on_wall)),
      B::real("y0_m", "m", kFinite, "y0 (on_wall = false only; else 0)", DAECTL_FIELD(e.reference.y0)),
      B::real("y_amplitude_m", "m", kFinite, "B (on_wall = false only; else 0)", DAECTL_FIELD(e.reference.y_amplitude)),
      B::real("on_wall_tolerance_m", "m", kNonNegative, "largest accepted |phi(X_d(t))| of the path",
              DAECTL_FIELD(e.reference.path.on_wall_tolerance)),
      B::real("singularity_margin", "", Range{0.0, 1.0, true, false},
              "smallest accepted |sin q2d| along the path (the elbow away from stretched or folded)",
              DAECTL_FIELD(e.reference.path.singularity_margin)),
  };
  reference.kinds.push_back(std::move(wall_path));
  s.sections.push_back(std::move(reference));

  // --- disturbances, integrator, output
  add_disturbance_integrator_output<E, 2>(s, "the joint torques q = [q1, q2]", "N m");

  Section<E> metrics{"metrics", "experiment", "", "the force/position tracking metrics", {}};
  Kind<E> tracking{"force_position", "", {}};
  tracking.keys = {
      B::real("transient_s", "s", kNonNegative, "the position and force errors 'after the transient' use t >= transient_s",
              DAECTL_FIELD(e.transient)),
      B::real("torque_jump_from_s", "s", kNonNegative, "the largest torque jump between samples counts from t >= this",
              DAECTL_FIELD(e.torque_jump_from)),
      B::real("settle_band_m", "m", kPositive, "band on |X - X_d| of the settling time", DAECTL_FIELD(e.settle_band)),
  };
  metrics.kinds.push_back(std::move(tracking));
  s.sections.push_back(std::move(metrics));
  return s;
}

}  // namespace

const Schema<ArmExperiment>& arm_schema() {
  static const Schema<ArmExperiment> schema = build();
  return schema;
}

}  // namespace daectl::harness
