#include "core/config_tooling.hpp"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <spdlog/spdlog.h>

#include "core/atomic_file.hpp"
#include "core/error.hpp"

namespace polargrain {
namespace {

// A parse-time error of --schema/--dump-config, reported by guarded_main as one line.
class ConfigToolingError : public CLI::ParseError {
 public:
  explicit ConfigToolingError(const std::string& message)
      : CLI::ParseError("ConfigToolingError", message, CLI::ExitCodes::BaseClass) {}
};

// The log level for the duration of a probe or dump: the reader's progress lines would
// otherwise mix into what the user asked for.
class QuietLog {
 public:
  QuietLog() : level_(spdlog::get_level()) { spdlog::set_level(spdlog::level::warn); }
  ~QuietLog() { spdlog::set_level(level_); }
  QuietLog(const QuietLog&) = delete;
  QuietLog& operator=(const QuietLog&) = delete;

 private:
  spdlog::level::level_enum level_;
};

}  // namespace

std::string config_schema_text(const ConfigReader& reader, const std::string& title, const nlohmann::json& seed,
                               const ProbeFiles& files) {
  namespace fs = std::filesystem;
  const fs::path previous = fs::current_path();
  const fs::path scratch = fs::temp_directory_path() / ("polargrain_schema_" + std::to_string(::getpid()));
  fs::create_directories(scratch);
  for (const auto& [name, content] : files) {
    const fs::path path = scratch / name;
    if (path.has_parent_path()) fs::create_directories(path.parent_path());
    write_file_atomically(path, content);
  }
  nlohmann::json schema;
  {
    const QuietLog quiet;
    spdlog::set_level(spdlog::level::off);  // a probe's placeholders are wrong on purpose
    fs::current_path(scratch);
    try {
      schema = config_schema(reader, title, seed);
    } catch (...) {
      fs::current_path(previous);
      std::error_code ignored;
      fs::remove_all(scratch, ignored);
      throw;
    }
    fs::current_path(previous);
  }
  std::error_code ignored;
  fs::remove_all(scratch, ignored);
  return schema.dump(2) + "\n";
}

void add_config_tooling(CLI::App& app, const ConfigArguments& arguments, ConfigReader reader, std::string title,
                        std::string tool, nlohmann::json seed, ProbeFiles files) {
  app.add_flag_callback(
      "--schema",
      [reader, title, tool, seed, files] {
        if (!reader)
          throw ConfigToolingError("--schema: not available for " + tool + " (docs/config.md §6 lists the tools)");
        std::fputs(config_schema_text(reader, title, seed, files).c_str(), stdout);
        throw CLI::Success();
      },
      "print the JSON Schema (draft 2020-12) of the configuration and exit");
  // CONFIG and --set are defined before this flag, so CLI11 has stored them when it runs.
  app.add_flag_callback(
      "--dump-config",
      [&arguments, reader, tool] {
        if (!reader)
          throw ConfigToolingError("--dump-config: not available for " + tool + " (docs/config.md §6 lists the tools)");
        if (arguments.config_path.empty()) throw ConfigToolingError("--dump-config: missing CONFIG");
        nlohmann::json resolved;
        try {
          const QuietLog quiet;
          resolved = config_with_defaults(load_config(arguments.config_path, arguments.overrides), reader);
        } catch (const std::exception& e) {
          throw ConfigToolingError(e.what());
        }
        std::fputs((resolved.dump(2) + "\n").c_str(), stdout);
        throw CLI::Success();
      },
      "print CONFIG resolved (after --set) with every default filled in, and exit");
}

}  // namespace polargrain
