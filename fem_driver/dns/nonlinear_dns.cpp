#include "fem_driver/dns/nonlinear_dns.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <map>
#include <memory>
#include <string>
#include <tuple>

#include "core/error.hpp"
#include "core/wall_clock.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/laws/contact_law_registry.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "fem_driver/linalg/linear_solver.hpp"

namespace polargrain::fem_driver {

NonlinearDnsLoad edge_load(const GrainSpecimen& s, DnsControl control, double value) {
  NonlinearDnsLoad load;
  const std::size_t n = s.size();
  load.force = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * n));
  for (std::size_t p = 0; p < n; ++p) {
    if (s.edge_length[p] == 0.0) continue;
    if (s.edge_length[p] > 0.0) {
      load.edge_dofs.push_back(3 * p);
      load.edge_length += s.edge_length[p];
    }
    if (control == DnsControl::traction) {
      load.force(static_cast<Eigen::Index>(3 * p)) = value * s.edge_length[p];
      load.force(static_cast<Eigen::Index>(3 * p + 2)) = -value * s.edge_length[p] * s.edge_offset[p];
    } else {
      load.prescribed.push_back(3 * p);
      load.prescribed_value.push_back(s.edge_length[p] > 0.0 ? value : -value);
    }
  }
  if (!s.spec.quarter) {  // against the rigid motions the loading leaves
    std::vector<std::size_t> held = {3 * s.anchors[0] + 1};
    if (control == DnsControl::traction) held = {3 * s.anchors[0], 3 * s.anchors[0] + 1, 3 * s.anchors[1] + 1};
    for (std::size_t d : held) {
      load.prescribed.push_back(d);
      load.prescribed_value.push_back(0.0);
    }
  }
  if (control == DnsControl::traction) load.traction = value;
  return load;
}

namespace nonlinear_dns_detail {

using Vector6 = Eigen::Matrix<double, 6, 1>;

// B of a pair (q = B (u_a, theta_a, u_b, theta_b)), as dem's pair_stiffness forms it: the
// internal load of the pair is B^T Q.
Eigen::Matrix<double, 3, 6> pair_kinematics(const dem::PairResponse& p) {
  const double nx = p.normal_x, ny = p.normal_y, tx = -ny, ty = nx;
  Eigen::Matrix<double, 3, 6> b;
  b << -nx, -ny, 0.0, nx, ny, 0.0, -tx, -ty, -p.arm_a, tx, ty, -p.arm_b, 0.0, 0.0, -1.0, 0.0, 0.0, 1.0;
  return b;
}

BondStiffness swap_blocks(const BondStiffness& m) {
  BondStiffness swapped;
  swapped << m.bottomRightCorner<3, 3>(), m.bottomLeftCorner<3, 3>(), m.topRightCorner<3, 3>(), m.topLeftCorner<3, 3>();
  return swapped;
}

// The specimen's bonds as dem's pairs: the grains, then one image particle per bond to a
// mirror image (its dofs the grain's through the sign map), each pair listed with the lower
// particle first (`swapped` when that is b).
class SpecimenPairs {
 public:
  SpecimenPairs(const GrainSpecimen& s, const dem::ContactLaw& law) : s_(s) {
    const std::size_t n = s.size();
    x_.reserve(n);
    for (std::size_t p = 0; p < n; ++p) {
      x_.push_back(s.positions[p].x());
      y_.push_back(s.positions[p].y());
      radius_.push_back(s.radii[p]);
    }
    particle_of_b_.resize(s.bonds.size());
    for (std::size_t c = 0; c < s.bonds.size(); ++c) {
      const SpecimenBond& bond = s.bonds[c];
      const bool image = bond.sign_b != Eigen::Vector3d::Ones() ||
                         (bond.b_position - s.positions[bond.b]).norm() > 1e-12 * s.radii[bond.b];
      std::size_t b = bond.b;
      if (image) {
        b = x_.size();
        x_.push_back(bond.b_position.x());
        y_.push_back(bond.b_position.y());
        radius_.push_back(s.radii[bond.b]);
        image_grain_.push_back(bond.b);
        image_sign_.push_back(bond.sign_b);
      }
      if (b == bond.a) throw Error("dns: a bond joins grain " + std::to_string(b) + " to itself");
      particle_of_b_[c] = b;
      const bool swap = b < bond.a;
      swapped_.push_back(swap);
      contacts_.first.push_back(static_cast<std::uint32_t>(swap ? b : bond.a));
      contacts_.second.push_back(static_cast<std::uint32_t>(swap ? bond.a : b));
      dem::ContactState state;
      state.reference_distance = (bond.b_position - s.positions[bond.a]).norm();
      contacts_.state.push_back(state);
    }
    law.create_bonds(contacts_, radius_);
    const std::size_t particles = x_.size();
    for (auto* v : {&ux_, &uy_, &rotation_, &ix_, &iy_, &ir_, &fx_, &fy_, &moment_}) v->assign(particles, 0.0);
  }

  dem::ContactList& contacts() { return contacts_; }
  std::size_t particles() const { return x_.size(); }
  bool swapped(std::size_t c) const { return swapped_[c]; }

  // Evaluates every pair at u (3N) from the states `base` (the committed ones with the
  // breaks of this relaxation marked) with increments from u_committed: trial states and,
  // when `pairs`, dem's per-pair response.
  void evaluate(const dem::ContactLaw& law, const std::vector<dem::ContactState>& base, const Eigen::VectorXd& u,
                const Eigen::VectorXd& u_committed, std::vector<dem::ContactState>& trial,
                std::vector<dem::PairResponse>* pairs) {
    const std::size_t n = s_.size();
    auto set = [&](std::size_t particle, std::size_t grain, const Eigen::Vector3d& sign) {
      const auto g = static_cast<Eigen::Index>(3 * grain);
      ux_[particle] = sign(0) * u(g);
      uy_[particle] = sign(1) * u(g + 1);
      rotation_[particle] = sign(2) * u(g + 2);
      ix_[particle] = sign(0) * (u(g) - u_committed(g));
      iy_[particle] = sign(1) * (u(g + 1) - u_committed(g + 1));
      ir_[particle] = sign(2) * (u(g + 2) - u_committed(g + 2));
    };
    for (std::size_t p = 0; p < n; ++p) set(p, p, Eigen::Vector3d::Ones());
    for (std::size_t k = 0; k < image_grain_.size(); ++k) set(n + k, image_grain_[k], image_sign_[k]);
    std::fill(fx_.begin(), fx_.end(), 0.0);
    std::fill(fy_.begin(), fy_.end(), 0.0);
    std::fill(moment_.begin(), moment_.end(), 0.0);
    contacts_.state = base;
    trial.resize(base.size());
    dem::ForceInput in;
    in.kinematics = dem::Kinematics::small_displacement;
    in.x = x_;
    in.y = y_;
    in.displacement_x = ux_;
    in.displacement_y = uy_;
    in.increment_x = ix_;
    in.increment_y = iy_;
    in.increment_rotation = ir_;
    in.increment_scale = 1.0;
    in.radius = radius_;
    dem::ForceOutput out;
    out.force_x = fx_;
    out.force_y = fy_;
    out.moment = moment_;
    out.pairs = pairs;
    out.want_force_sum = false;
    law.compute(in, contacts_, trial, out);
  }

  // Bond c's internal load (B^T Q) on (a, b itself): zero when inactive.
  Vector6 bond_load(std::size_t c, const dem::PairResponse& p, bool active) const {
    if (!active) return Vector6::Zero();
    const Eigen::Vector3d q(p.q.normal_force, p.q.shear_force, p.q.rolling_moment);
    Vector6 g = pair_kinematics(p).transpose() * q;
    if (swapped_[c]) g = (Vector6() << g.tail<3>(), g.head<3>()).finished();
    g.tail<3>() = g.tail<3>().cwiseProduct(s_.bonds[c].sign_b);
    return g;
  }

  // Bond c's 6x6 of the pair's response on (a, b itself).
  BondStiffness bond_matrix(std::size_t c, const dem::PairResponse& p) const {
    BondStiffness k = dem::pair_stiffness(p);
    if (swapped_[c]) k = swap_blocks(k);
    Vector6 t;
    t << 1.0, 1.0, 1.0, s_.bonds[c].sign_b;
    return t.asDiagonal() * k * t.asDiagonal();
  }

  // The pair's frame at the reference, for a regularisation of an open pair.
  dem::PairResponse reference_frame(std::size_t c) const {
    const auto a = contacts_.first[c], b = contacts_.second[c];
    const double dx = x_[b] - x_[a], dy = y_[b] - y_[a];
    const double d = std::hypot(dx, dy);
    dem::PairResponse p;
    p.normal_x = dx / d;
    p.normal_y = dy / d;
    p.arm_a = d * radius_[a] / (radius_[a] + radius_[b]);
    p.arm_b = d - p.arm_a;
    p.distance = d;
    return p;
  }
  double radius_of(std::uint32_t particle) const { return radius_[particle]; }

 private:
  const GrainSpecimen& s_;
  std::vector<double> x_, y_, radius_;
  std::vector<std::size_t> image_grain_;
  std::vector<Eigen::Vector3d> image_sign_;
  std::vector<std::size_t> particle_of_b_;
  std::vector<bool> swapped_;
  dem::ContactList contacts_;
  std::vector<double> ux_, uy_, rotation_, ix_, iy_, ir_, fx_, fy_, moment_;
};

// The Newton relaxation of the whole specimen at one load factor (the class comment of
// nonlinear_dns.hpp).
class SpecimenRelaxation {
 public:
  SpecimenRelaxation(const GrainSpecimen& s, const NonlinearDnsLoad& load, const NonlinearDnsSettings& settings,
                     NonlinearDnsResult& result)
      : s_(s), load_(load), settings_(settings), result_(result),
        law_(dem::make_contact_law(s.spec.material, "dns: specimen material")),
        intact_(law_->with_intact_bonds() != nullptr ? law_->with_intact_bonds() : law_.get()), pairs_(s, *law_),
        cholmod_(LinearSolverKind::cholmod), umfpack_(LinearSolverKind::umfpack) {
    const std::size_t dofs = 3 * s.size();
    held_.assign(dofs, false);
    for (std::size_t d : load.prescribed) held_[d] = true;
    index_.assign(dofs, -1);
    for (std::size_t d = 0; d < dofs; ++d)
      if (!held_[d]) index_[d] = free_++;
    committed_state_ = pairs_.contacts().state;
    for (std::size_t c = 0; c < s.bonds.size(); ++c) {
      const auto a = pairs_.contacts().first[c], b = pairs_.contacts().second[c];
      stiffness_ = std::max(
          stiffness_,
          intact_->stiffness_bound(committed_state_[c], pairs_.radius_of(a), pairs_.radius_of(b)).head<2>().maxCoeff());
    }
    committed_u_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs));
    u_ = committed_u_;
    partner_.assign(s.bonds.size(), s.bonds.size());
    std::map<std::tuple<std::size_t, std::size_t, int>, std::size_t> mirror;
    auto sign_key = [](const Eigen::Vector3d& v) { return (v(0) < 0 ? 1 : 0) + (v(1) < 0 ? 2 : 0); };
    for (std::size_t c = 0; c < s.bonds.size(); ++c)
      if (s.bonds[c].weight != 1.0) mirror[{s.bonds[c].a, s.bonds[c].b, sign_key(s.bonds[c].sign_b)}] = c;
    for (std::size_t c = 0; c < s.bonds.size(); ++c) {
      const SpecimenBond& bond = s.bonds[c];
      if (bond.weight == 1.0 || bond.a == bond.b) continue;
      const auto it = mirror.find({bond.b, bond.a, sign_key(bond.sign_b)});
      if (it != mirror.end()) partner_[c] = it->second;
    }
  }

  // Relaxes at load factor lambda from the committed state (breaking bonds at equilibria);
  // true when it converged (the state is then ready to commit).
  bool relax(double lambda, DnsStepRecord& record) {
    lambda_ = lambda;
    u_ = committed_u_;
    for (std::size_t k = 0; k < load_.prescribed.size(); ++k)
      u_(static_cast<Eigen::Index>(load_.prescribed[k])) = lambda * load_.prescribed_value[k];
    base_ = committed_state_;
    breaks_ = 0;
    bool done = round(record);
    while (done && intact_ != law_.get()) {
      const std::size_t weakest = weakest_bond();
      if (weakest == base_.size()) break;
      for (std::size_t c : {weakest, partner_[weakest]}) {
        if (c == base_.size() || !base_[c].bonded) continue;
        base_[c].bonded = 0;
        base_[c].broken = 1;
        ++breaks_;
      }
      if (breaks_ > settings_.max_breaks_per_step) return false;
      done = round(record);
    }
    return done;
  }

  void commit() {
    committed_state_ = trial_;
    committed_u_ = u_;
  }

  std::size_t breaks() const { return breaks_; }
  double residual_ratio() const { return r_max_ / scale_; }

  // The committed step's read-outs into the record and result.state.
  void report(DnsStepRecord& record) {
    const std::size_t n = s_.size();
    LinearDnsSolution& out = result_.state;
    out.dofs = committed_u_;
    out.external_force = lambda_ * load_.force;
    out.bond_load.assign(s_.bonds.size(), Vector6::Zero());
    result_.grain_broken.assign(n, 0);
    result_.grain_sliding.assign(n, 0);
    record.broken_bonds = record.sliding_contacts = record.open_contacts = 0;
    for (std::size_t c = 0; c < s_.bonds.size(); ++c) {
      const dem::ContactState& st = committed_state_[c];
      out.bond_load[c] = pairs_.bond_load(c, response_[c], st.active != 0);
      const SpecimenBond& bond = s_.bonds[c];
      const bool own_b = bond.weight == 1.0;
      if (st.broken) {
        ++record.broken_bonds;
        ++result_.grain_broken[bond.a];
        if (own_b) ++result_.grain_broken[bond.b];
        if (!st.active) ++record.open_contacts;
      }
      if (st.active && !st.bonded && (st.sliding || st.rolling_sliding)) {
        ++record.sliding_contacts;
        ++result_.grain_sliding[bond.a];
        if (own_b) ++result_.grain_sliding[bond.b];
      }
    }
    // internal_: the evaluation at the committed state (the last one of the relaxation).
    record.edge_force = 0.0;
    record.edge_displacement = 0.0;
    for (std::size_t d : load_.edge_dofs) {
      record.edge_force += internal_(static_cast<Eigen::Index>(d));
      record.edge_displacement += committed_u_(static_cast<Eigen::Index>(d));
    }
    if (!load_.edge_dofs.empty()) record.edge_displacement /= static_cast<double>(load_.edge_dofs.size());
    record.edge_stress = load_.edge_length > 0.0 ? record.edge_force / load_.edge_length : 0.0;
    out.traction = load_.traction != 0.0 ? lambda_ * load_.traction : record.edge_stress;
    complete_dns_solution(s_, held_, out);
    out.residual = residual_ratio();
    out.applied_force = record.edge_force;
    out.free_dofs = static_cast<std::size_t>(free_);
    if (!s_.spec.quarter && load_.traction != 0.0) remove_dns_rigid_motion(s_, out.dofs);
    record.residual = residual_ratio();
    result_.bonds = committed_state_;
  }

 private:
  // One Newton relaxation with the states of base_ held (no breakage), from u_.
  bool round(DnsStepRecord& record) {
    ++record.rounds;
    evaluate_held();
    for (int iteration = 0; !converged() && iteration < settings_.max_iterations; ++iteration) {
      ++record.iterations;
      ++result_.iterations;
      if (!direction(0.0) && !direction(1e-6)) return false;
      line_search();
    }
    return converged();
  }

  // The intact-law evaluation at u_: trial states, responses, residual and force scale.
  void evaluate_held() {
    const auto start = std::chrono::steady_clock::now();
    pairs_.evaluate(*intact_, base_, u_, committed_u_, trial_, &response_);
    const std::size_t dofs = 3 * s_.size();
    internal_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs));
    for (std::size_t c = 0; c < s_.bonds.size(); ++c) {
      if (!trial_[c].active) continue;
      const SpecimenBond& bond = s_.bonds[c];
      const Vector6 g = bond.weight * pairs_.bond_load(c, response_[c], true);
      internal_.segment<3>(static_cast<Eigen::Index>(3 * bond.a)) += g.head<3>();
      internal_.segment<3>(static_cast<Eigen::Index>(3 * bond.b)) += g.tail<3>();
    }
    residual_.resize(free_);
    for (std::size_t d = 0; d < dofs; ++d)
      if (index_[d] >= 0)
        residual_(index_[d]) = internal_(static_cast<Eigen::Index>(d)) -
                               lambda_ * load_.force(static_cast<Eigen::Index>(d));
    r_max_ = free_ > 0 ? residual_.cwiseAbs().maxCoeff() : 0.0;
    // Floored, as dem's quasi-static solver floors it, by 1e-3 x the largest stiffness x
    // the largest prescribed motion: a specimen broken through carries round-off only. (Not
    // by the trial's motion: a runaway iterate would raise the floor with it.)
    double motion = 0.0;
    for (double v : load_.prescribed_value) motion = std::max(motion, std::abs(lambda_ * v));
    scale_ = std::max({lambda_ * load_.force.cwiseAbs().maxCoeff(), internal_.cwiseAbs().maxCoeff(),
                       1e-3 * stiffness_ * motion, 1e-300});
    result_.evaluate_seconds += seconds_since(start);
  }

  bool converged() const { return r_max_ <= settings_.tolerance * scale_ || r_max_ == 0.0; }

  // Solves K delta = -residual on the free dofs; with regularization > 0 the tangent gets
  // a trace of the elastic stiffness on open pairs and sliding springs and regularization
  // x its own diagonal on every dof (dem's quasi-static solver's retry: the direction
  // changes, the residual, hence the solution, does not). False when singular.
  bool direction(double regularization) {
    const auto assemble_start = std::chrono::steady_clock::now();
    std::vector<BondStiffness> matrices(s_.bonds.size());
    bool symmetric = true;
    for (std::size_t c = 0; c < s_.bonds.size(); ++c) {
      const auto a = pairs_.contacts().first[c], b = pairs_.contacts().second[c];
      const dem::ContactState& st = trial_[c];
      dem::PairResponse p;
      if (st.active) {
        p = response_[c];
        if (!dem::pair_tangent_symmetric(p)) symmetric = false;
        if (regularization > 0.0 && (st.sliding || st.rolling_sliding)) {
          const Eigen::Vector3d k = intact_->stiffness_bound(st, pairs_.radius_of(a), pairs_.radius_of(b));
          if (st.sliding) p.tangent[4] += regularization * k[1];
          if (st.rolling_sliding) p.tangent[8] += regularization * k[2];
        }
      } else if (regularization > 0.0) {
        p = pairs_.reference_frame(c);
        const Eigen::Vector3d k = intact_->stiffness_bound(st, pairs_.radius_of(a), pairs_.radius_of(b));
        p.tangent = {regularization * k[0], 0, 0, 0, regularization * k[1], 0, 0, 0, regularization * k[2]};
      } else {
        matrices[c].setZero();
        continue;
      }
      matrices[c] = pairs_.bond_matrix(c, p);
    }
    SparseMatrix K = specimen_stiffness(s_, index_, free_, matrices);
    // The diagonal: a dof without stiffness (a grain whose bonds all broke and opened) is
    // held for this direction; with regularization every dof gets a trace of its own.
    Eigen::VectorXd rhs = -residual_;
    std::vector<double*> diagonal(static_cast<std::size_t>(free_), nullptr);
    for (int column = 0; column < free_; ++column)
      for (SparseMatrix::InnerIterator it(K, column); it; ++it)
        if (it.row() == column) diagonal[static_cast<std::size_t>(column)] = &it.valueRef();
    double max_diagonal = 0.0;
    for (double* d : diagonal) max_diagonal = std::max(max_diagonal, std::abs(*d));
    for (int i = 0; i < free_; ++i) {
      double& d = *diagonal[static_cast<std::size_t>(i)];
      if (std::abs(d) <= 1e-14 * max_diagonal) {
        d = 1.0;
        rhs(i) = 0.0;
      } else if (regularization > 0.0) {
        d += regularization * d;
      }
    }
    result_.assemble_seconds += seconds_since(assemble_start);
    const auto factor_start = std::chrono::steady_clock::now();
    // The last Cholesky factor as the preconditioner of conjugate gradients: K differs from
    // the K it factored by the bonds that broke and the contacts that opened or closed since
    // (a change of low rank, which CG resolves in about as many iterations as its rank), so
    // a step in the elastic range or a round after a break costs a few solves, not a factor.
    // Below settings.preconditioned_from_dofs a factor costs a few solves (and the solves'
    // threads wait on a loaded machine): factored directly.
    if (symmetric && regularization == 0.0 && free_ >= settings_.preconditioned_from_dofs && cholmod_.factored() &&
        preconditioned_solve(K, rhs)) {
      ++result_.preconditioned_directions;
      result_.factor_seconds += seconds_since(factor_start);
      return true;
    }
    LinearSolver& solver = symmetric ? cholmod_ : umfpack_;
    try {
      solver.factor(K);
    } catch (const Error&) {
      result_.factor_seconds += seconds_since(factor_start);
      return false;
    }
    if (symmetric) factor_seconds_ = solver.statistics().factor_seconds;  // the numeric factor alone
    ++result_.factorizations;
    if (!symmetric) ++result_.unsymmetric_factorizations;
    delta_ = solver.solve(rhs);
    result_.factor_seconds += seconds_since(factor_start);
    return delta_.allFinite();
  }

  // Conjugate gradients on K delta = rhs preconditioned by the kept CHOLMOD factor, to a
  // residual of 1e-11 |rhs| within the iterations that cost a factor; false (delta_ unusable) otherwise, or when
  // K is not positive definite along a search direction.
  bool preconditioned_solve(const SparseMatrix& K, const Eigen::VectorXd& rhs) {
    const double target = 1e-11 * rhs.norm();
    // CG pays while its solves cost less than a factorization: at most as many iterations
    // as a factor takes solves (measured), 2 to 40.
    const int limit = std::clamp(static_cast<int>(factor_seconds_ / std::max(solve_seconds_, 1e-9)), 2, 40);
    const auto start = std::chrono::steady_clock::now();
    int solves = 1;
    const auto finish = [&](bool converged) {
      solve_seconds_ = seconds_since(start) / solves;
      return converged;
    };
    delta_ = cholmod_.solve(rhs);
    Eigen::VectorXd r = rhs - K * delta_;
    if (r.norm() <= target) return finish(delta_.allFinite());
    Eigen::VectorXd z = cholmod_.solve(r);
    ++solves;
    Eigen::VectorXd p = z;
    double rz = r.dot(z);
    for (int iteration = 0; iteration < limit; ++iteration) {
      ++result_.conjugate_gradient_iterations;
      const Eigen::VectorXd kp = K * p;
      const double curvature = p.dot(kp);
      if (!(curvature > 0.0)) return finish(false);
      const double alpha = rz / curvature;
      delta_ += alpha * p;
      r -= alpha * kp;
      if (r.norm() <= target) {
        // The recurrence's residual drifts from the true one on a singular K: checked.
        return finish(delta_.allFinite() && (rhs - K * delta_).norm() <= 10.0 * target);
      }
      z = cholmod_.solve(r);
      ++solves;
      const double rz_next = r.dot(z);
      p = z + (rz_next / rz) * p;
      rz = rz_next;
    }
    return finish(false);
  }

  // Backtracking on the residual's Euclidean norm along delta_ (dem's quasi-static solver's
  // line search): the full step, halved until the residual decreases, else the regularised
  // direction once, else the last trial stands.
  void line_search() {
    const Eigen::VectorXd u0 = u_;
    const Eigen::VectorXd r0 = residual_;
    const double norm0 = r0.norm();
    bool regularized = false;
    double step = 1.0;
    for (int tries = 0;; ++tries) {
      u_ = u0;
      for (std::size_t d = 0; d < index_.size(); ++d)
        if (index_[d] >= 0) u_(static_cast<Eigen::Index>(d)) += step * delta_(index_[d]);
      evaluate_held();
      if (residual_.norm() <= (1.0 - 1e-4 * step) * norm0 || converged()) return;
      if (tries >= 10) {
        if (regularized) return;
        regularized = true;
        // The regularised direction from the start point (which stands if there is none).
        u_ = u0;
        evaluate_held();
        if (!direction(1e-6)) return;
        step = 1.0;
        tries = -1;
        continue;
      }
      step *= 0.5;
    }
  }

  // At a converged state: the bond the law itself breaks with the highest utilization;
  // base_.size() when none.
  std::size_t weakest_bond() {
    pairs_.evaluate(*law_, base_, u_, committed_u_, check_, nullptr);
    std::size_t weakest = base_.size();
    double most = 0.0;
    for (std::size_t c = 0; c < base_.size(); ++c) {
      if (!base_[c].bonded || !check_[c].broken) continue;
      const double utilization = law_->bond_utilization(response_[c].q);
      if (weakest == base_.size() || utilization > most) {
        weakest = c;
        most = utilization;
      }
    }
    return weakest;
  }

  const GrainSpecimen& s_;
  const NonlinearDnsLoad& load_;
  const NonlinearDnsSettings& settings_;
  NonlinearDnsResult& result_;
  std::unique_ptr<dem::ContactLaw> law_;
  const dem::ContactLaw* intact_;
  SpecimenPairs pairs_;
  LinearSolver cholmod_, umfpack_;
  std::vector<bool> held_;
  std::vector<int> index_;
  int free_ = 0;
  std::vector<std::size_t> partner_;
  std::vector<dem::ContactState> committed_state_, base_, trial_, check_;
  std::vector<dem::PairResponse> response_;
  Eigen::VectorXd committed_u_, u_, internal_, residual_, delta_;
  double lambda_ = 0.0, r_max_ = 0.0, scale_ = 1.0;
  double stiffness_ = 0.0;                             ///< the largest normal or shear stiffness of a pair [N/m/m]
  double factor_seconds_ = 0.0, solve_seconds_ = 0.0;  ///< the last Cholesky factor's, a solve's with it
  std::size_t breaks_ = 0;
};

}  // namespace nonlinear_dns_detail

NonlinearDnsResult solve_nonlinear_dns(const GrainSpecimen& s, const NonlinearDnsLoad& load,
                                       const NonlinearDnsSettings& settings, const DnsStepObserver& observer) {
  const std::size_t dofs = 3 * s.size();
  if (static_cast<std::size_t>(load.force.size()) != dofs || load.prescribed.size() != load.prescribed_value.size())
    throw Error("dns: the load does not match the specimen");
  for (std::size_t d : load.prescribed)
    if (d >= dofs) throw Error("dns: a prescribed dof is beyond the specimen's");
  if (settings.steps < 1) throw Error("dns: loading.steps must be >= 1");
  if (!(settings.tolerance > 0.0)) throw Error("dns: solver.tolerance must be > 0");
  if (settings.max_iterations < 1) throw Error("dns: solver.max_iterations must be >= 1");
  if (settings.max_cuts < 0) throw Error("dns: solver.max_cuts must be >= 0");
  NonlinearDnsResult result;
  nonlinear_dns_detail::SpecimenRelaxation relaxation(s, load, settings, result);
  double lambda = 0.0;
  for (int step = 1; step <= settings.steps; ++step) {
    const auto start = std::chrono::steady_clock::now();
    DnsStepRecord record;
    record.step = step;
    const double target = static_cast<double>(step) / settings.steps;
    double increment = target - lambda;
    const std::size_t broken_before = result.steps.empty() ? 0 : result.steps.back().broken_bonds;
    while (lambda < target) {
      const double next = std::min(lambda + increment, target);
      if (relaxation.relax(next, record)) {
        relaxation.commit();
        lambda = next;
        result.load_factor = lambda;
        continue;
      }
      if (++record.cuts > settings.max_cuts) {
        result.stopped = "no converged state past load factor " + std::to_string(lambda) + " in step " +
                         std::to_string(step) + " after " + std::to_string(settings.max_cuts) +
                         " cuts (under traction control: the specimen's peak load)";
        return result;
      }
      increment *= 0.5;
    }
    record.load_factor = lambda;
    relaxation.report(record);
    record.broken_in_step = record.broken_bonds - broken_before;
    record.seconds = seconds_since(start);
    result.steps.push_back(record);
    if (observer) observer(result);
  }
  result.completed = true;
  return result;
}

}  // namespace polargrain::fem_driver
