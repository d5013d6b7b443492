#pragma once
// The scenario loader's bad-input error (scenario.hpp), on its own: code that only reports or
// throws it (the sweep and tune specifications) need not compile the experiments' types.

#include <stdexcept>
#include <string>
#include <vector>

namespace daectl::scenario {

/// Bad input: every problem found, each as "<where>: <message>" (where = file:line:column or
/// "--set <arg>"). `daectl` prints them and exits 2.
class ScenarioError : public std::runtime_error {
 public:
  explicit ScenarioError(std::vector<std::string> problems);
  [[nodiscard]] const std::vector<std::string>& problems() const noexcept { return problems_; }

 private:
  std::vector<std::string> problems_;
};

}  // namespace daectl::scenario
