#pragma once
// The RVE value type: a 2D disc packing (per unit thickness) with everything that defines it
// as a representative volume element -- driven boundary particles, reference volume V,
// interaction pairs and the contact law -- plus summary statistics. This is what the RVE
// file stores under /rves/<key>/ and what read_rve() returns (docs/rve_generator.md).
#include <Eigen/Core>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

namespace polargrain::rve_generator {

/// Summary statistics of a packing (definitions in docs/rve_generator.md).
struct RveStatistics {
  std::int64_t n_particles = 0;
  std::int64_t n_boundary = 0;
  std::int64_t n_pairs = 0;                          ///< interaction pairs (bonds for cohesive_bond, else contacts)
  std::int64_t n_contacts = 0;                       ///< touching or overlapping pairs
  std::int64_t n_rattlers = 0;                       ///< free (interior) particles with fewer than 2 pairs
  double porosity = 0.0;                             ///< 1 - sum(pi R^2) / V
  double coordination_number = 0.0;                  ///< 2 n_pairs / n_particles
  double contact_coordination_number = 0.0;          ///< 2 n_contacts / n_particles
  Eigen::Matrix2d fabric = Eigen::Matrix2d::Zero();  ///< (1/n_pairs) sum n (x) n, trace 1
  double mean_radius = 0.0;
  double d50_radius = 0.0;  ///< radius with half the solid area (mass) in smaller grains
  double min_radius = 0.0;
  double max_radius = 0.0;
  double max_overlap = 0.0;  ///< max (Ra + Rb - d) / mean_radius over pairs, >= 0
  bool operator==(const RveStatistics&) const = default;
};

/// The committed state of one touching pair of a consolidated packing (docs/rve_generator.md
/// §2 "Consolidation"): the pair (first < second) is the contact of `first` with the image of
/// `second` nearest to it in the periodic cell (the only one that touches: the cell spans
/// more than eight largest radii), with the normal from first to that image.
struct ContactHistoryEntry {
  std::int64_t first = 0, second = 0;
  double shear = 0.0;    ///< elastic tangential spring u_s [m] (symmetric in the pair order)
  double rolling = 0.0;  ///< elastic relative rotation theta_second - theta_first [rad]
  std::int64_t flags = 0;  ///< contact_history_flag bits
  bool operator==(const ContactHistoryEntry&) const = default;
};
namespace contact_history_flag {
inline constexpr std::int64_t sliding = 1, rolling_sliding = 2;
}

struct Rve {
  std::string key;           ///< content hash of the defining data (rve_content_hash)
  std::string packing_type;  ///< "square_lattice", "hexagonal_lattice", "random"
  /// Particle centres [m], translated so that the centroid (grain-area weighted centre of
  /// gravity) is the origin: these are the reference positions X of the boundary control.
  std::vector<Eigen::Vector2d> positions;
  std::vector<double> radii;                                 ///< [m]
  std::vector<std::int64_t> boundary;                        ///< 1 = driven (outer layer), 0 = free
  std::vector<std::pair<std::int64_t, std::int64_t>> pairs;  ///< i < j, sorted
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();        ///< always (0,0) after centring
  double volume = 0.0;                                       ///< reference volume V [m^2 per unit thickness]
  nlohmann::json material;                                   ///< contact law spec, as taken by dem's registry
  nlohmann::json generator_config;                           ///< the resolved generator config of this RVE
  nlohmann::json generation;                                 ///< how it was made (relaxation report); {} for lattices
  RveStatistics statistics;
  /// Consolidated packings only (empty otherwise): the contact history of the touching pairs
  /// at the consolidated state, sorted by (first, second); part of the key.
  std::vector<ContactHistoryEntry> contact_history;
  /// Consolidated packings only (0 otherwise): the mean stress -(sigma11 + sigma22)/2 of the
  /// periodic cell at the consolidated state [Pa]; part of the key.
  double initial_pressure = 0.0;

  std::size_t size() const { return radii.size(); }
  bool operator==(const Rve&) const = default;
};

/// The data that determine an RVE, as canonical JSON (what the key hashes).
nlohmann::json defining_data(const Rve& rve);
/// SHA-256 of defining_data: the RVE's key.
std::string rve_content_hash(const Rve& rve);

}  // namespace polargrain::rve_generator
