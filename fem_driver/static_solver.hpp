#pragma once
// Quasi-static load stepping (docs/fem_driver.md §1). The stiffness is assembled from the model's
// elastic tangents K^e and factored ONCE; every step then iterates
//     K^e dd = F_ext(s_n) - F_int(d),   d <- d + dd
// until ||r_free|| <= tolerance * max(||F_ext||, ||reactions||, max K_ii |d|_inf). For the linear elastic
// model one correction is exact (the second residual is round-off); for the later DEM
// mode this is the semi-implicit scheme of eq 25-28 with the same factorization.
// Loads and prescribed values are scaled linearly: s_n = n / steps.
#include <functional>
#include <vector>

#include "fem_driver/assembly.hpp"
#include "fem_driver/constitutive_model.hpp"
#include "fem_driver/linear_solver.hpp"

namespace polargrain::fem {

struct SolverOptions {
  LinearSolverKind linear_solver = LinearSolverKind::cholmod;
  int steps = 1;
  int max_iterations = 25;
  double tolerance = 1e-10;  ///< relative residual
};

struct StepReport {
  int step = 0;              ///< 1-based
  double load_factor = 0.0;
  int iterations = 0;        ///< linear solves in the step
  double residual = 0.0;     ///< final relative residual
  bool converged = false;
};

class StaticSolver {
 public:
  StaticSolver(const Mesh& mesh, const LoadCase& loads, ConstitutiveModel& model,
               const SolverOptions& options);
  // The assembler refers to the members mesh_ and dofs_: not copyable or movable.
  StaticSolver(const StaticSolver&) = delete;
  StaticSolver& operator=(const StaticSolver&) = delete;

  /// Runs all steps; `on_step` is called after each converged step (for output). Stops at
  /// the first step that does not converge (its report has converged = false).
  std::vector<StepReport> run(const std::function<void(const StepReport&)>& on_step = {});

  const Eigen::VectorXd& displacement() const { return d_; }  ///< full dof vector
  std::span<const GeneralizedStrain> strains() const { return strains_; }
  std::span<const GeneralizedStress> stresses() const { return stresses_; }
  const DofMap& dofs() const { return dofs_; }
  const Assembler& assembler() const { return assembler_; }
  const LinearSolver& linear_solver() const { return solver_; }
  /// Full-size F_int at the current state (reactions at the prescribed dofs).
  const Eigen::VectorXd& internal_force() const { return f_int_; }

 private:
  /// Strains, stresses, F_int at the current d; returns the relative residual.
  double evaluate(double load_factor, Eigen::VectorXd& residual_free);
  /// Throws naming the node when a free dof has an empty stiffness column.
  void check_connected(const SparseMatrix& K) const;

  const Mesh& mesh_;
  ConstitutiveModel& model_;
  SolverOptions options_;
  DofMap dofs_;
  Assembler assembler_;
  LinearSolver solver_;
  Eigen::VectorXd f_ext_;  ///< at load factor 1
  double stiffness_scale_ = 0.0;  ///< max |K_ii| of the factored stiffness
  Eigen::VectorXd d_;
  Eigen::VectorXd f_int_;
  std::vector<GeneralizedStrain> strains_;
  std::vector<GeneralizedStress> stresses_;
  std::vector<Matrix7> tangents_;
};

}  // namespace polargrain::fem
