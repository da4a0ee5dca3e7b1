#pragma once
// --schema and --dump-config on a tool's command line (docs/config.md §6):
//   TOOL --schema                      prints the JSON Schema (draft 2020-12) of TOOL's config
//   TOOL --dump-config CONFIG [--set]  prints CONFIG resolved, with every default its reader used
// Both come from the tool's own config reader (core/config_schema.hpp) and exit 0 without
// running the tool; a bad CONFIG is the usual one-line error and exit status 1.
#include <CLI/CLI.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/command_line.hpp"
#include "core/config_schema.hpp"

namespace polargrain {

/// Files a probe's seed names (a generator config, a campaign), as (relative path, content):
/// written into the probe's temporary folder, so that a reader that loads or checks the files
/// a config names gets past them and on to the rest of its keys. Only the seed's own keys are
/// noted; a named file's keys belong to its own tool's schema.
using ProbeFiles = std::vector<std::pair<std::string, std::string>>;

/// Adds --schema and --dump-config to `app`, after add_config_arguments(app, arguments).
/// `title` names the schema ("fem_driver run configuration"). With an empty `reader` both
/// options refuse in one line naming `tool` (a reader the schema does not cover yet).
/// `seed` starts the probe (config_schema()); `files` are the files it names.
void add_config_tooling(CLI::App& app, const ConfigArguments& arguments, ConfigReader reader, std::string title,
                        std::string tool, nlohmann::json seed = nlohmann::json::object(), ProbeFiles files = {});

/// The schema text --schema prints: `reader` probed with the log silenced, inside a fresh
/// temporary folder holding `files` (a reader resolving a placeholder file name creates
/// nothing beside the user's files).
std::string config_schema_text(const ConfigReader& reader, const std::string& title,
                               const nlohmann::json& seed = nlohmann::json::object(), const ProbeFiles& files = {});

}  // namespace polargrain
