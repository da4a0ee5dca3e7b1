#pragma once
// The state of one DEM RVE as a copyable value: the FEM keeps one per Gauss point and rolls
// back a rejected iteration by copying it back (save = copy, restore = assign).
//
//   RveState rve = make_rve_state(particles, volume, *law);   // driven flags from particles
//   QuasiStaticSolver solver(*law);
//   GeneralizedStrain E;  E.gamma11() = 1e-4;
//   solver.apply(rve, E);                  // boundary by the second-order map, interior relaxed
//   RveResponse r = homogenize(rve, *law); // sigma, couple stress, statistics
//
// Boundary control (docs/dem.md §7, the uniform-displacement BC of the paper): a driven
// particle at X (from the centroid) gets
//   u = H X + 1/2 (kappa . X) W X,  theta = theta_bar + kappa . X,  H = gamma + theta_bar W,
// W = [[0,-1],[1,0]]; free particles are relaxed.
// A periodic RVE (make_periodic_rve_state, docs/dem.md §17, §18) is a cell Lx x Ly: every
// real particle is free, u = H X + 1/2 (kappa . X) W X + w, theta = kappa . X + phi with
// (w, phi) periodic, one particle's translation pinned (the two rigid translations). A pair
// across the cell boundary joins a to an image of b, an *image particle* appended after the
// real ones at X_b + s (s a cell shift): its DOFs are its master's plus the macro field's
// jump (u_M(X_b + s) - u_M(X_b), kappa . s), its loads are folded onto the master.
// All RVE solvers use small-displacement kinematics about the reference positions X.
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <vector>

#include "core/generalized_vectors.hpp"
#include "dem/contact/contact_detection.hpp"
#include "dem/contact/particles.hpp"
#include "dem/laws/contact_law.hpp"

namespace polargrain::dem {

/// The six in-plane components, in this order, of every 6-vector and 6x6 of dem/.
inline constexpr int in_plane_components[6] = {component::gamma11, component::gamma22, component::gamma12,
                                               component::gamma21, component::kappa31, component::kappa32};
using Vector6 = Eigen::Matrix<double, 6, 1>;
using Matrix6 = Eigen::Matrix<double, 6, 6>;

struct RveState {
  Particles particles;                           ///< x, y = centroid + X + u (kept in sync); rotation = theta [rad]
  std::vector<double> reference_x, reference_y;  ///< X from the centroid [m]
  std::vector<double> displacement_x, displacement_y;  ///< u [m] (exact, not x - X)
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  ///< mass centroid of the reference [m]
  double volume = 0.0;                                 ///< V [m^2 per m]
  ContactList contacts;                                ///< pairs and committed states
  /// DOFs (u_x, u_y, theta) at which contacts.state was committed: solvers evaluate the
  /// contact laws on the increment from these (apply_boundary moves only the driven DOFs).
  std::vector<double> committed_x, committed_y, committed_rotation;
  GeneralizedStrain strain;  ///< macro strain last applied to the boundary
  double theta_bar = 0.0;    ///< macro rotation last applied [rad]
  std::vector<std::uint32_t> driven_indices, free_indices;
  /// Periodic cell (both 0: not periodic) [m].
  Eigen::Vector2d cell = Eigen::Vector2d::Zero();
  /// Periodic only: image particle k is particle real_count() + k, an image of
  /// image_master[k] shifted by (image_shift_x[k], image_shift_y[k]); image_offset_x/y is
  /// u_M(X_b + s) - u_M(X_b) of the strain last applied (the image's displacement minus its
  /// master's: H s plus the quadratic field's jump), image_offset_rotation kappa . s.
  std::vector<std::uint32_t> image_master;
  std::vector<double> image_shift_x, image_shift_y, image_offset_x, image_offset_y, image_offset_rotation;
  /// Periodic only: the free particles whose translation is held (the rigid translations).
  std::vector<std::uint32_t> pinned_indices;

  std::size_t size() const { return particles.size(); }
  bool periodic() const { return cell.x() > 0.0; }
  /// Particles that are not images.
  std::size_t real_count() const { return size() - image_master.size(); }
};

/// Sets up an RVE: centroid and X, contacts on X (range of the law), bonds of the law.
/// Throws polargrain::Error when V <= 0, no particle is driven, or sizes disagree.
RveState make_rve_state(const Particles& particles, double volume, const ContactLaw& law);

/// A periodic RVE of the cell [cell_x x cell_y] (particles at their positions in any
/// translate of it; the driven flags are ignored): every particle free but particle 0's
/// translation, the pairs within the law's range over the cell and its 8 neighbours made
/// through image particles, bonds of the law, V = cell_x cell_y. Throws polargrain::Error
/// when the cell is not larger than the pair reach (the nearest images would not suffice)
/// or a particle lies outside the cell.
RveState make_periodic_rve_state(const Particles& particles, double cell_x, double cell_y, const ContactLaw& law);

/// d(u1, u2, theta)/d(gamma11, gamma22, gamma12, gamma21, kappa31, kappa32) at X: the
/// boundary-control matrix A_p of a driven particle (theta_bar excluded: it does no work).
Eigen::Matrix<double, 3, 6> boundary_map(double X1, double X2);

/// The second-order boundary map of (strain, theta_bar): (u1, u2, theta) of a driven
/// particle at X (the formula above; one place, so every path computes the same bits).
class BoundaryMotion {
 public:
  BoundaryMotion(const GeneralizedStrain& strain, double theta_bar = 0.0);
  Eigen::Vector3d at(double X1, double X2) const;

 private:
  Eigen::Matrix2d h_;
  Eigen::Vector2d kappa_;
  double theta_bar_;
};

/// Periodic (docs/dem.md §18.1): the macro field u_M = H X + 1/2 (kappa . X) W X,
/// theta_M = kappa . X of (strain, theta_bar) as every periodic path uses it (one place, so
/// the RveState and the RveDefinition paths compute the same bits).
class PeriodicMacroField {
 public:
  PeriodicMacroField(const GeneralizedStrain& strain, double theta_bar = 0.0);
  /// (u_M(X + s) - u_M(X), kappa . s): the DOF offset of an image at X + s of a master at X.
  Eigen::Vector3d image_offset(const Eigen::Vector2d& X, const Eigen::Vector2d& s) const;
  /// (u_M(X) - u_M,last(X), theta_M(X) - theta_M,last(X)): how a real particle at X moves
  /// when the field changes from `last` to this one (its fluctuation kept).
  Eigen::Vector3d change_from(const PeriodicMacroField& last, const Eigen::Vector2d& X) const;

 private:
  Eigen::Matrix2d h_;
  Eigen::Vector2d kappa_;
};

/// Prescribes the driven particles for (strain, theta_bar); free particles are untouched.
/// strain.gamma33() must be 0 (plane strain), else polargrain::Error.
/// Periodic: every real particle gets the change of the macro field at X (u += u_M - u_M,last,
/// theta += (kappa - kappa_last) . X; its fluctuation kept), the images follow their masters
/// with the macro field's jump across the cell (docs/dem.md §18).
void apply_boundary(RveState& rve, const GeneralizedStrain& strain, double theta_bar = 0.0);

/// Small-displacement ForceInput of the RVE with the given trial DOFs (u_x, u_y, theta) and
/// increments (trial minus committed); spans must outlive the returned value.
ForceInput rve_force_input(const RveState& rve, std::span<const double> trial_ux, std::span<const double> trial_uy,
                           std::span<const double> increment_x, std::span<const double> increment_y,
                           std::span<const double> increment_rotation);

/// Periodic: sets the image particles' DOFs from their masters' (u + offset, theta + offset).
void sync_images(const RveState& rve, std::span<double> ux, std::span<double> uy, std::span<double> rotation);

/// Bytes of state per particle held by an RveState (all per-particle vectors).
std::size_t rve_bytes_per_particle();

}  // namespace polargrain::dem
