// src/sweep/spec.hpp
#include "sweep/spec.hpp"
#include "scenario/scenario.hpp"
#include "sweep/spec_problems.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>
#include <toml++/toml.h>

namespace daectl::sweep {
namespace {

using scenario::ScenarioError;

using Problems = SpecProblems;

}  // namespace

std::string blank_table_lines(const std::string& text, const std::string& table) {
  std::istringstream in(text);
  std::ostringstream out;
  bool in_table = false;
  for (std::string line; std::getline(in, line);) {
    const auto first = line.find_first_not_of(" \t");
    if (first != std::string::npos && line[first] == '[') {
      // A table header: [name] or [[name]], spaces removed around the dots.
      std::string name;
      std::size_t i = first;
      while (i < line.size() && line[i] == '[') ++i;
      bool closed = false;
      for (; i < line.size(); ++i) {
        if (line[i] == ']') {
          closed = true;
          break;
        }
        if (line[i] != ' ' && line[i] != '\t') name += line[i];
      }
      // A multi-line array's element such as "[1, 2]," is no header; the result is checked anyway.
      if (closed && name.find(',') == std::string::npos && !name.empty()) {
        in_table = name == table || name.rfind(table + ".", 0) == 0;
      }
    }
    if (!in_table) out << line;
    out << '\n';
  }
  return out.str();
}

namespace {

const std::vector<std::string> kSweepKeys = {"seed", "samples", "worst", "worst_metrics", "vary"};
const std::vector<std::string> kDistributions = {"uniform", "normal", "log_uniform", "grid"};

std::vector<std::string> fields_of(DistributionKind k) {
  switch (k) {
    case DistributionKind::kUniform:
    case DistributionKind::kLogUniform: return {"distribution", "low", "high"};
    case DistributionKind::kNormal: return {"distribution", "mean", "std", "low", "high"};
    case DistributionKind::kGrid: return {"distribution", "values"};
  }
  return {};
}

/// A varied key as read from [sweep.vary], before it is checked against the scenario.
struct Entry {
  VariedKey key;
  std::string label;  ///< sweep.vary."path"
  toml::source_region region;
  std::map<std::string, toml::source_region> field_region;  ///< low, high, values[i] ...
  std::map<std::string, std::string> field_text;            ///< their TOML text as written
  std::map<std::string, std::int64_t> field_integer;        ///< the fields written as TOML integers
};

/// Reads one number field; a TOML integer stays exact in `text`.
bool read_number(const toml::table& t, const std::string& field, Entry& e, double& out, Problems& problems,
                 const std::string& source) {
  const toml::node* n = t.get(field);
  if (n == nullptr) {
    problems.add(e.region, source, e.label + ": missing '" + field + "' (a " + name(e.key.distribution.kind) + " needs " +
                                       [&] {
                                         std::string f;
                                         for (const std::string& x : fields_of(e.key.distribution.kind)) {
                                           if (x != "distribution") f += (f.empty() ? "" : ", ") + x;
                                         }
                                         return f;
                                       }() + ")");
    return false;
  }
  if (n->is_integer()) {
    out = static_cast<double>(n->as_integer()->get());
    e.field_text[field] = std::to_string(n->as_integer()->get());
    e.field_integer[field] = n->as_integer()->get();
  } else if (n->is_floating_point()) {
    out = n->as_floating_point()->get();
    e.field_text[field] = format_param(out);
  } else {
    problems.add(n->source(), source, e.label + "." + field + ": expected a number, got " + describe(*n));
    return false;
  }
  e.field_region[field] = n->source();
  if (!std::isfinite(out)) {
    problems.add(n->source(), source, e.label + "." + field + " = " + format_param(out) + ": must be finite");
    return false;
  }
  return true;
}

void read_entry(const std::string& path, const toml::table& t, const toml::source_region& region, const std::string& source,
                std::vector<Entry>& entries, bool& random, Problems& problems) {
  Entry e;
  e.key.path = path;
  e.key.stream = key_hash(path);
  e.key.where = where_of(source, region);
  e.label = "sweep.vary.\"" + path + "\"";
  e.region = region;
  const toml::node* dn = t.get("distribution");
  if (!dn->is_string()) {
    problems.add(dn->source(), source, e.label + ".distribution: expected a string naming the distribution, got " + describe(*dn));
    return;
  }
  const std::string dist = dn->as_string()->get();
  const auto it = std::find(kDistributions.begin(), kDistributions.end(), dist);
  if (it == kDistributions.end()) {
    problems.add(dn->source(), source,
                 e.label + ".distribution = \"" + dist + "\": unknown distribution" + suggest(dist, kDistributions));
    return;
  }
  Distribution& d = e.key.distribution;
  d.kind = static_cast<DistributionKind>(it - kDistributions.begin());
  random = random || d.kind != DistributionKind::kGrid;  // also when its fields are bad: `samples` is checked on it
  const std::vector<std::string> fields = fields_of(d.kind);
  bool ok = true;
  for (const auto& [k, v] : t) {
    const std::string f(k.str());
    if (std::find(fields.begin(), fields.end(), f) == fields.end()) {
      problems.add(k.source(), source, "unknown key '" + e.label + "." + f + "' for distribution \"" + dist + "\"" + suggest(f, fields));
      ok = false;
    }
  }
  if (d.kind == DistributionKind::kGrid) {
    const toml::node* vn = t.get("values");
    if (vn == nullptr) {
      problems.add(region, source, e.label + ": missing 'values' (a grid needs the list of values)");
      return;
    }
    const toml::array* a = vn->as_array();
    if (a == nullptr) {
      problems.add(vn->source(), source, e.label + ".values: expected an array of numbers, got " + describe(*vn));
      return;
    }
    if (a->empty()) {
      problems.add(vn->source(), source, e.label + ".values: a grid of zero values (the sweep would have no variant)");
      return;
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
      const toml::node& x = *a->get(i);
      const std::string field = "values[" + std::to_string(i) + "]";
      if (x.is_integer()) {
        d.values.emplace_back(static_cast<std::int64_t>(x.as_integer()->get()));
        e.field_text[field] = std::to_string(x.as_integer()->get());
      } else if (x.is_floating_point() && std::isfinite(x.as_floating_point()->get())) {
        d.values.emplace_back(x.as_floating_point()->get());
        e.field_text[field] = format_param(x.as_floating_point()->get());
      } else {
        problems.add(x.source(), source, e.label + "." + field + ": expected a finite number, got " + describe(x));
        ok = false;
        continue;
      }
      e.field_region[field] = x.source();
    }
  } else {
    if (d.kind == DistributionKind::kNormal) {
      ok = read_number(t, "mean", e, d.mean, problems, source) && ok;
      ok = read_number(t, "std", e, d.std, problems, source) && ok;
    }
    ok = read_number(t, "low", e, d.low, problems, source) && ok;
    ok = read_number(t, "high", e, d.high, problems, source) && ok;
    if (!ok) return;
    if (d.low > d.high) {
      problems.add(e.field_region["low"], source,
                   e.label + ": low = " + e.field_text["low"] + " > high = " + e.field_text["high"] + " (need low <= high)");
      return;
    }
    if (d.kind == DistributionKind::kLogUniform && !(d.low > 0.0)) {
      problems.add(e.field_region["low"], source, e.label + ".low = " + e.field_text["low"] + ": a log_uniform needs low > 0");
      return;
    }
    if (d.kind == DistributionKind::kNormal) {
      if (!(d.std > 0.0)) {
        problems.add(e.field_region["std"], source, e.label + ".std = " + e.field_text["std"] + ": must be > 0");
        return;
      }
      const double mass = normal_mass(d.mean, d.std, d.low, d.high);
      if (!(mass >= 0.01)) {
        char buf[160];
        std::snprintf(buf, sizeof buf, ": [low, high] holds %.3g %% of the normal's mass (at least 1 %% needed: widen it or use a uniform)",
                      100.0 * mass);
        problems.add(e.field_region["low"], source, e.label + buf);
        return;
      }
    }
  }
  if (ok) entries.push_back(std::move(e));
}

/// [sweep.vary]: a table holding `distribution` is one key's entry; any other table is a level of
/// a dotted key path (`plant.mismatch = {...}` and `"plant.mismatch" = {...}` are the same key).
void walk_vary(const toml::table& t, const std::string& prefix, const std::string& source, std::vector<Entry>& entries,
               bool& random, Problems& problems) {
  for (const auto& [k, v] : t) {
    const std::string path = prefix.empty() ? std::string(k.str()) : prefix + "." + std::string(k.str());
    const toml::table* sub = v.as_table();
    if (sub == nullptr) {
      problems.add(k.source(), source,
                   "sweep.vary.\"" + path + "\": expected a table { distribution = ..., ... }, got " + describe(v));
      continue;
    }
    if (sub->contains("distribution")) {
      read_entry(path, *sub, k.source(), source, entries, random, problems);
      continue;
    }
    bool has_field = sub->empty();
    for (const char* f : {"low", "high", "mean", "std", "values"}) has_field = has_field || sub->contains(f);
    if (has_field) {
      problems.add(k.source(), source,
                   "sweep.vary.\"" + path + "\": missing 'distribution'" + suggest("", kDistributions).substr(0));
      continue;
    }
    walk_vary(*sub, path, source, entries, random, problems);
  }
}

/// The integer field of [sweep] `key`, at least `min`, or nothing (the problem is recorded).
std::optional<std::int64_t> read_count(const toml::table& sweep, const std::string& key, std::int64_t min, const std::string& source,
                                       Problems& problems) {
  const toml::node* n = sweep.get(key);
  if (n == nullptr) return std::nullopt;
  if (!n->is_integer()) {
    problems.add(n->source(), source, "sweep." + key + ": expected an integer, got " + describe(*n));
    return std::nullopt;
  }
  const std::int64_t v = n->as_integer()->get();
  if (v < min) {
    problems.add(n->source(), source, "sweep." + key + " = " + std::to_string(v) + ": must be at least " + std::to_string(min));
    return std::nullopt;
  }
  return v;
}

/// The problems of loading with a probing override, blamed on the [sweep] entry: "--set k=v: msg"
/// becomes "file:line:col: sweep.vary."k".low: msg".
void blame(const ScenarioError& err, const std::string& arg, const std::string& where, const std::string& label, unsigned line,
           Problems& problems) {
  const std::string prefix = "--set " + arg + ": ";
  for (const std::string& p : err.problems()) {
    const std::string msg = p.rfind(prefix, 0) == 0 ? p.substr(prefix.size()) : p;
    problems.add_at(line, where + ": " + label + ": " + msg);
  }
}

std::string canonical_sweep_table(const SweepSpec& s) {
  std::ostringstream os;
  os << "\n[sweep]  # written by daectl sweep (docs/sweeps.md); worst and worst_metrics are not part of the identity\n";
  os << "seed    = " << s.seed << "\n";
  os << "samples = " << s.samples << "\n";
  os << "\n[sweep.vary]\n";
  for (const VariedKey& k : s.keys) {
    const Distribution& d = k.distribution;
    auto bound = [&](double v, std::int64_t i) { return d.integer ? format_param(i) : format_param(v); };
    os << "\"" << k.path << "\" = { distribution = \"" << name(d.kind) << "\"";
    if (d.kind == DistributionKind::kGrid) {
      os << ", values = [";
      for (std::size_t i = 0; i < d.values.size(); ++i) os << (i ? ", " : "") << format_param(d.values[i]);
      os << "]";
    } else {
      if (d.kind == DistributionKind::kNormal) os << ", mean = " << format_param(d.mean) << ", std = " << format_param(d.std);
      os << ", low = " << bound(d.low, d.int_low) << ", high = " << bound(d.high, d.int_high);
    }
    os << " }  # " << (d.integer ? "integer" : "real") << " key\n";
  }
  return os.str();
}

}  // namespace

std::vector<ParamValue> SweepSpec::parameters(std::uint64_t k) const {
  if (k >= variants) throw std::out_of_range("variant " + std::to_string(k) + " of a sweep of " + std::to_string(variants));
  const std::uint64_t sample = k % samples;
  std::uint64_t g = k / samples;
  std::vector<ParamValue> out(keys.size());
  // Grid keys row-major in file order: the last one varies fastest.
  for (std::size_t i = keys.size(); i-- > 0;) {
    const Distribution& d = keys[i].distribution;
    if (d.kind != DistributionKind::kGrid) continue;
    out[i] = d.values[g % d.values.size()];
    g /= d.values.size();
  }
  for (std::size_t i = 0; i < keys.size(); ++i) {
    const Distribution& d = keys[i].distribution;
    if (d.kind != DistributionKind::kGrid) out[i] = draw(d, seed, sample, keys[i].stream);
  }
  // A real key's grid value written as a TOML integer is still a real.
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (!keys[i].distribution.integer && std::holds_alternative<std::int64_t>(out[i])) out[i] = as_double(out[i]);
  }
  return out;
}

std::vector<std::string> SweepSpec::overrides(std::uint64_t k) const {
  std::vector<std::string> out = base_sets;
  const std::vector<ParamValue> p = parameters(k);
  for (std::size_t i = 0; i < keys.size(); ++i) out.push_back(keys[i].path + "=" + format_param(p[i]));
  return out;
}

scenario::Scenario SweepSpec::variant(std::uint64_t k, const std::vector<std::string>& extra) const {
  std::vector<std::string> all = overrides(k);
  all.insert(all.end(), extra.begin(), extra.end());
  return scenario::load_text(base_text, source, all);
}

std::string SweepSpec::variant_resolved(std::uint64_t k) const {
  return scenario::resolved_toml(variant(k), source + ", variant " + std::to_string(k) + " of its sweep");
}

SweepSpec load_spec(const std::filesystem::path& file, const std::vector<std::string>& sets) {
  return parse_spec(read_spec_file(file, "sweep spec"), file.string(), sets);
}

SweepSpec parse_spec(const std::string& text, const std::string& source, const std::vector<std::string>& sets) {
  toml::table root = parse_toml(text, source);
  SweepSpec s;
  s.source = source;
  s.text = text;
  s.sets = sets;
  Problems problems;
  const toml::node* sweep_node = root.get("sweep");
  if (sweep_node == nullptr || !sweep_node->is_table()) {
    throw ScenarioError({source + ": no [sweep] table: a sweep spec is a scenario file with a [sweep] table (docs/sweeps.md)"});
  }
  toml::table& sweep = *root.get("sweep")->as_table();
  // `--set sweep.seed=N` (samples, worst) changes the [sweep] table; every other --set is the base
  // scenario's. The values are checked here, so later messages about them name the argument.
  std::map<std::string, std::string> set_origin;
  for (const std::string& arg : sets) {
    if (arg.rfind("sweep.", 0) != 0) {
      s.base_sets.push_back(arg);
      continue;
    }
    const auto eq = arg.find('=');
    const std::string key = arg.substr(6, eq == std::string::npos ? std::string::npos : eq - 6);
    if (eq == std::string::npos || (key != "seed" && key != "samples" && key != "worst")) {
      problems.add_at(0, "--set " + arg + ": of the [sweep] table only sweep.seed, sweep.samples and sweep.worst can be set (key=integer)");
      continue;
    }
    const std::string text_value = arg.substr(eq + 1);
    const std::int64_t min = key == "samples" ? 1 : 0;
    std::size_t used = 0;
    long long v = -1;
    try {
      v = std::stoll(text_value, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != text_value.size() || v < min) {
      problems.add_at(0, "--set " + arg + ": sweep." + key + " must be an integer >= " + std::to_string(min) + ", got '" + text_value + "'");
      continue;
    }
    sweep.insert_or_assign(key, static_cast<std::int64_t>(v));
    set_origin[key] = arg;
  }
  // Where a [sweep] key is: its line, or the --set that gave it.
  const auto blame_key = [&](const std::string& key, const std::string& message) {
    if (const auto it = set_origin.find(key); it != set_origin.end()) problems.add_at(0, "--set " + it->second + ": " + message);
    else problems.add(sweep.get(key)->source(), source, message);
  };
  for (const auto& [k, v] : sweep) {
    const std::string key(k.str());
    if (std::find(kSweepKeys.begin(), kSweepKeys.end(), key) == kSweepKeys.end()) {
      problems.add(k.source(), source, "unknown key 'sweep." + key + "'" + suggest(key, kSweepKeys));
    }
  }
  // seed: required, so that the database and the docs always name it.
  if (!sweep.contains("seed")) problems.add(sweep.source(), source, "sweep: missing 'seed' (the sweep seed, an integer >= 0)");
  if (const auto seed = read_count(sweep, "seed", 0, source, problems)) s.seed = static_cast<std::uint64_t>(*seed);
  const auto samples = read_count(sweep, "samples", 1, source, problems);
  if (const auto worst = read_count(sweep, "worst", 0, source, problems)) s.worst = static_cast<std::uint64_t>(*worst);
  if (const toml::node* wm = sweep.get("worst_metrics")) {
    const toml::array* a = wm->as_array();
    if (a == nullptr || !a->is_homogeneous(toml::node_type::string)) {
      problems.add(wm->source(), source, "sweep.worst_metrics: expected an array of metric names (strings), got " + describe(*wm));
    } else {
      for (const toml::node& x : *a) s.worst_metrics.push_back(x.as_string()->get());
    }
  }
  if (s.worst > 0 && s.worst_metrics.empty()) {
    blame_key("worst", "sweep.worst = " + std::to_string(s.worst) + ": needs worst_metrics, the metrics whose worst variants are re-run");
  }
  std::vector<Entry> entries;
  bool random = false;
  const toml::node* vary = sweep.get("vary");
  if (vary == nullptr) {
    problems.add(sweep.source(), source, "sweep: missing 'vary' (a table [sweep.vary] with one distribution per varied key)");
  } else if (!vary->is_table()) {
    problems.add(vary->source(), source, "sweep.vary: expected a table, got " + describe(*vary));
  } else if (vary->as_table()->empty()) {
    problems.add(vary->source(), source, "sweep.vary: no varied key");
  } else {
    walk_vary(*vary->as_table(), "", source, entries, random, problems);
  }

  std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
    return std::pair(a.region.begin.line, a.region.begin.column) < std::pair(b.region.begin.line, b.region.begin.column);
  });
  long double grid = 1;
  for (const Entry& e : entries) {
    if (e.key.distribution.kind == DistributionKind::kGrid) grid *= static_cast<long double>(e.key.distribution.values.size());
  }
  if (random && !sweep.contains("samples")) {
    problems.add(sweep.source(), source, "sweep: missing 'samples' (the number of Monte Carlo samples of the random keys)");
  }
  if (!random && samples && *samples != 1 && problems.empty()) {  // (a bad entry may be the random one)
    blame_key("samples",
              "sweep.samples = " + std::to_string(*samples) + ": every key is a grid, so every sample would be the same run (omit samples)");
  }
  s.samples = samples ? static_cast<std::uint64_t>(*samples) : 1;
  s.grid_points = static_cast<std::uint64_t>(grid);
  if (grid * static_cast<long double>(s.samples) > 1e9L) {
    problems.add(sweep.source(), source, "sweep: more than 10^9 variants");
  }
  s.variants = s.grid_points * s.samples;
  // The entries read so far are checked against the scenario even when other problems were
  // found: every problem is reported at once.

  // The base scenario: the file without [sweep]. The blanked lines must leave exactly the rest.
  s.base_text = blank_table_lines(text, "sweep");
  {
    toml::table base;
    try {
      base = toml::parse(std::string_view(s.base_text), std::string_view(source));
    } catch (const toml::parse_error&) {
    }
    toml::table expected = root;
    expected.erase("sweep");
    if (base != expected) {
      throw ScenarioError({where_of(source, sweep.source()) +
                           ": sweep: write the sweep as [sweep] and [sweep.vary] table headers (not as dotted keys or inline tables), "
                           "after the scenario's own keys"});
    }
  }
  scenario::Scenario base;
  try {
    base = scenario::load_text(s.base_text, source, s.base_sets);
  } catch (const ScenarioError& err) {  // the base scenario itself is bad: nothing to check the keys against
    for (const std::string& p : err.problems()) problems.add_at(0, p);
    problems.throw_if_any();
  }

  // Every key against the scenario: the loader checks the key and each value alone; the resolved
  // scenario of the first probe tells the key's type.
  for (Entry& e : entries) {
    Distribution& d = e.key.distribution;
    std::vector<std::string> fields;
    if (d.kind == DistributionKind::kGrid) {
      for (std::size_t i = 0; i < d.values.size(); ++i) fields.push_back("values[" + std::to_string(i) + "]");
    } else {
      fields = {"low", "high"};
    }
    bool first = true;
    for (const std::string& f : fields) {
      const std::string arg = e.key.path + "=" + e.field_text[f];
      std::vector<std::string> overrides = s.base_sets;
      overrides.push_back(arg);
      const toml::source_region& r = e.field_region[f];
      try {
        const scenario::Scenario probe = scenario::load_text(s.base_text, source, overrides);
        if (!first) continue;
        first = false;
        const std::string resolved = scenario::resolved_toml(probe, source);
        const toml::table t = toml::parse(std::string_view(resolved), std::string_view("resolved"));
        const toml::node* n = t.at_path(e.key.path).node();
        if (n != nullptr && n->is_integer()) {
          d.integer = true;
        } else if (n == nullptr || !n->is_floating_point()) {
          problems.add(e.region, source,
                       e.label + ": '" + e.key.path + "' is " + (n == nullptr ? std::string("not a key of the resolved scenario") : describe(*n)) +
                           ": only real and integer keys can vary");
          break;
        }
      } catch (const ScenarioError& err) {
        // An unknown key or a key of another type (an array): the key itself, not this value.
        const bool unknown = first && err.problems().size() == 1 &&
                             (err.problems().front().find("unknown key '" + e.key.path + "'") != std::string::npos ||
                              err.problems().front().find(": expected an array") != std::string::npos);
        if (unknown) {  // the key itself, not this value: blamed on the key, once
          blame(err, arg, e.key.where, e.label, e.region.begin.line, problems);
          break;
        }
        blame(err, arg, where_of(source, r), e.label + "." + f, r.begin.line, problems);
      }
    }
    if (d.integer && d.kind != DistributionKind::kGrid && e.field_integer.contains("low") && e.field_integer.contains("high")) {
      // The bounds were checked as integers by the loader (an integer key refuses 1.5).
      d.int_low = e.field_integer["low"];
      d.int_high = e.field_integer["high"];
      if (d.kind == DistributionKind::kLogUniform && d.low < 1.0) {
        problems.add(e.field_region["low"], source, e.label + ".low = " + e.field_text["low"] + ": an integer log_uniform needs low >= 1");
      }
    }
  }
  problems.throw_if_any();
  for (Entry& e : entries) s.keys.push_back(std::move(e.key));
  s.resolved = scenario::resolved_toml(base, "the base scenario of a sweep spec") + canonical_sweep_table(s);
  return s;
}

}  // namespace daectl::sweep
