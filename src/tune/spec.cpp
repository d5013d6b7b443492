// src/tune/spec.hpp
#include "tune/spec.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>
#include <toml++/toml.h>

#include "daectl/analysis/metric_set.hpp"
#include "scenario/scenario.hpp"
#include "sweep/sampler.hpp"
#include "sweep/spec_problems.hpp"

namespace daectl::tune {
namespace {

using scenario::ScenarioError;

using sweep::describe;
using sweep::suggest;
using sweep::where_of;
using Problems = sweep::SpecProblems;

const std::vector<std::string> kTuneKeys = {"seed",      "budget",      "aggregate",          "global",
                                            "global_fraction", "validation_samples", "validation_seed", "penalty",
                                            "gains",     "objective",   "constraints"};
const std::vector<std::string> kGainFields = {"low", "high", "scale"};
const std::vector<std::string> kScales = {"linear", "log"};
const std::vector<std::string> kAggregates = {"worst", "mean"};
const std::vector<std::string> kGlobals = {"crs2", "esch", "none"};

/// A number (integer or real) that must be finite, or nothing (the problem recorded).
std::optional<double> read_real(const toml::node& n, const std::string& label, const std::string& source, Problems& problems) {
  double v = 0.0;
  if (n.is_integer()) v = static_cast<double>(n.as_integer()->get());
  else if (n.is_floating_point()) v = n.as_floating_point()->get();
  else {
    problems.add(n.source(), source, label + ": expected a number, got " + describe(n));
    return std::nullopt;
  }
  if (!std::isfinite(v)) {
    problems.add(n.source(), source, label + " = " + sweep::format_param(v) + ": must be finite");
    return std::nullopt;
  }
  return v;
}

std::optional<std::int64_t> read_count(const toml::table& tune, const std::string& key, std::int64_t min, const std::string& source,
                                       Problems& problems) {
  const toml::node* n = tune.get(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer()) {
    problems.add(n->source(), source, "tune." + key + ": expected an integer, got " + describe(*n));
    return std::nullopt;
  }
  const std::int64_t v = n->as_integer()->get();
  if (v < min) {
    problems.add(n->source(), source, "tune." + key + " = " + std::to_string(v) + ": must be at least " + std::to_string(min));
    return std::nullopt;
  }
  return v;
}

std::optional<std::string> read_choice(const toml::table& tune, const std::string& key, const std::vector<std::string>& allowed,
                                       const std::string& source, Problems& problems) {
  const toml::node* n = tune.get(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_string()) {
    problems.add(n->source(), source, "tune." + key + ": expected a string, got " + describe(*n));
    return std::nullopt;
  }
  const std::string v = n->as_string()->get();
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    problems.add(n->source(), source, "tune." + key + " = \"" + v + "\": unknown" + suggest(v, allowed));
    return std::nullopt;
  }
  return v;
}

/// A gain as read, before it is checked against the scenario.
struct GainEntry {
  Gain gain;
  std::string label;  ///< tune.gains."path"
  toml::source_region region, low_region, high_region;
};

/// [tune.gains]: a table holding `low` is one gain; any other table is a level of a dotted path.
void walk_gains(const toml::table& t, const std::string& prefix, const std::string& source, std::vector<GainEntry>& out,
                Problems& problems) {
  for (const auto& [k, v] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const std::string label = "tune.gains.\"" + path + "\"";
    const toml::table* sub = v.as_table();
    if (sub == nullptr) {
      problems.add(k.source(), source, label + R"(: expected a table { low = ..., high = ..., scale = "linear" | "log" }, got )" + describe(v));
      continue;
    }
    if (!sub->contains("low") && !sub->contains("high") && !sub->contains("scale") && !sub->empty()) {
      walk_gains(*sub, path, source, out, problems);
      continue;
    }
    GainEntry e;
    e.gain.path = path;
    e.gain.where = where_of(source, k.source());
    e.label = label;
    e.region = k.source();
    bool ok = true;
    for (const auto& [fk, fv] : *sub) {
      const std::string f(fk.str());
      if (std::find(kGainFields.begin(), kGainFields.end(), f) == kGainFields.end()) {
        problems.add(fk.source(), source, "unknown key '" + label + "." + f + "'" + suggest(f, kGainFields));
        ok = false;
      }
    }
    for (const char* f : {"low", "high"}) {
      const toml::node* n = sub->get(f);
      if (n == nullptr) {
        problems.add(k.source(), source, label + ": missing '" + f + "' (a gain needs low and high)");
        ok = false;
        continue;
      }
      const auto x = read_real(*n, label + "." + f, source, problems);
      if (!x) {
        ok = false;
        continue;
      }
      (std::string(f) == "low" ? e.gain.low : e.gain.high) = *x;
      (std::string(f) == "low" ? e.low_region : e.high_region) = n->source();
    }
    if (const toml::node* n = sub->get("scale")) {
      const std::string s = n->is_string() ? n->as_string()->get() : std::string();
      if (!n->is_string() || std::find(kScales.begin(), kScales.end(), s) == kScales.end()) {
        problems.add(n->source(), source, label + ".scale: " + (n->is_string() ? "\"" + s + "\": unknown scale" : describe(*n)) + suggest(s, kScales));
        ok = false;
      } else {
        e.gain.scale = s == "log" ? GainScale::kLog : GainScale::kLinear;
      }
    }
    if (!ok) continue;
    if (!(e.gain.low < e.gain.high)) {
      problems.add(e.low_region, source,
                   label + ": low = " + sweep::format_param(e.gain.low) + " >= high = " + sweep::format_param(e.gain.high) + " (need low < high)");
      continue;
    }
    if (e.gain.scale == GainScale::kLog && !(e.gain.low > 0.0)) {
      problems.add(e.low_region, source, label + ".low = " + sweep::format_param(e.gain.low) + ": a log scale needs low > 0");
      continue;
    }
    out.push_back(std::move(e));
  }
}

/// "path[3]" -> ("path", 3); "path" -> ("path", -1); malformed -> ("", -2).
std::pair<std::string, int> split_component(const std::string& path) {
  const auto br = path.find('[');
  if (br == std::string::npos) return {path, -1};
  if (path.back() != ']' || br + 2 > path.size() - 1) return {"", -2};
  const std::string digits = path.substr(br + 1, path.size() - br - 2);
  if (digits.empty() || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }) || digits.size() > 6) {
    return {"", -2};
  }
  return {path.substr(0, br), std::stoi(digits)};
}

std::string vector_text(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + sweep::format_param(v[i]);
  return out + "]";
}

/// The value text of a gain for an override.
std::string value_text(const Gain& g, double v) {
  if (g.integer) return sweep::format_param(static_cast<std::int64_t>(std::llround(v)));
  return sweep::format_param(v);
}

std::string canonical_tune_table(const TuneSpec& s) {
  std::ostringstream os;
  os << "\n[tune]  # written by daectl tune (docs/tuning.md)\n";
  os << "seed = " << s.seed << "\nbudget = " << s.budget << "\naggregate = \"" << name(s.aggregate) << "\"\nglobal = \""
     << name(s.global) << "\"\nglobal_fraction = " << sweep::format_param(s.global_fraction)
     << "\nvalidation_samples = " << s.validation_samples << "\nvalidation_seed = " << s.validation_seed
     << "\npenalty = " << sweep::format_param(s.penalty) << "\n\n[tune.gains]\n";
  for (const Gain& g : s.gains) {
    os << "\"" << g.path << "\" = { low = " << sweep::format_param(g.low) << ", high = " << sweep::format_param(g.high)
       << ", scale = \"" << name(g.scale) << "\" }\n";
  }
  os << "\n[tune.objective]\n";
  for (const ObjectiveTerm& t : s.objective) os << t.metric << " = " << sweep::format_param(t.weight) << "\n";
  os << "\n[tune.constraints]\n";
  for (const Constraint& c : s.constraints) os << c.metric << " = " << sweep::format_param(c.limit) << "\n";
  return os.str();
}

}  // namespace

const char* name(GainScale s) noexcept { return s == GainScale::kLog ? "log" : "linear"; }
const char* name(Aggregate a) noexcept { return a == Aggregate::kMean ? "mean" : "worst"; }
const char* name(GlobalStage g) noexcept {
  switch (g) {
    case GlobalStage::kCrs2: return "crs2";
    case GlobalStage::kEsch: return "esch";
    case GlobalStage::kNone: return "none";
  }
  return "?";
}

double Gain::from_unit(double u) const {
  u = std::clamp(u, 0.0, 1.0);
  double v = scale == GainScale::kLog ? std::exp(std::log(low) + u * (std::log(high) - std::log(low))) : low + u * (high - low);
  v = std::clamp(v, low, high);
  if (integer) v = std::clamp(std::round(v), std::ceil(low), std::floor(high));
  return v;
}

double Gain::to_unit(double value) const {
  const double v = std::clamp(value, low, high);
  const double u = scale == GainScale::kLog ? (std::log(v) - std::log(low)) / (std::log(high) - std::log(low)) : (v - low) / (high - low);
  return std::clamp(u, 0.0, 1.0);
}

std::vector<std::string> TuneSpec::gain_overrides(const std::vector<double>& values) const {
  std::vector<std::string> out;
  std::map<std::string, std::vector<double>> vectors;
  std::vector<std::string> vector_order;
  for (std::size_t i = 0; i < gains.size(); ++i) {
    const Gain& g = gains[i];
    if (!g.vector) {
      out.push_back(g.key + "=" + value_text(g, values.at(i)));
      continue;
    }
    auto it = vectors.find(g.key);
    if (it == vectors.end()) {
      const auto d = std::find_if(vector_defaults.begin(), vector_defaults.end(), [&](const VectorDefault& x) { return x.key == g.key; });
      it = vectors.emplace(g.key, d != vector_defaults.end() ? d->values : std::vector<double>{}).first;
      vector_order.push_back(g.key);
    }
    std::vector<double>& v = it->second;
    if (g.component < 0) std::fill(v.begin(), v.end(), values.at(i));
    else if (static_cast<std::size_t>(g.component) < v.size()) v[static_cast<std::size_t>(g.component)] = values.at(i);
  }
  for (const std::string& k : vector_order) out.push_back(k + "=" + vector_text(vectors.at(k)));
  return out;
}

std::vector<double> TuneSpec::default_gains() const {
  std::vector<double> out;
  for (const Gain& g : gains) out.push_back(g.default_value);
  return out;
}

std::string TuneSpec::tuned_scenario(const std::vector<double>& values, const std::string& origin) const {
  std::vector<std::string> overrides = training.base_sets;
  for (std::string& o : gain_overrides(values)) overrides.push_back(std::move(o));
  return scenario::resolved_toml(scenario::load_text(training.base_text, training.source, overrides), origin);
}

TuneSpec load_spec(const std::filesystem::path& file, const std::vector<std::string>& sets) {
  return parse_spec(sweep::read_spec_file(file, "tuning spec"), file.string(), sets);
}

TuneSpec parse_spec(const std::string& text, const std::string& source, const std::vector<std::string>& sets) {
  toml::table root = sweep::parse_toml(text, source);
  const toml::node* tune_node = root.get("tune");
  if (tune_node == nullptr || !tune_node->is_table()) {
    throw ScenarioError({source + ": no [tune] table: a tuning spec is a sweep spec with a [tune] table (docs/tuning.md)"});
  }
  toml::table& tune = *root.get("tune")->as_table();
  Problems problems;
  TuneSpec s;

  // --set tune.seed/budget/validation_samples change the [tune] table; the others go to the sweep spec.
  std::vector<std::string> sweep_sets;
  std::map<std::string, std::string> set_origin;
  for (const std::string& arg : sets) {
    if (arg.rfind("tune.", 0) != 0) {
      sweep_sets.push_back(arg);
      continue;
    }
    const auto eq = arg.find('=');
    const std::string key = arg.substr(5, eq == std::string::npos ? std::string::npos : eq - 5);
    if (eq == std::string::npos || (key != "seed" && key != "budget" && key != "validation_samples")) {
      problems.add_at(0, "--set " + arg + ": of the [tune] table only tune.seed, tune.budget and tune.validation_samples can be set (key=integer)");
      continue;
    }
    const std::string value = arg.substr(eq + 1);
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    const long long min = key == "seed" ? 0 : 1;
    if (used == 0 || used != value.size() || v < min) {
      problems.add_at(0, "--set " + arg + ": tune." + key + " must be an integer >= " + std::to_string(min) + ", got '" + value + "'");
      continue;
    }
    tune.insert_or_assign(key, static_cast<std::int64_t>(v));
    set_origin[key] = arg;
  }

  for (const auto& [k, v] : tune) {
    const std::string key(k.str());
    if (std::find(kTuneKeys.begin(), kTuneKeys.end(), key) == kTuneKeys.end()) {
      problems.add(k.source(), source, "unknown key 'tune." + key + "'" + suggest(key, kTuneKeys));
    }
  }
  if (!tune.contains("seed")) problems.add(tune.source(), source, "tune: missing 'seed' (the optimiser's seed, an integer >= 0)");
  if (const auto v = read_count(tune, "seed", 0, source, problems)) s.seed = static_cast<std::uint64_t>(*v);
  if (!tune.contains("budget")) problems.add(tune.source(), source, "tune: missing 'budget' (the number of evaluations, an integer >= 1)");
  if (const auto v = read_count(tune, "budget", 1, source, problems)) s.budget = static_cast<std::uint64_t>(*v);
  if (const auto v = read_count(tune, "validation_samples", 1, source, problems)) s.validation_samples = static_cast<std::uint64_t>(*v);
  const auto validation_seed = read_count(tune, "validation_seed", 0, source, problems);
  if (const auto v = read_choice(tune, "aggregate", kAggregates, source, problems)) s.aggregate = *v == "mean" ? Aggregate::kMean : Aggregate::kWorst;
  if (const auto v = read_choice(tune, "global", kGlobals, source, problems)) {
    s.global = *v == "esch" ? GlobalStage::kEsch : *v == "none" ? GlobalStage::kNone : GlobalStage::kCrs2;
  }
  if (const toml::node* n = tune.get("global_fraction")) {
    if (const auto v = read_real(*n, "tune.global_fraction", source, problems)) {
      if (*v < 0.0 || *v > 1.0) problems.add(n->source(), source, "tune.global_fraction = " + sweep::format_param(*v) + ": must be in [0, 1]");
      else s.global_fraction = *v;
    }
  }
  if (const toml::node* n = tune.get("penalty")) {
    if (const auto v = read_real(*n, "tune.penalty", source, problems)) {
      if (!(*v > 0.0)) problems.add(n->source(), source, "tune.penalty = " + sweep::format_param(*v) + ": must be > 0");
      else s.penalty = *v;
    }
  }

  // Objective and constraints: metric names with a weight or a limit.
  auto metric_table = [&](const std::string& key, bool required, auto&& take) {
    const toml::node* n = tune.get(key);
    if (n == nullptr) {
      if (required) problems.add(tune.source(), source, "tune: missing '" + key + "' (a table [tune." + key + "] of metric = weight)");
      return;
    }
    if (!n->is_table()) {
      problems.add(n->source(), source, "tune." + key + ": expected a table of metric names, got " + describe(*n));
      return;
    }
    if (required && n->as_table()->empty()) problems.add(n->source(), source, "tune." + key + ": no metric");
    for (const auto& [mk, mv] : *n->as_table()) {
      const std::string metric(mk.str());
      const std::string label = "tune." + key + "." + metric;
      if (!analysis::is_metric_name(metric)) {
        problems.add(mk.source(), source, label + ": '" + metric + "' is not a metric name (docs/examples.md, \"Metrics\")");
        continue;
      }
      if (const auto v = read_real(mv, label, source, problems)) take(metric, *v, mv.source(), where_of(source, mk.source()));
    }
  };
  metric_table("objective", true, [&](const std::string& m, double w, const toml::source_region& r, const std::string& where) {
    if (w == 0.0) problems.add(r, source, "tune.objective." + m + " = 0: a weight must be nonzero (remove the metric instead)");
    else s.objective.push_back({m, w, where});
  });
  metric_table("constraints", false, [&](const std::string& m, double limit, const toml::source_region&, const std::string& where) {
    s.constraints.push_back({m, limit, where});
  });

  std::vector<GainEntry> entries;
  if (const toml::node* n = tune.get("gains")) {
    if (!n->is_table()) problems.add(n->source(), source, "tune.gains: expected a table, got " + describe(*n));
    else if (n->as_table()->empty()) problems.add(n->source(), source, "tune.gains: no gain");
    else walk_gains(*n->as_table(), "", source, entries, problems);
  } else {
    problems.add(tune.source(), source, "tune: missing 'gains' (a table [tune.gains] with one entry per tuned key)");
  }
  std::sort(entries.begin(), entries.end(), [](const GainEntry& a, const GainEntry& b) {
    return std::pair(a.region.begin.line, a.region.begin.column) < std::pair(b.region.begin.line, b.region.begin.column);
  });

  // The sweep spec: the file without [tune]. The blanked lines must leave exactly the rest.
  const std::string without_tune = sweep::blank_table_lines(text, "tune");
  {
    toml::table rest;
    try {
      rest = toml::parse(std::string_view(without_tune), std::string_view(source));
    } catch (const toml::parse_error&) {
    }
    toml::table expected = root;
    expected.erase("tune");
    if (rest != expected) {
      throw ScenarioError({where_of(source, tune.source()) +
                           ": tune: write the tuning table as [tune], [tune.gains], [tune.objective] and [tune.constraints] table "
                           "headers (not as dotted keys or inline tables)"});
    }
  }
  bool have_training = false;
  try {
    s.training = sweep::parse_spec(without_tune, source, sweep_sets);
    have_training = true;
  } catch (const ScenarioError& e) {
    for (const std::string& p : e.problems()) {
      // "file:line:col: ..." keeps its line in the order of the file.
      unsigned line = 0;
      if (p.rfind(source + ":", 0) == 0) line = static_cast<unsigned>(std::atoi(p.c_str() + source.size() + 1));
      problems.add_at(line, p);
    }
  }

  if (have_training) {
    const scenario::Scenario base = scenario::load_text(s.training.base_text, source, s.training.base_sets);
    const toml::table resolved = toml::parse(scenario::resolved_toml(base, source));
    std::map<std::string, std::string> whole_vector;  // key -> gain path: a whole-vector gain
    std::map<std::string, std::vector<int>> components;
    for (GainEntry& e : entries) {
      Gain& g = e.gain;
      // Named copies, not a structured binding: the lambdas below capture them (C++20 allows
      // capturing a binding, clang 14 does not).
      const std::pair<std::string, int> split = split_component(g.path);
      const std::string key = split.first;
      const int component = split.second;
      if (component == -2) {
        problems.add(e.region, source, e.label + ": malformed component index (write \"key[i]\", i = 0, 1, ...)");
        continue;
      }
      g.key = key;
      g.component = component;
      const auto in_sweep = std::find_if(s.training.keys.begin(), s.training.keys.end(), [&](const sweep::VariedKey& k) { return k.path == key; });
      if (in_sweep != s.training.keys.end()) {
        problems.add(e.region, source, e.label + ": '" + key + "' also varies in [sweep.vary] (" + in_sweep->where + "): a key is a gain or a plant parameter, not both");
        continue;
      }
      const toml::node* n = resolved.at_path(key).node();
      std::vector<double> base_vector;
      if (n != nullptr && n->is_array()) {
        const toml::array& a = *n->as_array();
        for (const toml::node& x : a) {
          if (x.is_floating_point()) base_vector.push_back(x.as_floating_point()->get());
          else if (x.is_integer()) base_vector.push_back(static_cast<double>(x.as_integer()->get()));
        }
        if (base_vector.size() != a.size() || a.empty()) {
          problems.add(e.region, source, e.label + ": '" + key + "' is " + describe(*n) + " of other values: only real keys and real vectors can be tuned");
          continue;
        }
        g.vector = true;
        if (component >= static_cast<int>(base_vector.size())) {
          problems.add(e.region, source, e.label + ": '" + key + "' has " + std::to_string(base_vector.size()) + " components (0 to " +
                                             std::to_string(base_vector.size() - 1) + ")");
          continue;
        }
        g.default_value = base_vector[component < 0 ? 0 : static_cast<std::size_t>(component)];
        if (std::none_of(s.vector_defaults.begin(), s.vector_defaults.end(), [&](const auto& d) { return d.key == key; })) {
          s.vector_defaults.push_back({key, base_vector});
        }
        if (component < 0) whole_vector[key] = g.path;
        else components[key].push_back(component);
      } else if (n != nullptr && (n->is_floating_point() || n->is_integer())) {
        if (component >= 0) {
          problems.add(e.region, source, e.label + ": '" + key + "' is " + describe(*n) + ", not a vector: no component to tune");
          continue;
        }
        g.integer = n->is_integer();
        g.default_value = n->is_integer() ? static_cast<double>(n->as_integer()->get()) : n->as_floating_point()->get();
      } else if (n != nullptr) {
        problems.add(e.region, source, e.label + ": '" + key + "' is " + describe(*n) + ": only real and integer keys and real vectors can be tuned");
        continue;
      }
      // Each bound alone must be a valid value of the key (the loader's own checks and messages);
      // an unknown key is reported once, on the gain.
      for (const bool low : {true, false}) {
        const double v = low ? g.low : g.high;
        std::string arg;
        if (g.vector) {
          std::vector<double> vec = base_vector;
          if (component < 0) std::fill(vec.begin(), vec.end(), v);
          else vec[static_cast<std::size_t>(component)] = v;
          arg = key + "=" + vector_text(vec);
        } else {
          arg = key + "=" + (g.integer ? sweep::format_param(static_cast<std::int64_t>(std::llround(v))) : sweep::format_param(v));
        }
        std::vector<std::string> overrides = s.training.base_sets;
        overrides.push_back(arg);
        try {
          (void)scenario::load_text(s.training.base_text, source, overrides);
        } catch (const ScenarioError& err) {
          const std::string prefix = "--set " + arg + ": ";
          const toml::source_region& r = low ? e.low_region : e.high_region;
          for (const std::string& p : err.problems()) {
            const std::string msg = p.rfind(prefix, 0) == 0 ? p.substr(prefix.size()) : p;
            if (n == nullptr) {
              problems.add(e.region, source, e.label + ": " + msg);
            } else {
              problems.add(r, source, e.label + (low ? ".low" : ".high") + ": " + msg);
            }
          }
          if (n == nullptr) break;
        }
      }
    }
    for (const auto& [key, path] : whole_vector) {
      if (components.contains(key)) {
        problems.add_at(0, source + ": tune.gains.\"" + path + "\" sets every component of '" + key + "' and a component of it is tuned too: choose one");
      }
    }
  }
  problems.throw_if_any();
  for (GainEntry& e : entries) s.gains.push_back(std::move(e.gain));
  s.validation_seed = validation_seed ? static_cast<std::uint64_t>(*validation_seed)
                                      : sweep::splitmix64(s.training.seed ^ 0x76616C6964617465ull);  // "validate"
  s.validation = s.training;
  s.validation.seed = s.validation_seed;
  s.validation.samples = s.validation_samples;
  s.validation.variants = s.validation.grid_points * s.validation.samples;
  s.resolved = s.training.resolved + canonical_tune_table(s);
  return s;
}

}  // namespace daectl::tune
