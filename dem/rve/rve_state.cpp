#include "dem/rve/rve_state.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numeric>
#include <spdlog/fmt/fmt.h>
#include <string>
#include <tuple>

#include "core/error.hpp"

namespace polargrain::dem {

RveState make_rve_state(const Particles& particles, double volume, const ContactLaw& law) {
  if (!(volume > 0.0) || !std::isfinite(volume)) throw Error(fmt::format("RVE: volume must be > 0, got {:g}", volume));
  const std::size_t n = particles.size();
  if (n == 0) throw Error("RVE: no particles");
  RveState rve;
  rve.particles = particles;
  rve.volume = volume;
  double total_mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    rve.centroid += particles.mass[i] * Eigen::Vector2d(particles.x[i], particles.y[i]);
    total_mass += particles.mass[i];
  }
  rve.centroid /= total_mass;
  rve.reference_x.resize(n);
  rve.reference_y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    rve.reference_x[i] = particles.x[i] - rve.centroid.x();
    rve.reference_y[i] = particles.y[i] - rve.centroid.y();
    rve.particles.rotation[i] = 0.0;
    rve.particles.velocity_x[i] = rve.particles.velocity_y[i] = rve.particles.angular_velocity[i] = 0.0;
    if (particles.driven[i]) rve.driven_indices.push_back(static_cast<std::uint32_t>(i));
    else rve.free_indices.push_back(static_cast<std::uint32_t>(i));
  }
  if (rve.driven_indices.empty()) throw Error("RVE: no particle is driven (boundary particles must be tagged)");
  rve.displacement_x.assign(n, 0.0);
  rve.displacement_y.assign(n, 0.0);
  rve.committed_x.assign(n, 0.0);
  rve.committed_y.assign(n, 0.0);
  rve.committed_rotation.assign(n, 0.0);
  // Candidate pairs on the reference configuration; small strain: a skin of 10% of the
  // smallest radius covers the contacts that can close.
  double min_radius = particles.radius[0];
  for (double r : particles.radius) min_radius = std::min(min_radius, r);
  detect_contacts(rve.reference_x, rve.reference_y, particles.radius, nullptr,
                  DetectionSettings{.range_factor = law.range_factor(), .skin = 0.1 * min_radius}, rve.contacts);
  law.create_bonds(rve.contacts, particles.radius);
  return rve;
}

namespace {

// The place of a bond of the periodic cell (docs/dem.md §18.2): the whole-cell translate t
// of the pair that puts its midpoint in the cell centred on the macroscopic point (the
// centroid), so that the quadratic macro field is read where the bond sits. A midpoint on the
// cell boundary (a lattice cut through its bonds) goes to the side the sign of its other
// coordinate gives (x ties: + for y > 0; y ties: + for x < 0), a rule the lattice's quarter
// turns keep, so a centro-symmetric cell stays centro-symmetric.
int periodic_bond_translate(double midpoint, double other, double cell, bool x_direction) {
  const double tolerance = 1e-9 * cell;
  const int t = -static_cast<int>(std::lround(midpoint / cell));
  const double v = midpoint + t * cell;
  if (std::abs(v) < 0.5 * cell - tolerance) return t;
  const int upper = v > 0.0 ? t : t + 1, lower = upper - 1;
  const bool positive = x_direction ? other > tolerance : other < -tolerance;
  return positive ? upper : lower;
}

}  // namespace

RveState make_periodic_rve_state(const Particles& particles, double cell_x, double cell_y, const ContactLaw& law) {
  if (!(cell_x > 0.0) || !(cell_y > 0.0) || !std::isfinite(cell_x) || !std::isfinite(cell_y))
    throw Error(fmt::format("periodic RVE: the cell must be > 0, got {:g} x {:g}", cell_x, cell_y));
  const std::size_t n = particles.size();
  if (n == 0) throw Error("RVE: no particles");
  RveState rve;
  rve.cell = {cell_x, cell_y};
  rve.volume = cell_x * cell_y;
  double total_mass = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    rve.centroid += particles.mass[i] * Eigen::Vector2d(particles.x[i], particles.y[i]);
    total_mass += particles.mass[i];
  }
  rve.centroid /= total_mass;
  const auto [min_x, max_x] = std::minmax_element(particles.x.begin(), particles.x.end());
  const auto [min_y, max_y] = std::minmax_element(particles.y.begin(), particles.y.end());
  if (*max_x - *min_x >= cell_x || *max_y - *min_y >= cell_y)
    throw Error(fmt::format("periodic RVE: the particles span {:g} x {:g}, not within the cell {:g} x {:g}",
                            *max_x - *min_x, *max_y - *min_y, cell_x, cell_y));
  double min_radius = particles.radius[0], max_radius = particles.radius[0];
  for (double r : particles.radius) {
    min_radius = std::min(min_radius, r);
    max_radius = std::max(max_radius, r);
  }
  // The reach of detection (make_rve_state's: the law's range and a skin of 10 % of the
  // smallest radius). Within the cell and its 8 neighbours every image in reach is found
  // when the reach is below the cell: the positions span less than one cell.
  const double skin = 0.1 * min_radius;
  const double reach = 2.0 * law.range_factor() * max_radius + skin;
  if (reach > std::min(cell_x, cell_y))
    throw Error(fmt::format("periodic RVE: the pair reach {:g} exceeds the cell {:g} x {:g}", reach, cell_x, cell_y));
  std::vector<double> X(n), Y(n);
  for (std::size_t i = 0; i < n; ++i) {
    X[i] = particles.x[i] - rve.centroid.x();
    Y[i] = particles.y[i] - rve.centroid.y();
  }
  // Pairs (a, b, shift) with a <= b: every bond once (a self-image pair once, the shift
  // lexicographically positive).
  struct Candidate {
    std::uint32_t a, b;
    int sx, sy;
    double distance;
  };
  std::vector<Candidate> candidates;
  for (std::uint32_t a = 0; a < n; ++a)
    for (std::uint32_t b = a; b < n; ++b)
      for (int sx = -1; sx <= 1; ++sx)
        for (int sy = -1; sy <= 1; ++sy) {
          if (a == b && (sx < 0 || (sx == 0 && sy <= 0))) continue;
          const double dx = X[b] + sx * cell_x - X[a], dy = Y[b] + sy * cell_y - Y[a];
          const double d = std::hypot(dx, dy);
          const double range = law.range_factor() * (particles.radius[a] + particles.radius[b]) + skin;
          if (d < range) candidates.push_back({a, b, sx, sy, d});
        }
  rve.particles = particles;
  std::map<std::tuple<std::uint32_t, int, int>, std::uint32_t> image_of;
  // Particle p, or its image shifted by (ix, iy) cells.
  const auto particle_at = [&](std::uint32_t p, int ix, int iy) -> std::uint32_t {
    if (ix == 0 && iy == 0) return p;
    const auto key = std::make_tuple(p, ix, iy);
    auto it = image_of.find(key);
    if (it == image_of.end()) {
      const double sx = ix * cell_x, sy = iy * cell_y;
      const auto index = static_cast<std::uint32_t>(rve.particles.size());
      rve.particles.add(particles.x[p] + sx, particles.y[p] + sy, particles.radius[p], 1.0);
      rve.particles.mass[index] = particles.mass[p];
      rve.particles.inertia[index] = particles.inertia[p];
      rve.image_master.push_back(p);
      rve.image_shift_x.push_back(sx);
      rve.image_shift_y.push_back(sy);
      X.push_back(X[p] + sx);
      Y.push_back(Y[p] + sy);
      it = image_of.emplace(key, index).first;
    }
    return it->second;
  };
  std::vector<std::array<std::uint32_t, 2>> pairs;
  std::vector<double> distance;
  for (const Candidate& c : candidates) {
    const double mx = 0.5 * (X[c.a] + X[c.b] + c.sx * cell_x), my = 0.5 * (Y[c.a] + Y[c.b] + c.sy * cell_y);
    const int tx = periodic_bond_translate(mx, my, cell_x, true);
    const int ty = periodic_bond_translate(my, mx, cell_y, false);
    pairs.push_back({particle_at(c.a, tx, ty), particle_at(c.b, c.sx + tx, c.sy + ty)});
    distance.push_back(c.distance);
  }
  std::vector<std::size_t> order(pairs.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::sort(order.begin(), order.end(), [&](std::size_t i, std::size_t j) { return pairs[i] < pairs[j]; });
  for (std::size_t k : order) {
    rve.contacts.first.push_back(pairs[k][0]);
    rve.contacts.second.push_back(pairs[k][1]);
    ContactState s;
    s.reference_distance = distance[k];
    rve.contacts.state.push_back(s);
  }
  const std::size_t total = rve.particles.size();
  rve.reference_x = X;
  rve.reference_y = Y;
  for (std::size_t i = 0; i < total; ++i) {
    rve.particles.rotation[i] = 0.0;
    rve.particles.velocity_x[i] = rve.particles.velocity_y[i] = rve.particles.angular_velocity[i] = 0.0;
    rve.particles.driven[i] = 0;
  }
  rve.free_indices.resize(n);
  std::iota(rve.free_indices.begin(), rve.free_indices.end(), 0u);
  rve.pinned_indices = {0};
  rve.image_offset_x.assign(rve.image_master.size(), 0.0);
  rve.image_offset_y.assign(rve.image_master.size(), 0.0);
  rve.image_offset_rotation.assign(rve.image_master.size(), 0.0);
  rve.displacement_x.assign(total, 0.0);
  rve.displacement_y.assign(total, 0.0);
  rve.committed_x.assign(total, 0.0);
  rve.committed_y.assign(total, 0.0);
  rve.committed_rotation.assign(total, 0.0);
  law.create_bonds(rve.contacts, rve.particles.radius);
  return rve;
}

void sync_images(const RveState& rve, std::span<double> ux, std::span<double> uy, std::span<double> rotation) {
  const std::size_t base = rve.real_count();
  for (std::size_t k = 0; k < rve.image_master.size(); ++k) {
    const std::uint32_t m = rve.image_master[k];
    ux[base + k] = ux[m] + rve.image_offset_x[k];
    uy[base + k] = uy[m] + rve.image_offset_y[k];
    rotation[base + k] = rotation[m] + rve.image_offset_rotation[k];
  }
}

namespace {

// Periodic (docs/dem.md §18): the macro field u_M = H X + 1/2 (kappa . X) W X, theta_M =
// kappa . X follows the new strain at every real particle, the fluctuations stay; an image at
// X_b + s carries its master's DOFs plus the macro field's jump u_M(X_b + s) - u_M(X_b),
// kappa . s. theta_bar enters H only: a uniform rotation is the fluctuation's (phi is free).
void apply_periodic_boundary(RveState& rve, const GeneralizedStrain& strain, double theta_bar) {
  const PeriodicMacroField field(strain, theta_bar), last(rve.strain, rve.theta_bar);
  for (std::size_t p = 0; p < rve.real_count(); ++p) {
    const Eigen::Vector3d du = field.change_from(last, Eigen::Vector2d(rve.reference_x[p], rve.reference_y[p]));
    rve.displacement_x[p] += du.x();
    rve.displacement_y[p] += du.y();
    rve.particles.rotation[p] += du.z();
  }
  for (std::size_t k = 0; k < rve.image_master.size(); ++k) {
    const std::uint32_t m = rve.image_master[k];
    const Eigen::Vector3d offset = field.image_offset(Eigen::Vector2d(rve.reference_x[m], rve.reference_y[m]),
                                                      Eigen::Vector2d(rve.image_shift_x[k], rve.image_shift_y[k]));
    rve.image_offset_x[k] = offset.x();
    rve.image_offset_y[k] = offset.y();
    rve.image_offset_rotation[k] = offset.z();
  }
  std::span<double> rotation(rve.particles.rotation.data(), rve.particles.rotation.size());
  sync_images(rve, rve.displacement_x, rve.displacement_y, rotation);
  for (std::size_t p = 0; p < rve.size(); ++p) {
    rve.particles.x[p] = rve.centroid.x() + rve.reference_x[p] + rve.displacement_x[p];
    rve.particles.y[p] = rve.centroid.y() + rve.reference_y[p] + rve.displacement_y[p];
  }
  rve.strain = strain;
  rve.theta_bar = theta_bar;
}

}  // namespace

Eigen::Matrix<double, 3, 6> boundary_map(double X1, double X2) {
  // u = gamma X + 1/2 (kappa.X) W X, theta = kappa.X, with W X = (-X2, X1).
  Eigen::Matrix<double, 3, 6> a = Eigen::Matrix<double, 3, 6>::Zero();
  a(0, 0) = X1;              // gamma11
  a(1, 1) = X2;              // gamma22
  a(0, 2) = X2;              // gamma12
  a(1, 3) = X1;              // gamma21
  a(0, 4) = -0.5 * X1 * X2;  // kappa31
  a(1, 4) = 0.5 * X1 * X1;
  a(2, 4) = X1;
  a(0, 5) = -0.5 * X2 * X2;  // kappa32
  a(1, 5) = 0.5 * X1 * X2;
  a(2, 5) = X2;
  return a;
}

BoundaryMotion::BoundaryMotion(const GeneralizedStrain& strain, double theta_bar)
    : h_(strain.gamma() + theta_bar * Eigen::Matrix2d{{0.0, -1.0}, {1.0, 0.0}}), kappa_(strain.kappa()),
      theta_bar_(theta_bar) {}

Eigen::Vector3d BoundaryMotion::at(double X1, double X2) const {
  const Eigen::Matrix2d w{{0.0, -1.0}, {1.0, 0.0}};
  const Eigen::Vector2d X(X1, X2);
  const double kx = kappa_.dot(X);
  const Eigen::Vector2d u = h_ * X + 0.5 * kx * (w * X);
  return {u.x(), u.y(), theta_bar_ + kx};
}

PeriodicMacroField::PeriodicMacroField(const GeneralizedStrain& strain, double theta_bar)
    : h_(strain.gamma() + theta_bar * Eigen::Matrix2d{{0.0, -1.0}, {1.0, 0.0}}), kappa_(strain.kappa()) {}

Eigen::Vector3d PeriodicMacroField::image_offset(const Eigen::Vector2d& X, const Eigen::Vector2d& s) const {
  const Eigen::Matrix2d w{{0.0, -1.0}, {1.0, 0.0}};
  const auto macro = [&](const Eigen::Vector2d& at) { return Eigen::Vector2d(h_ * at + 0.5 * kappa_.dot(at) * (w * at)); };
  const Eigen::Vector2d u = kappa_.x() == 0.0 && kappa_.y() == 0.0 ? Eigen::Vector2d(h_ * s)
                                                                  : Eigen::Vector2d(macro(X + s) - macro(X));
  return {u.x(), u.y(), kappa_.dot(s)};
}

Eigen::Vector3d PeriodicMacroField::change_from(const PeriodicMacroField& last, const Eigen::Vector2d& X) const {
  const Eigen::Matrix2d w{{0.0, -1.0}, {1.0, 0.0}};
  const Eigen::Vector2d du = (h_ - last.h_) * X + 0.5 * (kappa_ - last.kappa_).dot(X) * (w * X);
  return {du.x(), du.y(), (kappa_ - last.kappa_).dot(X)};
}

void apply_boundary(RveState& rve, const GeneralizedStrain& strain, double theta_bar) {
  if (strain.gamma33() != 0.0) throw Error("RVE boundary: gamma33 must be 0 in plane strain");
  if (!strain.values.allFinite() || !std::isfinite(theta_bar))
    throw Error("RVE boundary: macro strain or rotation is not finite");
  if (rve.periodic()) return apply_periodic_boundary(rve, strain, theta_bar);
  const BoundaryMotion motion(strain, theta_bar);
  for (std::uint32_t p : rve.driven_indices) {
    const Eigen::Vector3d u = motion.at(rve.reference_x[p], rve.reference_y[p]);
    rve.displacement_x[p] = u.x();
    rve.displacement_y[p] = u.y();
    rve.particles.rotation[p] = u.z();
    rve.particles.x[p] = rve.centroid.x() + rve.reference_x[p] + u.x();
    rve.particles.y[p] = rve.centroid.y() + rve.reference_y[p] + u.y();
  }
  rve.strain = strain;
  rve.theta_bar = theta_bar;
}

ForceInput rve_force_input(const RveState& rve, std::span<const double> trial_ux, std::span<const double> trial_uy,
                           std::span<const double> increment_x, std::span<const double> increment_y,
                           std::span<const double> increment_rotation) {
  ForceInput in;
  in.kinematics = Kinematics::small_displacement;
  in.x = rve.reference_x;
  in.y = rve.reference_y;
  in.displacement_x = trial_ux;
  in.displacement_y = trial_uy;
  in.increment_x = increment_x;
  in.increment_y = increment_y;
  in.increment_rotation = increment_rotation;
  in.increment_scale = 1.0;
  in.radius = rve.particles.radius;
  in.mass = rve.particles.mass;
  return in;
}

std::size_t rve_bytes_per_particle() {
  // Particles: 12 doubles + the driven flag; RVE: X, Y, u_x, u_y, the committed DOFs (3); the contact list's
  // build positions and radius (3 doubles); one driven/free index.
  return 12 * sizeof(double) + 1 + 7 * sizeof(double) + 3 * sizeof(double) + sizeof(std::uint32_t);
}

}  // namespace polargrain::dem
