#pragma once
// One evaluation of a gain set (docs/tuning.md, "Objective"): every plant of a plant set (the
// variants of a sweep spec) run with the gains through the sweep engine's thread pool, and the
// outcomes aggregated into the optimiser's Trial. Plant v's cost is J_v = sum_m w_m metric_m(v);
// the objective is max_v J_v ("worst") or the mean of J_v ("mean"); constraint i holds when
// max_v metric_i(v) <= limit_i. A failed run (or a NaN objective metric) fails the gain set.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "sweep/engine.hpp"
#include "tune/optimiser.hpp"
#include "tune/spec.hpp"

namespace daectl::tune {

/// A metric of the spec that the runs do not report (bad input: exit 2).
class UnknownMetric : public std::runtime_error {
 public:
  UnknownMetric(const std::string& metric, const std::string& where, std::vector<std::string> reported);
  [[nodiscard]] const std::vector<std::string>& reported() const noexcept { return reported_; }

 private:
  std::vector<std::string> reported_;
};

/// Runs plants 0..plants.variants-1 of `plants` with the gains `values` (in the order of
/// spec.gains; none: the base scenario's own gains) on `threads` threads, each in
/// `tmp`/plant_<k> (removed afterwards); the outcomes in index order. Interrupted runs come back
/// as such (kInterrupted) once `stop` is set.
std::vector<sweep::VariantOutcome> run_plants(const TuneSpec& spec, const sweep::SweepSpec& plants, const std::vector<double>& values,
                                              unsigned threads, const std::filesystem::path& tmp, sweep::StopFlag& stop,
                                              const sweep::Tick& tick = {});

/// J_v of one plant's metrics (NaN when a term is NaN); throws UnknownMetric.
double plant_cost(const TuneSpec& spec, const analysis::MetricSet& metrics);

struct RobustValue {
  Trial trial;
  std::vector<double> term_values;        ///< per objective term: max_v (worst) or mean_v of the metric
  std::vector<double> constraint_values;  ///< per constraint: max_v of the metric
  std::uint64_t failed = 0;               ///< plants whose run failed
};

/// The aggregate of the outcomes of one gain set; throws UnknownMetric.
RobustValue aggregate(const TuneSpec& spec, const std::vector<sweep::VariantOutcome>& outcomes);

}  // namespace daectl::tune
