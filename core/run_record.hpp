#pragma once
// Provenance recorded in every run's outputs: the resolved config, its content hash, the
// project version (git describe at configure time) and the versions of the libraries.
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

namespace polargrain {

/// SHA-256 (hex) of the bytes.
std::string sha256_hex(std::string_view bytes);
/// Content hash of a JSON value: SHA-256 of its canonical dump (keys sorted, no spaces).
std::string content_hash(const nlohmann::json& value);

/// The current time, UTC, ISO 8601 to the second ("2026-12-16T10:30:00Z"): when a job or
/// campaign started or finished.
std::string utc_now();

/// `git describe` of the source tree when the build was configured.
std::string project_version();
/// {"eigen": "3.4.0", "hdf5": "1.10.8", ...}
nlohmann::json dependency_versions();

/// {"config": ..., "config_hash": ..., "version": ..., "dependencies": {...}}
nlohmann::json run_record(const nlohmann::json& resolved_config);

}  // namespace polargrain
