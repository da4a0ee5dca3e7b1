#include "core/command_line.hpp"

#include <cstdio>
#include <exception>

#include "core/log.hpp"

namespace polargrain {

void add_config_arguments(CLI::App& app, ConfigArguments& arguments) {
  app.add_option("config", arguments.config_path, "JSON configuration file")->required();
  app.add_option("--set", arguments.overrides,
                 "override KEY=VALUE (KEY dotted path; VALUE JSON, else a string); repeatable")
      ->take_all()
      ->allow_extra_args(false);
  app.add_option("--log-level", arguments.log_level, "trace, debug, info, warn, error or off")
      ->capture_default_str();
}

int guarded_main(const std::string& program, CLI::App& app, int argc, char** argv,
                 const std::function<int()>& body) {
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }
  try {
    return body();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: error: %s\n", program.c_str(), e.what());
    return 1;
  }
}

}  // namespace polargrain
