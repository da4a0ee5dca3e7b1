#pragma once
// The recipe of a job's content key (docs/rve_sampler.md §3), in one place: the sampler's
// jobs (rve_sampler::job_key) and the FEM hybrid's write-backs both key their jobs with it,
// and a stored job is reused by whoever computes the same key.
#include <nlohmann/json.hpp>
#include <string>

#include "core/content_key.hpp"

namespace polargrain::dem {
struct QuasiStaticOptions;
}

namespace polargrain::database {

/// SHA-256 of the canonical JSON (numbers as doubles, sorted keys; core/content_key.hpp) of
/// {key_version: job_key_version, conventions: conventions_version, rve: rve_key,
///  job: definition, solver: dem::to_json(solver)}. `definition` is the job definition as
/// stored in the catalog (JobRecord::definition). `key_version`: an older recipe's version
/// gives the key an older build stored the same job under (what a stale job's key is).
std::string job_content_key(const std::string& rve_key, const nlohmann::json& definition,
                            const dem::QuasiStaticOptions& solver, int key_version = job_key_version);

}  // namespace polargrain::database
