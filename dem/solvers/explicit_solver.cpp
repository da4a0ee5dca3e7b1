#include "dem/solvers/explicit_solver.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <spdlog/fmt/fmt.h>
#include <string>

#include "core/error.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/solvers/block_integrator.hpp"
#include "dem/solvers/explicit_stepper.hpp"
#include "dem/solvers/time_step_bounds.hpp"

namespace polargrain::dem {
namespace {

/// Evaluates the law on the assembly as it stands (no increments), for read-outs that must
/// not touch the committed contact state: returns the trial states, fills the active pairs'
/// forces and the elastic energy when asked.
/// The trial states (in w.trial) are not copied from the committed ones first: compute()
/// writes every pair's trial state (a serial copy of all states would be a tenth of the
/// read-out); w.forces is written for the active pairs when `forces`.
void forces_at_rest(const ContactLaw& law, const Assembly& assembly, ExplicitSolver::Readout& w, bool forces,
                    double* energy) {
  const Particles& p = assembly.particles;
  w.trial.resize(assembly.contacts.size());
  if (forces) w.forces.resize(assembly.contacts.size());
  w.force_x.assign(p.size(), 0.0);
  w.force_y.assign(p.size(), 0.0);
  w.moment.assign(p.size(), 0.0);
  w.zero.resize(p.size(), 0.0);  // never written
  std::span<const double> zero = w.zero;
  ForceInput in;
  in.kinematics = Kinematics::large_displacement;
  in.x = p.x;
  in.y = p.y;
  in.increment_x = in.increment_y = in.increment_rotation = zero;
  in.increment_scale = 0.0;
  in.radius = p.radius;
  in.mass = p.mass;
  in.box = assembly.box ? &*assembly.box : nullptr;
  ForceOutput out{.force_x = w.force_x, .force_y = w.force_y, .moment = w.moment};
  if (forces) out.pair_forces = w.forces;
  // Threaded like the time steps (the packing generator reads the stress every 50 steps).
  w.buffers.prepare(assembly.contacts, p.size());
  out.buffers = &w.buffers;
  out.want_energy = energy != nullptr;
  law.compute(in, assembly.contacts, w.trial, out);
  if (energy != nullptr) *energy = out.energy;
}

}  // namespace

ExplicitSolver::ExplicitSolver(const ContactLaw& law, ExplicitOptions options) : law_(&law), options_(options) {
  const auto& o = options_;
  if (!(o.local_damping >= 0.0 && o.local_damping < 1.0))
    throw Error(fmt::format("explicit solver: local_damping must be in [0, 1), got {:g}", o.local_damping));
  if (!(o.time_step >= 0.0) || !std::isfinite(o.time_step))
    throw Error(fmt::format("explicit solver: time_step must be >= 0, got {:g}", o.time_step));
  if (!(o.time_step_safety > 0.0 && o.time_step_safety <= 1.0))
    throw Error("explicit solver: time_step_safety must be in (0, 1]");
  if (!(o.thread_share >= 0.0 && o.thread_share < 1.0))
    throw Error(fmt::format("explicit solver: thread_share must be in [0, 1) (0: measured), got {:g}", o.thread_share));
  if (!(o.skin >= 0.0)) throw Error("explicit solver: skin must be >= 0");
  if (!(o.unbalanced_tolerance > 0.0)) throw Error("explicit solver: unbalanced_tolerance must be > 0");
  if (o.check_interval == 0) throw Error("explicit solver: check_interval must be > 0");
}

double ExplicitSolver::critical_time_step(const Assembly& assembly) {
  const PeriodicBox* box = assembly.box ? &*assembly.box : nullptr;
  const double omega2 = omega2_bound(*law_, assembly.contacts, assembly.particles, box);
  return omega2 > 0.0 ? 2.0 / std::sqrt(omega2) : std::numeric_limits<double>::infinity();
}

ExplicitReport ExplicitSolver::advance(Assembly& assembly, std::size_t steps) {
  return Stepper(*this, assembly, steps).run();
}

ExplicitReport ExplicitSolver::relax(Assembly& assembly) {
  ExplicitReport total;
  double touching = 0.0;
  while (total.steps < options_.max_steps) {
    const std::size_t chunk = std::min(options_.check_interval, options_.max_steps - total.steps);
    ExplicitReport r = advance(assembly, chunk);
    touching += r.mean_touching * static_cast<double>(r.steps);
    total.steps += r.steps;
    total.rebuilds += r.rebuilds;
    total.team_steps += r.team_steps;
    total.time_step = r.time_step;
    total.unbalanced_ratio = r.unbalanced_ratio;
    total.kinetic_energy = r.kinetic_energy;
    if (r.unbalanced_ratio < options_.unbalanced_tolerance) {
      total.converged = true;
      break;
    }
  }
  total.mean_touching = total.steps > 0 ? touching / static_cast<double>(total.steps) : 0.0;
  return total;
}

AssemblyStress ExplicitSolver::stress(const Assembly& assembly) const {
  const Particles& p = assembly.particles;
  const PeriodicBox* box = assembly.box ? &*assembly.box : nullptr;
  const std::size_t pair_count = assembly.contacts.size();
  forces_at_rest(*law_, assembly, readout_, true, nullptr);
  const std::vector<ContactState>& trial = readout_.trial;
  const std::vector<PairForce>& forces = readout_.forces;  // read where active only
  AssemblyStress result;
  if (box != nullptr) {
    result.area = box->area();
  } else if (p.size() > 0) {
    double lx = std::numeric_limits<double>::infinity(), hx = -lx, ly = lx, hy = -lx;
    for (std::size_t i = 0; i < p.size(); ++i) {
      lx = std::min(lx, p.x[i] - p.radius[i]);
      hx = std::max(hx, p.x[i] + p.radius[i]);
      ly = std::min(ly, p.y[i] - p.radius[i]);
      hy = std::max(hy, p.y[i] + p.radius[i]);
    }
    result.area = (hx - lx) * (hy - ly);
  }
  // In pair order, from f = N n + T t and the branch d n (the operations of PairResponse,
  // hence the same bits as a stress summed from the pair responses).
  for (std::size_t k = 0; k < pair_count; ++k) {
    if (!trial[k].active) continue;
    const PairForce& r = forces[k];
    const Eigen::Vector2d f(r.force_x, r.force_y), branch(r.branch_x, r.branch_y);  // f on a from b
    result.sigma += f * branch.transpose();
  }
  if (result.area > 0.0) result.sigma /= result.area;
  result.pressure = -0.5 * result.sigma.trace();
  return result;
}

double ExplicitSolver::elastic_energy(const Assembly& assembly) const {
  double energy = 0.0;
  forces_at_rest(*law_, assembly, readout_, false, &energy);
  return energy;
}

void ExplicitSolver::resize_box(Assembly& assembly, const PeriodicBox& box) {
  if (!assembly.box) throw Error("explicit solver: resize_box on an assembly without a periodic box");
  if (!(box.length_x() > 0.0 && box.length_y() > 0.0))
    throw Error("explicit solver: the new periodic box has a non-positive size");
  const PeriodicBox old = *assembly.box;
  Particles& p = assembly.particles;
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] = box.x_low + (p.x[i] - old.x_low) * box.length_x() / old.length_x();
    p.y[i] = box.y_low + (p.y[i] - old.y_low) * box.length_y() / old.length_y();
  }
  assembly.box = box;
}

ExplicitReport ExplicitSolver::relax(RveState& rve) {
  Particles& p = rve.particles;
  const std::size_t n = p.size();
  // Inertia and time step on the reference geometry (small displacements).
  std::vector<double> translation, rotation;
  stiffness_row_sums(*law_, rve.contacts, rve.reference_x, rve.reference_y, p.radius, nullptr, translation, rotation);
  // Periodic: an image particle moves with its master, so its pairs load the master (rows
  // and forces folded), and the pinned translations stay (docs/dem.md §17.2).
  const std::size_t image_base = rve.real_count();
  for (std::size_t k = 0; k < rve.image_master.size(); ++k) {
    translation[rve.image_master[k]] += translation[image_base + k];
    rotation[rve.image_master[k]] += rotation[image_base + k];
  }
  std::vector<std::uint8_t> pinned(n, 0);
  for (const std::uint32_t i : rve.pinned_indices) pinned[i] = 1;
  double dt = options_.time_step;
  ExplicitReport report;
  inverse_mass_.assign(n, 0.0);
  inverse_inertia_.assign(n, 0.0);
  if (options_.density_scaling && dt == 0.0) dt = 1.0;
  double omega2 = 0.0;
  const double scaling = dt * dt / (4.0 * options_.time_step_safety * options_.time_step_safety);
  for (std::uint32_t i : rve.free_indices) {
    double m = p.mass[i], inertia = p.inertia[i];
    if (options_.density_scaling) {
      m = std::max(m, translation[i] * scaling);
      inertia = std::max(inertia, rotation[i] * scaling);
    }
    inverse_mass_[i] = 1.0 / m;
    inverse_inertia_[i] = 1.0 / inertia;
    omega2 = std::max({omega2, translation[i] / m, rotation[i] / inertia});
  }
  if (dt == 0.0) dt = omega2 > 0.0 ? options_.time_step_safety * 2.0 / std::sqrt(omega2) : 1.0;
  report.time_step = dt;

  std::vector<double> ix(n), iy(n), ir(n);
  std::vector<double> vx(n, 0.0), vy(n, 0.0), w(n, 0.0);
  const double alpha = options_.local_damping;
  std::vector<double> fx(n), fy(n), fm(n);
  ForceOutput last{};
  for (std::size_t step = 0; step < options_.max_steps; ++step) {
    for (std::size_t i = 0; i < n; ++i) {
      ix[i] = rve.displacement_x[i] - rve.committed_x[i];
      iy[i] = rve.displacement_y[i] - rve.committed_y[i];
      ir[i] = p.rotation[i] - rve.committed_rotation[i];
    }
    std::fill(fx.begin(), fx.end(), 0.0);
    std::fill(fy.begin(), fy.end(), 0.0);
    std::fill(fm.begin(), fm.end(), 0.0);
    ForceInput in = rve_force_input(rve, rve.displacement_x, rve.displacement_y, ix, iy, ir);
    last = ForceOutput{.force_x = fx, .force_y = fy, .moment = fm};
    law_->compute(in, rve.contacts, rve.contacts.state, last);
    for (std::size_t k = 0; k < rve.image_master.size(); ++k) {
      const std::uint32_t m = rve.image_master[k];
      fx[m] += fx[image_base + k];
      fy[m] += fy[image_base + k];
      fm[m] += fm[image_base + k];
      fx[image_base + k] = fy[image_base + k] = fm[image_base + k] = 0.0;
    }
    for (const std::uint32_t i : rve.pinned_indices) fx[i] = fy[i] = 0.0;  // held: its reaction
    rve.committed_x = rve.displacement_x;
    rve.committed_y = rve.displacement_y;
    rve.committed_rotation.assign(p.rotation.begin(), p.rotation.end());
    double resultant = 0.0;
    for (std::uint32_t i : rve.free_indices) resultant += std::sqrt(fx[i] * fx[i] + fy[i] * fy[i]);
    const double mean_contact = last.active > 0 ? last.sum_force_magnitude / static_cast<double>(last.active) : 0.0;
    const double mean_resultant = rve.free_indices.empty() ? 0.0
                                                           : resultant / static_cast<double>(rve.free_indices.size());
    report.unbalanced_ratio = mean_contact > 0.0 ? mean_resultant / mean_contact : 0.0;
    report.steps = step + 1;
    if (step % options_.check_interval == 0 && report.unbalanced_ratio < options_.unbalanced_tolerance) {
      report.converged = true;
      break;
    }
    for (std::uint32_t i : rve.free_indices) {
      const double dfx = fx[i] - alpha * std::abs(fx[i]) * damping_sign(vx[i]);
      const double dfy = fy[i] - alpha * std::abs(fy[i]) * damping_sign(vy[i]);
      const double dm = fm[i] - alpha * std::abs(fm[i]) * damping_sign(w[i]);
      vx[i] += dt * dfx * inverse_mass_[i];
      vy[i] += dt * dfy * inverse_mass_[i];
      w[i] += dt * dm * inverse_inertia_[i];
      if (!pinned[i]) {
        rve.displacement_x[i] += dt * vx[i];
        rve.displacement_y[i] += dt * vy[i];
      }
      p.rotation[i] += dt * w[i];
    }
    if (rve.periodic())
      sync_images(rve, rve.displacement_x, rve.displacement_y, std::span<double>(p.rotation.data(), p.rotation.size()));
  }
  for (std::size_t i = 0; i < n; ++i) {
    p.x[i] = rve.centroid.x() + rve.reference_x[i] + rve.displacement_x[i];
    p.y[i] = rve.centroid.y() + rve.reference_y[i] + rve.displacement_y[i];
    p.force_x[i] = fx[i];
    p.force_y[i] = fy[i];
    p.moment[i] = fm[i];
    p.velocity_x[i] = p.velocity_y[i] = p.angular_velocity[i] = 0.0;
  }
  return report;
}

}  // namespace polargrain::dem
