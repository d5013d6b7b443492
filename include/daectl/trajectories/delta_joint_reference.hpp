#pragma once
/// \file
/// Joint-space reference of the Delta robot computed from a Cartesian path
/// (docs/theory/delta-robot.md (28)–(30), §11).
///
/// For a Cartesian sample \f$(P_d, \dot P_d, \ddot P_d)\f$ at time t:
/// \f[
///   \theta_d = \mathrm{IK}(P_d),\qquad
///   \dot\theta_d = -\Phi_a^{-1}\Phi_p \dot P_d,\qquad
///   \ddot\theta_d = -\Phi_a^{-1}\left(\Phi_p \ddot P_d + \dot\Phi_a\dot\theta_d + \dot\Phi_p \dot P_d\right),
/// \f]
/// evaluated through `models::try_inverse_dynamics` (delta_dynamics.hpp; only the geometry of the
/// model matters for θ_d, θ̇_d, θ̈_d; the masses only enter the unused torque).
///
/// | member of `JointReference` | symbol | unit |
/// |---|---|---|
/// | `position` | θ_d = x_ref | rad |
/// | `velocity` | θ̇_d = ẋ_ref | rad/s |
/// | `acceleration` | θ̈_d = ẍ_ref | rad/s² |
/// | `cartesian` | (P_d, Ṗ_d, P̈_d) it came from | m, m/s, m/s² |
///
/// `evaluate` is `noexcept` and allocation-free and reports failures as a `KinematicStatus`
/// (unreachable pose, serial or parallel singularity, non-finite value): it is a
/// `ReferenceGenerator<JointReference>` (core/reference.hpp) for the Delta controllers.
/// `describe_failure(t)` says why it fails at t (time, pose, leg, reason); `at` is the throwing
/// convenience for set-up code and tests.

#include <array>
#include <cmath>
#include <concepts>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>

#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/delta_dynamics.hpp"
#include "daectl/models/delta_kinematics.hpp"
#include "daectl/models/delta_robot.hpp"
#include "daectl/trajectories/cartesian_path.hpp"

namespace daectl::trajectories {

/// Joint reference θ_d, θ̇_d, θ̈_d at one instant and the Cartesian sample it came from.
struct JointReference {
  Vector3d position = Vector3d::Zero();      ///< θ_d [rad]
  Vector3d velocity = Vector3d::Zero();      ///< θ̇_d [rad/s]
  Vector3d acceleration = Vector3d::Zero();  ///< θ̈_d [rad/s²]
  CartesianSample cartesian;                 ///< P_d, Ṗ_d, P̈_d [m, m/s, m/s²]
};

/// Joint-space reference of a Delta robot following the Cartesian path `Path`.
template <CartesianPath Path>
class DeltaJointReference {
 public:
  DeltaJointReference(const models::DeltaRobotd& model, Path path) : model_(model), path_(std::move(path)) {}

  /// θ_d, θ̇_d, θ̈_d at t (§9 steps 1–3). On failure `out.cartesian` still holds the sample and
  /// the joint members are left as they were.
  [[nodiscard]] KinematicStatus evaluate(double t, JointReference& out) const noexcept {
    if (!std::isfinite(t)) return KinematicStatus::kNotFinite;
    out.cartesian = path_.evaluate(t);
    models::DeltaInverseDynamics<double> id;
    const KinematicStatus status = models::try_inverse_dynamics(model_, out.cartesian.position, out.cartesian.velocity,
                                                                out.cartesian.acceleration, id);
    if (status != KinematicStatus::kOk) return status;
    out.position = id.theta;
    out.velocity = id.dtheta;
    out.acceleration = id.ddtheta;
    return KinematicStatus::kOk;
  }

  /// Throwing form of `evaluate`: std::domain_error, e.g.
  /// "reference unreachable at t = 0.35 s: P = (0.9, 0, -0.7) m, leg 2: unreachable".
  [[nodiscard]] JointReference at(double t) const {
    JointReference out;
    const KinematicStatus status = evaluate(t, out);
    if (status != KinematicStatus::kOk) {
      std::ostringstream os;
      os << (status == KinematicStatus::kUnreachable ? "reference unreachable" : "reference unavailable")
         << " at t = " << t << " s: " << describe_failure(t);
      throw std::domain_error(os.str());
    }
    return out;
  }

  /// Why `evaluate` fails at t, e.g. "P = (0.9, 0, -0.7) m, leg 2: unreachable" (the model's
  /// own per-leg diagnosis where it has one, else the closed-form reachability test of §7.1 and
  /// the status); "ok" where it does not fail.
  [[nodiscard]] std::string describe_failure(double t) const {
    JointReference out;
    const KinematicStatus status = evaluate(t, out);
    if (status == KinematicStatus::kOk) return std::string(to_string(status));
    std::ostringstream os;
    const Vector3d& p = out.cartesian.position;
    os << "P = (" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
    if (status == KinematicStatus::kNotFinite && p.allFinite()) {
      // A finite pose: the path's own derivatives overflowed (e.g. a huge angular frequency).
      const Vector3d& v = out.cartesian.velocity;
      const Vector3d& a = out.cartesian.acceleration;
      os << ": the path's " << (!v.allFinite() ? "velocity" : !a.allFinite() ? "acceleration" : "joint-space values")
         << " is not finite there (dP/dt = (" << v.x() << ", " << v.y() << ", " << v.z() << ") m/s, d2P/dt2 = (" << a.x()
         << ", " << a.y() << ", " << a.z() << ") m/s^2)";
      return os.str();
    }
    std::string detail_text;
    try {
      (void)models::inverse_kinematics(model_, p);
    } catch (const std::domain_error& e) {
      const std::string what = e.what();
      const std::size_t pos = what.find("leg ");
      if (pos != std::string::npos) detail_text = ", " + what.substr(pos);
    }
    if (detail_text.empty()) {
      const int leg = failing_leg(p);
      if (leg > 0) os << ", leg " << leg;
      os << ": " << to_string(status);
    } else {
      os << detail_text;
    }
    return os.str();
  }

  [[nodiscard]] const models::DeltaRobotd& model() const noexcept { return model_; }
  [[nodiscard]] const Path& path() const noexcept { return path_; }

 private:
  /// The first leg (1-based) whose closed-form IK (§7.1) has no root or a double root at P,
  /// or 0 if every leg is fine (the failure is then elsewhere, e.g. a parallel singularity).
  [[nodiscard]] int failing_leg(const Vector3d& p) const noexcept {
    const auto& prm = model_.params();
    const double L1 = prm.upper_arm_length;
    const double L2 = prm.forearm_length;
    const double rho = prm.base_radius - prm.platform_radius;
    for (int i = 0; i < 3; ++i) {
      const double alpha = prm.leg_azimuths[i];
      const double w = p.x() * std::cos(alpha) + p.y() * std::sin(alpha);
      const double A = 2.0 * L1 * (rho - w);
      const double B = 2.0 * L1 * p.z();
      const double C = rho * rho - 2.0 * rho * w + p.squaredNorm() + L1 * L1 - L2 * L2;
      const double disc = A * A + B * B - C * C;
      if (!(disc > 1e-12 * (A * A + B * B))) return i + 1;
    }
    return 0;
  }

  models::DeltaRobotd model_;
  Path path_;
};

}  // namespace daectl::trajectories
