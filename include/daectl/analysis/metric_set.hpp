#pragma once
/// \file
/// The named metrics of one closed-loop run, in the order they are reported: the value that the
/// example programs print and write (io/metrics_table.hpp), and that the harness and the sweeps
/// store, so that every consumer uses the same names (docs/examples.md, "Metrics").
///
///     analysis::MetricSet m;
///     m.add("rms_joint_error_rad", 1.2e-4).add("ida_steps", 1842, analysis::MetricKind::kCount);
///     m.at("ida_steps");            // 1842
///     m.find("max_torque_Nm");      // std::nullopt
///
/// Names are snake_case (`[a-z0-9_]`, starting with a letter) and end in their unit
/// (`_m`, `_rad`, `_s`, `_N`, `_Nm`, `_Nm2`, `_per_s`, ...), except counters (`ida_*`,
/// `samples`). A count is printed and written as an integer.

#include <algorithm>
#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace daectl::analysis {

/// A metric is a real number or a count (printed and written as an integer).
enum class MetricKind { kReal, kCount };

struct Metric {
  std::string name;
  double value = 0.0;
  MetricKind kind = MetricKind::kReal;
};

/// True if `name` is a metric name: a lower-case letter, then lower-case letters, digits,
/// underscores, and the unit suffixes' upper-case letters (`_N`, `_Nm`).
[[nodiscard]] inline bool is_metric_name(std::string_view name) noexcept {
  if (name.empty() || !(name.front() >= 'a' && name.front() <= 'z')) return false;
  return std::ranges::all_of(
      name, [](char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_'; });
}

class MetricSet {
 public:
  /// Appends a metric; throws std::invalid_argument for a malformed or repeated name.
  MetricSet& add(std::string name, double value, MetricKind kind = MetricKind::kReal) {
    if (!is_metric_name(name)) {
      throw std::invalid_argument("MetricSet: '" + name +
                                  "' is not a metric name (a lower-case letter, then letters, digits and '_')");
    }
    if (find(name)) throw std::invalid_argument("MetricSet: the metric '" + name + "' is already in the set");
    metrics_.push_back({std::move(name), value, kind});
    return *this;
  }

  /// Appends every metric of `other` (the same checks as `add`).
  MetricSet& append(const MetricSet& other) {
    for (const Metric& m : other) add(m.name, m.value, m.kind);
    return *this;
  }

  [[nodiscard]] std::optional<double> find(std::string_view name) const noexcept {
    for (const Metric& m : metrics_) {
      if (m.name == name) return m.value;
    }
    return std::nullopt;
  }

  /// The value of `name`; throws std::out_of_range naming it if the set has no such metric.
  [[nodiscard]] double at(std::string_view name) const {
    if (const std::optional<double> v = find(name)) return *v;
    throw std::out_of_range("MetricSet: no metric named '" + std::string(name) + "'");
  }

  [[nodiscard]] std::vector<std::string> names() const {
    std::vector<std::string> out;
    out.reserve(metrics_.size());
    for (const Metric& m : metrics_) out.push_back(m.name);
    return out;
  }

  [[nodiscard]] std::size_t size() const noexcept { return metrics_.size(); }
  [[nodiscard]] bool empty() const noexcept { return metrics_.empty(); }
  [[nodiscard]] const Metric& operator[](std::size_t i) const { return metrics_.at(i); }
  [[nodiscard]] std::vector<Metric>::const_iterator begin() const noexcept { return metrics_.begin(); }
  [[nodiscard]] std::vector<Metric>::const_iterator end() const noexcept { return metrics_.end(); }

 private:
  std::vector<Metric> metrics_;
};

}  // namespace daectl::analysis
