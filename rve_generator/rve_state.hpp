#pragma once
// An RVE of rve_generator as dem's solvers take it: the contact law of its material and
// the RveState of its discs, driven as the boundary mode says (docs/dem.md §7).
//
//   const auto law = make_rve_contact_law(rve);
//   dem::RveState state = make_rve_state(rve, RveBoundary::relaxed, *law);
#include <memory>

#include "core/rve_boundary.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_state.hpp"
#include "rve_generator/rve.hpp"

namespace polargrain::rve_generator {

/// The disc density of make_rve_state [kg/m^3] where none is given: a quasi-static
/// response does not depend on it, any positive value will do.
inline constexpr double default_rve_density = 2650.0;

/// The contact law of rve.material (dem's registry); an error names "RVE <key>: material".
std::unique_ptr<dem::ContactLaw> make_rve_contact_law(const Rve& rve);

/// dem's state of `rve` under `law`: its discs at `density`, the tagged outer layer driven
/// (relaxed), every disc driven (affine), or the periodic cell of the packing (periodic:
/// a square lattice's nx 2R x ny 2R, a random packing's generation cell; other packings are
/// refused) with its image pairs (dem::make_periodic_rve_state).
dem::RveState make_rve_state(const Rve& rve, RveBoundary boundary, const dem::ContactLaw& law,
                             double density = default_rve_density);

/// Sets the committed pair states of `state` (made from `rve`) to the RVE's consolidated
/// contact history (nothing when it has none): shear and rolling springs, sliding flags of
/// the touching pairs. make_rve_state calls it; a periodic state must hold every history pair.
void apply_contact_history(const Rve& rve, dem::RveState& state);

/// The periodic cell (L_x, L_y) of `rve` [m]; polargrain::Error when it has none.
Eigen::Vector2d periodic_cell(const Rve& rve);

}  // namespace polargrain::rve_generator
