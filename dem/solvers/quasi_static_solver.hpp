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
// Bond breakage is decided at equilibrium only (docs/dem.md §6): Newton runs with the bonds
// held intact (the law's with_intact_bonds()); at the converged state the law's own
// criterion is evaluated, the most overstressed bond that exceeds it is broken, and the
// free particles are relaxed again from there; until no bond exceeds at a converged state.
// Trial iterates overshoot: a criterion read at them broke bonds that equilibrium never
// loads that far, earlier the larger the load increment.
// Singular DOFs: a free DOF whose row of K is zero (a rattler; a disc spinning freely on
// sliding contacts) is held for the iteration (held_dofs). A singular or non-decreasing
// Newton step is retried with the Jacobian regularised by 1e-6 x stiffness on open
// candidate pairs and sliding springs and by 1e-6 x its diagonal on every DOF (a mechanism
// of intact bonds: a disc hanging by one bond); the direction changes, the residual never
// does (docs/dem.md §6).
// Factorization reuse: the workspace keeps the last unregularised factorization with the
// pair data it came from (pairs, free-DOF map, active flags, normals, arms, tangents). When
// the next Newton direction's pair data are the same bits (the elastic regime at the next
// Gauss point of the FEM, whose RVE has the same intact bonds), K_ff would be the same
// bits: the kept factorization is used, with the same answer as refactoring.
#include <Eigen/Dense>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseCore>
#include <Eigen/SparseLU>
#include <cstddef>
#include <span>
#include <vector>

#include "core/generalized_vectors.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/rve/rve_state.hpp"

namespace polargrain::dem {

struct QuasiStaticOptions {
  /// Converged when max |g_free| <= tolerance x (mean |contact force| + tiny).
  double tolerance = 1e-10;
  int max_iterations = 40;
  int max_line_search = 10;
  std::size_t dense_limit = 400;  ///< free DOFs up to which dense factorizations are used
};

struct QuasiStaticReport {
  int iterations = 0;            ///< Newton iterations (factorizations), all rounds
  int rounds = 0;                ///< Newton relaxations: 1 + one per bond broken
  std::size_t bonds_broken = 0;  ///< bonds broken in this relaxation (at equilibrium states)
  double residual_ratio = 0.0;   ///< max |g_free| / mean |contact force| at the end
  bool converged = false;
  std::size_t held_dofs = 0;  ///< singular free DOFs held fixed
  /// AdaptiveQuasiStaticSolver only (0 from a plain Newton relaxation): sub-increments solved
  /// after the increment was cut, and sub-increments relaxed by explicit dynamic relaxation.
  int substeps = 0;
  int fallbacks = 0;
};

/// Buffers of one relaxation, kept between calls so that a solve allocates nothing once
/// they have grown to the RVE's size (one per thread).
struct QuasiStaticWorkspace {
  /// In: the start iterate (driven DOFs prescribed); out: the last iterate.
  std::vector<double> ux, uy, rotation;
  /// In: the pairs with their committed states; out: the bonds broken by the solve marked
  /// (bonded 0, broken 1, their committed deformation kept: the frictional response starts there).
  ContactList base;
  /// Out: the evaluation at the last iterate (forces, trial pair states).
  RveEvaluation evaluation;
  // Internal.
  RveEvaluation start_evaluation;
  std::vector<double> ux0, uy0, rotation0;
  std::vector<long> dof_of;
  Eigen::VectorXd r, r0, rhs, delta, diagonal;
  Eigen::MatrixXd dense;
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  Eigen::PartialPivLU<Eigen::MatrixXd> lu;
  std::vector<Eigen::Triplet<double>> triplets;
  /// The kept factorization (see above): its pair data, kind, held DOFs and the sparse
  /// factors (the dense ones are ldlt and lu above).
  struct Factorization {
    bool valid = false, dense = true, symmetric = true;
    std::vector<double> key;  ///< per pair: 0 (inactive) or 1, n, arms, tangent; then the pairs and DOF map
    std::vector<Eigen::Index> held;
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> sparse_ldlt;
    Eigen::SparseLU<Eigen::SparseMatrix<double>> sparse_lu;
    Factorization() = default;
    // Eigen's sparse factors cannot be copied: a copied workspace starts without a kept
    // factorization (the next direction factors anew).
    Factorization(const Factorization&) {}
    Factorization& operator=(const Factorization&) {
      valid = false;
      return *this;
    }
  } kept;
  std::vector<double> key;                     ///< scratch: the key of the current direction
  std::size_t factorizations = 0, reuses = 0;  ///< counters (benchmarks)
};

/// The relaxation of the free particles (the algorithm above: Newton rounds with the bonds
/// held intact, breakage decided at each converged state) on `ws`.
QuasiStaticReport relax(const RveProblem& rve, const QuasiStaticOptions& options, QuasiStaticWorkspace& ws);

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
  QuasiStaticWorkspace workspace_;
};

}  // namespace polargrain::dem
