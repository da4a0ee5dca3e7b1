#include "fem_driver/static_solver.hpp"

#include <algorithm>
#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "core/log.hpp"

namespace polargrain::fem {

StaticSolver::StaticSolver(const Mesh& mesh, const LoadCase& loads, ConstitutiveModel& model,
                           const SolverOptions& options)
    : mesh_(mesh),
      model_(model),
      options_(options),
      dofs_((check_boundaries_exist(mesh, loads, "boundary conditions"), DofMap(mesh, loads))),
      assembler_(mesh_, dofs_),
      solver_(options.linear_solver) {
  if (options.steps < 1) throw Error("solver: steps must be >= 1");
  if (model.state_count() != assembler_.gauss_point_count())
    throw Error("solver: the constitutive model holds " + std::to_string(model.state_count()) +
                " states for " + std::to_string(assembler_.gauss_point_count()) + " Gauss points");
  if (options.linear_solver == LinearSolverKind::cholmod && !model.symmetric_tangent())
    throw Error("solver: cholmod needs a symmetric tangent; the model '" + model.name() +
                "' is not symmetric, use umfpack");
  const std::size_t n_gauss = assembler_.gauss_point_count();
  strains_.resize(n_gauss);
  stresses_.resize(n_gauss);
  tangents_.resize(n_gauss);
  f_ext_ = assembler_.external_force(mesh, loads);
  d_ = Eigen::VectorXd::Zero(dofs_.dof_count());
  f_int_ = Eigen::VectorXd::Zero(dofs_.dof_count());
  model_.elastic_tangents(tangents_);
  const SparseMatrix K = assembler_.stiffness(tangents_);
  stiffness_scale_ = K.rows() > 0 ? K.diagonal().cwiseAbs().maxCoeff() : 0.0;
  check_connected(K);
  solver_.factor(K);
}

void StaticSolver::check_connected(const SparseMatrix& K) const {
  // A free dof whose stiffness column is empty belongs to a node no element uses: the
  // matrix is singular for that reason, not for rigid motions.
  for (int dof = 0; dof < dofs_.dof_count(); ++dof) {
    const int column = dofs_.equation(dof);
    if (column < 0) continue;
    bool stiff = false;
    for (SparseMatrix::InnerIterator it(K, column); it && !stiff; ++it) stiff = it.value() != 0.0;
    if (stiff) continue;
    const int node = dof / dofs_per_node;
    const bool unused = std::none_of(mesh_.elements.begin(), mesh_.elements.end(), [&](const auto& el) {
      return std::find(el.begin(), el.end(), node) != el.end();
    });
    constexpr const char* names[] = {"u1", "u2", "theta3"};
    if (unused)
      throw Error(fmt::format("solver: stiffness is singular: node {} (at {:g}, {:g}) is not connected to any "
                              "element (remove it from the mesh or prescribe its dofs)",
                              node, mesh_.nodes[node].x(), mesh_.nodes[node].y()));
    throw Error(fmt::format("solver: stiffness is singular: dof {} of node {} (at {:g}, {:g}) has no stiffness",
                            names[dof % dofs_per_node], node, mesh_.nodes[node].x(), mesh_.nodes[node].y()));
  }
}

double StaticSolver::evaluate(double load_factor, Eigen::VectorXd& residual_free) {
  assembler_.strains(d_, strains_);
  model_.update(strains_, stresses_, tangents_);
  f_int_ = assembler_.internal_force(stresses_);
  const Eigen::VectorXd residual = load_factor * f_ext_ - f_int_;
  residual_free = dofs_.free_part(residual);
  double reactions = 0.0;
  for (int dof = 0; dof < dofs_.dof_count(); ++dof)
    if (dofs_.prescribed(dof)) reactions += f_int_[dof] * f_int_[dof];
  // The force level K_ii |d|_inf keeps the criterion meaningful when loads and reactions
  // vanish (rigid motions: the residual is then pure round-off).
  const double reference = std::max({(load_factor * f_ext_).norm(), std::sqrt(reactions),
                                     stiffness_scale_ * d_.cwiseAbs().maxCoeff(), 1e-300});
  const double r = residual_free.norm() / reference;
  if (!std::isfinite(r)) throw Error("solver: residual is not finite (NaN in the stresses?)");
  return r;
}

std::vector<StepReport> StaticSolver::run(const std::function<void(const StepReport&)>& on_step) {
  std::vector<StepReport> reports;
  for (int n = 1; n <= options_.steps; ++n) {
    StepReport report;
    report.step = n;
    report.load_factor = static_cast<double>(n) / options_.steps;
    for (int dof = 0; dof < dofs_.dof_count(); ++dof)
      if (dofs_.prescribed(dof)) d_[dof] = report.load_factor * dofs_.prescribed_values()[dof];
    Eigen::VectorXd r;
    report.residual = evaluate(report.load_factor, r);
    while (report.residual > options_.tolerance && report.iterations < options_.max_iterations) {
      dofs_.add_free_part(solver_.solve(r), d_);
      ++report.iterations;
      report.residual = evaluate(report.load_factor, r);
    }
    report.converged = report.residual <= options_.tolerance;
    log::info("step {}/{}: load factor {:.4g}, {} iteration(s), relative residual {:.3e}{}", n,
              options_.steps, report.load_factor, report.iterations, report.residual,
              report.converged ? "" : " (NOT converged)");
    reports.push_back(report);
    if (!report.converged) {
      model_.rollback();
      break;
    }
    model_.commit();
    if (on_step) on_step(report);
  }
  return reports;
}

}  // namespace polargrain::fem
