#pragma once
// Quasi-static implicit RVE solver: Newton on the assembled 3N x 3N contact stiffness of the
// free particles (small-displacement kinematics about X), with backtracking line search.
//
//   QuasiStaticSolver solver(*law);             // reusable across RVEs; not thread-shared
//   QuasiStaticReport r = solver.apply(rve, E); // boundary to E, free particles relaxed,
//                                               // contact states committed when converged
//
// Each iteration evaluates the contacts from the committed state to the trial displacement
// (return mapping of the law), assembles g = sum B^T Q and K = sum B^T (dQ/dq) B, and solves
// K_ff du = -g_f: dense LDL^T (symmetric) or partial-pivot LU (sliding contacts make K
// non-symmetric) up to `dense_limit` free DOFs, Eigen's sparse LDL^T / SparseLU above.
// Elastic and intact-bond regimes are linear: the first solve is exact and the second
// residual check ends the loop.
// Singular DOFs: a free DOF whose row of K is zero (a rattler; a disc spinning freely on
// sliding contacts) is held for the iteration (held_dofs). A singular or non-decreasing
// Newton step is retried with the Jacobian regularised by 1e-6 x stiffness on open
// candidate pairs and sliding springs: the direction changes, the residual never does
// (docs/dem.md §6).
#include <cstddef>
#include <vector>

#include "core/generalized_vectors.hpp"
#include "dem/contact_law.hpp"
#include "dem/rve_state.hpp"

namespace polargrain::dem {

struct QuasiStaticOptions {
  /// Converged when max |g_free| <= tolerance x (mean |contact force| + tiny).
  double tolerance = 1e-10;
  int max_iterations = 40;
  int max_line_search = 10;
  std::size_t dense_limit = 400;  ///< free DOFs up to which dense factorizations are used
};

struct QuasiStaticReport {
  int iterations = 0;            ///< Newton iterations (factorizations)
  double residual_ratio = 0.0;   ///< max |g_free| / mean |contact force| at the end
  bool converged = false;
  std::size_t held_dofs = 0;     ///< singular free DOFs held fixed
};

class QuasiStaticSolver {
 public:
  explicit QuasiStaticSolver(const ContactLaw& law, QuasiStaticOptions options = {});
  /// apply_boundary(rve, strain, theta_bar), then solve(rve).
  QuasiStaticReport apply(RveState& rve, const GeneralizedStrain& strain, double theta_bar = 0.0);
  /// Relaxes the free particles with the driven ones where they are. When not converged
  /// the RVE holds the last iterate and its contact states are NOT committed.
  QuasiStaticReport solve(RveState& rve);
  const QuasiStaticOptions& options() const { return options_; }

 private:
  const ContactLaw* law_;
  QuasiStaticOptions options_;
};

}  // namespace polargrain::dem
