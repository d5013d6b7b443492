// compare_csv: compares a CSV produced by an example with a stored reference, column by
// column, with per-column tolerances (never bitwise; docs/design.md §6 layer 4).
//
// usage: compare_csv REFERENCE ACTUAL [--default RTOL:ATOL] [--tol COLUMN=RTOL:ATOL]...
//                    [--at-most COLUMN=RTOL:ATOL]... [--ignore COLUMN]... [--rows NAME,...]
// A value passes if |actual - reference| <= atol + rtol |reference| (NaN equals NaN); an
// --at-most column (a work counter such as IDA steps, where less is never a regression) passes
// if actual <= reference + atol + rtol |reference|.
// A column with a cell that is not a number (a run's name, e.g. `controller`) is compared as
// text: the strings must be equal, tolerances do not apply (--ignore does).
// --rows keeps only the reference rows whose first cell is one of the names, in the order
// given (a run of one controller against a stored table of several).
// Exit status: 0 all values within tolerance, 1 a mismatch (every one is listed), 2 usage or
// file errors.
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

namespace {

struct Cell {
  std::string text;
  double value = 0.0;
  bool numeric = false;
};

struct Table {
  std::vector<std::string> columns;
  std::vector<std::vector<Cell>> rows;
};

[[noreturn]] void usage_error(const std::string& msg) {
  std::cerr << "compare_csv: " << msg
            << "\nusage: compare_csv REFERENCE ACTUAL [--default RTOL:ATOL] [--tol COLUMN=RTOL:ATOL]... "
               "[--at-most COLUMN=RTOL:ATOL]... [--ignore COLUMN]... [--rows NAME,...]\n";
  std::exit(2);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) out.push_back(cell);
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

Table read(const std::string& path) {
  std::ifstream in(path);
  if (!in) usage_error("cannot open '" + path + "'");
  Table t;
  std::string line;
  if (!std::getline(in, line)) usage_error("'" + path + "' is empty");
  t.columns = split(line);
  int line_no = 1;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty()) continue;
    const std::vector<std::string> cells = split(line);
    if (cells.size() != t.columns.size()) {
      usage_error("'" + path + "' line " + std::to_string(line_no) + ": " + std::to_string(cells.size()) + " values for " +
                  std::to_string(t.columns.size()) + " columns");
    }
    std::vector<Cell> row;
    for (const std::string& c : cells) {
      char* end = nullptr;
      const double v = std::strtod(c.c_str(), &end);
      row.push_back({c, v, end != c.c_str() && *end == '\0'});
    }
    t.rows.push_back(row);
  }
  return t;
}

std::pair<double, double> parse_tol(const std::string& text) {
  const auto colon = text.find(':');
  if (colon == std::string::npos) usage_error("tolerance '" + text + "' is not RTOL:ATOL");
  char* e1 = nullptr;
  char* e2 = nullptr;
  const std::string r = text.substr(0, colon), a = text.substr(colon + 1);
  const double rtol = std::strtod(r.c_str(), &e1);
  const double atol = std::strtod(a.c_str(), &e2);
  if (*e1 != '\0' || *e2 != '\0' || r.empty() || a.empty() || rtol < 0 || atol < 0) usage_error("tolerance '" + text + "' is not RTOL:ATOL");
  return {rtol, atol};
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 3) usage_error("needs REFERENCE and ACTUAL");
  const std::string ref_path = argv[1], act_path = argv[2];
  std::pair<double, double> default_tol{0.0, 0.0};
  std::map<std::string, std::pair<double, double>> tols;
  std::set<std::string> ignored, upper_bound_only;
  std::vector<std::string> kept_rows;  // --rows: empty keeps every reference row
  for (int i = 3; i < argc; ++i) {
    const std::string arg = argv[i];
    if (i + 1 >= argc) usage_error("option '" + arg + "' needs a value");
    const std::string value = argv[++i];
    if (arg == "--default") {
      default_tol = parse_tol(value);
    } else if (arg == "--tol" || arg == "--at-most") {
      const auto eq = value.find('=');
      if (eq == std::string::npos) usage_error(arg + " needs COLUMN=RTOL:ATOL");
      tols[value.substr(0, eq)] = parse_tol(value.substr(eq + 1));
      if (arg == "--at-most") {
        upper_bound_only.insert(value.substr(0, eq));
      } else {
        upper_bound_only.erase(value.substr(0, eq));
      }
    } else if (arg == "--ignore") {
      ignored.insert(value);
    } else if (arg == "--rows") {
      kept_rows = split(value);
      if (kept_rows.empty()) usage_error("--rows needs NAME[,NAME...]");
    } else {
      usage_error("unknown option '" + arg + "'");
    }
  }
  Table ref = read(ref_path);
  const Table act = read(act_path);
  if (!kept_rows.empty()) {
    std::vector<std::vector<Cell>> rows;
    for (const std::string& name : kept_rows) {
      bool found = false;
      for (const auto& row : ref.rows) {
        if (!row.empty() && row.front().text == name) {
          rows.push_back(row);
          found = true;
          break;
        }
      }
      if (!found) usage_error("--rows: '" + name + "' is not the first cell of a row of '" + ref_path + "'");
    }
    ref.rows = std::move(rows);
  }
  if (ref.columns != act.columns) {
    std::cerr << "compare_csv: the columns differ between '" << ref_path << "' and '" << act_path << "'\n";
    return 1;
  }
  if (ref.rows.size() != act.rows.size()) {
    std::cerr << "compare_csv: " << ref.rows.size() << " reference rows but " << act.rows.size() << " actual rows\n";
    return 1;
  }
  int mismatches = 0;
  for (std::size_t j = 0; j < ref.columns.size(); ++j) {
    const std::string& name = ref.columns[j];
    if (ignored.count(name)) continue;
    const auto it = tols.find(name);
    const auto [rtol, atol] = it == tols.end() ? default_tol : it->second;
    const bool at_most = upper_bound_only.count(name) > 0;
    bool text_column = false;
    for (std::size_t i = 0; i < ref.rows.size(); ++i) {
      text_column = text_column || !ref.rows[i][j].numeric || !act.rows[i][j].numeric;
    }
    if (text_column) {
      if (tols.count(name)) usage_error("column '" + name + "' is text: a tolerance does not apply to it");
      for (std::size_t i = 0; i < ref.rows.size(); ++i) {
        if (ref.rows[i][j].text != act.rows[i][j].text) {
          std::cerr << "row " << i + 1 << ", " << name << ": '" << act.rows[i][j].text << "' vs reference '"
                    << ref.rows[i][j].text << "' (text, must be equal)\n";
          ++mismatches;
        }
      }
      continue;
    }
    for (std::size_t i = 0; i < ref.rows.size(); ++i) {
      const double r = ref.rows[i][j].value, a = act.rows[i][j].value;
      const bool both_nan = std::isnan(r) && std::isnan(a);
      const double excess = at_most ? a - r : std::abs(a - r);
      if (!both_nan && !(excess <= atol + rtol * std::abs(r))) {
        std::cerr.precision(10);
        std::cerr << "row " << i + 1 << ", " << name << ": " << a << (at_most ? " above" : " vs") << " reference " << r
                  << " (rtol " << rtol << ", atol " << atol << ")\n";
        ++mismatches;
      }
    }
  }
  if (mismatches > 0) {
    std::cerr << "compare_csv: " << mismatches << " value(s) outside tolerance\n";
    return 1;
  }
  std::cout << "compare_csv: " << ref.rows.size() << " rows x " << ref.columns.size() - ignored.size() << " columns within tolerance\n";
  return 0;
}
