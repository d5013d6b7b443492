#pragma once
/// \file
/// Parameters of the lumped-mass 3-RUS Delta robot (docs/theory/delta-robot.md §2): the geometry,
/// the masses, the constraint scaling and the singularity tolerance, with their validation and the
/// derived constants J_a, m_E, k_g and rho. The model is daectl/models/delta_robot.hpp; the
/// kinematics and the dynamics on it are daectl/models/delta_kinematics.hpp and
/// daectl/models/delta_dynamics.hpp.
///
/// Defaults (Nguyen2018 Table 1.2): L1 = 0.3 m, L2 = 0.8 m, R = 0.266 m, r = 0.04 m, m1 = 0.42 kg,
/// m_b = 0.2 kg (each end), m_P = 0.75 kg, I1y = m1 L1^2/3 = 0.0126 kg m^2, g = 9.81 m/s^2,
/// alpha = (0, 2pi/3, 4pi/3).

#include <array>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <string>

#include "daectl/core/scalar.hpp"
#include "daectl/core/validation.hpp"

namespace daectl::models {

/// Parameters of the lumped-mass 3-RUS Delta robot (docs/theory/delta-robot.md §2). All configurable.
template <class ScalarT = double>
struct DeltaRobotParams {
  using Scalar = ScalarT;

  Scalar upper_arm_length = Scalar(0.3);      ///< L1 [m]
  Scalar forearm_length = Scalar(0.8);        ///< L2 [m]
  Scalar base_radius = Scalar(0.266);         ///< R [m], motor axis distance from O
  Scalar platform_radius = Scalar(0.04);      ///< r [m]
  Scalar upper_arm_mass = Scalar(0.42);       ///< m1 [kg], uniform rod
  Scalar forearm_end_mass = Scalar(0.2);      ///< m_b [kg], at each end of each forearm
  Scalar platform_mass = Scalar(0.75);        ///< m_P [kg]
  Scalar upper_arm_inertia = Scalar(0.0126);  ///< I1y [kg m^2] about the motor axis (= m1 L1^2/3)
  Scalar gravity = Scalar(9.81);              ///< g [m/s^2]
  std::array<Scalar, 3> leg_azimuths = {Scalar(0.0), Scalar(2.0 * std::numbers::pi / 3.0),
                                        Scalar(4.0 * std::numbers::pi / 3.0)};  ///< alpha_i [rad]
  /// Divide the constraint rows by 2 L2 (residual ~ length error in m, lambda = rod force in N).
  bool scale_constraints = true;
  /// Relative threshold on the dimensionless singularity measures (see the file comment), in (0, 1).
  double singularity_tolerance = 1e-6;

  /// J_a = I1y + m_b L1^2 [kg m^2].
  Scalar actuated_inertia() const { return upper_arm_inertia + forearm_end_mass * upper_arm_length * upper_arm_length; }
  /// m_E = m_P + 3 m_b [kg].
  Scalar moving_platform_mass() const { return platform_mass + 3.0 * forearm_end_mass; }
  /// k_g = g L1 (m1/2 + m_b) [N m].
  Scalar gravity_torque_constant() const { return gravity * upper_arm_length * (0.5 * upper_arm_mass + forearm_end_mass); }
  /// rho = R - r [m].
  Scalar radius_offset() const { return base_radius - platform_radius; }

  /// Throws std::invalid_argument naming the field and its value
  /// ("DeltaRobotParams.<field> = <value>: must be …").
  void validate() const {
    require("DeltaRobotParams.upper_arm_length", upper_arm_length, positive_finite);
    require("DeltaRobotParams.forearm_length", forearm_length, positive_finite);
    require("DeltaRobotParams.base_radius", base_radius, positive_finite);
    require("DeltaRobotParams.platform_radius", platform_radius, non_negative_finite);
    require("DeltaRobotParams.upper_arm_mass", upper_arm_mass, non_negative_finite);
    require("DeltaRobotParams.forearm_end_mass", forearm_end_mass, non_negative_finite);
    require("DeltaRobotParams.platform_mass", platform_mass, non_negative_finite);
    require("DeltaRobotParams.upper_arm_inertia", upper_arm_inertia, non_negative_finite);
    require("DeltaRobotParams.gravity", gravity, non_negative_finite);
    require("DeltaRobotParams.leg_azimuths", leg_azimuths, finite_number);
    for (std::size_t i = 0; i < 3; ++i) {
      for (std::size_t j = i + 1; j < 3; ++j) {
        const double ai = daectl::scalar_value(leg_azimuths[i]);
        const std::string other = "distinct from leg_azimuths[" + std::to_string(i) + "] modulo 2 pi";
        require("DeltaRobotParams.leg_azimuths[" + std::to_string(j) + "]", leg_azimuths[j],
                [ai](double aj) { return std::abs(std::sin(0.5 * (aj - ai))) >= 1e-6; }, other);
      }
    }
    // J_a = I1y + m_b L1^2 and m_E = m_P + 3 m_b (both >= 0 here) vanish only with m_b = 0.
    const double ja = daectl::scalar_value(actuated_inertia());
    const double me = daectl::scalar_value(moving_platform_mass());
    require("DeltaRobotParams.upper_arm_inertia", upper_arm_inertia, [ja](double) { return ja > 0.0; },
            "positive when forearm_end_mass = 0 (M would be singular)");
    require("DeltaRobotParams.platform_mass", platform_mass, [me](double) { return me > 0.0; },
            "positive when forearm_end_mass = 0 (M would be singular)");
    require("DeltaRobotParams.singularity_tolerance", singularity_tolerance, open_unit_interval);
  }

  /// The same robot with m1, m_b, m_P and I1y multiplied by `factor` (model mismatch, §17):
  /// M, C and g scale by `factor`, the kinematics is unchanged. Throws std::invalid_argument
  /// unless factor is positive and finite.
  DeltaRobotParams with_inertia_scale(double factor) const {
    require("DeltaRobotParams::with_inertia_scale: factor", factor, positive_finite);
    DeltaRobotParams p = *this;
    p.upper_arm_mass = upper_arm_mass * factor;
    p.forearm_end_mass = forearm_end_mass * factor;
    p.platform_mass = platform_mass * factor;
    p.upper_arm_inertia = upper_arm_inertia * factor;
    return p;
  }

  /// The same parameters on scalar type T.
  template <class T>
  DeltaRobotParams<T> cast() const {
    DeltaRobotParams<T> p;
    p.upper_arm_length = daectl::scalar_cast<T>(upper_arm_length);
    p.forearm_length = daectl::scalar_cast<T>(forearm_length);
    p.base_radius = daectl::scalar_cast<T>(base_radius);
    p.platform_radius = daectl::scalar_cast<T>(platform_radius);
    p.upper_arm_mass = daectl::scalar_cast<T>(upper_arm_mass);
    p.forearm_end_mass = daectl::scalar_cast<T>(forearm_end_mass);
    p.platform_mass = daectl::scalar_cast<T>(platform_mass);
    p.upper_arm_inertia = daectl::scalar_cast<T>(upper_arm_inertia);
    p.gravity = daectl::scalar_cast<T>(gravity);
    for (std::size_t i = 0; i < 3; ++i) p.leg_azimuths[i] = daectl::scalar_cast<T>(leg_azimuths[i]);
    p.scale_constraints = scale_constraints;
    p.singularity_tolerance = singularity_tolerance;
    return p;
  }
};

}  // namespace daectl::models
