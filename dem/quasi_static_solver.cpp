#include "dem/quasi_static_solver.hpp"

#include <Eigen/Dense>
#include <Eigen/Sparse>
#include <Eigen/SparseCholesky>
#include <Eigen/SparseLU>
#include <algorithm>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "dem/rve_evaluation.hpp"

namespace polargrain::dem {
namespace {

// Free-DOF residual g_f = -(contact loads on free particles) and its max norm.
double residual(const RveState& rve, const RveEvaluation& e, Eigen::VectorXd& r) {
  const auto& free = rve.free_indices;
  r.resize(static_cast<Eigen::Index>(3 * free.size()));
  for (std::size_t k = 0; k < free.size(); ++k) {
    const auto p = free[k];
    r[static_cast<Eigen::Index>(3 * k)] = -e.force_x[p];
    r[static_cast<Eigen::Index>(3 * k + 1)] = -e.force_y[p];
    r[static_cast<Eigen::Index>(3 * k + 2)] = -e.moment[p];
  }
  return r.size() > 0 ? r.cwiseAbs().maxCoeff() : 0.0;
}

// Assembles K_ff (plus `regularization` x stiffness bound on open candidate pairs and on
// sliding springs) and solves
// K_ff delta = -r. DOFs without stiffness are held (delta = 0). False when singular.
bool newton_direction(const RveState& rve, const RveEvaluation& e, const std::vector<long>& dof_of,
                      Eigen::Index nf, double regularization, const Eigen::VectorXd& residual_in,
                      Eigen::VectorXd& delta, std::size_t& held, const ContactLaw& law,
                      std::size_t dense_limit) {
  bool symmetric = true;
  const bool dense = static_cast<std::size_t>(nf) <= dense_limit;
  Eigen::MatrixXd kd;
  std::vector<Eigen::Triplet<double>> triplets;
  if (dense) kd.setZero(nf, nf);
  Eigen::VectorXd diagonal = Eigen::VectorXd::Zero(nf);
  Eigen::VectorXd r = residual_in;
  for (std::size_t c = 0; c < rve.contacts.size(); ++c) {
    const auto a = rve.contacts.first[c], b = rve.contacts.second[c];
    PairResponse p;
    if (e.trial[c].active) {
      p = e.pairs[c];
      symmetric = symmetric && pair_tangent_symmetric(p);
      if (regularization > 0.0 && (e.trial[c].sliding || e.trial[c].rolling_sliding)) {
        // A sliding spring has no tangent stiffness: give it a trace of the elastic one.
        const Eigen::Vector3d k = law.stiffness_bound(e.trial[c], rve.particles.radius[a], rve.particles.radius[b]);
        if (e.trial[c].sliding) p.tangent[4] += regularization * k[1];
        if (e.trial[c].rolling_sliding) p.tangent[8] += regularization * k[2];
      }
    } else if (regularization > 0.0) {
      const double dx = rve.reference_x[b] - rve.reference_x[a], dy = rve.reference_y[b] - rve.reference_y[a];
      const double d = std::hypot(dx, dy), ra = rve.particles.radius[a], rb = rve.particles.radius[b];
      const Eigen::Vector3d k = law.stiffness_bound(e.trial[c], ra, rb);
      p.normal_x = dx / d;
      p.normal_y = dy / d;
      p.arm_a = d * ra / (ra + rb);
      p.arm_b = d - p.arm_a;
      p.tangent = {regularization * k[0], 0, 0, 0, regularization * k[1], 0, 0, 0, regularization * k[2]};
    } else {
      continue;
    }
    const Eigen::Matrix<double, 6, 6> k = pair_stiffness(p);
    const std::size_t base[2] = {3 * std::size_t{a}, 3 * std::size_t{b}};
    for (int i = 0; i < 6; ++i) {
      const long fi = dof_of[base[i / 3] + static_cast<std::size_t>(i % 3)];
      if (fi < 0) continue;
      for (int j = 0; j < 6; ++j) {
        const long fj = dof_of[base[j / 3] + static_cast<std::size_t>(j % 3)];
        if (fj < 0 || k(i, j) == 0.0) continue;
        if (dense) kd(fi, fj) += k(i, j); else triplets.emplace_back(fi, fj, k(i, j));
        if (fi == fj) diagonal[fi] += k(i, j);
      }
    }
  }
  // Hold DOFs without stiffness (rattlers; rotations with no tangential/rolling spring).
  const double max_diagonal = nf > 0 ? diagonal.cwiseAbs().maxCoeff() : 0.0;
  held = 0;
  for (Eigen::Index i = 0; i < nf; ++i) {
    if (std::abs(diagonal[i]) <= 1e-14 * max_diagonal) {
      ++held;
      r[i] = 0.0;
      if (dense) kd(i, i) = 1.0; else triplets.emplace_back(i, i, 1.0);
    }
  }
  if (dense) {
    if (symmetric) {
      Eigen::LDLT<Eigen::MatrixXd> ldlt(kd);
      if (ldlt.info() != Eigen::Success) return false;
      delta = -ldlt.solve(r);
    } else {
      delta = -kd.partialPivLu().solve(r);
    }
  } else {
    Eigen::SparseMatrix<double> ks(nf, nf);
    ks.setFromTriplets(triplets.begin(), triplets.end());
    if (symmetric) {
      Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>> ldlt(ks);
      if (ldlt.info() != Eigen::Success) return false;
      delta = -ldlt.solve(r);
    } else {
      Eigen::SparseLU<Eigen::SparseMatrix<double>> lu;
      lu.compute(ks);
      if (lu.info() != Eigen::Success) return false;
      delta = -lu.solve(r);
    }
  }
  // A direction far larger than the residual allows (a near-singular pivot) is no use.
  return delta.allFinite();
}

}  // namespace

QuasiStaticSolver::QuasiStaticSolver(const ContactLaw& law, QuasiStaticOptions options)
    : law_(&law), options_(options) {
  if (!(options_.tolerance > 0.0)) throw Error("quasi-static solver: tolerance must be > 0");
  if (options_.max_iterations < 1) throw Error("quasi-static solver: max_iterations must be >= 1");
  if (options_.max_line_search < 0) throw Error("quasi-static solver: max_line_search must be >= 0");
}

QuasiStaticReport QuasiStaticSolver::apply(RveState& rve, const GeneralizedStrain& strain,
                                           double theta_bar) {
  apply_boundary(rve, strain, theta_bar);
  return solve(rve);
}

QuasiStaticReport QuasiStaticSolver::solve(RveState& rve) {
  const std::size_t n = rve.size();
  const auto& free = rve.free_indices;
  const auto nf = static_cast<Eigen::Index>(3 * free.size());
  std::vector<long> dof_of(3 * n, -1);  // global DOF -> free DOF
  for (std::size_t k = 0; k < free.size(); ++k)
    for (int c = 0; c < 3; ++c) dof_of[3 * free[k] + static_cast<std::size_t>(c)] = static_cast<long>(3 * k) + c;

  std::vector<double> ux = rve.displacement_x, uy = rve.displacement_y, th = rve.particles.rotation;
  RveEvaluation e;
  Eigen::VectorXd r;
  QuasiStaticReport report;
  // Bonds that break at some iterate stay broken for the rest of the increment (from their
  // committed deformation), so that breakage cannot flip back and forth between iterates.
  ContactList base = rve.contacts;
  const auto evaluate = [&](const std::vector<double>& x, const std::vector<double>& y,
                            const std::vector<double>& t) {
    evaluate_rve(*law_, rve, base, x, y, t, e);
    for (std::size_t c = 0; c < base.size(); ++c)
      if (base.state[c].bonded && e.trial[c].broken) {
        base.state[c].bonded = 0;
        base.state[c].broken = 1;
      }
  };
  evaluate(ux, uy, th);
  double r_max = residual(rve, e, r);
  // Force scale of the criterion: the mean contact force, floored by 1e-3 x (largest
  // stiffness x largest motion) so that a rigid motion (all forces round-off) converges.
  double stiffness = 0.0, motion = 0.0;
  for (std::size_t c = 0; c < rve.contacts.size(); ++c) {
    const auto a = rve.contacts.first[c], b = rve.contacts.second[c];
    stiffness = std::max(stiffness, law_->stiffness_bound(rve.contacts.state[c], rve.particles.radius[a],
                                                           rve.particles.radius[b]).head<2>().maxCoeff());
  }
  for (std::size_t i = 0; i < n; ++i)
    motion = std::max(motion, std::hypot(ux[i], uy[i]) + rve.particles.radius[i] * std::abs(th[i]));
  const double floor = 1e-3 * stiffness * motion;
  const auto scale = [&] { return std::max({e.mean_contact_force(), floor, 1e-300}); };

  const auto converged = [&] { return r_max <= options_.tolerance * scale() || r_max == 0.0; };
  while (!converged() && report.iterations < options_.max_iterations) {
    ++report.iterations;
    // Newton direction; on a singular or useless step (a mechanism of the current active
    // set, e.g. contacts that opened), retried with a Jacobian regularised by 1e-6 of the
    // stiffness on the candidate pairs that are open and on sliding springs (a disc whose
    // contacts all slide spins freely). Only the direction changes: the
    // residual, hence the converged solution, is the unregularised one.
    Eigen::VectorXd delta;
    if (!newton_direction(rve, e, dof_of, nf, 0.0, r, delta, report.held_dofs, *law_, options_.dense_limit)) {
      if (!newton_direction(rve, e, dof_of, nf, 1e-6, r, delta, report.held_dofs, *law_, options_.dense_limit)) break;
    }
    // Backtracking line search on the Euclidean residual norm.
    const double r0 = r.norm();
    const Eigen::VectorXd r0_vector = r;
    const RveEvaluation e0 = e;
    bool regularized = false;
    const std::vector<double> ux0 = ux, uy0 = uy, th0 = th;
    double step = 1.0;
    for (int ls = 0;; ++ls) {
      for (std::size_t k = 0; k < free.size(); ++k) {
        const auto p = free[k];
        ux[p] = ux0[p] + step * delta[static_cast<Eigen::Index>(3 * k)];
        uy[p] = uy0[p] + step * delta[static_cast<Eigen::Index>(3 * k + 1)];
        th[p] = th0[p] + step * delta[static_cast<Eigen::Index>(3 * k + 2)];
      }
      evaluate(ux, uy, th);
      r_max = residual(rve, e, r);
      if (r.norm() <= (1.0 - 1e-4 * step) * r0 || converged()) break;
      if (ls >= options_.max_line_search) {
        if (regularized) break;  // accept: the next iteration starts from here
        // No decrease along the plain Newton direction: retry with the regularised one.
        regularized = true;
        if (!newton_direction(rve, e0, dof_of, nf, 1e-6, r0_vector, delta, report.held_dofs, *law_, options_.dense_limit)) break;
        step = 1.0;
        ls = -1;
        continue;
      }
      step *= 0.5;
    }
  }
  report.converged = converged();
  report.residual_ratio = r_max / scale();
  rve.displacement_x = ux;
  rve.displacement_y = uy;
  rve.particles.rotation = th;
  for (std::size_t i = 0; i < n; ++i) {
    rve.particles.x[i] = rve.centroid.x() + rve.reference_x[i] + ux[i];
    rve.particles.y[i] = rve.centroid.y() + rve.reference_y[i] + uy[i];
    rve.particles.force_x[i] = e.force_x[i];
    rve.particles.force_y[i] = e.force_y[i];
    rve.particles.moment[i] = e.moment[i];
  }
  if (report.converged) {
    rve.contacts.state = e.trial;
    rve.committed_x = ux;
    rve.committed_y = uy;
    rve.committed_rotation = th;
  }
  return report;
}

}  // namespace polargrain::dem
