// src/tune/robust_objective.hpp
#include "tune/robust_objective.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "sweep/variant_run.hpp"

namespace daectl::tune {
namespace {

std::string join(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += (out.empty() ? "" : ", ") + s;
  return out;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.6g", v);
  return buf;
}

double metric_of(const analysis::MetricSet& m, const std::string& name, const std::string& where) {
  const std::optional<double> v = m.find(name);
  if (!v) throw UnknownMetric(name, where, m.names());
  return *v;
}

}  // namespace

UnknownMetric::UnknownMetric(const std::string& metric, const std::string& where, std::vector<std::string> reported)
    : std::runtime_error(where + ": no metric named '" + metric + "' (the runs report: " + join(reported) + ")"),
      reported_(std::move(reported)) {}

std::vector<sweep::VariantOutcome> run_plants(const TuneSpec& spec, const sweep::SweepSpec& plants, const std::vector<double>& values,
                                              unsigned threads, const std::filesystem::path& tmp, sweep::StopFlag& stop,
                                              const sweep::Tick& tick) {
  // The gains go into the base overrides: a gain is never a varied key (load_spec checks), so
  // the order against the plant's own overrides does not matter.
  sweep::SweepSpec with_gains = plants;
  if (!values.empty()) {
    for (std::string& o : spec.gain_overrides(values)) with_gains.base_sets.push_back(std::move(o));
  }
  std::vector<std::uint64_t> indices(plants.variants);
  for (std::uint64_t k = 0; k < plants.variants; ++k) indices[k] = k;
  std::vector<sweep::VariantOutcome> out(plants.variants);
  sweep::run_variants(
      indices, threads,
      [&](std::uint64_t k, const sweep::StopFlag& s) {
        const std::filesystem::path dir = tmp / std::string("plant_").append(std::to_string(k));
        sweep::VariantOutcome r = sweep::evaluate_variant(with_gains, k, dir, s, false);
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
        if (r.status == sweep::VariantStatus::kInterrupted) stop.store(true);
        return r;
      },
      [&](sweep::VariantOutcome&& r) { out.at(r.index) = std::move(r); }, stop, tick);
  return out;
}

double plant_cost(const TuneSpec& spec, const analysis::MetricSet& metrics) {
  double j = 0.0;
  for (const ObjectiveTerm& t : spec.objective) j += t.weight * metric_of(metrics, t.metric, t.where);
  return j;
}

RobustValue aggregate(const TuneSpec& spec, const std::vector<sweep::VariantOutcome>& outcomes) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  RobustValue r;
  r.term_values.assign(spec.objective.size(), nan);
  r.constraint_values.assign(spec.constraints.size(), nan);
  r.trial.constraints.assign(spec.constraints.size(), 0.0);
  std::string first_failure;
  for (const sweep::VariantOutcome& o : outcomes) {
    if (o.status != sweep::VariantStatus::kOk) {
      ++r.failed;
      if (first_failure.empty()) first_failure = "plant " + std::to_string(o.index) + ": " + o.message;
    }
  }
  const auto n = static_cast<double>(outcomes.size());
  if (r.failed > 0) {
    r.trial.failed = true;
    r.trial.failed_fraction = static_cast<double>(r.failed) / n;
    r.trial.objective = nan;
    r.trial.constraints.assign(spec.constraints.size(), nan);
    r.trial.reason = std::to_string(r.failed) + " of " + std::to_string(outcomes.size()) + " runs failed; " + first_failure;
    return r;
  }
  // Metrics first checked by name on every plant (a misspelt name is bad input, not a failure).
  double worst = -std::numeric_limits<double>::infinity(), sum = 0.0;
  std::vector<double> term_max(spec.objective.size(), -std::numeric_limits<double>::infinity()), term_sum(spec.objective.size(), 0.0);
  for (const sweep::VariantOutcome& o : outcomes) {
    const double j = plant_cost(spec, o.metrics);
    for (std::size_t i = 0; i < spec.objective.size(); ++i) {
      const double m = metric_of(o.metrics, spec.objective[i].metric, spec.objective[i].where);
      term_max[i] = std::max(term_max[i], m);
      term_sum[i] += m;
      if (std::isnan(m) && !r.trial.failed) {
        r.trial.failed = true;
        r.trial.reason = "plant " + std::to_string(o.index) + ": the objective metric " + spec.objective[i].metric +
                         " is NaN (e.g. never settled)";
      }
    }
    worst = std::max(worst, j);
    sum += j;
    for (std::size_t i = 0; i < spec.constraints.size(); ++i) {
      const double m = metric_of(o.metrics, spec.constraints[i].metric, spec.constraints[i].where);
      double& c = r.constraint_values[i];
      if (std::isnan(m)) c = std::numeric_limits<double>::infinity();  // a NaN constraint metric: violated
      else if (std::isnan(c) || m > c) c = m;
    }
  }
  for (std::size_t i = 0; i < spec.objective.size(); ++i) r.term_values[i] = spec.aggregate == Aggregate::kWorst ? term_max[i] : term_sum[i] / n;
  if (r.trial.failed) {
    r.trial.failed_fraction = 1.0 / n;
    r.trial.objective = nan;
    r.trial.constraints.assign(spec.constraints.size(), nan);
    return r;
  }
  r.trial.objective = spec.aggregate == Aggregate::kWorst ? worst : sum / n;
  for (std::size_t i = 0; i < spec.constraints.size(); ++i) {
    const Constraint& c = spec.constraints[i];
    const double scale = c.limit != 0.0 ? std::fabs(c.limit) : 1.0;
    const double v = r.constraint_values[i];
    r.trial.constraints[i] = std::isfinite(v) ? (v - c.limit) / scale : 1.0;
    if (!(v <= c.limit)) {
      r.trial.reason += (r.trial.reason.empty() ? "" : "; ") + c.metric + " = " + number(v) + " > " + number(c.limit) + " on some plant";
    }
  }
  return r;
}

}  // namespace daectl::tune
