// src/harness/output_files.hpp
#include "harness/output_files.hpp"

#include <algorithm>
#include <system_error>
#include <utility>

namespace daectl::harness {

namespace fs = std::filesystem;

OutputDirectorySnapshot::OutputDirectorySnapshot(fs::path dir) : dir_(std::move(dir)) {
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code entry_ec;
    if (!it->is_regular_file(entry_ec)) continue;
    const auto written = it->last_write_time(entry_ec);
    if (!entry_ec) before_[it->path()] = written;
  }
}

bool OutputDirectorySnapshot::written_since(const fs::path& p) const {
  const auto it = before_.find(p);
  if (it == before_.end()) return true;
  std::error_code ec;
  const auto now = fs::last_write_time(p, ec);
  return !ec && now != it->second;
}

std::vector<std::string> OutputDirectorySnapshot::written_files() const {
  std::vector<std::string> names;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code entry_ec;
    if (it->is_regular_file(entry_ec) && written_since(it->path())) names.push_back(it->path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<fs::path> OutputDirectorySnapshot::report_incomplete(const std::string& program, std::ostream& err,
                                                                 const std::vector<std::string>& outputs) const {
  std::vector<fs::path> partial;
  std::error_code ec;
  for (fs::directory_iterator it(dir_, ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code entry_ec;
    if (it->path().extension() == ".partial" && it->is_regular_file(entry_ec) && written_since(it->path())) {
      partial.push_back(it->path());
    }
  }
  std::sort(partial.begin(), partial.end());
  std::vector<fs::path> stale;  // complete files the run did not write
  for (const fs::path& p : partial) {
    err << program << ": incomplete output left in " << p.string() << "\n";
    stale.push_back(fs::path(p).replace_extension());  // x.csv.partial -> x.csv
  }
  for (const std::string& name : outputs) {
    const fs::path p = dir_ / name;
    if (std::find(stale.begin(), stale.end(), p) == stale.end()) stale.push_back(p);
  }
  for (const fs::path& complete : stale) {
    std::error_code c_ec;
    if (!fs::is_regular_file(complete, c_ec) || written_since(complete)) continue;
    fs::path previous = complete;
    previous += ".previous";
    fs::rename(complete, previous, c_ec);
    if (c_ec) {
      err << program << ": note: " << complete.string() << " is from an earlier run (it could not be renamed: "
          << c_ec.message() << ")\n";
    } else {
      err << program << ": the earlier run's " << complete.filename().string() << " was renamed to " << previous.string()
          << "\n";
    }
  }
  return partial;
}

}  // namespace daectl::harness
