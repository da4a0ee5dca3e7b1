// fem_driver CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL] [--help]
// Micropolar Q4 finite elements; see docs/fem_driver.md (the command line: docs/config.md §1).
#include <CLI/CLI.hpp>

#include "core/command_line.hpp"
#include "core/config.hpp"
#include "core/log.hpp"
#include "fem_driver/fem_run.hpp"

int main(int argc, char** argv) {
  CLI::App app{"fem_driver: micropolar (Cosserat) Q4 finite elements; writes summary.json, "
               "VTU/PVD and results.h5 into output.dir"};
  polargrain::ConfigArguments arguments;
  polargrain::add_config_arguments(app, arguments);
  return polargrain::guarded_main("fem_driver", app, argc, argv, [&] {
    polargrain::log::set_level(arguments.log_level);
    const auto doc = polargrain::load_config(arguments.config_path, arguments.overrides);
    const auto summary = polargrain::fem::run_fem(doc);
    if (summary["Kc"].is_number())
      std::printf("Kc = %.6f  (summary: %s/summary.json)\n", summary["Kc"].get<double>(),
                  doc.resolved()["output"]["dir"].get<std::string>().c_str());
    return 0;
  });
}
