#pragma once
// The nonlinear static solve of a GrainSpecimen under load steps (docs/fem/dns.md §5): the
// specimen's own contact law (dem's, from spec.material: bond breaking, Coulomb sliding and
// rolling, contacts opening and closing) with its history committed between steps, in small
// displacements about the reference (the kinematics of the linear DNS and of dem's
// quasi-static solver).
//
// Per step the load factor goes to k / steps and the grains are relaxed as dem's
// quasi-static solver relaxes an RVE (docs/dem.md §6): Newton with the bonds held intact
// (the law's with_intact_bonds()) on the consistent tangent K = sum_c w_c T_c^T (dQ/dq)_c T_c
// of the whole specimen, factored by CHOLMOD (fem_driver/linalg) while it is symmetric and
// by UMFPACK's LU when a sliding contact makes it not (a symmetric direction is first tried
// by conjugate gradients preconditioned by the last Cholesky factor: K changes by low rank
// between iterations), with a backtracking line search; at the
// converged state the law's own criterion is evaluated and the most overstressed bond that
// exceeds it is broken (with its mirror partner on the quarter), and the grains are relaxed
// again, until no bond exceeds at an equilibrium. A step whose Newton stalls is retried
// with half the increment, up to max_cuts times; then the run stops (under traction
// control: the load has passed the specimen's peak).
// A bond to a mirror image is a pair of dem's with an image particle whose dofs are the
// grain's through the sign map: the law sees the same kinematics as the full plate.
//
//   NonlinearDnsLoad load = edge_load(specimen, DnsControl::displacement, 8e-4);
//   NonlinearDnsResult r = solve_nonlinear_dns(specimen, load, {.steps = 32});
#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "dem/contact/contact_state.hpp"
#include "fem_driver/dns/grain_specimen.hpp"
#include "fem_driver/dns/linear_dns.hpp"

namespace polargrain::fem_driver {

/// What is applied at load factor lambda: the forces lambda * force on the free dofs and
/// u_d = lambda * prescribed_value on each prescribed dof d (3p + i).
struct NonlinearDnsLoad {
  Eigen::VectorXd force;                 ///< 3N at lambda = 1 [N/m; N for a moment]
  std::vector<std::size_t> prescribed;   ///< dofs with a displacement (held ones: value 0)
  std::vector<double> prescribed_value;  ///< at lambda = 1 [m, rad]
  /// The loaded edge's u_x dofs (x = W): the edge force is the sum of their internal
  /// forces (the reaction under displacement control), the edge displacement their mean.
  std::vector<std::size_t> edge_dofs;
  double edge_length = 0.0;  ///< the loaded edge's length [m]: edge stress = edge force / it
  double traction = 0.0;     ///< t at lambda = 1 under traction control, else 0 [Pa]
};

enum class DnsControl { traction, displacement };

/// The specimen's edge loading at load factor 1: a traction t as solve_linear_dns applies it
/// (force t l_p and moment on each loaded grain; the full plate's three anchor dofs held),
/// or a displacement U of the loaded grains' centres along x (u_x = U on x = W, -U on
/// x = -W; their u_y and theta free; the full plate's first anchor's u_y held).
NonlinearDnsLoad edge_load(const GrainSpecimen& specimen, DnsControl control, double value);

struct NonlinearDnsSettings {
  int steps = 1;
  /// Converged when max |residual| over the free dofs <= tolerance x the force scale (the
  /// largest applied load or internal force, reactions included).
  double tolerance = 1e-9;
  int max_iterations = 30;  ///< Newton iterations per relaxation round
  int max_cuts = 6;         ///< halvings of a step's increment before the run stops
  std::size_t max_breaks_per_step = 100000;
  /// From this many free dofs on a symmetric direction is first tried by conjugate gradients
  /// preconditioned by the last Cholesky factor (below, a factor costs a few solves).
  long preconditioned_from_dofs = 50000;
};

struct DnsStepRecord {
  int step = 0;
  double load_factor = 0.0;
  double edge_force = 0.0;         ///< sum of the edge dofs' internal forces [N/m]
  double edge_stress = 0.0;        ///< edge_force / edge length [Pa]
  double edge_displacement = 0.0;  ///< mean u_x of the edge grains [m]
  int iterations = 0;              ///< Newton iterations (factorizations) of the step
  int rounds = 0;                  ///< relaxations: 1 + one per break, over the tries
  int cuts = 0;                    ///< halvings of the increment
  std::size_t broken_bonds = 0;    ///< listed bonds broken so far
  std::size_t broken_in_step = 0;
  std::size_t sliding_contacts = 0;  ///< active unbonded pairs at the Coulomb (or rolling) limit
  std::size_t open_contacts = 0;     ///< broken bonds carrying no force
  double residual = 0.0;             ///< max |residual| / force scale at the end
  double seconds = 0.0;
};

struct NonlinearDnsResult {
  std::vector<DnsStepRecord> steps;  ///< the converged steps
  /// The last converged step in the linear solve's fields (bond_load: each bond's internal
  /// load B^T Q in b's own frame; traction: lambda t, or the edge stress under displacement
  /// control; residual over the free dofs / the force scale), for the probes.
  LinearDnsSolution state;
  std::vector<dem::ContactState> bonds;  ///< the committed state of each specimen bond
  /// Per grain: its broken bonds and its sliding contacts (a bond to an image counts for its
  /// grain a; the image's grain has its own bond to a's image).
  std::vector<int> grain_broken, grain_sliding;
  bool completed = false;
  std::string stopped;       ///< why the run stopped early
  double load_factor = 0.0;  ///< the last committed one (within a step, when it stopped)
  int iterations = 0, factorizations = 0, unsymmetric_factorizations = 0;
  /// Newton directions solved by conjugate gradients preconditioned by the last Cholesky
  /// factor instead of a factorization, and their CG iterations (one solve with it each).
  int preconditioned_directions = 0, conjugate_gradient_iterations = 0;
  double evaluate_seconds = 0.0, assemble_seconds = 0.0, factor_seconds = 0.0;
};

/// Called after every converged step with the result so far.
using DnsStepObserver = std::function<void(const NonlinearDnsResult&)>;

/// Throws polargrain::Error for a load that does not match the specimen or bad settings.
NonlinearDnsResult solve_nonlinear_dns(const GrainSpecimen& specimen, const NonlinearDnsLoad& load,
                                       const NonlinearDnsSettings& settings, const DnsStepObserver& observer = {});

}  // namespace polargrain::fem_driver
