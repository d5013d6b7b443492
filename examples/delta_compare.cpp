// Backstepping and DSC-SMC on the same Delta-robot scenario with the same seeded disturbance;
// prints the metrics table and writes one CSV per controller plus the metrics as CSV.
#include <iostream>

#include "common/program.hpp"
#include "common/delta_scenario.hpp"

int main(int argc, char** argv) {
  using namespace daectl;
  examples::DeltaOptions options;
  examples::OptionParser parser("delta_compare",
                                "Runs backstepping and DSC-SMC on the same Delta-robot scenario and prints the comparison\n"
                                "table. Writes delta_compare_backstepping.csv, delta_compare_dsc_smc.csv and\n"
                                "delta_compare_metrics.csv to --out.");
  options.register_options(parser);
  parser.parse_or_exit(argc, argv);
  options.validate_or_exit(parser);
  if (!examples::prepare_output_directory(options.out)) return 1;
  return examples::run_reporting_errors("delta_compare", options.out, [&] {
    std::vector<examples::DeltaRun> runs;
    runs.push_back(examples::run_delta("backstepping", "delta_compare_backstepping",
                                       harness::DeltaControllerKind::kBackstepping, options));
    runs.push_back(
        examples::run_delta("dsc_smc", "delta_compare_dsc_smc", harness::DeltaControllerKind::kDscSmc, options));
    examples::print_delta_table(std::cout, runs, options);
    examples::write_delta_metrics_csv((std::filesystem::path(options.out) / "delta_compare_metrics.csv").string(), runs);
    std::cout << "\nwrote " << options.out << "/delta_compare_{backstepping,dsc_smc,metrics}.csv\n";
  });
}
