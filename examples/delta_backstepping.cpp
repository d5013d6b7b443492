// The Delta robot tracking its reference under backstepping (docs/theory/delta-robot.md §12); writes delta_backstepping.csv
// and delta_backstepping_metrics.csv and prints the metrics.
#include <iostream>

#include "common/program.hpp"
#include "common/delta_scenario.hpp"

int main(int argc, char** argv) {
  using namespace daectl;
  examples::DeltaOptions options;
  examples::OptionParser parser("delta_backstepping", "Simulates the Delta robot under backstepping (docs/theory/delta-robot.md §12)\nand writes delta_backstepping.csv and delta_backstepping_metrics.csv to --out.");
  options.register_options(parser);
  parser.parse_or_exit(argc, argv);
  options.validate_or_exit(parser);
  if (!examples::prepare_output_directory(options.out)) return 1;
  return examples::run_reporting_errors("delta_backstepping", options.out, [&] {
    const examples::DeltaRun m = examples::run_delta("backstepping", "delta_backstepping",
                                                     harness::DeltaControllerKind::kBackstepping, options);
    examples::print_delta_table(std::cout, {m}, options);
    examples::write_delta_metrics_csv((std::filesystem::path(options.out) / "delta_backstepping_metrics.csv").string(), {m});
    std::cout << "\nwrote " << options.out << "/delta_backstepping{,_metrics}.csv\n";
  });
}
