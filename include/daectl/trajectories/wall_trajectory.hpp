#pragma once
/// \file
/// Desired motion of the two-link arm on the inclined wall and the desired contact force
/// (arm-on-wall.md §7).
///
/// x_d(t) = x0 − A sin(ω t), y_d(t) = tan θ_w (x_w − x_d), so X_d stays on the wall
/// φ(X) = 0; λ_d(t) = λ0 + λ1 cos(ω_λ t). Joint references by IK on the elbow branch:
/// q̇_d = J_x⁻¹ Ẋ_d, q̈_d = J_x⁻¹ (Ẍ_d − J̇_x q̇_d); they satisfy φ(q_d) = 0 and J_φ q̇_d = 0.
///
/// | member of `ArmWallReference` | symbol | unit |
/// |---|---|---|
/// | `position`, `velocity`, `acceleration` | q_d, q̇_d, q̈_d | rad, rad/s, rad/s² |
/// | `cartesian`, `cartesian_velocity` | X_d, Ẋ_d | m, m/s |
/// | `force`, `force_rate` | λ_d, λ̇_d | model units of λ (N·m² for the wall of §4), per s |

#include <Eigen/LU>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

#include "daectl/core/scalar.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/models/planar_arm.hpp"
#include "daectl/models/planar_surface.hpp"

namespace daectl::trajectories {

struct ArmWallReference {
  Vector<double, 2> position = Vector<double, 2>::Zero();
  Vector<double, 2> velocity = Vector<double, 2>::Zero();
  Vector<double, 2> acceleration = Vector<double, 2>::Zero();
  Vector<double, 2> cartesian = Vector<double, 2>::Zero();
  Vector<double, 2> cartesian_velocity = Vector<double, 2>::Zero();
  double force = 0.0;
  double force_rate = 0.0;
};

struct WallTrajectoryParams {
  double x0 = 0.7;             ///< centre of the stroke along x [m] [reconstructed]
  double amplitude = 0.1;      ///< A [m] [reconstructed]
  double omega = 1.0;          ///< ω [rad/s]
  double force_offset = 20.0;  ///< λ0 [source: λ_d = 20 + cos 5t]
  double force_amplitude = 1.0;
  double force_omega = 5.0;

  void validate() const {
    auto bad = [](const char* field, double v, const char* why) {
      throw std::invalid_argument(std::string("WallTrajectoryParams.") + field + " = " + format_number(v) + ": " + why);
    };
    if (!std::isfinite(x0)) bad("x0", x0, "must be finite");
    if (!(std::isfinite(amplitude) && amplitude >= 0.0)) bad("amplitude", amplitude, "must be finite and non-negative");
    if (!std::isfinite(omega)) bad("omega", omega, "must be finite");
    if (!std::isfinite(force_offset)) bad("force_offset", force_offset, "must be finite");
    if (!std::isfinite(force_amplitude)) bad("force_amplitude", force_amplitude, "must be finite");
    if (!std::isfinite(force_omega)) bad("force_omega", force_omega, "must be finite");
  }
};

/// The reference of §7 for a two-link arm on an `InclinedWall`.
class WallTrajectory {
 public:
  using Arm = models::PlanarArm<2, models::InclinedWall<double>, double>;

  /// Throws std::invalid_argument for bad parameters and std::domain_error (naming the time and
  /// the point) when the path leaves the arm's workspace anywhere on a period.
  WallTrajectory(const Arm& arm, WallTrajectoryParams p = {}) : arm_(arm), p_(p) {
    p_.validate();
    const double period = p_.omega != 0.0 ? 2.0 * 3.14159265358979323846 / std::abs(p_.omega) : 1.0;
    for (int k = 0; k <= 200; ++k) (void)at(period * k / 200.0);
  }

  [[nodiscard]] KinematicStatus evaluate(double t, ArmWallReference& out) const noexcept {
    const double slope = std::tan(arm_.surface().slope_angle());
    const double s = std::sin(p_.omega * t), c = std::cos(p_.omega * t);
    const double xd = p_.x0 - p_.amplitude * s;
    const double dxd = -p_.amplitude * p_.omega * c;
    const double ddxd = p_.amplitude * p_.omega * p_.omega * s;
    out.cartesian = Vector<double, 2>(xd, slope * (arm_.surface().x_intercept() - xd));
    out.cartesian_velocity = Vector<double, 2>(dxd, -slope * dxd);
    const Vector<double, 2> ddx(ddxd, -slope * ddxd);
    const KinematicStatus st = arm_.try_inverse_kinematics(out.cartesian, out.position);
    if (st != KinematicStatus::kOk) return st;
    const Matrix<double, 2, 2> jx = arm_.end_effector_jacobian(out.position);
    const Eigen::PartialPivLU<Matrix<double, 2, 2>> lu(jx);
    if (!(std::abs(jx.determinant()) > 1e-9)) return KinematicStatus::kSerialSingular;
    out.velocity = lu.solve(out.cartesian_velocity);
    const Matrix<double, 2, 2> jxd = arm_.end_effector_jacobian_derivative(out.position, out.velocity);
    out.acceleration = lu.solve(ddx - jxd * out.velocity);
    out.force = p_.force_offset + p_.force_amplitude * std::cos(p_.force_omega * t);
    out.force_rate = -p_.force_amplitude * p_.force_omega * std::sin(p_.force_omega * t);
    return KinematicStatus::kOk;
  }

  /// Throwing form: std::domain_error naming t, X_d and the reason.
  [[nodiscard]] ArmWallReference at(double t) const {
    ArmWallReference out;
    const KinematicStatus st = evaluate(t, out);
    if (st != KinematicStatus::kOk) {
      std::ostringstream os;
      os << "wall reference unreachable at t = " << t << " s: X_d = " << format_vector(out.cartesian) << " m: " << to_string(st);
      throw std::domain_error(os.str());
    }
    return out;
  }

  [[nodiscard]] const WallTrajectoryParams& params() const noexcept { return p_; }

 private:
  Arm arm_;
  WallTrajectoryParams p_;
};

}  // namespace daectl::trajectories
