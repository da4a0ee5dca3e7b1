#pragma once
// Sparse direct solvers, factored once and reused for many right-hand sides (the load
// steps and the semi-implicit iterations K^e dd = F_ext - F_int(d) of eq 27-28):
// CHOLMOD supernodal Cholesky (its own AMD/METIS ordering choice) for the SPD stiffness,
// UMFPACK LU for a non-symmetric one.
#include <memory>
#include <string>

#include "fem_driver/assembly.hpp"

namespace polargrain::fem {

enum class LinearSolverKind { cholmod, umfpack };
/// "cholmod" / "umfpack".
const char* solver_name(LinearSolverKind kind);

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind);
  ~LinearSolver();
  LinearSolver(LinearSolver&&) noexcept;
  LinearSolver& operator=(LinearSolver&&) noexcept;

  /// Symbolic analysis (once per pattern) and numeric factorization. Throws
  /// polargrain::Error when the matrix is singular or, for CHOLMOD, not positive definite
  /// (typically: rigid motions not removed by the boundary conditions).
  void factor(const SparseMatrix& K);
  /// Solves K x = rhs with the kept factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;
  bool factored() const { return factored_; }
  LinearSolverKind kind() const { return kind_; }
  int factorizations() const { return factorizations_; }
  int solves() const { return solves_; }

 private:
  struct Impl;
  LinearSolverKind kind_;
  std::unique_ptr<Impl> impl_;
  bool factored_ = false;
  int factorizations_ = 0;
  mutable int solves_ = 0;
};

}  // namespace polargrain::fem
