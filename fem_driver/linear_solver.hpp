#pragma once
// Sparse direct solvers, factored once and reused for many right-hand sides (the load
// steps and the semi-implicit iterations K^e dd = F_ext - F_int(d) of eq 27-28):
// CHOLMOD supernodal Cholesky for the SPD stiffness (fill-reducing ordering computed on
// the node graph: docs/fem_driver.md §1), UMFPACK LU for a non-symmetric one.
#include <memory>
#include <string>
#include <string_view>

#include "fem_driver/assembly.hpp"

namespace polargrain::fem {

enum class LinearSolverKind { cholmod, umfpack };
/// "cholmod" / "umfpack".
const char* solver_name(LinearSolverKind kind);

/// Fill-reducing ordering of the CHOLMOD factor. The stiffness has one dense block per node
/// pair (all dofs of a node share a column pattern), so `amd` and `nested_dissection` order
/// the node graph (consecutive columns with the same pattern merged: 1/9 of the non-zeros
/// with 3 free dofs per node) and expand the node order to the dofs. `cholmod` is CHOLMOD's
/// own choice on the dof graph (AMD, then METIS when AMD's fill is high; the default before
/// issue 14, kept for comparison).
enum class CholmodOrdering { amd, nested_dissection, cholmod };
/// "amd" / "nested_dissection" / "cholmod".
const char* ordering_name(CholmodOrdering ordering);

/// What CHOLMOD's analysis and factorization did (the CHOLMOD factor only).
struct FactorStatistics {
  std::string ordering;           ///< the ordering CHOLMOD used ("amd", "metis", "nesdis", "given: ...")
  double matrix_nonzeros = 0;     ///< anz: non-zeros of one triangle of K
  double factor_nonzeros = 0;     ///< lnz: non-zeros of L (without supernodal padding)
  double factor_entries = 0;      ///< entries CHOLMOD stores for L (supernodal padding included)
  double flops = 0;               ///< fl: flops of the LL^T factorization
  long supernodes = 0;
  double analyze_seconds = 0;     ///< wall, ordering + symbolic analysis (last analysis)
  double factor_seconds = 0;      ///< wall, last numeric factorization
};

class LinearSolver {
 public:
  explicit LinearSolver(LinearSolverKind kind, CholmodOrdering ordering = CholmodOrdering::amd);
  ~LinearSolver();
  LinearSolver(LinearSolver&&) noexcept;
  LinearSolver& operator=(LinearSolver&&) noexcept;

  /// Symbolic analysis (once per pattern) and numeric factorization. Throws
  /// polargrain::Error when the matrix is singular or, for CHOLMOD, not positive definite
  /// (typically: rigid motions not removed by the boundary conditions).
  void factor(const SparseMatrix& K);
  /// The symbolic analysis alone (factor() calls it when the pattern changed).
  void analyze(const SparseMatrix& K);
  /// Solves K x = rhs with the kept factorization.
  Eigen::VectorXd solve(const Eigen::VectorXd& rhs) const;
  bool factored() const { return factored_; }
  LinearSolverKind kind() const { return kind_; }
  CholmodOrdering ordering() const { return ordering_; }
  /// CHOLMOD's figures of the last analysis/factorization (zeros for UMFPACK).
  const FactorStatistics& statistics() const { return statistics_; }
  int factorizations() const { return factorizations_; }
  int solves() const { return solves_; }

 private:
  struct Impl;
  bool same_pattern(const SparseMatrix& K) const;
  LinearSolverKind kind_;
  CholmodOrdering ordering_;
  std::unique_ptr<Impl> impl_;
  FactorStatistics statistics_;
  bool factored_ = false;
  int factorizations_ = 0;
  mutable int solves_ = 0;
};

}  // namespace polargrain::fem
