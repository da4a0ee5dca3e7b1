#pragma once
// Random polydisperse packings (packing.type = "random"), made with dem's explicit solver:
//   1. radii drawn from the grain-size distribution with a seeded stream;
//   2. centres placed uniformly at random in a periodic box, radii shrunk so that the
//      initial overlaps are small;
//   3. porosity target: radius growth in the fixed cell of that porosity under a pressure
//      servo (servo pressure from the overlap tolerance), the compaction friction lowered
//      while the servo holds, until the final radii; then settling at fixed volume under
//      the initial friction with a rolling spring. Confining pressure: radius growth, then
//      servo-controlled isotropic compression of the cell (frictionless by default);
//   4. equilibrium (unbalanced-force ratio below tolerance); the packing is refused when
//      the overlaps exceed the tolerance even frictionless (porosity too low to reach) or
//      the grains do not form a load-bearing network (porosity too high);
//   5. the particles whose centres lie in the periodic cell are the RVE, V is the cell
//      area, and the outer layer (centre within R_i + boundary_layer * mean R of the cell
//      edge) is driven.
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <optional>

#include "core/config.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/grain_size_distribution.hpp"

namespace polargrain::rve_generator {

struct CompactionSettings {
  double kn = 0.0;                   ///< normal stiffness of the compaction law [Pa]
  double friction = 0.0;             ///< Coulomb friction during compaction
  double density = 2650.0;           ///< [kg/m^3]; sets the time scale only
  double local_damping = 0.7;        ///< Cundall's non-viscous damping
  double tolerance = 1e-4;           ///< unbalanced-force ratio of equilibrium
  double servo_pressure = 0.0;       ///< [Pa] growth servo of the porosity target (set from kn)
  double overlap_tolerance = 0.02;   ///< max overlap / mean radius accepted
  std::int64_t max_steps = 2000000;  ///< steps allowed in all
};

/// Isotropic consolidation of a non-cohesive packing under its own material law (the RVE's
/// initial state): after the target is reached, the law becomes the material's
/// (linear_frictional: friction, kr, rolling_friction) and a servo on each cell length holds
/// -sigma11 and -sigma22 at `pressure` until both are within `tolerance` x pressure and the
/// unbalanced-force ratio is below `unbalanced_force` (as YADE's PeriTriaxController).
struct ConsolidationSettings {
  double pressure = 0.0;                 ///< p0 [Pa]
  double tolerance = 1e-2;               ///< relative error of each normal stress
  double unbalanced_force = 1e-4;        ///< unbalanced-force ratio of equilibrium
  std::int64_t max_steps = 1'000'000;    ///< consolidation steps allowed (then an error)
  nlohmann::json material;               ///< the RVE's contact law spec
};

struct RandomPackingSettings {
  std::uint64_t seed = 0;
  std::optional<std::int64_t> n_grains;       ///< shape by number of grains ...
  std::optional<std::array<double, 2>> size;  ///< ... or by cell size [m]
  double aspect_ratio = 1.0;                  ///< Ly / Lx when shaped by n_grains
  GrainSizeDistribution radii;
  std::optional<double> porosity;            ///< target: porosity ...
  std::optional<double> confining_pressure;  ///< ... or confining pressure [Pa]
  double boundary_layer = 1.0;               ///< driven-layer thickness beyond R_i, x mean R
  CompactionSettings compaction;
  std::optional<ConsolidationSettings> consolidation;
  std::string where;  ///< "file: packing" for error messages
};

RandomPackingSettings read_random_packing_settings(const ConfigNode& packing, const nlohmann::json& material);
PackingGeometry random_packing(const RandomPackingSettings& settings);

}  // namespace polargrain::rve_generator
