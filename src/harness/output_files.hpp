#pragma once
// What a program says about its output directory after a run that did not finish (the CSV
// writers of include/daectl/io leave `<file>.partial` behind and never a truncated `<file>`):
// which incomplete files this run left, and that an older complete `<file>` beside one of them
// is not this run's output. Shared by the `daectl` program and the example programs.

#include <filesystem>
#include <map>
#include <ostream>
#include <string>
#include <vector>

namespace daectl::harness {

/// The regular files of an output directory before a run (their modification times), to tell
/// the files the run wrote from those of earlier runs.
class OutputDirectorySnapshot {
 public:
  explicit OutputDirectorySnapshot(std::filesystem::path dir);

  /// After a failed or interrupted run: names every `*.partial` file that the run wrote
  /// (`<program>: incomplete output left in <path>`; older ones are left unmentioned), and
  /// renames a complete `<file>` beside one of them that the run did not write to
  /// `<file>.previous`, saying so, so that no earlier result is taken for this run's. Nothing is
  /// deleted. `outputs` names further files the run would have written (e.g. its metrics
  /// table, written only at the end): an earlier run's copy of one is renamed the same way.
  /// Returns the partial files of this run.
  /// The names of the regular files written since the snapshot, sorted (what a run produced).
  [[nodiscard]] std::vector<std::string> written_files() const;

  std::vector<std::filesystem::path> report_incomplete(const std::string& program, std::ostream& err,
                                                       const std::vector<std::string>& outputs = {}) const;

 private:
  [[nodiscard]] bool written_since(const std::filesystem::path& p) const;

  std::filesystem::path dir_;
  std::map<std::filesystem::path, std::filesystem::file_time_type> before_;
};

}  // namespace daectl::harness
