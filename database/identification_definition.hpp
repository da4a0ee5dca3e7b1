#pragma once
// What a perturbation identification was made with, and which one a lookup wants
// (docs/database.md §6). An RVE may hold several identifications of one boundary mode --
// another delta, curvature map, couple-stress form or prestrain -- each a done perturbation
// job with its own D; Database::identification returns the one a query names, with its job
// key, and refuses to choose between several.
//
//   const IdentifiedModuli id = db.identification(rve_key, {.boundary = RveBoundary::relaxed, .delta = 1e-6});
//   id.job_key;  id.moduli.D;  id.definition.describe();
//
// The defaults are the sampler's (rve_sampler takes its defaults from here): a perturbation
// job's stored definition names the fields it was run with; a field it does not name is its
// default (the sampler's jobs name curvature map and couple-stress form only when they are
// not the default, so the keys of existing jobs are unchanged).
#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "core/rve_boundary.hpp"
#include "database/records.hpp"

namespace polargrain::database {

/// The names of the curvature maps and couple-stress forms, as jobs and configs spell them
/// (docs/identification.md §4).
inline constexpr std::array<std::string_view, 2> curvature_map_names = {"second_order", "rotation_only"};
inline constexpr std::array<std::string_view, 2> couple_stress_form_names = {"consistent", "paper_eq9"};

struct IdentificationDefinition {
  static constexpr RveBoundary default_boundary = RveBoundary::relaxed;
  static constexpr double default_delta = 1e-6;
  static constexpr std::string_view default_curvature_map = "second_order";
  static constexpr std::string_view default_couple_stress_form = "consistent";

  RveBoundary boundary = default_boundary;
  /// Perturbation of each strain component [-] (the kappa components: delta / mean radius).
  double delta = default_delta;
  std::string curvature_map{default_curvature_map};            ///< "second_order" | "rotation_only"
  std::string couple_stress_form{default_couple_stress_form};  ///< "consistent" | "paper_eq9"
  /// State about which D is measured: gamma11 gamma22 gamma12 gamma21 [-], kappa31 kappa32 [1/m].
  std::array<double, 6> prestrain{};

  /// From a perturbation job's stored definition: its "boundary", "delta", "prestrain",
  /// "curvature_map" and "couple_stress_form" (each absent one is the default). Throws a
  /// polargrain::Error naming `where` when a field has the wrong type.
  static IdentificationDefinition from_job_definition(const nlohmann::json& definition, const std::string& where);
  /// "relaxed, delta 1e-06, second_order, consistent" (and ", prestrain [...]" when not zero).
  std::string describe() const;
  bool operator==(const IdentificationDefinition&) const = default;
};

/// Which identification a lookup wants: the boundary mode, and each other field either
/// named (matched exactly) or left unset (any value matches). A designated initializer names
/// the fields, e.g. {.boundary = RveBoundary::affine, .delta = 1e-5}; exactly() names all.
struct IdentificationQuery {
  RveBoundary boundary = IdentificationDefinition::default_boundary;
  std::optional<double> delta = std::nullopt;
  std::optional<std::string> curvature_map = std::nullopt;
  std::optional<std::string> couple_stress_form = std::nullopt;
  std::optional<std::array<double, 6>> prestrain = std::nullopt;

  static IdentificationQuery exactly(const IdentificationDefinition& definition);
  bool matches(const IdentificationDefinition& definition) const;
  /// The named fields other than the boundary, "delta 2e-06, curvature map rotation_only"
  /// (empty when none is named).
  std::string named_fields() const;
  /// "relaxed" or "relaxed with delta 2e-06, curvature map rotation_only": what errors name.
  std::string describe() const;
};

/// One identification of an RVE: the done perturbation job, what it was run with, its moduli.
struct IdentifiedModuli {
  std::string job_key;  ///< the job whose moduli these are (provenance: e.g. a FEM summary)
  IdentificationDefinition definition;
  ModuliRecord moduli;
  /// The job's key version (JobRecord::key_version; 0: not recorded, a job stored before
  /// catalog schema 5). Below job_key_version the identification is stale.
  int key_version = 0;
  bool stale() const;
};

}  // namespace polargrain::database
