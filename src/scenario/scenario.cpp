// Scenario files: TOML -> key tables -> experiment struct, and back (src/scenario/scenario.hpp).
#include "scenario/scenario.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <functional>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <toml++/toml.h>
#include <utility>

#include "daectl/version.hpp"
#include "harness/arm_schema.hpp"
#include "harness/delta_schema.hpp"
#include "harness/pkm_schema.hpp"

namespace daectl::scenario {

ScenarioError::ScenarioError(std::vector<std::string> problems)
    : std::runtime_error(problems.empty() ? std::string("invalid scenario") : problems.front()),
      problems_(std::move(problems)) {}

namespace {

using harness::Key;
using harness::Kind;
using harness::Schema;
using harness::Section;
using harness::Value;
using harness::ValueType;

std::string join_path(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      const bool same = std::tolower(static_cast<unsigned char>(a[i - 1])) == std::tolower(static_cast<unsigned char>(b[j - 1]));
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (same ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// "; did you mean 'x'?" for the nearest candidate within reach, else the list of valid names.
std::string suggestion(const std::string& name, const std::vector<std::string>& candidates, const std::string& prefix) {
  const std::string* best = nullptr;
  std::size_t best_distance = 0;
  for (const std::string& c : candidates) {
    const std::size_t d = edit_distance(name, c);
    if (best == nullptr || d < best_distance) {
      best = &c;
      best_distance = d;
    }
  }
  if (best != nullptr && best_distance <= std::max<std::size_t>(2, std::max(name.size(), best->size()) / 3)) {
    return "; did you mean '" + join_path(prefix, *best) + "'?";
  }
  std::string all;
  for (const std::string& c : candidates) all += (all.empty() ? "" : ", ") + c;
  return candidates.empty() ? std::string("; nothing is valid here") : "; valid here: " + all;
}

std::string describe_node(const toml::node& n) {
  std::ostringstream os;
  if (n.is_string()) os << "string \"" << n.as_string()->get() << "\"";
  else if (n.is_integer()) os << "integer " << n.as_integer()->get();
  else if (n.is_floating_point()) os << "real " << harness::format_real(n.as_floating_point()->get());
  else if (n.is_boolean()) os << "boolean " << (n.as_boolean()->get() ? "true" : "false");
  else if (n.is_table()) os << "a table";
  else if (n.is_array()) os << "an array of " << n.as_array()->size();
  else os << "a date/time";
  return os.str();
}

/// Collects problems with their place: file:line:column, or the --set argument that made the node.
class Diagnostics {
 public:
  Diagnostics(std::string source, std::map<std::string, std::string> set_origin)
      : source_(std::move(source)), set_origin_(std::move(set_origin)) {}

  void add(const toml::source_region& where, const std::string& path, const std::string& message) {
    std::string place;
    // A value given by --set was parsed from its own one-line document: its region is line 1 of
    // "--set", not of the scenario file, so name the argument.
    const bool from_set = where.path && *where.path == "--set";
    if (where.begin.line > 0 && !from_set) {
      place = source_ + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column);
    } else {
      place = "--set";
      for (const auto& [p, arg] : set_origin_) {
        if (p == path || p.rfind(path + ".", 0) == 0 || p.rfind(path + "[", 0) == 0 || path.rfind(p, 0) == 0) {
          place = "--set " + arg;
          break;
        }
      }
    }
    problems_.emplace_back(where.begin.line > 0 && !from_set ? where.begin.line : 0u, place + ": " + message);
  }
  void add_plain(const std::string& message) { problems_.emplace_back(0u, source_ + ": " + message); }

  void throw_if_any() {
    if (problems_.empty()) return;
    std::stable_sort(problems_.begin(), problems_.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
    std::vector<std::string> out;
    for (auto& p : problems_) out.push_back(std::move(p.second));
    throw ScenarioError(std::move(out));
  }

 private:
  std::string source_;
  std::map<std::string, std::string> set_origin_;
  std::vector<std::pair<unsigned, std::string>> problems_;
};

/// A node's value as the key's type, or nothing (the problem is reported).
template <class Exp>
std::optional<Value> read_key(const Key<Exp>& key, const toml::node& n, const std::string& path, Diagnostics& diag) {
  auto type_error = [&](const std::string& expected) {
    diag.add(n.source(), path, path + ": expected " + expected + ", got " + describe_node(n));
    return std::optional<Value>{};
  };
  auto number = [](const toml::node& x, double& out) {
    if (x.is_floating_point()) out = x.as_floating_point()->get();
    else if (x.is_integer()) out = static_cast<double>(x.as_integer()->get());
    else return false;
    return true;
  };
  auto check_range = [&](double v, const std::string& what) {
    if (key.range.contains(v)) return true;
    diag.add(n.source(), path,
             what + " = " + harness::format_real(v) + ": out of range, allowed " + harness::describe(key.range) +
                 (key.unit.empty() ? "" : " [" + key.unit + "]"));
    return false;
  };
  switch (key.type) {
    case ValueType::kReal: {
      double v = 0.0;
      if (!number(n, v)) return type_error("a real number");
      if (!check_range(v, path)) return {};
      return Value(v);
    }
    case ValueType::kInteger: {
      if (!n.is_integer()) return type_error("an integer");
      const auto v = n.as_integer()->get();
      if (!check_range(static_cast<double>(v), path)) return {};
      return Value(static_cast<std::int64_t>(v));
    }
    case ValueType::kBoolean:
      if (!n.is_boolean()) return type_error("true or false");
      return Value(n.as_boolean()->get());
    case ValueType::kString:
      if (!n.is_string()) return type_error("a string");
      return Value(n.as_string()->get());
    case ValueType::kChoice: {
      std::string all;
      for (const std::string& c : key.choices) all += (all.empty() ? "" : ", ") + c;
      if (!n.is_string()) return type_error("one of the strings " + all);
      const std::string v = n.as_string()->get();
      if (std::find(key.choices.begin(), key.choices.end(), v) == key.choices.end()) {
        diag.add(n.source(), path, path + " = \"" + v + "\": not a valid choice" + suggestion(v, key.choices, "") +
                                       " (allowed: " + all + ")");
        return {};
      }
      return Value(v);
    }
    case ValueType::kRealVector: {
      const std::string expected = "an array of " + std::to_string(key.size) + " real numbers";
      const toml::array* a = n.as_array();
      if (a == nullptr || a->size() != static_cast<std::size_t>(key.size)) return type_error(expected);
      std::vector<double> out(a->size());
      bool ok = true;
      for (std::size_t i = 0; i < a->size(); ++i) {
        if (!number(*a->get(i), out[i])) return type_error(expected);
        ok = check_range(out[i], path + "[" + std::to_string(i) + "]") && ok;
      }
      if (!ok) return {};
      return Value(std::move(out));
    }
  }
  return {};
}

/// Names valid in the table at `path` besides the keys of its own kind: the selector and the
/// first segment of every section below it.
template <class Exp>
std::vector<std::string> child_sections(const Schema<Exp>& schema, const std::string& path) {
  std::vector<std::string> out;
  const std::string prefix = path.empty() ? "" : path + ".";
  for (const Section<Exp>& s : schema.sections) {
    if (s.path.empty() || s.path.rfind(prefix, 0) != 0 || s.path == path) continue;
    const std::string rest = s.path.substr(prefix.size());
    const std::string first = rest.substr(0, rest.find('.'));
    if (std::find(out.begin(), out.end(), first) == out.end()) out.push_back(first);
  }
  return out;
}

template <class Exp>
const Section<Exp>* section_at(const Schema<Exp>& schema, const std::string& path) {
  for (const Section<Exp>& s : schema.sections) {
    if (s.path == path) return &s;
  }
  return nullptr;
}

/// Reads one table of a section (item: the array element of a repeated section).
template <class Exp>
void read_table(const Section<Exp>& section, const toml::table& table, const std::string& path, std::size_t item,
                const Schema<Exp>& schema, Exp& e, Diagnostics& diag) {
  const Kind<Exp>* kind = section.kinds.empty() ? nullptr : &section.kinds.front();
  if (!section.selector.empty()) {
    if (const toml::node* sel = table.get(section.selector)) {
      const std::string sel_path = join_path(path, section.selector);
      std::vector<std::string> names;
      for (const Kind<Exp>& k : section.kinds) names.push_back(k.name);
      if (!sel->is_string()) {
        diag.add(sel->source(), sel_path, sel_path + ": expected a string naming the kind, got " + describe_node(*sel));
        return;
      }
      const std::string want = sel->as_string()->get();
      kind = section.find_kind(want);
      if (kind == nullptr) {
        std::string all;
        for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
        diag.add(sel->source(), sel_path,
                 sel_path + " = \"" + want + "\": unknown " + section.category + " kind" + suggestion(want, names, "") +
                     " (allowed: " + all + ")");
        return;
      }
      kind->select(e);
    } else {
      kind = section.selected_kind(e);  // the default kind
    }
  }
  std::vector<std::string> valid = child_sections(schema, path);
  if (!section.selector.empty()) valid.push_back(section.selector);
  if (kind != nullptr) {
    for (const Key<Exp>& k : kind->keys) valid.push_back(k.name);
  }
  for (auto&& [name, node] : table) {
    const std::string key_name(name.str());
    const std::string key_path = join_path(path, key_name);
    if (key_name == section.selector) continue;
    const Key<Exp>* key = nullptr;
    if (kind != nullptr) {
      for (const Key<Exp>& k : kind->keys) {
        if (k.name == key_name) key = &k;
      }
    }
    if (key != nullptr) {
      if (auto v = read_key(*key, node, key_path, diag)) key->set(e, item, *v);
      continue;
    }
    const auto children = child_sections(schema, path);
    if (std::find(children.begin(), children.end(), key_name) != children.end()) continue;  // read as its own section
    std::string context = kind != nullptr && !section.selector.empty()
                              ? " (" + section.category + " kind \"" + kind->name + "\")"
                              : std::string();
    diag.add(name.source(), key_path, "unknown key '" + key_path + "'" + context + suggestion(key_name, valid, path));
  }
}

/// Unknown names in tables that hold only sections (e.g. `disturbance`).
template <class Exp>
void check_intermediate(const toml::table& table, const std::string& path, const Schema<Exp>& schema, Diagnostics& diag) {
  const auto children = child_sections(schema, path);
  for (auto&& [name, node] : table) {
    const std::string key_name(name.str());
    const std::string key_path = join_path(path, key_name);
    if (std::find(children.begin(), children.end(), key_name) == children.end()) {
      diag.add(name.source(), key_path, "unknown key '" + key_path + "'" + suggestion(key_name, children, path));
    } else if (section_at(schema, key_path) == nullptr) {
      if (const toml::table* t = node.as_table()) check_intermediate(*t, key_path, schema, diag);
      else diag.add(node.source(), key_path, key_path + ": expected a table, got " + describe_node(node));
    }
  }
}

template <class Exp>
Exp load_with(const Schema<Exp>& schema, const toml::table& root, Diagnostics& diag) {
  Exp e{};
  for (const Section<Exp>& section : schema.sections) {
    if (section.path.empty()) {
      read_table(section, root, "", 0, schema, e, diag);
      continue;
    }
    // Walk to the section's node; a missing one keeps the defaults.
    const toml::node* node = &root;
    std::string walked;
    bool ok = true;
    std::istringstream segments(section.path);
    for (std::string seg; std::getline(segments, seg, '.');) {
      const toml::table* t = node->as_table();
      const toml::node* next = t != nullptr ? t->get(seg) : nullptr;
      walked = join_path(walked, seg);
      if (next == nullptr) {
        ok = false;
        break;
      }
      node = next;
    }
    if (!ok) continue;
    if (!section.repeated) {
      if (const toml::table* t = node->as_table()) read_table(section, *t, section.path, 0, schema, e, diag);
      else diag.add(node->source(), section.path, section.path + ": expected a table [" + section.path + "], got " + describe_node(*node));
      continue;
    }
    const toml::array* a = node->as_array();
    if (a == nullptr || !a->is_array_of_tables()) {
      diag.add(node->source(), section.path,
               section.path + ": expected an array of tables [[" + section.path + "]], got " + describe_node(*node));
      continue;
    }
    if (a->size() > section.max_items) {
      diag.add(node->source(), section.path,
               section.path + ": " + std::to_string(a->size()) + " entries, at most " + std::to_string(section.max_items) + " allowed");
      continue;
    }
    section.resize(e, a->size());
    for (std::size_t i = 0; i < a->size(); ++i) {
      read_table(section, *a->get(i)->as_table(), section.path + "[" + std::to_string(i) + "]", i, schema, e, diag);
    }
  }
  // Tables that hold only sections.
  for (auto&& [name, node] : root) {
    const std::string key_name(name.str());
    if (section_at(schema, key_name) == nullptr && node.is_table()) {
      const auto children = child_sections(schema, "");
      if (std::find(children.begin(), children.end(), key_name) != children.end()) {
        check_intermediate(*node.as_table(), key_name, schema, diag);
      }
    }
  }
  return e;
}

template <class Exp>
void write_with(const Schema<Exp>& schema, const Exp& e, std::ostream& os) {
  auto write_keys = [&](const Section<Exp>& section, const Kind<Exp>& kind, std::size_t item) {
    std::size_t width = section.selector.size();
    for (const Key<Exp>& k : kind.keys) width = std::max(width, k.name.size());
    if (!section.selector.empty()) {
      os << std::left << std::setw(static_cast<int>(width)) << section.selector << " = \"" << kind.name << "\"\n";
    }
    for (const Key<Exp>& k : kind.keys) {
      const std::string value = harness::format_value(k.get(e, item));
      os << std::left << std::setw(static_cast<int>(width)) << k.name << " = " << value;
      os << "  # " << (k.unit.empty() ? "" : "[" + k.unit + "] ") << k.doc << "\n";
    }
  };
  for (const Section<Exp>& section : schema.sections) {
    const std::size_t n = section.repeated ? section.items(e) : 1;
    for (std::size_t item = 0; item < n; ++item) {
      if (!section.path.empty()) {
        os << "\n" << (section.repeated ? "[[" : "[") << section.path << (section.repeated ? "]]" : "]") << "  # "
           << section.doc << "\n";
      }
      write_keys(section, *section.selected_kind(e), item);
    }
  }
}

template <class Exp>
void list_with(const Schema<Exp>& schema, std::ostream& os, bool markdown) {
  Exp e{};
  for (const Section<Exp>& section : schema.sections) {
    if (section.repeated) section.resize(e, 1);
    for (const Kind<Exp>& kind : section.kinds) {
      Exp ek = e;
      kind.select(ek);
      const std::string where = section.path.empty() ? "top level" : (section.repeated ? "[[" + section.path + "]]" : "[" + section.path + "]");
      const std::string title = section.category + " `" + kind.name + "`";
      if (markdown) {
        os << "\n#### " << title << ": " << where;
        if (!section.selector.empty()) os << ", `" << section.selector << " = \"" << kind.name << "\"`";
        os << "\n\n" << (kind.doc.empty() ? section.doc : kind.doc) << ".\n\n";
        os << "| key | type | default | unit | allowed | meaning |\n|---|---|---|---|---|---|\n";
      } else {
        os << "\n" << section.category << " " << kind.name << "  (" << where;
        if (!section.selector.empty()) os << ", " << section.selector << " = \"" << kind.name << "\"";
        os << ")\n  " << (kind.doc.empty() ? section.doc : kind.doc) << "\n";
      }
      for (const Key<Exp>& k : kind.keys) {
        std::string type = harness::describe(k.type);
        if (k.type == ValueType::kRealVector) {
          type += '[';  // appended piecewise: "[" + to_string(...) trips GCC 12's -Wrestrict false positive
          type += std::to_string(k.size);
          type += ']';
        }
        std::string allowed;
        if (k.type == ValueType::kChoice) {
          for (const std::string& c : k.choices) allowed += (allowed.empty() ? "" : " | ") + c;
        } else if (k.type == ValueType::kReal || k.type == ValueType::kInteger || k.type == ValueType::kRealVector) {
          allowed = harness::describe(k.range);
        }
        const std::string def = harness::format_value(k.get(ek, 0));
        if (markdown) {
          auto escape = [](const std::string& s) {
            std::string out;
            for (char c : s) out += (c == '|') ? std::string("\\|") : std::string(1, c);
            return out;
          };
          os << "| `" << k.name << "` | " << type << " | `" << def << "` | " << k.unit << " | " << escape(allowed) << " | "
             << escape(k.doc) << " |\n";
        } else {
          os << "  " << std::left << std::setw(32) << k.name << std::setw(10) << type << " default " << def
             << (k.unit.empty() ? "" : " [" + k.unit + "]") << (allowed.empty() ? "" : "  allowed " + allowed) << "\n"
             << "      " << k.doc << "\n";
        }
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// The model registry: one entry per model. Adding a model (the PKM, the arm): its experiment
// struct (an alternative of Experiment), its schema and harness::run overload, and one line in
// models() below.
struct ModelEntry {
  std::string name;
  std::string doc;
  std::function<Experiment(const toml::table&, Diagnostics&)> load;
  std::function<void(const Experiment&, std::ostream&)> write;
  std::function<void(std::ostream&, bool)> list;
  /// The key path that sets a library field `member` (from a library message
  /// "Struct.member = ...") in the chosen kinds, or "" when no key or several match.
  std::function<std::string(const Experiment&, const std::string&)> key_for_field;
};

/// The key of the chosen kinds that sets a library field: its name is the field's name, or the
/// field's name followed by a unit suffix (`duration` -> `duration_s`, `c1` -> `c1_per_s`).
/// Only an unambiguous match counts; a repeated section gives its path without an index.
template <class Exp>
std::string key_for_field(const Schema<Exp>& schema, const Exp& e, const std::string& member) {
  std::vector<std::string> found;
  for (const Section<Exp>& section : schema.sections) {
    const Kind<Exp>* kind = section.selected_kind(e);
    if (kind == nullptr) continue;
    for (const Key<Exp>& k : kind->keys) {
      if (k.name == member || k.name.rfind(member + "_", 0) == 0) found.push_back(join_path(section.path, k.name));
    }
  }
  return found.size() == 1 ? found.front() : std::string();
}

template <class Exp>
ModelEntry model_entry(const Schema<Exp>& (*schema)()) {
  return ModelEntry{schema().model, schema().doc,
                    [schema](const toml::table& t, Diagnostics& d) { return Experiment(load_with(schema(), t, d)); },
                    [schema](const Experiment& x, std::ostream& os) { write_with(schema(), std::get<Exp>(x), os); },
                    [schema](std::ostream& os, bool md) { list_with(schema(), os, md); },
                    [schema](const Experiment& x, const std::string& member) {
                      return key_for_field(schema(), std::get<Exp>(x), member);
                    }};
}

const std::vector<ModelEntry>& models() {
  static const std::vector<ModelEntry> entries = {
      model_entry(&harness::delta_schema),
      model_entry(&harness::pkm_schema),
      model_entry(&harness::arm_schema),
  };
  return entries;
}

/// Applies `key.path=value` to the tree; the value is TOML (a number, true/false, an array, a
/// quoted string) or else taken as a bare string. `a.b[1].c` addresses an array of tables.
void apply_override(toml::table& root, const std::string& arg, std::map<std::string, std::string>& origin,
                    std::vector<std::string>& problems) {
  const auto eq = arg.find('=');
  if (eq == std::string::npos || eq == 0) {
    problems.push_back("--set " + arg + ": expected key.path=value");
    return;
  }
  const std::string path = arg.substr(0, eq);
  const std::string text = arg.substr(eq + 1);
  std::vector<std::pair<std::string, long>> segments;  // name, array index (-1: none)
  std::istringstream in(path);
  for (std::string seg; std::getline(in, seg, '.');) {
    long index = -1;
    if (const auto br = seg.find('['); br != std::string::npos) {
      if (seg.back() != ']') {
        problems.push_back("--set " + arg + ": malformed index in '" + seg + "'");
        return;
      }
      try {
        index = std::stol(seg.substr(br + 1, seg.size() - br - 2));
      } catch (const std::exception&) {
        problems.push_back("--set " + arg + ": malformed index in '" + seg + "'");
        return;
      }
      seg = seg.substr(0, br);
    }
    const bool valid = !seg.empty() && std::all_of(seg.begin(), seg.end(), [](char c) {
      return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
    });
    if (!valid || index < -1) {
      problems.push_back("--set " + arg + ": malformed key path '" + path + "'");
      return;
    }
    segments.emplace_back(seg, index);
  }
  if (segments.empty() || segments.back().second >= 0) {
    problems.push_back("--set " + arg + ": the key path must end in a key");
    return;
  }
  toml::table* table = &root;
  for (std::size_t i = 0; i + 1 < segments.size(); ++i) {
    const auto& [name, index] = segments[i];
    toml::node* next = table->get(name);
    if (index < 0) {
      if (next == nullptr) next = &table->insert_or_assign(name, toml::table{}).first->second;
      table = next->as_table();
    } else {
      if (next == nullptr) next = &table->insert_or_assign(name, toml::array{}).first->second;
      toml::array* a = next->as_array();
      if (a != nullptr && static_cast<std::size_t>(index) == a->size()) a->push_back(toml::table{});
      table = a != nullptr && static_cast<std::size_t>(index) < a->size() ? a->get(static_cast<std::size_t>(index))->as_table()
                                                                           : nullptr;
    }
    if (table == nullptr) {
      problems.push_back("--set " + arg + ": '" + name + (index >= 0 ? "[" + std::to_string(index) + "]" : "") +
                         "' is not a table in the scenario");
      return;
    }
  }
  toml::table parsed;
  try {
    const std::string doc = "v = " + text;
    parsed = toml::parse(std::string_view(doc), std::string_view("--set"));
  } catch (const toml::parse_error&) {
    parsed = toml::table{};
    parsed.insert_or_assign("v", text);  // a bare word: a string (its type is then checked like any value)
  }
  toml::node* value = parsed.get("v");
  if (value == nullptr || parsed.size() != 1) {
    problems.push_back("--set " + arg + ": cannot parse the value '" + text + "'");
    return;
  }
  const std::string last = segments.back().first;
  value->visit([&](auto& v) { table->insert_or_assign(last, std::move(v)); });  // v: a node of `parsed`, not used again
  // A node made by --set has no source line: Diagnostics names the argument instead.
  std::string dotted;
  for (const auto& [name, index] : segments) {
    dotted = join_path(dotted, name) + (index >= 0 ? "[" + std::to_string(index) + "]" : "");
  }
  origin[dotted] = arg;
}

/// A message of the library's validation ("DntsmcGains.k = ...: must be ...", or the harness's
/// "plant.mismatch = ...") blamed on the scenario key that sets the field: at the key's line,
/// or on its --set argument, or (a default) on the file with the key named.
void report_validation_error(const std::string& message, const ModelEntry& entry, const Experiment& e, const toml::table& root,
                             Diagnostics& diag) {
  std::string key;
  const auto dot = message.find('.');
  const auto end = message.find_first_of(" :=[");
  if (dot != std::string::npos && end != std::string::npos && dot < end) {
    const std::string owner = message.substr(0, dot), member = message.substr(dot + 1, end - dot - 1);
    if (!owner.empty() && std::isupper(static_cast<unsigned char>(owner.front()))) {
      key = entry.key_for_field(e, member);  // a library struct's field
    } else {
      key = message.substr(0, end);  // already a scenario key path
    }
  } else if (end != std::string::npos) {
    key = entry.key_for_field(e, message.substr(0, end));  // a top-level key such as `name`
  }
  if (key.empty()) {
    diag.add_plain(message);
    return;
  }
  const toml::node* node = root.at_path(key).node();
  if (node == nullptr) {
    diag.add_plain(key + " (not given: its default): " + message);
    return;
  }
  const bool same = message.rfind(key, 0) == 0;
  diag.add(node->source(), key, same ? message : key + ": " + message);
}

Scenario load_table(toml::table& root, const std::string& source, const std::vector<std::string>& overrides) {
  std::map<std::string, std::string> origin;
  std::vector<std::string> problems;
  for (const std::string& arg : overrides) apply_override(root, arg, origin, problems);
  if (!problems.empty()) throw ScenarioError(problems);
  Diagnostics diag(source, origin);

  std::string model = "delta";
  const toml::table* plant = root["plant"].as_table();
  const toml::node* model_node = plant != nullptr ? plant->get("model") : nullptr;
  if (model_node != nullptr) {
    if (!model_node->is_string()) {
      diag.add(model_node->source(), "plant.model", "plant.model: expected a string naming the model, got " + describe_node(*model_node));
      diag.throw_if_any();
    }
    model = model_node->as_string()->get();
  }
  const ModelEntry* entry = nullptr;
  std::vector<std::string> names;
  for (const ModelEntry& m : models()) {
    names.push_back(m.name);
    if (m.name == model) entry = &m;
  }
  if (entry == nullptr) {
    std::string all;
    for (const std::string& n : names) all += (all.empty() ? "" : ", ") + n;
    diag.add(model_node->source(), "plant.model",
             "plant.model = \"" + model + "\": unknown model" + suggestion(model, names, "") + " (registered: " + all + ")");
    diag.throw_if_any();
  }
  Scenario s{entry->name, entry->load(root, diag)};
  diag.throw_if_any();
  try {
    std::visit([](const auto& e) { harness::validate(e); }, s.experiment);
  } catch (const std::exception& ex) {  // invalid_argument, or a domain_error of a model's check
    report_validation_error(ex.what(), *entry, s.experiment, root, diag);
  }
  diag.throw_if_any();
  return s;
}

/// Refuses, before toml++ sees it, text on which toml++ 3.3 (Debian 12) runs into undefined
/// behaviour: a non-ASCII code point where the parser asks whether it is whitespace reaches a
/// __builtin_unreachable in its Unicode tables (marzer/tomlplusplus#295 and #190, fixed after
/// 3.3; found by tests/fuzz/fuzz_scenario). TOML allows non-ASCII only inside strings and
/// comments, so a non-ASCII byte anywhere else is a syntax error said here; inside a multi-line
/// basic string, the character after a backslash and the first one after a line-ending
/// backslash (both tested for whitespace by toml++) must be ASCII too. A quote opens a string
/// only where TOML can have one: in a key at the start of a line or after [ { , . and in a value
/// after = [ , or a line break in an array; elsewhere, as in `6"é"` or `0.'''é`, toml++ reads it
/// as part of a bare token and tests the characters after it. Everything else is left to toml++.
void check_code_points(std::string_view text, const std::string& source) {
  std::size_t i = 0;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") i = 3;  // a UTF-8 byte-order mark, which toml++ skips
  unsigned line = 1, column = 1;  // column in code points, as toml++ counts
  auto refuse = [&](const std::string& what) {
    std::ostringstream os;
    os << source << ":" << line << ":" << column << ": TOML syntax error: " << what << " (byte 0x" << std::hex
       << std::setw(2) << std::setfill('0') << static_cast<unsigned>(static_cast<unsigned char>(text[i])) << ")";
    throw ScenarioError({os.str()});
  };
  auto advance = [&] {
    if (text[i] == '\n') {
      ++line;
      column = 1;
    } else if ((static_cast<unsigned char>(text[i]) & 0xC0) != 0x80) {
      ++column;  // not a UTF-8 continuation byte
    }
    ++i;
  };
  auto at = [&](std::string_view s) { return text.substr(i, s.size()) == s; };
  auto ascii = [&] { return static_cast<unsigned char>(text[i]) < 0x80; };
  char before = '\n';  // the last character outside strings and comments other than space and tab
  bool value = false;  // in a value (after '=', in an array) rather than in a key or a table header
  std::string open;    // the arrays ('a') and inline tables ('t') the position is in
  while (i < text.size()) {
    const bool string_may_start = std::string_view(value ? "=[,\n" : "\n[{,.").find(before) != std::string_view::npos;
    if (text[i] != ' ' && text[i] != '\t' && text[i] != '#') before = text[i];
    const char c = text[i];
    if (c == '=' && !value) {
      value = true;
    } else if (c == '[' && value) {
      open += 'a';
    } else if (c == ']' && !open.empty() && open.back() == 'a') {
      open.pop_back();
    } else if (c == '{' && value) {
      open += 't';
      value = false;
    } else if (c == '}' && !open.empty() && open.back() == 't') {
      open.pop_back();
      value = true;
    } else if (c == ',' && !open.empty()) {
      value = open.back() == 'a';
    } else if (c == '\n') {
      value = !open.empty() && open.back() == 'a';
    }
    if (text[i] == '#') {  // a comment, to the end of the line
      while (i < text.size() && text[i] != '\n') advance();
    } else if (string_may_start && (at(R"(""")") || at("'''"))) {  // a multi-line string
      const std::string_view delimiter = text.substr(i, 3);
      const bool basic = delimiter[0] == '"';
      for (int k = 0; k < 3; ++k) advance();
      while (i < text.size() && !at(delimiter)) {
        if (basic && text[i] == '\\') {
          advance();
          if (i < text.size() && !ascii()) {  // toml++ asks whether it is whitespace (a line-ending backslash)
            refuse("a non-ASCII character after a backslash in a multi-line string");
          }
          std::size_t j = i;
          while (j < text.size() && (text[j] == ' ' || text[j] == '\t' || text[j] == '\r')) ++j;
          if (j < text.size() && text[j] == '\n') {  // a line-ending backslash: whitespace is trimmed
            while (i < text.size() && (text[i] == ' ' || text[i] == '\t' || text[i] == '\r' || text[i] == '\n')) advance();
            if (i < text.size() && !ascii()) {
              refuse("a non-ASCII character after a line-ending backslash in a multi-line string (the TOML library "
                     "cannot read it; put the backslash after it or use an escape)");
            }
            continue;
          }
          if (i < text.size()) advance();  // the escaped character
          continue;
        }
        advance();
      }
      for (int k = 0; k < 3 && i < text.size(); ++k) advance();
      for (int k = 0; k < 2 && i < text.size() && text[i] == delimiter[0]; ++k) advance();  // up to two quotes of the content
    } else if (string_may_start && (text[i] == '"' || text[i] == '\'')) {  // a string on one line
      const char quote = text[i];
      advance();
      while (i < text.size() && text[i] != quote && text[i] != '\n') {
        if (quote == '"' && text[i] == '\\') advance();
        if (i < text.size() && text[i] != '\n') advance();
      }
      if (i < text.size() && text[i] == quote) advance();
    } else if (!ascii()) {
      refuse("a non-ASCII character outside a string or a comment");
    } else {
      advance();
    }
  }
}

std::string format_parse_error(const toml::parse_error& err, const std::string& source) {
  const auto& where = err.source();
  std::string file = where.path ? *where.path : source;
  return file + ":" + std::to_string(where.begin.line) + ":" + std::to_string(where.begin.column) +
         ": TOML syntax error: " + std::string(err.description());
}

}  // namespace

Scenario load(const std::filesystem::path& path, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) {
      root = toml::parse_file(path.string());  // cannot be read: toml++'s message, as always
    } else {
      std::ostringstream buffer;
      buffer << in.rdbuf();
      const std::string text = buffer.str();
      check_code_points(text, path.string());
      root = toml::parse(std::string_view(text), path.string());
    }
  } catch (const toml::parse_error& err) {
    throw ScenarioError({format_parse_error(err, path.string())});
  }
  return load_table(root, path.string(), overrides);
}

Scenario load_text(const std::string& text, const std::string& source, const std::vector<std::string>& overrides) {
  toml::table root;
  try {
    check_code_points(text, source);
    root = toml::parse(std::string_view(text), std::string_view(source));
  } catch (const toml::parse_error& err) {
    throw ScenarioError({format_parse_error(err, source)});
  }
  return load_table(root, source, overrides);
}

std::string resolved_toml(const Scenario& s, const std::string& origin) {
  std::ostringstream os;
  os << "# Resolved scenario written by daectl " << DAECTL_VERSION_STRING << " from " << origin
     << ": every key of the chosen kinds with its value.\n# `daectl run` of this file reproduces the run "
        "(docs/scenarios.md).\n\n";
  for (const ModelEntry& m : models()) {
    if (m.name == s.model) m.write(s.experiment, os);
  }
  // The model selector is a key of [plant]; written by the section writer.
  return os.str();
}

std::string run_name(const Scenario& s) {
  return std::visit([](const auto& e) { return e.run.name; }, s.experiment);
}

double duration(const Scenario& s) {
  return std::visit([](const auto& e) { return e.run.duration; }, s.experiment);
}

analysis::MetricSet run(const Scenario& s, const std::filesystem::path& out_dir, const harness::RunMonitor& monitor) {
  return std::visit([&](const auto& e) { return harness::run(e, out_dir, monitor); }, s.experiment);
}

void list(std::ostream& os, bool markdown) {
  for (const ModelEntry& m : models()) {
    if (markdown) os << "\n### model `" << m.name << "`\n\n" << m.doc << ".\n";
    else os << "model " << m.name << ": " << m.doc << "\n";
    m.list(os, markdown);
  }
}

}  // namespace daectl::scenario
