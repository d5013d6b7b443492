// Backstepping and DSC-SMC on the same Delta-robot scenario with the same seeded disturbance;
// prints the metrics table and writes one CSV per controller plus the metrics as CSV.
#include <iostream>

#include "common/program.hpp"
#include "common/delta_scenario.hpp"
#include "daectl/controllers/backstepping.hpp"
#include "daectl/controllers/dsc_smc.hpp"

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
    const examples::DeltaSetup setup = examples::make_delta_setup(options);
    controllers::BacksteppingGains backstepping_gains;
    backstepping_gains.torque_limit = options.torque_limit_gain();
    controllers::DscSmcGains dsc_smc_gains;
    dsc_smc_gains.torque_limit = options.torque_limit_gain();
    const controllers::Backstepping backstepping(setup.controller_model, backstepping_gains);
    const controllers::DscSmc dsc_smc(setup.controller_model, dsc_smc_gains);
    std::vector<examples::DeltaRun> runs;
    runs.push_back(examples::run_delta("backstepping", "delta_compare_backstepping", backstepping, setup, options));
    runs.push_back(examples::run_delta("dsc_smc", "delta_compare_dsc_smc", dsc_smc, setup, options));
    examples::print_delta_table(std::cout, runs, options);
    examples::write_delta_metrics_csv((std::filesystem::path(options.out) / "delta_compare_metrics.csv").string(), runs);
    std::cout << "\nwrote " << options.out << "/delta_compare_{backstepping,dsc_smc,metrics}.csv\n";
  });
}
