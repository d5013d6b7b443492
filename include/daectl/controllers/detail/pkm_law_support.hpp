#pragma once
/// \file
/// Private to daectl (not API): pieces shared by the slider-PKM sliding-mode laws
/// (decoupled_ntsmc.hpp, pkm_smc.hpp; docs/theory/slider-pkm.md §5–§8): the signum, saturation
/// and power functions, the per-axis decoupled model (M_ii, C_ii), the compensator's
/// acceleration input, the minimum-norm distribution of τ over the four slider forces, the
/// errors of a reference sample, the requirement "non-positive and finite" and the failure
/// description for the simulator.

#include <cmath>
#include <sstream>
#include <string>

#include "daectl/controllers/pkm_law_terms.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"
#include "daectl/core/validation.hpp"
#include "daectl/models/slider_pm3.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace daectl::controllers::detail {

/// sgn(x) with sgn(0) = 0.
inline double sgn(double x) noexcept { return static_cast<double>((x > 0.0) - (x < 0.0)); }

/// sig^γ(x) = |x|^γ sgn(x) (§6).
inline double sig(double x, double gamma) noexcept { return std::pow(std::abs(x), gamma) * sgn(x); }

/// sat(x) = x for |x| ≤ 1, sgn(x) otherwise (§6).
inline double sat(double x) noexcept { return x > 1.0 ? 1.0 : (x < -1.0 ? -1.0 : x); }

inline bool is_non_positive_finite(double x) noexcept { return std::isfinite(x) && x <= 0.0; }
/// The sign of a leak rate k_f ≤ 0 (core/validation.hpp has the other named requirements).
inline constexpr Requirement non_positive_finite{&is_non_positive_finite, "non-positive and finite"};

/// The per-axis decoupled model M′ = diag(M_ii), C′ = diag(C_ii) (§5) at (q, q̇).
struct DecoupledModel {
  Vector3d mass = Vector3d::Zero();      ///< M_ii [kg, kg, kg·m²]
  Vector3d coriolis = Vector3d::Zero();  ///< C_ii [kg/s, kg/s, kg·m²/s]
};

inline DecoupledModel decoupled_model(const models::SliderPm3<double>& model, const Vector3d& q,
                                      const Vector3d& v) noexcept {
  return {model.mass_matrix(q).diagonal(), model.coriolis_matrix(q, v).diagonal()};
}

/// The compensator's acceleration input (see `CompensatorAcceleration`): q̈_d, or the back
/// difference of the measured velocity over the previous sample (0 before the first one).
inline Vector3d compensator_acceleration(CompensatorAcceleration which, const Vector3d& desired, double t,
                                         const Vector3d& v, double t_prev, const Vector3d& v_prev) noexcept {
  if (which == CompensatorAcceleration::kDesired) return desired;
  const double dt = t - t_prev;
  return dt > 0.0 ? Vector3d((v - v_prev) / dt) : Vector3d::Zero();
}

/// F = J(JᵀJ)⁻¹τ on the controller's model (§3); kSingularConfiguration or kNotFinite on failure
/// (F is then zero).
inline ControlStatus distribute(const models::SliderPm3<double>& model, const Vector3d& q, const Vector3d& tau,
                                Vector<double, 4>& forces) noexcept {
  if (!tau.allFinite()) {
    forces.setZero();
    return ControlStatus::kNotFinite;
  }
  const KinematicStatus st = model.try_force_distribution(q, tau, forces);
  if (st == KinematicStatus::kOk && forces.allFinite()) return ControlStatus::kOk;
  forces.setZero();
  return st == KinematicStatus::kNotFinite ? ControlStatus::kNotFinite : ControlStatus::kSingularConfiguration;
}

/// q_d, q̇_d, q̈_d all finite.
inline bool is_finite_reference(const trajectories::TaskSample& r) noexcept {
  return r.position.allFinite() && r.velocity.allFinite() && r.acceleration.allFinite();
}

/// Checks the inputs, copies the reference sample r into `out` and forms e = q_d − q,
/// ė = q̇_d − q̇ (§5). False, with out.status set, on a non-finite input (`state_finite` = the
/// controller state is finite) or reference.
inline bool reference_and_errors(const trajectories::TaskSample& r, double t, const PkmMeasurement& y,
                                 bool state_finite, PkmLawTerms& out) noexcept {
  if (!std::isfinite(t) || !y.q.allFinite() || !y.v.allFinite() || !state_finite) {
    out.status = ControlStatus::kNotFinite;
    return false;
  }
  out.desired_position = r.position;
  out.desired_velocity = r.velocity;
  out.desired_acceleration = r.acceleration;
  if (!is_finite_reference(r)) {
    out.status = ControlStatus::kReferenceUnavailable;
    return false;
  }
  out.error = out.desired_position - y.q;
  out.error_rate = out.desired_velocity - y.v;
  return true;
}

/// From out.acceleration_command: τ_i = M_ii · command_i + C_ii q̇_i, plus τ̂_c = compensate(a)
/// with the chosen acceleration input a, then F = J(JᵀJ)⁻¹τ (§6.3, §6.5, §8).
template <class Compensate>
void generalized_and_slider_forces(const models::SliderPm3<double>& model, Compensate&& compensate,
                                   CompensatorAcceleration which, double t, const PkmMeasurement& y, double t_prev,
                                   const Vector3d& v_prev, PkmLawTerms& out) noexcept {
  const DecoupledModel dm = decoupled_model(model, y.q, y.v);
  out.tau_sliding = dm.mass.cwiseProduct(out.acceleration_command) + dm.coriolis.cwiseProduct(y.v);
  const Vector3d a = compensator_acceleration(which, out.desired_acceleration, t, y.v, t_prev, v_prev);
  out.tau_compensation = compensate(a);
  out.tau = out.tau_sliding + out.tau_compensation;
  out.status = distribute(model, y.q, out.tau, out.forces);
}

/// Why a PKM controller failed at (t, q, q̇) with the reference sample r: non-finite input or
/// reference, the kinematic status of the controller's model at q (unreachable pose, serial
/// or parallel singularity), or, where the model is regular, an overflow of the law's terms.
inline std::string describe_pkm_failure(const models::SliderPm3<double>& model, double t, const PkmMeasurement& y,
                                        const trajectories::TaskSample& r) {
  std::ostringstream os;
  os.precision(10);
  if (!std::isfinite(t) || !y.q.allFinite() || !y.v.allFinite()) {
    os << "non-finite measurement q = (" << y.q.transpose() << "), dq = (" << y.v.transpose() << ")";
    return os.str();
  }
  if (!is_finite_reference(r)) {
    os << "the reference is not finite at t = " << t << " s: q_d = (" << r.position.transpose() << ")";
    return os.str();
  }
  const KinematicStatus st = model.check_singularity(y.q);
  if (st == KinematicStatus::kOk) {
    // Finite inputs and a regular model: the law's own arithmetic overflowed.
    os << "the law's terms overflow at q = (" << y.q.transpose()
       << ") where the controller's model is regular: a gain or bound too large for double arithmetic";
    return os.str();
  }
  os << "controller model at q = (" << y.q.transpose() << "): " << to_string(st);
  if (st != KinematicStatus::kOk && st != KinematicStatus::kUnreachable) {
    os << " (serial measures w_i/L_i = " << model.serial_singularity_measures(y.q).transpose()
       << ", parallel measure = " << model.parallel_singularity_measure(y.q) << ")";
  }
  return os.str();
}

}  // namespace daectl::controllers::detail
