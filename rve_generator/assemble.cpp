#include "rve_generator/assemble.hpp"

#include "core/error.hpp"
#include "rve_generator/interaction_pairs.hpp"
#include "rve_generator/statistics.hpp"

namespace polargrain::rve_generator {

Eigen::Vector2d grain_centroid(const std::vector<Eigen::Vector2d>& positions, const std::vector<double>& radii) {
  Eigen::Vector2d weighted = Eigen::Vector2d::Zero();
  double total = 0.0;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const double area = radii[i] * radii[i];
    weighted += area * positions[i];
    total += area;
  }
  return total > 0.0 ? Eigen::Vector2d(weighted / total) : Eigen::Vector2d::Zero();
}

Rve assemble_rve(PackingGeometry geometry, nlohmann::json material, nlohmann::json generator_config) {
  const std::size_t n = geometry.radii.size();
  if (n == 0) throw Error("packing has no particles");
  if (geometry.positions.size() != n || geometry.boundary.size() != n)
    throw Error("packing: positions, radii and boundary flags differ in length");
  if (!(geometry.volume > 0.0)) throw Error("packing: reference volume must be > 0");
  Rve rve;
  rve.packing_type = std::move(geometry.type);
  const Eigen::Vector2d centroid = grain_centroid(geometry.positions, geometry.radii);
  rve.positions = std::move(geometry.positions);
  for (auto& p : rve.positions) p -= centroid;
  rve.radii = std::move(geometry.radii);
  rve.boundary = std::move(geometry.boundary);
  rve.volume = geometry.volume;
  rve.generation = std::move(geometry.generation);
  rve.generator_config = std::move(generator_config);
  rve.contact_history = std::move(geometry.contact_history);
  rve.initial_pressure = geometry.initial_pressure;
  return with_material(rve, std::move(material));
}

Rve with_material(const Rve& source, nlohmann::json material) {
  Rve rve = source;
  // A consolidated history is the equilibrium of its own material: another law (other
  // stiffnesses or friction) does not hold it, so the override starts from no history.
  if (!source.material.is_null() && source.material != material) {
    rve.contact_history.clear();
    rve.initial_pressure = 0.0;
  }
  rve.material = std::move(material);
  rve.pairs = find_pairs(rve.positions, rve.radii, rve.material);
  rve.centroid = grain_centroid(rve.positions, rve.radii);
  rve.statistics = compute_statistics(rve.positions, rve.radii, rve.boundary, rve.pairs, rve.volume);
  rve.key = rve_content_hash(rve);
  return rve;
}

}  // namespace polargrain::rve_generator
