#pragma once
// One RVE shared by thousands of Gauss points (docs/dem.md §"Definition and history"):
//  - RveDefinition: immutable, shared through std::shared_ptr<const RveDefinition>:
//    reference positions X, radii, masses, the candidate pairs with their reference
//    distances and initial states, the contact law, driven/free lists, volume, options.
//  - RveHistory: the small per-Gauss-point state: the DOFs of the free particles, the
//    per-pair history (shear and rolling springs, flags) and the committed macro strain
//    (the driven DOFs follow from it by the boundary map, so they are not stored). The
//    rolling springs are stored only when the law has a rolling stiffness (some k_r > 0):
//    with k_r = 0 everywhere theta_r never produces a moment (a spring without stiffness),
//    so it is not history (5 x 5 cohesive RVE: 1,016 instead of 1,592 bytes per point).
//
//   auto definition = make_rve_definition(make_rve_state(particles, V, *law), law);
//   RveHistory committed = initial_history(*definition), trial;
//   RveSolver solver;                              // one per thread (its workspace)
//   RveTrial t = solver.solve(*definition, committed, E, trial);   // committed untouched
//   if (t.report.converged) committed = std::move(trial);          // commit by move
//
// solve() is the QuasiStaticSolver's Newton relaxation (same code, same bits) started from
// the committed free DOFs with the driven DOFs at E; theta_bar = 0 (a rigid rotation of the
// RVE does no work; the FEM's E carries the rotation through gamma12 - gamma21).
// The stress returned is the boundary form S = (1/V) sum_p A_p^T g_p (reactions g_p on the
// driven particles), the work conjugate of E: homogenize()'s boundary_stress.
// A periodic RVE (make_periodic_rve_state, docs/dem.md §17, §18, §15) shares its cell: the
// image particles with their masters and shifts, the pinned translations. Its history holds
// every real particle's DOFs (total: macro field plus fluctuation); a solve moves them by the
// change of the macro field from the committed strain (fluctuation kept), the images follow
// with the jumps of the new strain, and the stress is the consistent contact sum with the
// images at their shifted X (homogenize()'s boundary_stress of a periodic RVE).
#include <cstdint>
#include <memory>
#include <vector>

#include "core/generalized_vectors.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_state.hpp"
#include "dem/solvers/quasi_static_solver.hpp"

namespace polargrain::dem {

struct RveDefinition {
  std::shared_ptr<const ContactLaw> law;
  QuasiStaticOptions options;
  std::vector<double> reference_x, reference_y;  ///< X from the centroid [m]
  std::vector<double> radius, mass;              ///< [m], [kg/m]
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();
  double volume = 0.0;  ///< V [m^2 per m]
  std::vector<std::uint32_t> driven_indices, free_indices;
  std::vector<std::uint32_t> first, second;  ///< candidate pairs (a < b), sorted
  std::vector<double> reference_distance;    ///< per pair [m]
  std::vector<ContactState> initial_state;   ///< per pair, at the reference (bonds made)
  /// Periodic cell (both 0: not periodic) [m] and, periodic only, the RveState fields of the
  /// same names: the image particles (the last image_master.size() particles: their master
  /// and cell shift) and the free particles whose translation is held. Every real particle
  /// is free, none is driven; the image offsets follow from the strain (PeriodicMacroField).
  Eigen::Vector2d cell = Eigen::Vector2d::Zero();
  std::vector<std::uint32_t> image_master;
  std::vector<double> image_shift_x, image_shift_y;
  std::vector<std::uint32_t> pinned_indices;
  /// The law's stiffness bound has k_r > 0 for some state (bonded or not): RveHistory
  /// keeps the rolling springs; else RveHistory::rolling is empty (they do no work).
  bool rolling_spring = true;

  std::size_t size() const { return radius.size(); }
  std::size_t pair_count() const { return first.size(); }
  bool periodic() const { return cell.x() > 0.0; }
  /// Particles that are not images.
  std::size_t real_count() const { return size() - image_master.size(); }
  /// Bytes of the shared definition (once per RVE, not per Gauss point).
  std::size_t bytes() const;
};

/// Per-pair flags of RveHistory::flags.
namespace pair_flag {
inline constexpr std::uint8_t bonded = 1, broken = 2, sliding = 4, rolling_sliding = 8, active = 16;
}

struct RveHistory {
  /// (u_x, u_y, theta) of free particle k at 3k, 3k+1, 3k+2 [m, m, rad].
  std::vector<double> free_dofs;
  std::vector<double> shear;        ///< per pair: ContactState::shear [m]
  std::vector<double> rolling;      ///< per pair: ContactState::rolling [rad]; empty without rolling_spring
  std::vector<std::uint8_t> flags;  ///< per pair: pair_flag bits
  GeneralizedStrain strain;         ///< macro strain the history was committed at

  /// Heap + object bytes of this history.
  std::size_t bytes() const;
  bool operator==(const RveHistory& other) const {
    return free_dofs == other.free_dofs && shear == other.shear && rolling == other.rolling && flags == other.flags &&
           strain.values == other.strain.values;
  }
};

/// Definition from a set-up RVE (make_rve_state) and its law. The state's current
/// displacements are ignored: the definition is the reference configuration with the
/// state's pairs; use history_of() for its committed state.
std::shared_ptr<const RveDefinition> make_rve_definition(const RveState& reference,
                                                         std::shared_ptr<const ContactLaw> law,
                                                         const QuasiStaticOptions& options = {});
/// The reference history: zero DOFs and strain, the initial pair states.
RveHistory initial_history(const RveDefinition& definition);
/// The committed state of an RveState of this definition (its theta_bar must be 0 and its
/// driven committed DOFs those of the boundary map of rve.strain, as after solve()).
RveHistory history_of(const RveDefinition& definition, const RveState& rve);
/// An RveState at a history (committed = current = the history), for the read-outs that
/// take one (homogenize, condensed_tangent).
RveState to_rve_state(const RveDefinition& definition, const RveHistory& history);

struct RveTrial {
  QuasiStaticReport report;
  GeneralizedStress stress;  ///< boundary form (see above); sigma33 = 0
};

/// The solver of one thread: owns the workspace, so a solve allocates nothing in steady state.
class RveSolver {
 public:
  /// Relaxes the RVE at `strain` from `committed` into `trial` (resized as needed).
  /// `committed` is never changed. When not converged, `trial` holds the last iterate.
  RveTrial solve(const RveDefinition& definition, const RveHistory& committed, const GeneralizedStrain& strain,
                 RveHistory& trial);
  /// The Newton workspace (its factorization counters: `factorizations`, `reuses`).
  const QuasiStaticWorkspace& workspace() const { return workspace_; }

 private:
  void load_committed(const RveDefinition& definition, const RveHistory& committed);
  QuasiStaticWorkspace workspace_;
  std::vector<double> committed_x_, committed_y_, committed_rotation_;
  std::vector<double> image_offset_x_, image_offset_y_, image_offset_rotation_;  ///< periodic, at the trial strain
};

/// dem::condensed_tangent at a history (unloading tangent of its committed pair states).
Matrix6 condensed_tangent(const RveDefinition& definition, const RveHistory& history);

}  // namespace polargrain::dem
