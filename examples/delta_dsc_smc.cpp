// The Delta robot tracking its reference under dynamic-surface sliding-mode control (docs/theory/delta-robot.md §13); writes delta_dsc_smc.csv
// and delta_dsc_smc_metrics.csv and prints the metrics.
#include <iostream>

#include "common/program.hpp"
#include "common/delta_scenario.hpp"

int main(int argc, char** argv) {
  using namespace daectl;
  examples::DeltaOptions options;
  examples::OptionParser parser("delta_dsc_smc", "Simulates the Delta robot under dynamic-surface sliding-mode control (docs/theory/delta-robot.md §13)\nand writes delta_dsc_smc.csv and delta_dsc_smc_metrics.csv to --out.");
  options.register_options(parser);
  parser.parse_or_exit(argc, argv);
  options.validate_or_exit(parser);
  if (!examples::prepare_output_directory(options.out)) return 1;
  return examples::run_reporting_errors("delta_dsc_smc", options.out, [&] {
    const examples::DeltaRun m =
        examples::run_delta("dsc_smc", "delta_dsc_smc", harness::DeltaControllerKind::kDscSmc, options);
    examples::print_delta_table(std::cout, {m}, options);
    examples::write_delta_metrics_csv((std::filesystem::path(options.out) / "delta_dsc_smc_metrics.csv").string(), {m});
    std::cout << "\nwrote " << options.out << "/delta_dsc_smc{,_metrics}.csv\n";
  });
}
