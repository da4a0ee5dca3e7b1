#pragma once
// Logging: spdlog, to stderr, with the level chosen on the command line (--log-level).
// Components call log::info(...) etc. with fmt-style formatting.
#include <spdlog/spdlog.h>

#include <string>

namespace polargrain::log {

/// "trace", "debug", "info", "warn", "error", "off"; throws polargrain::Error otherwise.
void set_level(const std::string& level);

using spdlog::debug;
using spdlog::error;
using spdlog::info;
using spdlog::trace;
using spdlog::warn;

}  // namespace polargrain::log
