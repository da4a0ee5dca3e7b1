#pragma once
// Where a material's RVE comes from (docs/fem/models_coupling.md §4):
//
//   "rve": "3f2a...c9"                              the RVE key as stored (rvedb list)
//   "rve": {"generator": "../rve/cubic_5x5.json"}   the key of the RVE that generator config
//                                                   makes (generated here, deterministic)
//   "campaign": "../campaigns/identify_cubic_5x5.json"   optional: when the database does
//       not hold the RVE's moduli for the boundary mode, this rve_sampler campaign is run
//       first (its `database` must be the material's `database`); jobs already done are
//       reused, so a second run costs nothing. The run's owner (ModelContext::run_campaign)
//       runs it; validating a config never does.
//   "identification": {"delta": 1e-6, "curvature_map": "second_order",
//                      "couple_stress_form": "consistent"}   optional: which identification
//       of the RVE (with `boundary`) a lookup takes when the database holds several.
// Paths are relative to the config file's folder.
#include <array>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>

#include "core/config.hpp"
#include "core/rve_boundary.hpp"
#include "database/identification_definition.hpp"
#include "fem_driver/models/constitutive_model.hpp"

namespace polargrain::fem_driver {

struct RveSource {
  std::filesystem::path database;                  ///< resolved
  std::string key;                                 ///< the RVE key in the database (a prefix resolved)
  std::optional<std::filesystem::path> generator;  ///< when the key came from a generator config
  std::optional<std::filesystem::path> campaign;   ///< campaign that fills the database
  /// Which of the RVE's identifications a lookup takes, but for the boundary mode (which
  /// query() sets): each field the material's `identification` names must match, an
  /// unnamed one matches any, so that a database holding several is an error, not a guess.
  database::IdentificationQuery identification;

  database::IdentificationQuery query(const std::string& boundary) const;
};

/// Reads `database`, `rve`, `campaign` and `identification` of a material node (keys named
/// in messages); a key prefix (>= 6 characters) is resolved against the database.
RveSource read_rve_source(const ConfigNode& material, const std::filesystem::path& config_dir);

/// The one identification of (key, boundary) the source names, or std::nullopt when the
/// database (or the RVE) is not there or holds none; several matching are a one-line error
/// listing them.
std::optional<database::IdentifiedModuli> find_identification(const RveSource& source, const std::string& boundary);

/// True when the database holds the identification of (key, boundary) the source names, of
/// the current job_key_version: a stale one only (an old database) lets the source's
/// campaign run again, which recomputes it (docs/database.md §2).
bool has_moduli(const RveSource& source, const std::string& boundary);

/// Runs the source's campaign (through context.run_campaign) when the database lacks moduli
/// of (key, boundary); no-op without a campaign. Throws naming the campaign when it cannot
/// run, fails or does not produce them.
void ensure_moduli(const ConfigNode& material, const RveSource& source, const std::string& boundary,
                   const ModelContext& context);

}  // namespace polargrain::fem_driver
