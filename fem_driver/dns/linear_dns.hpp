#pragma once
// The linear static solve of a GrainSpecimen (docs/fem/dns.md): K u = f over the grains'
// dofs (u_x, u_y, theta) with K the sum of every bond's stiffness at the reference state
// (dem's pair stiffness of the RVE's contact law; a bond to a mirror image through the
// image's sign map, at half weight), a uniform traction t on the loaded edge as forces t
// times each loaded grain's edge length (the lattice: 2R) on its centre, factored by CHOLMOD (fem_driver/linalg). The quarter needs no
// constraint (its mirror bonds hold it); the full plate is solved with three dofs held and
// the rigid motion then removed so that the mean displacement and rotation are zero (what
// the symmetric solution has). The probes the FEM has too:
//  - section_stress: the x-force the bonds crossing the line x = 0 carry between y0 and y1
//    (cell faces; a bond whose midpoint is on a face counts half), divided by y1 - y0;
//  - apparent_modulus: t x_load / u_load, the loaded grains' mean x and mean u_x (the
//    lattice quarter: t (W - R) / the loaded column's mean u_x; the full plate: the
//    differences between the right and the left edge's means);
//  - grain_stress: sigma_p = (1/A_p) sum_c (x_c - x_p) (x) f_c, i.e. sigma_ij = (1/A_p)
//    sum_c (x_c - x_p)_i f_c,j, with f_c the bond force ON the grain, x_c the bond's contact
//    point (the middle of the discs' overlap: the midpoint of equal discs) and A_p the
//    grain's area (the lattice: its 2R x 2R cell; a packing: pi R_p^2 / (1 - porosity)).
//    The load on an edge grain acts at its centre and is not a bond force: its stress lacks it.
#include <Eigen/Core>
#include <vector>

#include "fem_driver/dns/grain_specimen.hpp"
#include "fem_driver/linalg/linear_solver.hpp"
#include "fem_driver/linalg/sparse_matrix.hpp"

namespace polargrain::fem_driver {

struct LinearDnsSolution {
  double traction = 0.0;           ///< t [Pa] on the loaded edge(s)
  Eigen::VectorXd dofs;            ///< 3N: u_x, u_y [m], theta [rad] of grain p at 3p..3p+2
  Eigen::VectorXd internal_force;  ///< 3N: K u
  Eigen::VectorXd external_force;  ///< 3N: the applied loads f
  double residual = 0.0;           ///< max |K u - f| over the free dofs / max |f|
  double applied_force = 0.0;      ///< sum of the loads on the right edge [N/m]
  double apparent_modulus = 0.0;   ///< [Pa]
  std::vector<Eigen::Matrix2d> grain_stress;
  /// Per bond: K_c (u_a, image of u_b), unweighted: minus the bond force ON a (head) and ON
  /// b or its image (tail), in the image's frame.
  std::vector<Eigen::Matrix<double, 6, 1>> bond_load;
  std::size_t free_dofs = 0;
  double assemble_seconds = 0.0, factor_seconds = 0.0;
  FactorStatistics factor_statistics;  ///< CHOLMOD's analysis and factor (where the time goes)
};

/// K = sum_c w_c T_c^T K_c T_c over the dofs numbered by `index` (index[3p + i] = the free
/// number of grain p's dof i, -1 for a held one; `free` of them), built as compressed
/// columns directly: the pattern from the grain graph (a 3 x 3 block per pair of bonded
/// grains, structural zeros kept), then every bond's blocks added in place.
SparseMatrix specimen_stiffness(const GrainSpecimen& specimen, const std::vector<int>& index, int free);
/// The same with bond c's matrix `bond_matrices[c]` on (u_a, theta_a, u_b, theta_b) of b
/// itself (unweighted; its weight applied here) in place of its reference stiffness: a
/// tangent of the nonlinear DNS (dns/nonlinear_dns.hpp), perhaps not symmetric.
SparseMatrix specimen_stiffness(const GrainSpecimen& specimen, const std::vector<int>& index, int free,
                                const std::vector<BondStiffness>& bond_matrices);

/// From solution.dofs, .bond_load, .external_force and .traction: the internal force sum_c
/// w_c g_c, the grain stresses, the residual max |internal - external| over the dofs not
/// `held` / max |external| and the apparent modulus (what solve_linear_dns reports).
void complete_dns_solution(const GrainSpecimen& specimen, const std::vector<bool>& held, LinearDnsSolution& solution);

/// The full plate: the rigid motion (translation and rotation) with which the mean
/// displacement and the mean rotation about the centre vanish, taken out of u (3N).
void remove_dns_rigid_motion(const GrainSpecimen& specimen, Eigen::VectorXd& u);

LinearDnsSolution solve_linear_dns(const GrainSpecimen& specimen, double traction);

/// The window probe (docs/fem/dns.md §2): the grains of the specimen as solved (on the
/// quarter its own grains, not their images) whose centres x_p satisfy |x_p - point| <= radius
/// (to 1e-9 R), and the area average of their grain stresses, sum_p A_p sigma_p / sum_p A_p
/// with A_p the grain's area (the lattice: its 2R x 2R cell): the area average of the piecewise constant field that
/// gives every cell its grain's stress, over the union of the counted cells.
struct WindowAverage {
  std::size_t grains = 0;
  double area = 0.0;                                ///< sum_p A_p [m^2]
  Eigen::Matrix2d stress = Eigen::Matrix2d::Zero();  ///< sigma_ij, the grain stress's index order [Pa]
};

/// Throws polargrain::Error for radius <= 0 or a window that holds no grain.
WindowAverage window_stress(const GrainSpecimen& specimen, const LinearDnsSolution& solution,
                            const Eigen::Vector2d& point, double radius);

/// Mean sigma_xx across the line x = x0 between y0 < y1 (the lattice: cell faces on x = 0)
/// [Pa]: the x-force of the bonds whose branch crosses the line there, over y1 - y0.
double section_stress(const GrainSpecimen& specimen, const LinearDnsSolution& solution, double y0, double y1,
                      double x0 = 0.0);

/// The lowest cell face at or above the hole on x = 0: where the ligament's first cell begins
/// (a random packing: the hole's radius).
double hole_top_face(const GrainSpecimen& specimen);

}  // namespace polargrain::fem_driver
