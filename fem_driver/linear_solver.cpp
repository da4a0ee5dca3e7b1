#include "fem_driver/linear_solver.hpp"

#include <Eigen/CholmodSupport>
#include <Eigen/UmfPackSupport>

#include <cmath>
#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "core/log.hpp"

namespace polargrain::fem {

const char* solver_name(LinearSolverKind kind) {
  return kind == LinearSolverKind::cholmod ? "cholmod" : "umfpack";
}

/// Eigen's supernodal LLT with CHOLMOD's rcond (min/max of diag(L), squared) of its factor.
class SupernodalLlt : public Eigen::CholmodSupernodalLLT<SparseMatrix, Eigen::Lower> {
 public:
  double rcond() { return m_cholmodFactor != nullptr ? cholmod_rcond(m_cholmodFactor, &cholmod()) : 0.0; }
};

struct LinearSolver::Impl {
  SupernodalLlt cholmod;
  Eigen::UmfPackLU<SparseMatrix> umfpack;
  /// Eigen's UmfPackLU keeps pointers into the factored matrix (umfpack_di_solve reads it
  /// for iterative refinement), so the matrix must outlive the factorization.
  SparseMatrix umfpack_matrix;
  Eigen::Index analysed_size = -1;
  Eigen::Index analysed_nonzeros = -1;
};

namespace {

/// CHOLMOD reports through its common object; it would print to stdout, which belongs to
/// the tools' results. Its messages go to the log (stderr) instead.
void cholmod_message_to_log(int status, const char* file, int line, const char* message) {
  if (status < 0) log::error("cholmod: {} ({}:{})", message, file, line);
  else log::info("cholmod: {} ({}:{})", message, file, line);  // our own error explains it
}

/// Below this CHOLMOD rcond estimate (min/max diag(L), squared) K is singular to round-off.
constexpr double singular_rcond = 1e-14;

/// Entries whose square overflows make the factorization overflow although K is finite.
constexpr double overflow_limit = 1e150;

double max_abs_entry(const SparseMatrix& K) {
  double m = 0.0;
  for (int j = 0; j < K.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(K, j); it; ++it) m = std::max(m, std::abs(it.value()));
  return m;
}

[[noreturn]] void explain_failed_factorization(const SparseMatrix& K, LinearSolverKind kind) {
  const double largest = max_abs_entry(K);
  if (largest > overflow_limit)
    throw Error(fmt::format("linear solver ({}): the factorization overflows: stiffness entries reach {:g} "
                            "(overflowing moduli? use units that keep them below about 1e150)",
                            solver_name(kind), largest));
  throw Error(fmt::format("linear solver ({}): stiffness is singular{}; are all rigid motions (u1, u2 and the "
                          "rotation) removed by the boundary conditions?",
                          solver_name(kind), kind == LinearSolverKind::cholmod ? " or not positive definite" : ""));
}

}  // namespace

LinearSolver::LinearSolver(LinearSolverKind kind) : kind_(kind), impl_(std::make_unique<Impl>()) {
  cholmod_common& common = impl_->cholmod.cholmod();
  common.print = 0;  // nothing printed by CHOLMOD itself ...
  common.error_handler = cholmod_message_to_log;  // ... every message to the log
}
LinearSolver::~LinearSolver() = default;
LinearSolver::LinearSolver(LinearSolver&&) noexcept = default;
LinearSolver& LinearSolver::operator=(LinearSolver&&) noexcept = default;

void LinearSolver::factor(const SparseMatrix& K) {
  if (K.rows() == 0) throw Error("linear solver: no free degrees of freedom");
  // The symbolic analysis depends on the pattern only; redo it when the pattern changes.
  const bool same_pattern = impl_->analysed_size == K.rows() && impl_->analysed_nonzeros == K.nonZeros();
  factored_ = false;
  for (int j = 0; j < K.outerSize(); ++j)
    for (SparseMatrix::InnerIterator it(K, j); it; ++it)
      if (!std::isfinite(it.value()))
        throw Error(fmt::format("linear solver ({}): the stiffness has non-finite entries (row {}, column {}: {}); "
                                "overflowing moduli or a degenerate element?",
                                solver_name(kind_), it.row(), it.col(), it.value()));
  if (kind_ == LinearSolverKind::cholmod) {
    if (!same_pattern) impl_->cholmod.analyzePattern(K);
    impl_->cholmod.factorize(K);
    if (impl_->cholmod.info() != Eigen::Success) explain_failed_factorization(K, kind_);
    // A singular K (rigid motion left) does not always stop the factorization: whether the
    // pivot of the null direction comes out <= 0 or as round-off > 0 depends on the BLAS's
    // order of operations (reference BLAS: <= 0; OpenBLAS: ~1e-16 relative). Its rcond
    // estimate tells: round-off pivots give ~1e-16, a sound stiffness far more (>= 1/cond).
    if (const double rcond = impl_->cholmod.rcond(); !(rcond > singular_rcond)) {
      log::info("cholmod: rcond estimate {:.3e} <= {:g}: numerically singular", rcond, singular_rcond);
      explain_failed_factorization(K, kind_);
    }
  } else {
    impl_->umfpack_matrix = K;
    if (!same_pattern) impl_->umfpack.analyzePattern(impl_->umfpack_matrix);
    impl_->umfpack.factorize(impl_->umfpack_matrix);
    if (impl_->umfpack.info() != Eigen::Success) explain_failed_factorization(K, kind_);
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
