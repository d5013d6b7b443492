// src/tune/tune_command.hpp
#include "tune/tune_command.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <set>
#include <thread>

#include "daectl/version.hpp"
#include "harness/stop_signal.hpp"
#include "sweep/database.hpp"
#include "sweep/summary.hpp"
#include "tune/history_database.hpp"
#include "tune/optimiser.hpp"
#include "tune/progress.hpp"
#include "tune/robust_objective.hpp"
#include "tune/spec.hpp"

namespace daectl::tune {
namespace {

namespace fs = std::filesystem;
constexpr const char* kProgram = "daectl";

/// Raised by the trial function when a signal asked to stop.
struct Interrupted {};

sweep::Cell real_cell(double v) {
  if (std::isnan(v)) return std::monostate{};
  return v;
}

std::string short_number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", v);
  return buf;
}

std::string gains_text(const TuneSpec& spec, const std::vector<double>& values) {
  std::string out;
  for (std::size_t i = 0; i < spec.gains.size(); ++i) {
    out += (i ? ", " : "") + spec.gains[i].path + " = " + sweep::format_param(values[i]);
  }
  return out;
}

/// The gains of a point of the unit box; a coordinate at the start point's is the default itself
/// (clamped to the bounds), not its round trip through the log scale.
std::vector<double> gains_of(const TuneSpec& spec, const std::vector<double>& unit) {
  std::vector<double> out(spec.gains.size());
  for (std::size_t i = 0; i < spec.gains.size(); ++i) {
    const Gain& g = spec.gains[i];
    const bool at_default = unit[i] == g.to_unit(g.default_value) && !g.integer;
    out[i] = at_default ? std::clamp(g.default_value, g.low, g.high) : g.from_unit(unit[i]);
  }
  return out;
}

/// The plants of a set as a table: set, plant, one column per varied key.
void add_plants(sweep::Table& t, const std::string& set, const sweep::SweepSpec& plants) {
  for (std::uint64_t k = 0; k < plants.variants; ++k) {
    std::vector<sweep::Cell> row{set, static_cast<std::int64_t>(k)};
    for (const sweep::ParamValue& p : plants.parameters(k)) {
      if (const auto* i = std::get_if<std::int64_t>(&p)) row.emplace_back(*i);
      else row.emplace_back(std::get<double>(p));
    }
    t.rows.push_back(std::move(row));
  }
}

/// min / median / p95 / max per metric (and the plant cost J_v) over the ok plants of one gain set.
void add_validation_rows(sweep::Table& t, const TuneSpec& spec, const std::string& gains, const std::vector<sweep::VariantOutcome>& runs) {
  std::vector<std::string> metrics{"objective"};
  std::map<std::string, std::vector<double>> values;
  std::uint64_t failed = 0;
  for (const sweep::VariantOutcome& r : runs) {
    if (r.status != sweep::VariantStatus::kOk) {
      ++failed;
      continue;
    }
    values["objective"].push_back(plant_cost(spec, r.metrics));
    for (const analysis::Metric& m : r.metrics) {
      if (m.name.rfind("wall_", 0) == 0) continue;  // the machine's, not the controller's
      if (values.find(m.name) == values.end()) metrics.push_back(m.name);
      values[m.name].push_back(m.value);
    }
  }
  for (const std::string& m : metrics) {
    std::vector<double> v;
    for (const double x : values[m]) {
      if (!std::isnan(x)) v.push_back(x);
    }
    std::sort(v.begin(), v.end());
    t.rows.push_back({m, gains, static_cast<std::int64_t>(v.size()), static_cast<std::int64_t>(failed), real_cell(sweep::quantile(v, 0.0)),
                      real_cell(sweep::quantile(v, 0.5)), real_cell(sweep::quantile(v, 0.95)), real_cell(sweep::quantile(v, 1.0))});
  }
}

void print_validation(const sweep::Table& t, std::ostream& os) {
  std::size_t width = 9;
  for (const auto& row : t.rows) width = std::max(width, std::get<std::string>(row[0]).size());
  char line[512];
  std::snprintf(line, sizeof line, "%-*s %-7s %5s %6s %11s %11s %11s %11s\n", static_cast<int>(width), "metric", "gains", "n", "failed", "min",
                "median", "p95", "max");
  os << line;
  auto cell = [](const sweep::Cell& c) {
    if (const auto* d = std::get_if<double>(&c)) return short_number(*d);
    if (const auto* i = std::get_if<std::int64_t>(&c)) return std::to_string(*i);
    return std::string("-");
  };
  // Rows of one metric together: default, then tuned.
  std::vector<std::size_t> order(t.rows.size());
  for (std::size_t i = 0; i < order.size(); ++i) order[i] = i;
  std::map<std::string, std::size_t> first;
  for (std::size_t i = 0; i < t.rows.size(); ++i) first.emplace(std::get<std::string>(t.rows[i][0]), i);
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) {
    return first.at(std::get<std::string>(t.rows[a][0])) < first.at(std::get<std::string>(t.rows[b][0]));
  });
  for (const std::size_t i : order) {
    const auto& r = t.rows[i];
    std::snprintf(line, sizeof line, "%-*s %-7s %5s %6s %11s %11s %11s %11s\n", static_cast<int>(width), std::get<std::string>(r[0]).c_str(),
                  std::get<std::string>(r[1]).c_str(), cell(r[2]).c_str(), cell(r[3]).c_str(), cell(r[4]).c_str(), cell(r[5]).c_str(),
                  cell(r[6]).c_str(), cell(r[7]).c_str());
    os << line;
  }
}

int report(const scenario::ScenarioError& e) {
  for (const std::string& p : e.problems()) std::cerr << kProgram << ": error: " << p << "\n";
  std::cerr << kProgram << ": nothing was run\n";
  return 2;
}

}  // namespace

int tune_command(const TuneOptions& o) {
  TuneSpec spec;
  try {
    spec = load_spec(o.spec, o.sets);
  } catch (const scenario::ScenarioError& e) {
    return report(e);
  }
  if (o.out.empty()) {
    std::cerr << kProgram << ": error: --out DIR is required (the folder of tuned.toml, tune.sqlite, history.csv, validation.csv)\n";
    return 2;
  }
  const fs::path out = o.out;
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec || !fs::is_directory(out)) {
    std::cerr << kProgram << ": error: cannot create output directory '" << out.string() << "'" << (ec ? ": " + ec.message() : "") << "\n";
    return 1;
  }
  for (const char* f : {"tuned.toml", "history.csv", "validation.csv"}) fs::remove(out / f, ec);
  const fs::path tmp = out / "tmp";
  fs::remove_all(tmp, ec);
  const unsigned threads = o.threads > 0 ? o.threads : std::max(1u, std::thread::hardware_concurrency());

  try {
    HistoryDatabase db(out / "tune.sqlite");
    // Columns: the gains, the objective, each term and constraint aggregate, status.
    sweep::Table history;
    std::vector<std::string> types;
    const auto column = [&](std::string name, const char* type) {
      history.columns.emplace_back(std::move(name));
      types.emplace_back(type);
    };
    column("evaluation", "INTEGER");
    column("stage", "TEXT");
    for (const Gain& g : spec.gains) column(g.path, g.integer ? "INTEGER" : "REAL");
    column("objective", "REAL");
    column("penalised_objective", "REAL");
    for (const ObjectiveTerm& t : spec.objective) column(std::string(name(spec.aggregate)) + "." + t.metric, "REAL");
    for (const Constraint& c : spec.constraints) column("max." + c.metric, "REAL");
    column("status", "TEXT");
    column("reason", "TEXT");
    column("failed_plants", "INTEGER");
    column("wall_time_s", "REAL");
    db.create("evaluations", history.columns, types);
    {
      sweep::Table info;
      info.columns = {"key", "value"};
      info.rows = {{std::string("spec"), spec.training.source},
                   {std::string("version"), std::string(DAECTL_VERSION_STRING)},
                   {std::string("resolved_spec"), spec.resolved}};
      db.write("tune", info, {"TEXT", "TEXT"});
      sweep::Table plants;
      plants.columns = {"set", "plant"};
      for (const sweep::VariedKey& k : spec.training.keys) plants.columns.push_back(k.path);
      add_plants(plants, "training", spec.training);
      add_plants(plants, "validation", spec.validation);
      std::vector<std::string> plant_types = {"TEXT", "INTEGER"};
      for (const sweep::VariedKey& k : spec.training.keys) plant_types.emplace_back(k.distribution.integer ? "INTEGER" : "REAL");
      db.write("plants", plants, plant_types);
    }

    const std::vector<double> defaults = spec.default_gains();
    std::cout << kProgram << " tune: " << spec.training.source << ": " << spec.gains.size() << " gains, " << spec.training.variants
              << " training plants (" << name(spec.aggregate) << " case), " << spec.validation.variants << " validation plants; budget "
              << spec.budget << " evaluations, seed " << spec.seed << ", " << threads << (threads == 1 ? " thread" : " threads") << "\n";
    for (std::size_t i = 0; i < spec.gains.size(); ++i) {
      const Gain& g = spec.gains[i];
      if (defaults[i] < g.low || defaults[i] > g.high) {
        std::cout << "  note: the default " << g.path << " = " << sweep::format_param(defaults[i]) << " is outside [" << sweep::format_param(g.low)
                  << ", " << sweep::format_param(g.high) << "]: the first evaluation uses the nearest bound\n";
      }
    }
    std::cout << std::flush;

    harness::install_stop_handlers();
    sweep::StopFlag stop{false};
    TuneProgress progress(std::cout, isatty(STDOUT_FILENO) == 1, spec.budget);
    const sweep::Tick tick = [&] {
      if (harness::stop_signal() != 0) stop.store(true);
      progress.draw();
    };
    std::uint64_t evaluation = 0, failed = 0, infeasible = 0;
    std::vector<RobustValue> values;  // per history entry
    std::vector<double> wall_times;
    const auto t0 = std::chrono::steady_clock::now();

    const TrialFunction trial = [&](const std::vector<double>& x, const std::string&) {
      const auto w0 = std::chrono::steady_clock::now();
      const std::vector<double> g = gains_of(spec, x);
      const fs::path dir = tmp / std::string("evaluation_").append(std::to_string(evaluation));
      std::vector<sweep::VariantOutcome> runs = run_plants(spec, spec.training, g, threads, dir, stop, tick);
      if (harness::stop_signal() != 0 || std::any_of(runs.begin(), runs.end(), [](const auto& r) { return r.status == sweep::VariantStatus::kInterrupted; })) {
        throw Interrupted{};
      }
      values.push_back(aggregate(spec, runs));
      wall_times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - w0).count());
      return values.back().trial;
    };
    const EvaluationObserver observe = [&](const Evaluation& e, const OptimiserResult& so_far) {
      const RobustValue& v = values.back();
      std::vector<sweep::Cell> row{static_cast<std::int64_t>(evaluation), e.stage};
      for (const double g : gains_of(spec, e.x)) row.emplace_back(g);
      for (std::size_t i = 0; i < spec.gains.size(); ++i) {
        if (spec.gains[i].integer) row[2 + i] = static_cast<std::int64_t>(std::llround(std::get<double>(row[2 + i])));
      }
      row.push_back(real_cell(e.trial.objective));
      row.push_back(real_cell(e.penalised));
      for (const double t : v.term_values) row.push_back(real_cell(t));
      for (const double c : v.constraint_values) row.push_back(real_cell(c));
      row.emplace_back(std::string(name(e.status)));
      row.push_back(e.trial.reason.empty() ? sweep::Cell{} : sweep::Cell{e.trial.reason});
      row.emplace_back(static_cast<std::int64_t>(v.failed));
      row.emplace_back(wall_times.back());
      db.insert("evaluations", row);
      history.rows.push_back(std::move(row));
      ++evaluation;
      if (e.status == TrialStatus::kFailed) ++failed;
      if (e.status == TrialStatus::kInfeasible) ++infeasible;
      const Evaluation& best = so_far.history[so_far.best];
      progress.update(evaluation, e.stage, best.status == TrialStatus::kFeasible ? best.trial.objective : best.penalised, so_far.feasible,
                      failed, infeasible);
    };

    OptimiserSettings settings;
    for (std::size_t i = 0; i < spec.gains.size(); ++i) settings.start.push_back(spec.gains[i].to_unit(defaults[i]));
    settings.constraints = spec.constraints.size();
    settings.budget = spec.budget;
    settings.global_fraction = spec.global_fraction;
    settings.global = spec.global == GlobalStage::kEsch ? GlobalAlgorithm::kEsch : spec.global == GlobalStage::kNone ? GlobalAlgorithm::kNone
                                                                                                                      : GlobalAlgorithm::kCrs2;
    settings.seed = spec.seed;
    settings.penalty = spec.penalty;

    OptimiserResult result;
    try {
      result = minimise(settings, trial, observe);
    } catch (const Interrupted&) {
      progress.clear();
      fs::remove_all(tmp, ec);
      sweep::write_csv(history, out / "history.csv");
      std::cerr << kProgram << ": interrupted by " << harness::stop_signal_name() << " after " << evaluation << " evaluations; they are in "
                << db.path().string() << " and " << (out / "history.csv").string() << "\n";
      return 128 + harness::stop_signal();
    } catch (const UnknownMetric& e) {
      progress.clear();
      fs::remove_all(tmp, ec);
      std::cerr << kProgram << ": error: " << e.what() << "\n" << kProgram << ": the tuning stopped at its first run\n";
      return 2;
    }
    progress.clear();
    fs::remove_all(tmp, ec);
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    sweep::write_csv(history, out / "history.csv");
    const Evaluation& start = result.history.front();
    const Evaluation& best = result.history[result.best];
    char rate[200];
    std::snprintf(rate, sizeof rate, "%llu evaluations (%llu optimiser calls) in %.3g s: %.3g evaluations/s, %.3g plant runs/s; ",
                  static_cast<unsigned long long>(evaluation), static_cast<unsigned long long>(result.calls), wall,
                  wall > 0 ? static_cast<double>(evaluation) / wall : 0.0,
                  wall > 0 ? static_cast<double>(evaluation * spec.training.variants) / wall : 0.0);
    std::cout << rate << failed << " failed, " << infeasible << " infeasible; global stage " << result.global_result << ", local stage "
              << result.local_result << "\n";
    std::cout << "default: " << gains_text(spec, gains_of(spec, start.x)) << ": objective " << short_number(start.trial.objective) << " ("
              << name(start.status) << (start.trial.reason.empty() ? "" : ": " + start.trial.reason) << ")\n";

    if (!result.feasible) {
      // What the bounds lack: each violated constraint with its count and the least value seen,
      // the first failure's reason.
      std::string why;
      for (std::size_t i = 0; i < spec.constraints.size(); ++i) {
        const Constraint& c = spec.constraints[i];
        std::uint64_t violated = 0;
        double least = std::numeric_limits<double>::infinity();
        for (const RobustValue& v : values) {
          if (v.failed > 0) continue;
          if (!(v.constraint_values[i] <= c.limit)) ++violated;
          least = std::min(least, v.constraint_values[i]);
        }
        if (violated > 0) {
          why += (why.empty() ? "" : "; ") + c.metric + " <= " + short_number(c.limit) + " violated by " + std::to_string(violated) + " of " +
                 std::to_string(evaluation) + " (the least worst case seen: " + short_number(least) + ")";
        }
      }
      for (const Evaluation& e : result.history) {
        if (e.status != TrialStatus::kFailed) continue;
        why += (why.empty() ? "" : "; ") + std::to_string(failed) + " with a failed run (the first: " + e.trial.reason + ")";
        break;
      }
      std::cerr << kProgram << ": error: no feasible gain set in the bounds of [tune.gains] after " << evaluation
                << " evaluations: " << why << ". The least bad: " << gains_text(spec, gains_of(spec, best.x))
                << ". Widen the bounds, relax [tune.constraints] or raise tune.budget; the history is in " << db.path().string() << "\n";
      return 1;
    }
    const std::vector<double> tuned = gains_of(spec, best.x);
    std::cout << "tuned:   " << gains_text(spec, tuned) << ": objective " << short_number(best.trial.objective) << " (evaluation "
              << result.best << ", " << best.stage << " stage)\n";
    if (best.trial.objective >= spec.penalty) {
      std::cerr << kProgram << ": warning: the objective reaches tune.penalty = " << spec.penalty
                << ": infeasible gain sets may rank above feasible ones; raise tune.penalty\n";
    }
    {
      std::ofstream toml(out / "tuned.toml");
      toml << spec.tuned_scenario(tuned, spec.training.source + ", tuned by daectl tune (evaluation " + std::to_string(result.best) + ")");
      toml.close();
      if (!toml) throw std::runtime_error("cannot write '" + (out / "tuned.toml").string() + "'");
    }

    // Held-out validation: the default and the tuned gains on plants the optimiser never saw.
    std::cout << "\nvalidation on " << spec.validation.variants << " held-out plants (seed " << spec.validation.seed << "):\n" << std::flush;
    // The default row is the base scenario itself (a whole-vector gain's start sets every
    // component to the first one's value; the base scenario keeps its own vector).
    const std::vector<sweep::VariantOutcome> default_runs = run_plants(spec, spec.validation, {}, threads, tmp / "default", stop, tick);
    const std::vector<sweep::VariantOutcome> tuned_runs = run_plants(spec, spec.validation, tuned, threads, tmp / "tuned", stop, tick);
    fs::remove_all(tmp, ec);
    if (harness::stop_signal() != 0) {
      std::cerr << kProgram << ": interrupted by " << harness::stop_signal_name() << " during the validation; " << (out / "tuned.toml").string()
                << " and the history are written\n";
      return 128 + harness::stop_signal();
    }
    sweep::Table validation;
    validation.columns = {"metric", "gains", "n", "failed", "min", "median", "p95", "max"};
    add_validation_rows(validation, spec, "default", default_runs);
    add_validation_rows(validation, spec, "tuned", tuned_runs);
    print_validation(validation, std::cout);
    db.write("validation", validation, {"TEXT", "TEXT", "INTEGER", "INTEGER", "REAL", "REAL", "REAL", "REAL"});
    sweep::write_csv(validation, out / "validation.csv");
    std::cout << "\nwrote " << out.string() << "/{tuned.toml,tune.sqlite,history.csv,validation.csv}\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << kProgram << ": error: " << e.what() << "\n";
    return 1;
  }
}

}  // namespace daectl::tune
