#include "dem/solvers/adaptive_quasi_static_solver.hpp"

#include <algorithm>

namespace polargrain::dem {
namespace {

/// Adds the work of one sub-increment's relaxation to the report of the whole increment.
void add_substep_work(QuasiStaticReport& total, const QuasiStaticReport& part) {
  total.iterations += part.iterations;
  total.rounds += part.rounds;
  total.bonds_broken += part.bonds_broken;
  total.held_dofs = std::max(total.held_dofs, part.held_dofs);
  total.residual_ratio = part.residual_ratio;
}

}  // namespace

AdaptiveQuasiStaticSolver::AdaptiveQuasiStaticSolver(const ContactLaw& law, QuasiStaticOptions options,
                                                     AdaptiveOptions adaptive)
    : newton_(law, options), explicit_(law, adaptive.relaxation), adaptive_(adaptive) {}

QuasiStaticReport AdaptiveQuasiStaticSolver::relax_dynamically(RveState& rve, const GeneralizedStrain& strain,
                                                                double theta_bar) {
  apply_boundary(rve, strain, theta_bar);
  const ExplicitReport relaxed = explicit_.relax(rve);
  QuasiStaticReport report;
  report.converged = relaxed.converged;
  report.residual_ratio = relaxed.unbalanced_ratio;
  if (!relaxed.converged || !adaptive_.polish) return report;
  // Newton from the relaxed (committed) state: a small increment of the same equilibrium.
  RveState at_rest = rve;
  const QuasiStaticReport polished = newton_.solve(rve);
  if (polished.converged) return polished;
  rve = std::move(at_rest);
  return report;
}

QuasiStaticReport AdaptiveQuasiStaticSolver::apply(RveState& rve, const GeneralizedStrain& strain, double theta_bar) {
  const RveState start = rve;
  QuasiStaticReport total = newton_.apply(rve, strain, theta_bar);
  if (total.converged) return total;
  rve = start;
  // Cut: sub-increments along the straight strain path from the committed strain, halved
  // while Newton stalls and doubled again after each one that converges.
  const Eigen::Matrix<double, 7, 1> from = start.strain.values, to = strain.values;
  const double theta_from = start.theta_bar;
  double done = 0.0, fraction = 0.5;
  RveState before;
  while (done < 1.0) {
    fraction = std::min(fraction, 1.0 - done);
    const bool last = done + fraction >= 1.0 - 1e-12;
    const double next = last ? 1.0 : done + fraction;
    GeneralizedStrain e = strain;
    double theta = theta_bar;
    if (!last) {
      e.values = from + next * (to - from);
      theta = theta_from + next * (theta_bar - theta_from);
    }
    before = rve;
    QuasiStaticReport part = newton_.apply(rve, e, theta);
    if (!part.converged) {
      rve = before;
      if (0.5 * fraction >= adaptive_.min_fraction * (1.0 - 1e-12)) {
        fraction *= 0.5;
        continue;
      }
      part = relax_dynamically(rve, e, theta);
      ++total.fallbacks;
      if (!part.converged) {
        add_substep_work(total, part);
        rve = start;
        total.converged = false;
        return total;
      }
    }
    add_substep_work(total, part);
    ++total.substeps;
    done = next;
    fraction *= 2.0;
  }
  total.converged = true;
  return total;
}

}  // namespace polargrain::dem
