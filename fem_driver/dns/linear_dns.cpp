#include "fem_driver/dns/linear_dns.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/wall_clock.hpp"
#include "fem_driver/linalg/linear_solver.hpp"

namespace polargrain::fem_driver {
namespace {

std::size_t dof(std::size_t grain, int component) { return 3 * grain + static_cast<std::size_t>(component); }

}  // namespace

void remove_dns_rigid_motion(const GrainSpecimen& s, Eigen::VectorXd& u) {
  const auto n = static_cast<double>(s.size());
  double mx = 0, my = 0, moment = 0, inertia = 0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    mx += u(static_cast<Eigen::Index>(dof(p, 0))) / n;
    my += u(static_cast<Eigen::Index>(dof(p, 1))) / n;
  }
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector2d& x = s.positions[p];
    moment += x.x() * (u(static_cast<Eigen::Index>(dof(p, 1))) - my) -
              x.y() * (u(static_cast<Eigen::Index>(dof(p, 0))) - mx);
    inertia += x.squaredNorm();
  }
  const double omega = moment / inertia;
  for (std::size_t p = 0; p < s.size(); ++p) {
    const Eigen::Vector2d& x = s.positions[p];
    u(static_cast<Eigen::Index>(dof(p, 0))) -= mx - omega * x.y();
    u(static_cast<Eigen::Index>(dof(p, 1))) -= my + omega * x.x();
    u(static_cast<Eigen::Index>(dof(p, 2))) -= omega;
  }
}

namespace {

// The assembly of specimen_stiffness with bond c's matrix on its own dofs (unweighted) from
// `bond_matrix(c)`.
template <class BondMatrix>
SparseMatrix assemble_specimen_stiffness(const GrainSpecimen& s, const std::vector<int>& index, int free,
                                         const BondMatrix& bond_matrix) {
  const std::size_t n = s.size();
  if (index.size() != 3 * n) throw Error("dns: the dof numbering does not match the specimen");
  // The grain graph: every grain's neighbours (itself included), sorted, as compressed rows.
  std::vector<std::size_t> start(n + 1, 0);
  for (const SpecimenBond& bond : s.bonds)
    if (bond.a != bond.b) {
      ++start[bond.a + 1];
      ++start[bond.b + 1];
    }
  for (std::size_t p = 0; p < n; ++p) start[p + 1] += start[p] + 1;
  std::vector<std::size_t> neighbour(start[n]), fill(start.begin(), start.end() - 1);
  for (std::size_t p = 0; p < n; ++p) neighbour[fill[p]++] = p;
  for (const SpecimenBond& bond : s.bonds)
    if (bond.a != bond.b) {
      neighbour[fill[bond.a]++] = bond.b;
      neighbour[fill[bond.b]++] = bond.a;
    }
  // Sorted and without repeats (two bonds between the same grains: a grain's bonds to two
  // images of one grain), the rows of each grain block then ascend in every column.
  std::vector<std::size_t> unique_start(n + 1, 0);
  std::size_t kept = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const auto first = neighbour.begin() + static_cast<std::ptrdiff_t>(start[p]);
    const auto last = neighbour.begin() + static_cast<std::ptrdiff_t>(start[p + 1]);
    std::sort(first, last);
    const auto end = std::unique(first, last);
    unique_start[p] = kept;
    for (auto it = first; it != end; ++it) neighbour[kept++] = *it;
  }
  unique_start[n] = kept;
  neighbour.resize(kept);
  // Free dofs per grain and, per (grain, neighbour), the rows before the neighbour's in the
  // grain's columns: every free column of a grain has the same pattern.
  auto free_dofs = [&](std::size_t q) {
    return (index[3 * q] >= 0) + (index[3 * q + 1] >= 0) + (index[3 * q + 2] >= 0);
  };
  std::vector<int> row_offset(kept);
  std::vector<int> column_length(n);
  for (std::size_t p = 0; p < n; ++p) {
    int rows = 0;
    for (std::size_t k = unique_start[p]; k < unique_start[p + 1]; ++k) {
      row_offset[k] = rows;
      rows += free_dofs(neighbour[k]);
    }
    column_length[p] = rows;
  }
  SparseMatrix K(free, free);
  long long entries = 0;
  for (std::size_t d = 0; d < 3 * n; ++d)
    if (index[d] >= 0) entries += column_length[d / 3];
  if (entries > std::numeric_limits<int>::max()) throw Error("dns: the stiffness has more than 2^31 entries");
  K.resizeNonZeros(static_cast<Eigen::Index>(entries));
  int* outer = K.outerIndexPtr();
  int* inner = K.innerIndexPtr();
  double* value = K.valuePtr();
  outer[0] = 0;
  for (std::size_t d = 0; d < 3 * n; ++d) {
    if (index[d] < 0) continue;
    const std::size_t p = d / 3;
    int* row = inner + outer[index[d]];
    for (std::size_t k = unique_start[p]; k < unique_start[p + 1]; ++k)
      for (std::size_t c = 0; c < 3; ++c)
        if (index[3 * neighbour[k] + c] >= 0) *row++ = index[3 * neighbour[k] + c];
    outer[index[d] + 1] = outer[index[d]] + column_length[p];
  }
  std::fill(value, value + entries, 0.0);
  // Where grain y's rows begin in grain x's columns.
  auto slot = [&](std::size_t x, std::size_t y) {
    const auto first = neighbour.begin() + static_cast<std::ptrdiff_t>(unique_start[x]);
    const auto last = neighbour.begin() + static_cast<std::ptrdiff_t>(unique_start[x + 1]);
    return row_offset[static_cast<std::size_t>(std::lower_bound(first, last, y) - neighbour.begin())];
  };
  for (std::size_t c = 0; c < s.bonds.size(); ++c) {
    const SpecimenBond& bond = s.bonds[c];
    const BondStiffness k = bond.weight * bond_matrix(c);
    const std::size_t grain[2] = {bond.a, bond.b};
    for (int bx = 0; bx < 2; ++bx)
      for (int by = 0; by < 2; ++by) {
        const std::size_t x = grain[bx], y = grain[by];
        const int offset = slot(x, y);
        for (int cx = 0; cx < 3; ++cx) {
          const int column = index[3 * x + static_cast<std::size_t>(cx)];
          if (column < 0) continue;
          double* block = value + outer[column] + offset;
          int r = 0;
          for (int cy = 0; cy < 3; ++cy)
            if (index[3 * y + static_cast<std::size_t>(cy)] >= 0) block[r++] += k(3 * by + cy, 3 * bx + cx);
        }
      }
  }
  return K;
}

}  // namespace

SparseMatrix specimen_stiffness(const GrainSpecimen& s, const std::vector<int>& index, int free) {
  return assemble_specimen_stiffness(s, index, free, [&s](std::size_t c) { return s.stiffness(c); });
}

SparseMatrix specimen_stiffness(const GrainSpecimen& s, const std::vector<int>& index, int free,
                                const std::vector<BondStiffness>& bond_matrices) {
  if (bond_matrices.size() != s.bonds.size()) throw Error("dns: one bond matrix per bond needed");
  return assemble_specimen_stiffness(s, index, free, [&bond_matrices](std::size_t c) -> const BondStiffness& {
    return bond_matrices[c];
  });
}

double hole_top_face(const GrainSpecimen& s) {
  if (s.random) return s.spec.hole_radius;
  const double r = s.spec.radius;
  int j = 0;
  while (Eigen::Vector2d(r, (2 * j + 1) * r).norm() < s.spec.hole_radius) ++j;
  return 2.0 * r * j;
}

LinearDnsSolution solve_linear_dns(const GrainSpecimen& s, double traction) {
  const auto assemble_start = std::chrono::steady_clock::now();
  LinearDnsSolution out;
  out.traction = traction;
  const std::size_t n = s.size(), dofs = 3 * n;
  out.external_force = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs));
  for (std::size_t p = 0; p < n; ++p)
    if (s.edge_length[p] != 0.0) {
      out.external_force(static_cast<Eigen::Index>(dof(p, 0))) = traction * s.edge_length[p];
      out.external_force(static_cast<Eigen::Index>(dof(p, 2))) = -traction * s.edge_length[p] * s.edge_offset[p];
      if (s.edge_length[p] > 0.0) out.applied_force += traction * s.edge_length[p];
    }
  std::vector<bool> held(dofs, false);
  if (!s.spec.quarter)  // three dofs against the rigid motions; removed again below
    held[dof(s.anchors[0], 0)] = held[dof(s.anchors[0], 1)] = held[dof(s.anchors[1], 1)] = true;
  std::vector<int> index(dofs, -1);
  int free = 0;
  for (std::size_t d = 0; d < dofs; ++d)
    if (!held[d]) index[d] = free++;
  out.free_dofs = static_cast<std::size_t>(free);
  const SparseMatrix K = specimen_stiffness(s, index, free);
  Eigen::VectorXd f(free);
  for (std::size_t d = 0; d < dofs; ++d)
    if (index[d] >= 0) f(index[d]) = out.external_force(static_cast<Eigen::Index>(d));
  out.assemble_seconds = seconds_since(assemble_start);
  log::info("dns: assembled K of {} free dofs ({} nonzeros) in {:.3g} s", free, K.nonZeros(), out.assemble_seconds);
  const auto factor_start = std::chrono::steady_clock::now();
  LinearSolver solver(LinearSolverKind::cholmod);
  try {
    solver.factor(K);
  } catch (const Error& e) {
    if (!s.random) throw;
    // Grains with two bonds or more can still form a floppy group (without kr a bond holds
    // two of the three relative dofs); finding them needs a rigidity analysis, not done here.
    throw Error(std::string("dns: the random packing's bond network has a mechanism (") + e.what() +
                "); give the law a rolling stiffness kr > 0");
  }
  log::info("dns: factored K in {:.3g} s", seconds_since(factor_start));
  const Eigen::VectorXd u_free = solver.solve(f);
  out.factor_seconds = seconds_since(factor_start);
  log::info("dns: solved in {:.3g} s (factor and solve)", out.factor_seconds);
  out.factor_statistics = solver.statistics();

  out.dofs = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs));
  for (std::size_t d = 0; d < dofs; ++d)
    if (index[d] >= 0) out.dofs(static_cast<Eigen::Index>(d)) = u_free(index[d]);
  if (!s.spec.quarter) remove_dns_rigid_motion(s, out.dofs);
  // K u bond by bond: what each grain's bonds need held, and the grain stresses.
  out.bond_load.reserve(s.bonds.size());
  for (std::size_t c = 0; c < s.bonds.size(); ++c) {
    const SpecimenBond& bond = s.bonds[c];
    Eigen::Matrix<double, 6, 1> u;
    u << out.dofs.segment<3>(static_cast<Eigen::Index>(3 * bond.a)),
        out.dofs.segment<3>(static_cast<Eigen::Index>(3 * bond.b));
    out.bond_load.push_back(s.stiffness(c) * u);
  }
  complete_dns_solution(s, held, out);
  return out;
}

void complete_dns_solution(const GrainSpecimen& s, const std::vector<bool>& held, LinearDnsSolution& out) {
  const std::size_t n = s.size(), dofs = 3 * n;
  if (out.bond_load.size() != s.bonds.size() || held.size() != dofs)
    throw Error("dns: the solution's bond loads or held dofs do not match the specimen");
  out.internal_force = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dofs));
  out.grain_stress.assign(n, Eigen::Matrix2d::Zero());
  out.residual = 0.0;
  for (std::size_t c = 0; c < s.bonds.size(); ++c) {
    const SpecimenBond& bond = s.bonds[c];
    const Eigen::Matrix<double, 6, 1>& g = out.bond_load[c];
    out.internal_force.segment<3>(static_cast<Eigen::Index>(3 * bond.a)) += bond.weight * g.head<3>();
    out.internal_force.segment<3>(static_cast<Eigen::Index>(3 * bond.b)) += bond.weight * g.tail<3>();
    // The bond force ON a grain is -g; its contact point x_c = x_a + (1/2 + (R_a - R_b) /
    // 2d) (x_b - x_a), the middle of the overlap (of the gap) of the discs: the midpoint of
    // equal ones. A bond to an image is a whole contact of a; b has its own bond to a's image.
    const Eigen::Vector2d branch = bond.b_position - s.positions[bond.a];
    const double shift = (s.radii[bond.a] - s.radii[bond.b]) / (2.0 * branch.norm());
    // sigma_ij = f_i (x_c - x_p)_j, the index order of docs/conventions.md (t_i = sigma_ij n_j).
    out.grain_stress[bond.a] -= g.head<2>() * ((0.5 + shift) * branch).transpose();
    if (bond.weight == 1.0) out.grain_stress[bond.b] += g.segment<2>(3) * ((0.5 - shift) * branch).transpose();
  }
  for (std::size_t p = 0; p < n; ++p) out.grain_stress[p] /= s.area[p];
  const double load_scale = out.external_force.cwiseAbs().maxCoeff();
  for (std::size_t d = 0; d < dofs; ++d)
    if (!held[d])
      out.residual = std::max(out.residual, std::abs(out.internal_force(static_cast<Eigen::Index>(d)) -
                                                     out.external_force(static_cast<Eigen::Index>(d))));
  if (load_scale > 0.0) out.residual /= load_scale;
  // The loaded grains' mean x and u_x on either edge (the quarter: its plane x = 0 stays).
  double x[2] = {0, 0}, u[2] = {0, 0};
  int count[2] = {0, 0};
  for (std::size_t p = 0; p < n; ++p)
    if (s.edge_length[p] != 0.0) {
      const int side = s.edge_length[p] > 0.0 ? 0 : 1;
      x[side] += s.positions[p].x();
      u[side] += out.dofs(static_cast<Eigen::Index>(dof(p, 0)));
      ++count[side];
    }
  for (int side = 0; side < 2; ++side)
    if (count[side] > 0) {
      x[side] /= count[side];
      u[side] /= count[side];
    }
  out.apparent_modulus = out.traction * (x[0] - x[1]) / (u[0] - u[1]);
}

double section_stress(const GrainSpecimen& s, const LinearDnsSolution& solution, double y0, double y1, double x0) {
  if (!(y1 > y0)) throw Error("dns: a section needs y1 > y0");
  const double tolerance = 1e-9 * s.spec.radius;
  double force = 0.0;
  for (std::size_t c = 0; c < s.bonds.size(); ++c) {
    const SpecimenBond& bond = s.bonds[c];
    const Eigen::Vector2d& a = s.positions[bond.a];
    const Eigen::Vector2d& b = bond.b_position;
    if ((a.x() > x0) == (b.x() > x0)) continue;  // does not cross x = x0
    // Where the branch crosses the line (the midpoint, for the lattice's bonds across x = 0).
    const double mid = a.x() - x0 == x0 - b.x() ? 0.5 * (a.y() + b.y())
                                                : a.y() + (b.y() - a.y()) * (x0 - a.x()) / (b.x() - a.x());
    double share = 0.0;
    if (mid > y0 + tolerance && mid < y1 - tolerance) share = 1.0;
    else if (std::abs(mid - y0) <= tolerance || std::abs(mid - y1) <= tolerance) share = 0.5;
    // On the quarter's plane y = 0 a crossing bond also stands for its mirror below.
    if (s.spec.quarter && std::abs(mid) <= tolerance && std::abs(y0) <= tolerance) share = 1.0;
    if (share == 0.0) continue;
    // The tension across the line: the x-force that holds the bond's right end.
    force += share * (a.x() > x0 ? solution.bond_load[c](0) : solution.bond_load[c](3) * bond.sign_b(0));
  }
  return force / (y1 - y0);
}

}  // namespace polargrain::fem_driver

namespace polargrain::fem_driver {

WindowAverage window_stress(const GrainSpecimen& s, const LinearDnsSolution& solution, const Eigen::Vector2d& point,
                            double radius) {
  if (!(radius > 0.0)) throw Error("dns: a window's radius must be > 0");
  const double reach = radius + 1e-9 * s.spec.radius;
  WindowAverage out;
  for (std::size_t p = 0; p < s.size(); ++p)
    if ((s.positions[p] - point).norm() <= reach) {
      out.stress += s.area[p] * solution.grain_stress[p];
      out.area += s.area[p];
      ++out.grains;
    }
  if (out.grains == 0)
    throw Error("dns: the window at (" + std::to_string(point.x()) + ", " + std::to_string(point.y()) +
                ") with radius " + std::to_string(radius) + " holds no grain centre");
  out.stress /= out.area;
  return out;
}

}  // namespace polargrain::fem_driver
