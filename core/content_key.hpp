#pragma once
// Content keys from normalized content (docs/rve_sampler.md §Keys): two inputs that mean the
// same physics must hash to the same key, so what is hashed is what the code uses, not what
// was typed. A key's defining JSON carries `conventions_version`; numbers are normalized to
// doubles (4e9, 4000000000 and 4000000000.0 are one value) and objects are sorted by key
// (nlohmann::json objects are std::map), so key order never matters.
#include <nlohmann/json.hpp>
#include <string>

namespace polargrain {

/// Sign and ordering conventions of every stored quantity (docs/conventions.md); part of
/// every content key and an attribute of stored data. Bump it when a convention changes.
inline constexpr const char* conventions_version = "polargrain.conventions/1";

/// Version of the RVE response computations behind a job key (the sampler's jobs and the
/// hybrid's write-backs): bump it when the same job would now give another response, so that
/// stored results of the old code are recomputed instead of reused. 2: bond breakage decided
/// at equilibrium states (docs/dem.md §6), not at Newton iterates. 3: the periodic boundary
/// identifies its curvature rows on the second-order cell (docs/dem.md §18); version 2
/// periodic jobs hold first-order results only. The catalog stores it per job (schema 5), and
/// lookups prefer jobs of this version (docs/database.md §2).
inline constexpr int job_key_version = 3;

/// `value` with every number (integer or floating) replaced by the double it denotes.
nlohmann::json numbers_as_doubles(const nlohmann::json& value);

/// content_hash (core/run_record.hpp) of numbers_as_doubles(value).
std::string normalized_content_hash(const nlohmann::json& value);

}  // namespace polargrain
