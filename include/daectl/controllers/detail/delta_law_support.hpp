#pragma once
/// \file
/// Private to daectl (not API): pieces shared by the Delta-robot laws (backstepping.hpp,
/// dsc_smc.hpp): optional torque saturation, the mapping from kinematic to control status, the
/// check of a reference sample and the failure description for the simulator.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>

#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace daectl::controllers::detail {

/// |u_i| ≤ limit, componentwise; +inf leaves u as it is.
inline void saturate(Vector3d& u, double limit) noexcept {
  if (limit < std::numeric_limits<double>::infinity()) {
    for (int i = 0; i < 3; ++i) u[i] = std::clamp(u[i], -limit, limit);
  }
}

/// A torque limit may be +inf (no saturation) but must be positive and not NaN.
inline bool is_torque_limit(double v) noexcept { return v > 0.0; }

/// The computed-torque step both Delta laws end with (docs/theory/delta-robot.md §12, §13):
/// u_unsaturated = M(θ) v + C(θ, θ̇) θ̇ + G(θ) from the reduced dynamics `rd` at (θ, θ̇), then
/// u = u_unsaturated with |u_i| ≤ torque_limit. kNotFinite (and zero u_unsaturated, u untouched)
/// if the torque is not finite.
inline ControlStatus computed_torque(const models::DeltaReducedDynamics<double>& rd, const Vector3d& v,
                                     const Vector3d& dtheta, double torque_limit, Vector3d& u_unsaturated,
                                     Vector3d& u) noexcept {
  u_unsaturated.noalias() = rd.mass_matrix * v;
  u_unsaturated.noalias() += rd.coriolis_matrix * dtheta;
  u_unsaturated += rd.gravity;
  if (!u_unsaturated.allFinite()) {
    u_unsaturated.setZero();
    return ControlStatus::kNotFinite;
  }
  u = u_unsaturated;
  saturate(u, torque_limit);
  return ControlStatus::kOk;
}

inline ControlStatus to_reduced_status(KinematicStatus s) noexcept {
  return s == KinematicStatus::kNotFinite ? ControlStatus::kNotFinite : ControlStatus::kSingularConfiguration;
}

/// θ_d, θ̇_d, θ̈_d all finite.
inline bool is_finite_reference(const trajectories::JointReference& r) noexcept {
  return r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite();
}

/// Text for a failed `compute` at (t, θ, θ̇) with the reference sample r: a non-finite input or
/// reference, or the reduced model's status at the measured joint angles.
inline std::string describe_delta_failure(const models::DeltaRobotd& model, double t, const Vector3d& theta,
                                          const Vector3d& dtheta, const trajectories::JointReference& r) {
  std::ostringstream os;
  os.precision(10);
  if (!std::isfinite(t) || !theta.allFinite() || !dtheta.allFinite()) {
    os << "non-finite measurement theta = (" << theta.transpose() << ") rad, dtheta = (" << dtheta.transpose()
       << ") rad/s";
    return os.str();
  }
  if (!is_finite_reference(r)) {
    os << "non-finite reference theta_d = (" << r.position.transpose() << ") rad";
    return os.str();
  }
  const models::DeltaReducedDynamics<double> rd = models::reduced_dynamics(model, theta, dtheta);
  if (rd.status != KinematicStatus::kOk) {
    os << "controller model at theta = (" << theta(0) << ", " << theta(1) << ", " << theta(2)
       << ") rad: " << to_string(rd.status);
    return os.str();
  }
  os << "non-finite control at theta = (" << theta(0) << ", " << theta(1) << ", " << theta(2) << ") rad";
  return os.str();
}

}  // namespace daectl::controllers::detail
