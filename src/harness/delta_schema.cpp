// The Delta key tables (src/harness/delta_schema.hpp).
#include "harness/delta_schema.hpp"

#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "harness/common_sections.hpp"
#include "harness/key_builders.hpp"

namespace daectl::harness {

namespace {

using E = DeltaExperiment;
using B = KeyBuilder<E>;

Schema<E> build() {
  Schema<E> s;
  s.model = "delta";
  s.doc = "3-RUS Delta robot (models/delta_robot.hpp): 6 coordinates s = [theta1..3, x, y, z], 3 motor torques";

  s.sections.push_back(run_section<E>());

  // --- plant
  Section<E> plant{"plant", "model", "model", "the simulated robot and the controller's model of it", {}};
  Kind<E> delta{"delta", "Delta robot (DeltaRobotParams); the controller uses these parameters, the plant scales its masses and inertias by 1 + mismatch", {}};
  delta.keys = {
      B::real("mismatch", "", Range{-1.0, kInf, false, false},
           "plant masses and inertias = (1 + mismatch) x the controller's model (0.2: +20 %)", DAECTL_FIELD(e.mismatch)),
      B::choice<DeltaStartPose>("start_pose", "initial pose at rest: small = P_d(0) + (1, -1, 0.5) cm, large = (0.31, -0.01, -0.695) m",
                             {{"small", DeltaStartPose::kSmall}, {"large", DeltaStartPose::kLarge}}, DAECTL_FIELD(e.start)),
      B::real("upper_arm_length_m", "m", kPositive, "L1", DAECTL_FIELD(e.model.upper_arm_length)),
      B::real("forearm_length_m", "m", kPositive, "L2", DAECTL_FIELD(e.model.forearm_length)),
      B::real("base_radius_m", "m", kPositive, "R, motor axis distance from the centre", DAECTL_FIELD(e.model.base_radius)),
      B::real("platform_radius_m", "m", kNonNegative, "r", DAECTL_FIELD(e.model.platform_radius)),
      B::real("upper_arm_mass_kg", "kg", kNonNegative, "m1, uniform rod", DAECTL_FIELD(e.model.upper_arm_mass)),
      B::real("forearm_end_mass_kg", "kg", kNonNegative, "m_b, at each end of each forearm", DAECTL_FIELD(e.model.forearm_end_mass)),
      B::real("platform_mass_kg", "kg", kNonNegative, "m_P", DAECTL_FIELD(e.model.platform_mass)),
      B::real("upper_arm_inertia_kg_m2", "kg m^2", kNonNegative, "I1y about the motor axis", DAECTL_FIELD(e.model.upper_arm_inertia)),
      B::real("gravity_m_per_s2", "m/s^2", kNonNegative, "g", DAECTL_FIELD(e.model.gravity)),
  };
  plant.kinds.push_back(std::move(delta));
  s.sections.push_back(std::move(plant));

  // --- controller
  Section<E> controller{"controller", "controller", "kind", "the control law and its gains", {}};
  Kind<E> bc{"backstepping", "backstepping (controllers::BacksteppingGains, docs/theory/delta-robot.md §12)", {}};
  bc.keys = {
      B::vector<3>("c1_per_s", "1/s", kPositive, "first-surface gain c1", DAECTL_FIELD(e.backstepping.c1)),
      B::vector<3>("c2_per_s", "1/s", kPositive, "second-surface gain c2", DAECTL_FIELD(e.backstepping.c2)),
      B::real("torque_limit_Nm", "N m", kPositiveOrInf, "|u_i| <= limit; inf: no limit (run it sampled: the limit is a kink)",
           DAECTL_FIELD(e.backstepping.torque_limit)),
  };
  select_by(bc, &E::controller, DeltaControllerKind::kBackstepping);
  Kind<E> dsc{"dsc_smc", "dynamic-surface sliding mode (controllers::DscSmcGains, docs/theory/delta-robot.md §13)", {}};
  dsc.keys = {
      B::vector<3>("c1_per_s", "1/s", kPositive, "first-surface gain c1", DAECTL_FIELD(e.dsc_smc.c1)),
      B::vector<3>("c2_per_s", "1/s", kPositive, "sliding-surface gain c2", DAECTL_FIELD(e.dsc_smc.c2)),
      B::vector<3>("lambda1_per_s", "1/s", kPositive, "sliding-surface slope lambda1", DAECTL_FIELD(e.dsc_smc.lambda1)),
      B::real("filter_time_constant_s", "s", kPositive, "first-order filter time constant T", DAECTL_FIELD(e.dsc_smc.filter_time_constant)),
      B::vector<3>("disturbance_bound_rad_per_s2", "rad/s^2", kPositive, "B = (beta1, beta2, beta3)",
                DAECTL_FIELD(e.dsc_smc.disturbance_bound)),
      B::real("epsilon", "", kPositive, "epsilon of Young's inequality", DAECTL_FIELD(e.dsc_smc.epsilon)),
      B::real("torque_limit_Nm", "N m", kPositiveOrInf, "|u_i| <= limit; inf: no limit (run it sampled: the limit is a kink)",
           DAECTL_FIELD(e.dsc_smc.torque_limit)),
      B::boolean("boundary_layer_sign", "use beta_i sat(sigma_i/phi) instead of beta_i^2 sigma_i/(2 epsilon)",
              DAECTL_FIELD(e.dsc_smc.boundary_layer_sign)),
      B::real("boundary_layer_width_rad_per_s", "rad/s", kPositive, "phi (checked even when boundary_layer_sign is false)",
           DAECTL_FIELD(e.dsc_smc.boundary_layer_width)),
  };
  select_by(dsc, &E::controller, DeltaControllerKind::kDscSmc);
  controller.kinds.push_back(std::move(bc));
  controller.kinds.push_back(std::move(dsc));
  s.sections.push_back(std::move(controller));

  // --- reference
  Section<E> reference{"reference", "reference", "kind", "the Cartesian path; the joint reference follows by IK", {}};
  Kind<E> eight{"figure_eight", "x = ax sin(omega t), y = ay sin(2 omega t), z = z0 (trajectories::FigureEight)", {}};
  eight.keys = {
      B::real("amplitude_x_m", "m", kFinite, "ax", DAECTL_FIELD(e.figure_eight.amplitude_x)),
      B::real("amplitude_y_m", "m", kFinite, "ay", DAECTL_FIELD(e.figure_eight.amplitude_y)),
      B::real("omega_rad_per_s", "rad/s", kPositive, "path angular frequency", DAECTL_FIELD(e.figure_eight.omega)),
      B::real("z0_m", "m", kFinite, "height of the path plane", DAECTL_FIELD(e.figure_eight.z0)),
  };
  select_by(eight, &E::reference, DeltaReferenceKind::kFigureEight);
  Kind<E> circle{"circle", "circle of the radius about the z axis at z0 (trajectories::Circle)", {}};
  circle.keys = {
      B::real("radius_m", "m", kPositive, "radius", DAECTL_FIELD(e.circle.radius)),
      B::real("omega_rad_per_s", "rad/s", kPositive, "angular frequency (2 pi: one lap per second)", DAECTL_FIELD(e.circle.omega)),
      B::real("z0_m", "m", kFinite, "height of the path plane", DAECTL_FIELD(e.circle.z0)),
  };
  select_by(circle, &E::reference, DeltaReferenceKind::kCircle);
  reference.kinds.push_back(std::move(eight));
  reference.kinds.push_back(std::move(circle));
  s.sections.push_back(std::move(reference));

  // --- disturbances, integrator, output
  add_disturbance_integrator_output<E, 6>(s, "s = [theta1..3, x, y, z]", "N m (theta1..3), N (x, y, z)");

  Section<E> metrics{"metrics", "experiment", "", "the tracking metrics", {}};
  Kind<E> tracking{"tracking", "", {}};
  tracking.keys = {
      B::real("transient_s", "s", kNonNegative, "the 'after the transient' metrics use t >= transient_s", DAECTL_FIELD(e.transient)),
      B::real("settle_band_rad", "rad", kPositive, "band on the joint error (inf-norm) of the settling time", DAECTL_FIELD(e.settle_band)),
  };
  metrics.kinds.push_back(std::move(tracking));
  s.sections.push_back(std::move(metrics));
  return s;
}


}  // namespace

const Schema<DeltaExperiment>& delta_schema() {
  static const Schema<DeltaExperiment> schema = build();
  return schema;
}

}  // namespace daectl::harness
