#pragma once
// Turns raw packing geometry into a complete Rve: centring on the centroid, interaction
// pairs for its contact law, statistics and the content key. Every generator ends here, so
// lattices, random packings, scaled and re-materialled RVEs obey the same definitions.
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "rve_generator/rve.hpp"

namespace polargrain::rve_generator {

struct PackingGeometry {
  std::string type;
  std::vector<Eigen::Vector2d> positions;
  std::vector<double> radii;
  std::vector<std::int64_t> boundary;
  double volume = 0.0;  ///< V, see docs/rve_generator.md
  nlohmann::json generation = nlohmann::json::object();
  /// Consolidated random packings: the contact history and mean stress of the cell.
  std::vector<ContactHistoryEntry> contact_history;
  double initial_pressure = 0.0;
};

/// Grain-area weighted centre of gravity (the centroid of the paper's boundary control).
Eigen::Vector2d grain_centroid(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& radii);

Rve assemble_rve(PackingGeometry geometry, nlohmann::json material, nlohmann::json generator_config);

/// The same packing with another contact law (a sampling-time override): pairs,
/// statistics and key are recomputed, since the interaction range may differ.
Rve with_material(const Rve& rve, nlohmann::json material);

}  // namespace polargrain::rve_generator
