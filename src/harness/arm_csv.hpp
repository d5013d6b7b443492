#pragma once
// The per-sample CSV of the arm on the wall, shared by arm_force_position and the `daectl`
// harness so that both write exactly the same columns (docs/examples.md, "Arm CSV columns").
// Needs daectl::daectl only (no SUNDIALS, no TOML, no CLI).

#include "daectl/core/types.hpp"
#include "daectl/io/sample_schema.hpp"

namespace daectl::harness {

/// One CSV row: what the observer reads of a loop sample, computed once (the two controller
/// set-ups, with and without the force sensor, have different sample types).
struct ArmRow {
  double t = 0.0;
  Vector<double, 2> q, v;           // joint angles [rad] and rates [rad/s]
  Vector<double, 2> x, x_d;         // end effector and its reference [m]
  double lambda = 0.0, lambda_d = 0.0;  // contact multiplier and its reference [N·m²]
  Vector<double, 2> u;              // joint torques held from t on [N·m]
  double residual = 0.0;            // φ(q) [m]
  double contact_force = 0.0;       // λ / (J_φ J_φᵀ): the normal force on the wall [N]
};

/// The arm CSV (docs/examples.md, "Arm CSV columns"), each column declared once with what it reads.
inline io::SampleSchema<ArmRow> arm_csv_schema() {
  io::SampleSchema<ArmRow> c;
  c.add("t", [](const ArmRow& r) { return r.t; });
  c.add_indexed("q", 2, "", [](const ArmRow& r, int i) { return r.q(i); });
  c.add_indexed("dq", 2, "", [](const ArmRow& r, int i) { return r.v(i); });
  c.add("x", [](const ArmRow& r) { return r.x(0); });
  c.add("y", [](const ArmRow& r) { return r.x(1); });
  c.add("x_d", [](const ArmRow& r) { return r.x_d(0); });
  c.add("y_d", [](const ArmRow& r) { return r.x_d(1); });
  c.add("lambda", [](const ArmRow& r) { return r.lambda; });
  c.add("lambda_d", [](const ArmRow& r) { return r.lambda_d; });
  c.add_indexed("u", 2, "", [](const ArmRow& r, int i) { return r.u(i); });
  c.add("phi", [](const ArmRow& r) { return r.residual; });
  c.add("contact_force_n", [](const ArmRow& r) { return r.contact_force; });
  return c;
}

}  // namespace daectl::harness
