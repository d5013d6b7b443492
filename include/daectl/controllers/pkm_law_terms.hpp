#pragma once
/// \file
/// What the slider-PKM sliding-mode controllers (decoupled_ntsmc.hpp, pkm_smc.hpp;
/// docs/theory/slider-pkm.md §5–§8) read, return and expose: the measurement and output types,
/// the terms every law computes, and the choice of the compensator's acceleration input. The
/// reference the laws follow is a `trajectories::TaskSample` (q_d, q̇_d, q̈_d) handed to them at
/// each sample (core/reference.hpp), e.g. from `trajectories::PkmCircle` or `PkmSquare`.

#include "daectl/core/controller.hpp"
#include "daectl/core/status.hpp"
#include "daectl/core/types.hpp"

namespace daectl::controllers {

/// The acceleration fed to the compensator τ̂_c(q, q̇, q̈) (§7 "Acceleration inputs").
enum class CompensatorAcceleration {
  /// q̈_d(t) [choice, default]: no algebraic loop.
  kDesired,
  /// The measured acceleration of the previous sample, (q̇_k − q̇_{k−1})/(t_k − t_{k−1}) (the paper's
  /// delay block). With an exact compensator the loop q̈_k = M⁻¹M′v + M⁻¹M_off q̈_{k−1} is stable
  /// only if ρ(M⁻¹M_off) < 1; at the default parameters it is not (M22 M33 < 4 M23², §7).
  kDelayedMeasured,
};

/// Measurement and output types of the PKM controllers (q = [y, z, β], m = 0, u = F).
using PkmMeasurement = PlantMeasurement<3, 0>;
using PkmOutput = ControlOutput<4>;

/// The terms every PKM sliding-mode law computes (tests, logging).
struct PkmLawTerms {
  ControlStatus status = ControlStatus::kOk;
  Vector3d desired_position = Vector3d::Zero();      ///< q_d
  Vector3d desired_velocity = Vector3d::Zero();      ///< q̇_d
  Vector3d desired_acceleration = Vector3d::Zero();  ///< q̈_d
  Vector3d error = Vector3d::Zero();                 ///< e = q_d − q
  Vector3d error_rate = Vector3d::Zero();            ///< ė = q̇_d − q̇
  Vector3d sliding = Vector3d::Zero();               ///< s
  Vector3d acceleration_command = Vector3d::Zero();  ///< the bracket of τ_i / M_ii
  Vector3d tau_sliding = Vector3d::Zero();           ///< M′ · command + C′ q̇ [N, N, N·m]
  Vector3d tau_compensation = Vector3d::Zero();      ///< τ̂_c
  Vector3d tau = Vector3d::Zero();                   ///< τ = τ_sliding + τ̂_c
  Vector<double, 4> forces = Vector<double, 4>::Zero();  ///< F = J(JᵀJ)⁻¹τ [N]
};

}  // namespace daectl::controllers
