#include "fem_driver/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>

#include "core/error.hpp"

namespace polargrain::fem {

const char* solver_name(LinearSolverKind kind) {
  return kind == LinearSolverKind::cholmod ? "cholmod" : "umfpack";
}

struct LinearSolver::Impl {
  Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> cholmod;
  Eigen::UmfPackLU<SparseMatrix> umfpack;
  /// Eigen's UmfPackLU keeps pointers into the factored matrix (umfpack_di_solve reads it
  /// for iterative refinement), so the matrix must outlive the factorization.
  SparseMatrix umfpack_matrix;
  Eigen::Index analysed_size = -1;
  Eigen::Index analysed_nonzeros = -1;
};

LinearSolver::LinearSolver(LinearSolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {}
LinearSolver::~LinearSolver() = default;
LinearSolver::LinearSolver(LinearSolver&&) noexcept = default;
LinearSolver& LinearSolver::operator=(LinearSolver&&) noexcept = default;

void LinearSolver::factor(const SparseMatrix& K) {
  if (K.rows() == 0) throw Error("linear solver: no free degrees of freedom");
  // The symbolic analysis depends on the pattern only; redo it when the pattern changes.
  const bool same_pattern = impl_->analysed_size == K.rows() && impl_->analysed_nonzeros == K.nonZeros();
  factored_ = false;
  if (kind_ == LinearSolverKind::cholmod) {
    if (!same_pattern) impl_->cholmod.analyzePattern(K);
    impl_->cholmod.factorize(K);
    if (impl_->cholmod.info() != Eigen::Success)
      throw Error("linear solver (cholmod): stiffness is not positive definite; are all rigid "
                  "motions (u1, u2 and the rotation) removed by the boundary conditions?");
  } else {
    impl_->umfpack_matrix = K;
    if (!same_pattern) impl_->umfpack.analyzePattern(impl_->umfpack_matrix);
    impl_->umfpack.factorize(impl_->umfpack_matrix);
    if (impl_->umfpack.info() != Eigen::Success)
      throw Error("linear solver (umfpack): stiffness is singular; are all rigid motions removed "
                  "by the boundary conditions?");
  }
  impl_->analysed_size = K.rows();
  impl_->analysed_nonzeros = K.nonZeros();
  factored_ = true;
  ++factorizations_;
}

Eigen::VectorXd LinearSolver::solve(const Eigen::VectorXd& rhs) const {
  if (!factored_) throw Error("linear solver: solve called before factor");
  ++solves_;
  Eigen::VectorXd x = kind_ == LinearSolverKind::cholmod ? Eigen::VectorXd(impl_->cholmod.solve(rhs))
                                                         : Eigen::VectorXd(impl_->umfpack.solve(rhs));
  if (!x.allFinite()) throw Error(std::string("linear solver (") + solver_name(kind_) + "): solution is not finite");
  return x;
}

}  // namespace polargrain::fem
