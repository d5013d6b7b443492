#pragma once
/// \file
/// Helpers shared by the Delta-robot controllers (backstepping.hpp, dsc_smc.hpp): gain
/// validation with messages naming the field, index and value; optional torque saturation;
/// the mapping from kinematic to control status; failure descriptions for the simulator.

#include <algorithm>
#include <cmath>
#include <exception>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace daectl::controllers {

namespace detail {

/// Throws std::invalid_argument("<name>[i] = v: must be positive and finite") on the first bad entry.
inline void require_positive_finite(const char* name, const Vector3d& v) {
  for (int i = 0; i < 3; ++i) {
    if (!(std::isfinite(v[i]) && v[i] > 0.0)) {
      std::ostringstream os;
      os << name << "[" << i << "] = " << v[i] << ": must be positive and finite";
      throw std::invalid_argument(os.str());
    }
  }
}

inline void require_positive_finite(const char* name, double v) {
  if (!(std::isfinite(v) && v > 0.0)) {
    std::ostringstream os;
    os << name << " = " << v << ": must be positive and finite";
    throw std::invalid_argument(os.str());
  }
}

/// A torque limit may be +inf (no saturation) but must be positive and not NaN.
inline void require_torque_limit(const char* name, double v) {
  if (!(v > 0.0)) {
    std::ostringstream os;
    os << name << " = " << v << ": must be positive (+inf disables saturation)";
    throw std::invalid_argument(os.str());
  }
}

inline void saturate(Vector3d& u, double limit) noexcept {
  if (limit < std::numeric_limits<double>::infinity()) {
    for (int i = 0; i < 3; ++i) u[i] = std::clamp(u[i], -limit, limit);
  }
}

inline ControlStatus to_reduced_status(KinematicStatus s) noexcept {
  return s == KinematicStatus::kNotFinite ? ControlStatus::kNotFinite : ControlStatus::kSingularConfiguration;
}

/// Text for a failed `compute` at (t, y): the reference's own message (time, pose, leg) for
/// an unreachable reference, the measured joint angles for a singular configuration.
template <class Reference>
std::string describe_delta_failure(const Reference& reference, const models::DeltaRobotd& model, double t,
                                   const Vector3d& theta, const Vector3d& dtheta) {
  std::ostringstream os;
  os.precision(10);
  trajectories::JointReference r;
  if (reference.evaluate(t, r) != KinematicStatus::kOk) {
    try {
      (void)reference.at(t);
    } catch (const std::exception& e) {
      return e.what();
    }
    return "reference unavailable at t = " + std::to_string(t) + " s";
  }
  const typename models::DeltaRobotd::ReducedDynamics rd = model.reduced_dynamics(theta, dtheta);
  if (rd.status != KinematicStatus::kOk) {
    os << "controller model at theta = (" << theta(0) << ", " << theta(1) << ", " << theta(2)
       << ") rad: " << to_string(rd.status);
    return os.str();
  }
  os << "non-finite control at theta = (" << theta(0) << ", " << theta(1) << ", " << theta(2) << ") rad";
  return os.str();
}

}  // namespace detail

}  // namespace daectl::controllers
