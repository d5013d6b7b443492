#pragma once
// The Delta robot's run-time path choice and its per-sample CSV schema, shared by the Delta
// example programs (examples/common/delta_scenario.hpp) and the `daectl` harness, so that both
// write exactly the same columns (docs/examples.md, "Delta CSV columns"). Needs daectl::daectl
// only (no SUNDIALS, no TOML, no CLI).

#include <string>

#include "daectl/io/sample_schema.hpp"
#include "daectl/trajectories/cartesian_path.hpp"
#include "daectl/trajectories/delta_joint_reference.hpp"

namespace daectl::harness {

/// Figure-eight or circle, chosen at run time (docs/theory/delta-robot.md §15).
class DeltaPath {
 public:
  enum class Kind { kFigureEight, kCircle };
  explicit DeltaPath(trajectories::FigureEight figure_eight) : kind_(Kind::kFigureEight), figure_eight_(figure_eight) {}
  explicit DeltaPath(trajectories::Circle circle) : kind_(Kind::kCircle), circle_(circle) {}
  [[nodiscard]] trajectories::CartesianSample evaluate(double t) const noexcept {
    return kind_ == Kind::kFigureEight ? figure_eight_.evaluate(t) : circle_.evaluate(t);
  }
  [[nodiscard]] Kind kind() const noexcept { return kind_; }

 private:
  Kind kind_;
  trajectories::FigureEight figure_eight_{};
  trajectories::Circle circle_{};
};

using DeltaReference = trajectories::DeltaJointReference<DeltaPath>;

/// The Delta CSV (docs/examples.md, "Delta CSV columns"), each column declared once with what
/// it reads of a loop sample: the state s = [θ; P], ṡ = [θ̇; Ṗ], the reference the controller
/// followed, u held from t on, λ, the residual; with a torque limit a last column `u_limit`
/// [N·m] carries it, so that scripts/plot.py draws it.
template <class Sample>
io::SampleSchema<Sample> delta_csv_schema(double torque_limit) {
  io::SampleSchema<Sample> c;
  auto xyz = [&c](const char* prefix, const char* suffix, auto read) {
    const char* axes[] = {"x", "y", "z"};
    for (int i = 0; i < 3; ++i) {
      c.add(std::string(prefix) + axes[i] + suffix, [read, i](const Sample& s) { return read(s, i); });
    }
  };
  c.add("t", [](const Sample& s) { return s.t; });
  c.add_indexed("theta", 3, "", [](const Sample& s, int i) { return s.q(i); });
  c.add_indexed("dtheta", 3, "", [](const Sample& s, int i) { return s.v(i); });
  xyz("", "", [](const Sample& s, int i) { return s.q(3 + i); });
  xyz("d", "", [](const Sample& s, int i) { return s.v(3 + i); });
  c.add_indexed("theta_d", 3, "", [](const Sample& s, int i) { return s.reference.position(i); });
  xyz("", "_d", [](const Sample& s, int i) { return s.reference.cartesian.position(i); });
  c.add_indexed("u", 3, "", [](const Sample& s, int i) { return s.u(i); });
  c.add_indexed("lambda", 3, "", [](const Sample& s, int i) { return s.lambda(i); });
  c.add("constraint_residual", [](const Sample& s) { return s.constraint_residual; });
  if (torque_limit > 0.0) c.add("u_limit", [torque_limit](const Sample&) { return torque_limit; });
  return c;
}

}  // namespace daectl::harness
