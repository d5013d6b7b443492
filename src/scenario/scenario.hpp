#pragma once
// Scenario files (TOML, docs/scenarios.md) loaded into the harness's experiment structs, and
// written back as a resolved scenario: every key of the chosen kinds with its value. All
// checks come from the key tables of src/harness/ (key_table.hpp). Links toml++; the
// library targets daectl::daectl and daectl::sim never see this layer.

#include <filesystem>
#include <ostream>
#include <stdexcept>
#include <string>
#include <variant>
#include <vector>

#include "daectl/analysis/metric_set.hpp"
#include "harness/arm_experiment.hpp"
#include "harness/delta_experiment.hpp"
#include "harness/pkm_experiment.hpp"
#include "scenario/scenario_error.hpp"

namespace daectl::scenario {

/// One experiment of any registered model (one alternative per model).
using Experiment = std::variant<harness::DeltaExperiment, harness::ArmExperiment, harness::PkmExperiment>;

struct Scenario {
  std::string model;  ///< the registered model's name (plant.model)
  Experiment experiment;
};

/// Parses `path`, applies the `--set key.path=value` overrides, validates every key against
/// the tables and the experiment with the library's own checks. Throws ScenarioError.
Scenario load(const std::filesystem::path& path, const std::vector<std::string>& overrides = {});
/// The same from TOML text (`source` names it in messages).
Scenario load_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides = {});

/// The resolved scenario as TOML: every section and key of the chosen kinds with its value
/// (defaults filled in), each with its unit and meaning as a comment; `origin` is noted at the top.
std::string resolved_toml(const Scenario& s, const std::string& origin);

/// The run's name (the experiment's `name`).
std::string run_name(const Scenario& s);

/// The run's simulated time [s] (`duration_s`).
double duration(const Scenario& s);

/// Runs it (harness::run of the model) into `out_dir`; `monitor` sees every sample's time and
/// may stop the run (harness::RunInterrupted).
analysis::MetricSet run(const Scenario& s, const std::filesystem::path& out_dir, const harness::RunMonitor& monitor = {});

/// Every model with its sections, kinds and keys (type, default, unit, range, meaning), as a
/// plain-text listing or as the Markdown tables of docs/scenarios.md.
void list(std::ostream& os, bool markdown);

}  // namespace daectl::scenario
