#pragma once
// The quasi-static RVE solver for granular plasticity (docs/dem.md §20): contacts open and
// close, slide and roll; grains lose their contacts (rattlers). Newton (QuasiStaticSolver)
// solves the increment when it can; when it stalls, the increment is cut (halved down to
// `min_fraction` of it, doubled again after a converged sub-increment) and, if a
// sub-increment of the smallest size still stalls, that sub-increment is relaxed by explicit
// dynamic relaxation (ExplicitSolver::relax with local damping, density scaling) until the
// unbalanced-force ratio is below `relaxation.unbalanced_tolerance`, then polished by
// Newton from that state when Newton converges from there.
//
//   AdaptiveQuasiStaticSolver solver(*law);
//   QuasiStaticReport r = solver.apply(rve, E);   // r.substeps, r.fallbacks: the counts
//
// Rattlers (free grains without a load-bearing contact): their DOFs have no stiffness, so
// Newton holds them (held_dofs) and the relaxation leaves them at rest (no force): both paths
// keep them where they were, so both solve the same problem. The result is a committed
// equilibrium state (converged) or, when even the relaxation fails, the RVE as it was
// before the call with `converged` false.
#include "core/generalized_vectors.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_state.hpp"
#include "dem/solvers/explicit_solver.hpp"
#include "dem/solvers/quasi_static_solver.hpp"

namespace polargrain::dem {

struct AdaptiveOptions {
  /// Smallest sub-increment, as a fraction of the increment (halvings: log2 of its inverse).
  double min_fraction = 1.0 / 64.0;
  /// Dynamic relaxation of a sub-increment Newton cannot solve.
  ExplicitOptions relaxation{.local_damping = 0.7,
                             .density_scaling = true,
                             .unbalanced_tolerance = 1e-8,
                             .max_steps = 400000,
                             .check_interval = 50};
  /// Newton once more from the relaxed state (the quasi-static tolerance when it converges).
  bool polish = true;
};

class AdaptiveQuasiStaticSolver {
 public:
  explicit AdaptiveQuasiStaticSolver(const ContactLaw& law, QuasiStaticOptions options = {},
                                     AdaptiveOptions adaptive = {});
  /// From rve.strain to `strain` (theta_bar as QuasiStaticSolver::apply); see above.
  QuasiStaticReport apply(RveState& rve, const GeneralizedStrain& strain, double theta_bar = 0.0);
  const AdaptiveOptions& adaptive_options() const { return adaptive_; }

 private:
  /// One sub-increment to (strain, theta_bar) by dynamic relaxation (+ polish).
  QuasiStaticReport relax_dynamically(RveState& rve, const GeneralizedStrain& strain, double theta_bar);
  QuasiStaticSolver newton_;
  ExplicitSolver explicit_;
  AdaptiveOptions adaptive_;
};

}  // namespace polargrain::dem
