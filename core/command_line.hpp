#pragma once
// The shared command-line contract of every polargrain CLI (DESIGN.md §7):
//   TOOL CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL] [--help]
// and the top-level guard that turns any error into one line on stderr and exit status 1.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace polargrain {

struct ConfigArguments {
  std::string config_path;
  std::vector<std::string> overrides;  ///< "--set" assignments, in order
  std::string log_level = "info";
};

/// Adds CONFIG, --set and --log-level to `app` (or a subcommand).
void add_config_arguments(CLI::App& app, ConfigArguments& arguments);

/// Runs `body` and converts exceptions into "PROGRAM: message" on stderr and exit code 1.
/// CLI11 parse errors (and --help) are handled by CLI11's own exit codes.
int guarded_main(const std::string& program, CLI::App& app, int argc, char** argv,
                 const std::function<int()>& body);

}  // namespace polargrain
