#pragma once
/// \file
/// Status codes returned by the noexcept (hot-path) functions of models and controllers.
///
/// Functions that may throw (constructors, set-up, the throwing kinematics wrappers) report
/// the same conditions as exceptions whose message names the value and the reason.

#include <string_view>

namespace daectl {

/// Outcome of a kinematic or dynamic evaluation that can fail at some configurations.
enum class KinematicStatus {
  kOk = 0,
  kUnreachable,       ///< no assembly exists for the requested pose or joint angles
  kSerialSingular,    ///< inverse-kinematic (serial) singularity, e.g. det(Phi_a) ~ 0
  kParallelSingular,  ///< forward-kinematic (parallel) singularity, e.g. det(Phi_p) ~ 0
  kNotFinite,         ///< an input or a result is NaN or infinite
};

/// Outcome of one controller evaluation.
enum class ControlStatus {
  kOk = 0,
  kReferenceUnavailable,  ///< the reference generator failed (unreachable pose)
  kSingularConfiguration, ///< the controller's model is singular at the measured state
  kNotFinite,             ///< the control came out NaN or infinite
};

constexpr std::string_view to_string(KinematicStatus s) noexcept {
  switch (s) {
    case KinematicStatus::kOk: return "ok";
    case KinematicStatus::kUnreachable: return "unreachable";
    case KinematicStatus::kSerialSingular: return "serial (inverse-kinematic) singularity";
    case KinematicStatus::kParallelSingular: return "parallel (forward-kinematic) singularity";
    case KinematicStatus::kNotFinite: return "non-finite value";
  }
  return "unknown";
}

constexpr std::string_view to_string(ControlStatus s) noexcept {
  switch (s) {
    case ControlStatus::kOk: return "ok";
    case ControlStatus::kReferenceUnavailable: return "reference unavailable (unreachable pose)";
    case ControlStatus::kSingularConfiguration: return "singular configuration";
    case ControlStatus::kNotFinite: return "non-finite control";
  }
  return "unknown";
}

}  // namespace daectl
