#pragma once
// The slider PKM's run-time path choice and its per-sample CSV schema (moved unchanged out of
// examples/pkm_compare.cpp), so that pkm_compare and `daectl run` of a slider_pkm scenario write
// exactly the same columns (docs/examples.md, "PKM CSV columns"). Needs daectl::daectl only.

#include <optional>
#include <string>

#include "daectl/core/types.hpp"
#include "daectl/io/sample_schema.hpp"
#include "daectl/trajectories/pkm_paths.hpp"

namespace daectl::harness {

/// The reference input of the PKM controllers: one of the two paths, a closed-form generator of
/// `TaskSample`s (core/reference.hpp) given to the loop, which hands each sample to the law.
struct PkmPath {
  std::optional<trajectories::PkmCircle> circle;
  std::optional<trajectories::PkmSquare> square;
  [[nodiscard]] trajectories::TaskSample evaluate(double t) const noexcept {
    return circle ? circle->evaluate(t) : square->evaluate(t);
  }
};

/// What one CSV row shows besides the loop sample: computed once per written sample.
template <class Sample>
struct PkmRow {
  const Sample& sample;
  Vector3d generalized_force;  // τ = B(q) F, what the held slider forces apply now
  Vector3d sliding;            // the law's sliding variables s1..s3
};

/// The PKM CSV (docs/examples.md, "PKM CSV columns"), each column declared once with what it
/// reads: the pose q = [y, z, β], q̇, the reference the controller followed, the held slider
/// forces F1..F4, τ = B(q) F and the sliding variables.
template <class Sample>
io::SampleSchema<PkmRow<Sample>> pkm_csv_schema() {
  using Row = PkmRow<Sample>;
  io::SampleSchema<Row> c;
  const char* axes[] = {"y", "z", "beta"};
  auto per_axis = [&](const char* prefix, const char* suffix, auto read) {
    for (int i = 0; i < 3; ++i) {
      c.add(std::string(prefix) + axes[i] + suffix, [read, i](const Row& r) { return read(r, i); });
    }
  };
  c.add("t", [](const Row& r) { return r.sample.t; });
  per_axis("", "", [](const Row& r, int i) { return r.sample.q[i]; });
  per_axis("d", "", [](const Row& r, int i) { return r.sample.v[i]; });
  per_axis("", "_d", [](const Row& r, int i) { return r.sample.reference.position[i]; });
  c.add_indexed("F", 4, "", [](const Row& r, int i) { return r.sample.u[i]; });
  c.add_indexed("tau", 3, "", [](const Row& r, int i) { return r.generalized_force[i]; });
  c.add_indexed("s", 3, "", [](const Row& r, int i) { return r.sliding[i]; });
  return c;
}

}  // namespace daectl::harness
