// The direct simulation of the plate grain by grain against values it must reproduce:
//  - a plate without a hole of a nearest-neighbour square lattice under uniform tension t:
//    every bond along x carries t 2R, so u_x = t x / kn exactly, u_y = theta = 0, and the
//    apparent modulus is the infinite lattice's C11 = kn (docs/fem/dns.md: the bond sum
//    C11 = kn a^2 / a^2 with a = 2R; nu = C12 / C11 = 0);
//  - equilibrium of every grain (K u = f at every free dof) and the force across the
//    section x = 0 equal to the applied load;
//  - the quarter with its mirror bonds equals the full plate.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

#include <Eigen/Dense>
#include <numbers>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "fem_driver/dns/dns_run.hpp"
#include "fem_driver/dns/lattice_specimen.hpp"
#include "fem_driver/dns/linear_dns.hpp"
#include "fem_driver/dns/random_specimen.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::fem_driver {
namespace {

// Without diagonal bonds (factor 1.05) and without a rolling stiffness the nearest-neighbour
// lattice has a zero-energy mode: neighbours counter-rotating like gears (theta = +-theta_0
// on a checkerboard leaves every shear spring unstretched); kr > 0 removes it and does no
// work under a uniform strain.
nlohmann::json bonded_law(double interaction_radius_factor) {
  return {{"law", "cohesive_bond"},
          {"interaction_radius_factor", interaction_radius_factor},
          {"kr", 2e5},
          {"kn", 4e9},
          {"ks", 4e8},
          {"tensile_strength", 1e9},
          {"shear_cohesion", 1e9},
          {"friction", 0.5}};
}

TEST(Dns, PlateWithoutAHoleStretchesAsTheInfiniteLattice) {
  const double t = 1e6, kn = 4e9, w = 0.5;
  for (const bool quarter : {true, false}) {
    SCOPED_TRACE(quarter ? "quarter" : "full plate");
    const GrainSpecimen s = make_lattice_specimen(
        {.radius = 0.05, .half_width = w, .hole_radius = 0.0, .material = bonded_law(1.05), .quarter = quarter});
    ASSERT_EQ(s.size(), quarter ? 25u : 100u);  // W / 2R = 5 cells per half width
    const LinearDnsSolution d = solve_linear_dns(s, t);
    EXPECT_LT(d.residual, 1e-12);
    const double scale = t * w / kn;
    for (std::size_t p = 0; p < s.size(); ++p) {
      EXPECT_NEAR(d.dofs(3 * p), t * s.positions[p].x() / kn, 1e-11 * scale) << p;
      EXPECT_NEAR(d.dofs(3 * p + 1), 0.0, 1e-11 * scale) << p;
      EXPECT_NEAR(d.dofs(3 * p + 2), 0.0, 1e-11 * scale / 0.05) << p;
    }
    EXPECT_NEAR(d.apparent_modulus, kn, 1e-9 * kn);
    EXPECT_NEAR(d.applied_force, t * (quarter ? w : 2 * w), 1e-9 * t);
    // The section x = 0 over the whole height, and over any cells, carries t.
    EXPECT_NEAR(section_stress(s, d, quarter ? 0.0 : -w, w), t, 1e-9 * t);
    EXPECT_NEAR(section_stress(s, d, 0.1, 0.3), t, 1e-9 * t);
    // The grain stress of a grain away from the loaded edges is the uniform stress.
    for (std::size_t p = 0; p < s.size(); ++p)
      if (std::abs(s.positions[p].x()) < w - 2 * s.spec.radius) {
        EXPECT_NEAR(d.grain_stress[p](0, 0), t, 1e-9 * t) << p;
        EXPECT_NEAR(d.grain_stress[p](1, 1), 0.0, 1e-9 * t) << p;
        EXPECT_NEAR(d.grain_stress[p](0, 1), 0.0, 1e-9 * t) << p;
      }
  }
}

// With the diagonal bonds the lattice is cubic: the periodic cell's bond sums (docs/dem.md
// §17) give c1111 = 2 kn + ks / sqrt(2), c1122 = kn - ks / sqrt(2), so a plate in uniaxial
// stress has E = c1111 - c1122^2 / c1111. The hole-free plate's edge row of grains is softer
// (a layer one cell thick: the deficit halves with R), so the two plates R = 0.01 and 0.005
// extrapolated to R = 0 (E(R) = E0 - c R) must give that E.
TEST(Dns, HoleFreePlateExtrapolatesToTheInfiniteCubicLattice) {
  const double kn = 4e9, ks = 4e8, t = 1e6;
  const double c1111 = 2 * kn + ks / std::sqrt(2.0), c1122 = kn - ks / std::sqrt(2.0);
  const double closed_form = c1111 - c1122 * c1122 / c1111;
  double modulus[2] = {0, 0};
  const double radii[2] = {0.01, 0.005};
  for (int k = 0; k < 2; ++k) {
    const GrainSpecimen s = make_lattice_specimen(
        {.radius = radii[k], .half_width = 0.5, .hole_radius = 0.0, .material = bonded_law(1.5)});
    const LinearDnsSolution d = solve_linear_dns(s, t);
    EXPECT_LT(d.residual, 1e-10);
    modulus[k] = d.apparent_modulus;
    EXPECT_LT(modulus[k], closed_form);                                 // the edge layer is softer
    EXPECT_GT(modulus[k], (1 - 0.01 * radii[k] / 0.01) * closed_form);  // by less than R / 1 m
  }
  const double extrapolated = 2 * modulus[1] - modulus[0];
  EXPECT_NEAR(extrapolated, closed_form, 5e-4 * closed_form);
}

TEST(Dns, EveryGrainIsInEquilibriumAndTheSectionCarriesTheLoad) {
  const GrainSpecimen s = make_lattice_specimen(
      {.radius = 0.01, .half_width = 0.5, .hole_radius = 0.05, .material = bonded_law(1.5)});
  const double t = 1e6;
  const LinearDnsSolution d = solve_linear_dns(s, t);
  EXPECT_LT(d.residual, 1e-10);
  // Across x = 0 the ligament above the hole carries the applied load t W.
  const double top = hole_top_face(s);
  EXPECT_NEAR(section_stress(s, d, top, 0.5) * (0.5 - top), t * 0.5, 1e-8 * t * 0.5);
  // The stress concentrates at the hole: the first cell above it carries more than t.
  EXPECT_GT(section_stress(s, d, top, top + 0.02), 1.2 * t);
}

// The grain stress in the index order of docs/conventions.md, sigma_ij = (1/A_p) sum_c f_i
// (x_c - x_p)_j: its skew part is the torque of the bond forces about the centre,
// A_p (sigma21 - sigma12) = sum_c (x_c - x_p) x f_c, recomputed here bond by bond. With kr > 0
// the rotations near the hole load the bonds' couples, so the torque is not zero and the
// transposed order has the opposite sign.
TEST(Dns, TheGrainStressSkewPartIsTheTorqueOfItsBondForces) {
  const GrainSpecimen s = make_lattice_specimen(
      {.radius = 0.025, .half_width = 0.5, .hole_radius = 0.1, .material = bonded_law(1.5)});
  const LinearDnsSolution d = solve_linear_dns(s, 1e6);
  std::vector<double> torque(s.size(), 0.0);
  std::vector<bool> mirrored(s.size(), false);
  for (std::size_t c = 0; c < s.bonds.size(); ++c) {
    const SpecimenBond& bond = s.bonds[c];
    const Eigen::Vector2d branch = bond.b_position - s.positions[bond.a];
    const double shift = (s.radii[bond.a] - s.radii[bond.b]) / (2.0 * branch.norm());
    const auto cross = [](const Eigen::Vector2d& r, const Eigen::Vector2d& f) { return r.x() * f.y() - r.y() * f.x(); };
    // The bond force on a grain is minus its load g; the contact point as in docs/fem/dns.md §2.
    torque[bond.a] += cross((0.5 + shift) * branch, -d.bond_load[c].head<2>());
    if (bond.weight == 1.0) {
      torque[bond.b] += cross(-(0.5 - shift) * branch, -d.bond_load[c].segment<2>(3));
    } else {
      mirrored[bond.a] = mirrored[bond.b] = true;  // a mirror bond: b's share is its image's
    }
  }
  double largest_torque = 0.0, stress_scale = 0.0;
  for (std::size_t p = 0; p < s.size(); ++p) stress_scale = std::max(stress_scale, d.grain_stress[p].cwiseAbs().maxCoeff());
  for (std::size_t p = 0; p < s.size(); ++p) {
    if (mirrored[p]) continue;
    const double skew = s.area[p] * (d.grain_stress[p](1, 0) - d.grain_stress[p](0, 1));
    EXPECT_NEAR(skew, torque[p], 1e-9 * stress_scale * s.area[p]) << p;
    largest_torque = std::max(largest_torque, std::abs(torque[p]));
  }
  EXPECT_GT(largest_torque, 1e-4 * stress_scale * s.area[0]);
}

TEST(Dns, TheQuarterEqualsTheFullPlate) {
  const double t = 1e6, r = 0.025;
  const GrainSpecimen quarter = make_lattice_specimen(
      {.radius = r, .half_width = 0.5, .hole_radius = 0.1, .material = bonded_law(1.5)});
  SpecimenSpec full_spec = quarter.spec;
  full_spec.quarter = false;
  const GrainSpecimen full = make_lattice_specimen(full_spec);
  const LinearDnsSolution q = solve_linear_dns(quarter, t), f = solve_linear_dns(full, t);
  EXPECT_LT(q.residual, 1e-10);
  EXPECT_LT(f.residual, 1e-10);
  const double scale = t * 0.5 / 4e9;
  std::size_t compared = 0;
  for (std::size_t p = 0; p < quarter.size(); ++p)
    for (std::size_t g = 0; g < full.size(); ++g)
      if ((full.positions[g] - quarter.positions[p]).norm() < 1e-9) {
        EXPECT_NEAR(q.dofs(3 * p), f.dofs(3 * g), 1e-9 * scale) << p;
        EXPECT_NEAR(q.dofs(3 * p + 1), f.dofs(3 * g + 1), 1e-9 * scale) << p;
        EXPECT_NEAR(q.dofs(3 * p + 2), f.dofs(3 * g + 2), 1e-9 * scale / r) << p;
        ++compared;
      }
  EXPECT_EQ(compared, quarter.size());
  EXPECT_NEAR(q.apparent_modulus, f.apparent_modulus, 1e-9 * q.apparent_modulus);
  const double top = hole_top_face(quarter);
  EXPECT_NEAR(section_stress(quarter, q, top, top + 2 * r), section_stress(full, f, top, top + 2 * r), 1e-8 * t);
}

// The stiffness from the few reference bond geometries, scattered straight into compressed
// columns, against the straightforward assembly: the full plate's grains as one RVE (its
// pairs by rve_generator's rule, its law through dem's RveState), every pair's
// dem::pair_stiffness added into a dense K.
TEST(Dns, TheStiffnessEqualsAnAssemblyThroughDemsRveState) {
  const GrainSpecimen s = make_lattice_specimen(
      {.radius = 0.05, .half_width = 0.5, .hole_radius = 0.12, .material = bonded_law(1.5), .quarter = false});
  const auto n = static_cast<Eigen::Index>(3 * s.size());
  rve_generator::PackingGeometry geometry;
  geometry.type = "square_lattice";
  geometry.positions = s.positions;
  geometry.radii.assign(s.size(), s.spec.radius);
  geometry.boundary.assign(s.size(), 0);
  geometry.volume = 1.0;
  const rve_generator::Rve rve = rve_generator::assemble_rve(geometry, s.spec.material, nlohmann::json::object());
  const auto law = rve_generator::make_rve_contact_law(rve);
  const dem::RveState state = rve_generator::make_rve_state(rve, RveBoundary::affine, *law);
  const std::vector<double> zero(s.size(), 0.0);
  dem::RveEvaluation e;
  dem::evaluate_rve(*law, state, zero, zero, zero, e);
  Eigen::MatrixXd reference = Eigen::MatrixXd::Zero(n, n);
  for (std::size_t c = 0; c < rve.pairs.size(); ++c) {
    ASSERT_TRUE(e.trial[c].active);
    const Eigen::Matrix<double, 6, 6> k = dem::pair_stiffness(e.pairs[c]);
    const Eigen::Index at[2] = {3 * rve.pairs[c].first, 3 * rve.pairs[c].second};
    for (int i = 0; i < 2; ++i)
      for (int j = 0; j < 2; ++j) reference.block<3, 3>(at[i], at[j]) += k.block<3, 3>(3 * i, 3 * j);
  }
  EXPECT_EQ(s.bonds.size(), rve.pairs.size());
  std::vector<int> index(static_cast<std::size_t>(n));
  for (std::size_t d = 0; d < index.size(); ++d) index[d] = static_cast<int>(d);
  const Eigen::MatrixXd assembled(specimen_stiffness(s, index, static_cast<int>(n)));
  EXPECT_LE((assembled - reference).cwiseAbs().maxCoeff(), 1e-12 * reference.cwiseAbs().maxCoeff());
  // With dofs held, the stiffness is the reference with their rows and columns struck out.
  index.assign(index.size(), -1);
  int free = 0;
  std::vector<Eigen::Index> kept;
  for (std::size_t d = 0; d < index.size(); ++d)
    if (d % 7 != 3) {
      index[d] = free++;
      kept.push_back(static_cast<Eigen::Index>(d));
    }
  const Eigen::MatrixXd reduced(specimen_stiffness(s, index, free));
  EXPECT_LE((reduced - reference(kept, kept)).cwiseAbs().maxCoeff(), 1e-12 * reference.cwiseAbs().maxCoeff());
}

// The quarter's stiffness with its mirror bonds against the full plate's: a displacement
// field with the plate's symmetry (u_x, theta odd in x; u_y, theta odd in y) stores in the
// full plate four times the quarter's energy.
TEST(Dns, TheQuarterStoresAQuarterOfTheSymmetricEnergy) {
  const SpecimenSpec spec{.radius = 0.05, .half_width = 0.5, .hole_radius = 0.12, .material = bonded_law(1.5)};
  const GrainSpecimen quarter = make_lattice_specimen(spec);
  SpecimenSpec full_spec = spec;
  full_spec.quarter = false;
  const GrainSpecimen full = make_lattice_specimen(full_spec);
  auto identity = [](std::size_t dofs) {
    std::vector<int> index(dofs);
    for (std::size_t d = 0; d < dofs; ++d) index[d] = static_cast<int>(d);
    return index;
  };
  const SparseMatrix kq = specimen_stiffness(quarter, identity(3 * quarter.size()), static_cast<int>(3 * quarter.size()));
  const SparseMatrix kf = specimen_stiffness(full, identity(3 * full.size()), static_cast<int>(3 * full.size()));
  std::mt19937 random(7);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  Eigen::VectorXd uq(3 * quarter.size()), uf(3 * full.size());
  for (Eigen::Index d = 0; d < uq.size(); ++d) uq(d) = value(random);
  std::size_t matched = 0;
  for (std::size_t g = 0; g < full.size(); ++g) {
    const Eigen::Vector2d x = full.positions[g];
    for (std::size_t p = 0; p < quarter.size(); ++p)
      if ((quarter.positions[p] - x.cwiseAbs()).norm() < 1e-9) {
        const double sx = x.x() < 0 ? -1.0 : 1.0, sy = x.y() < 0 ? -1.0 : 1.0;
        uf.segment<3>(static_cast<Eigen::Index>(3 * g)) =
            Eigen::Vector3d(sx, sy, sx * sy).cwiseProduct(uq.segment<3>(static_cast<Eigen::Index>(3 * p)));
        ++matched;
      }
  }
  ASSERT_EQ(matched, full.size());
  const double energy_quarter = uq.dot(kq * uq), energy_full = uf.dot(kf * uf);
  EXPECT_GT(energy_quarter, 0.0);
  EXPECT_NEAR(energy_full, 4.0 * energy_quarter, 1e-12 * energy_full);
}

// The window probe: on a hole-free nearest-neighbour plate under uniform tension every grain
// away from the loaded edges carries sigma = t e_x (x) e_x, so any window of them averages to
// it; the grains counted are those whose centres lie within rho (a lattice point at exactly
// rho counts).
TEST(Dns, TheWindowAverageOfAUniformTensionIsTheTension) {
  const double t = 1e6, r = 0.025;
  for (const bool quarter : {true, false}) {
    SCOPED_TRACE(quarter ? "quarter" : "full plate");
    const GrainSpecimen s = make_lattice_specimen(
        {.radius = r, .half_width = 0.5, .hole_radius = 0.0, .material = bonded_law(1.05), .quarter = quarter});
    const LinearDnsSolution d = solve_linear_dns(s, t);
    for (const Eigen::Vector2d& point : {Eigen::Vector2d(0.2, 0.25), Eigen::Vector2d(0.1, 0.0), Eigen::Vector2d(0.0, 0.0)}) {
      const WindowAverage w = window_stress(s, d, point, 0.15);
      EXPECT_NEAR(w.stress(0, 0), t, 1e-9 * t);
      EXPECT_NEAR(w.stress(1, 1), 0.0, 1e-9 * t);
      EXPECT_NEAR(w.stress(0, 1), 0.0, 1e-9 * t);
      EXPECT_NEAR(w.stress(1, 0), 0.0, 1e-9 * t);
      EXPECT_NEAR(w.area, static_cast<double>(w.grains) * 4 * r * r, 1e-12);
    }
    // Centred on a grain: radius 2R holds it and its 4 neighbours, 2 sqrt(2) R the 9 of its block.
    const Eigen::Vector2d grain(7 * r, 9 * r);
    EXPECT_EQ(window_stress(s, d, grain, 2 * r).grains, 5u);
    EXPECT_EQ(window_stress(s, d, grain, 2 * std::sqrt(2.0) * r).grains, 9u);
    // A window reaching the loaded column sees its grains' stress without the load (t / 2).
    EXPECT_LT(window_stress(s, d, Eigen::Vector2d(0.5, 0.25), 0.06).stress(0, 0), 0.9 * t);
  }
  const GrainSpecimen s = make_lattice_specimen(
      {.radius = r, .half_width = 0.5, .hole_radius = 0.0, .material = bonded_law(1.05)});
  const LinearDnsSolution d = solve_linear_dns(s, t);
  EXPECT_THROW(window_stress(s, d, Eigen::Vector2d(-0.2, -0.2), 0.1), Error);  // no grain centre there
  EXPECT_THROW(window_stress(s, d, Eigen::Vector2d(0.2, 0.2), 0.0), Error);
}

// A window across the quarter's symmetry planes is cut by them: its even components (sigma_xx,
// sigma_yy) equal the full plate's window, whose odd ones vanish by symmetry.
TEST(Dns, AWindowOnTheSymmetryPlaneMatchesTheFullPlate) {
  const double t = 1e6;
  const GrainSpecimen quarter = make_lattice_specimen(
      {.radius = 0.025, .half_width = 0.5, .hole_radius = 0.1, .material = bonded_law(1.5)});
  SpecimenSpec full_spec = quarter.spec;
  full_spec.quarter = false;
  const GrainSpecimen full = make_lattice_specimen(full_spec);
  const LinearDnsSolution q = solve_linear_dns(quarter, t), f = solve_linear_dns(full, t);
  const Eigen::Vector2d point(0.0, 0.15);
  const WindowAverage wq = window_stress(quarter, q, point, 0.08), wf = window_stress(full, f, point, 0.08);
  EXPECT_EQ(wf.grains, 2 * wq.grains);
  EXPECT_GT(wq.stress(0, 0), 1.1 * t);  // near the hole: concentrated
  EXPECT_NEAR(wq.stress(0, 0), wf.stress(0, 0), 1e-8 * t);
  EXPECT_NEAR(wq.stress(1, 1), wf.stress(1, 1), 1e-8 * t);
  EXPECT_NEAR(wf.stress(0, 1), 0.0, 1e-8 * t);
  EXPECT_NEAR(wf.stress(1, 0), 0.0, 1e-8 * t);
}

// The random packing of configs/rve/random_400.json (lognormal radii, porosity 0.18) made at
// specimen scale: about 230 grains of mean radius 0.032 m in the 1 m plate.
GrainSpecimen random_plate(double hole_radius) {
  const nlohmann::json material = {{"law", "cohesive_bond"}, {"interaction_radius_factor", 1.05},
                                   {"kn", 4e9},          {"ks", 4e8},
                                   {"tensile_strength", 1e9}, {"shear_cohesion", 1e9},
                                   {"friction", 0.5}};
  const ConfigDocument generator("random_plate", {{"packing",
                                                   {{"type", "random"},
                                                    {"seed", 1},
                                                    {"n_grains", 400},
                                                    {"radii", {{"distribution", "lognormal"}, {"median_radius", 0.05}, {"sigma", 0.25}}},
                                                    {"target", {{"porosity", 0.18}}},
                                                    {"compaction", {{"friction", 0.5}}}}}});
  const auto settings = rve_generator::read_random_packing_settings(generator.root().child("packing"), material);
  return make_random_specimen(
      {.radius = 0.032, .half_width = 0.5, .hole_radius = hole_radius, .material = material, .quarter = false},
      settings);
}

// A random packing: every grain in equilibrium, every vertical line across the plate carrying
// the applied load, and the grain stresses summing (Love's formula) to the external loads'
// moment: sum_p A_p sigma_p = sum_p x_p (x) F_p, since the bond forces on the two grains of a
// bond act at one contact point and cancel.
TEST(Dns, ARandomPackingIsInEquilibriumAndEveryLineCarriesTheLoad) {
  const double t = 1e6, w = 0.5;
  const GrainSpecimen s = random_plate(0.1);
  ASSERT_GT(s.size(), 150u);
  for (std::size_t p = 0; p < s.size(); ++p) ASSERT_GE(s.positions[p].norm(), 0.1) << p;  // the hole is empty
  const LinearDnsSolution d = solve_linear_dns(s, t);
  EXPECT_LT(d.residual, 1e-10);
  EXPECT_NEAR(d.applied_force, t * 2 * w, 1e-9 * t);
  // The loads balance (force and moment) as the traction does: the held dofs carry nothing.
  EXPECT_LE((d.internal_force - d.external_force).cwiseAbs().maxCoeff(), 1e-10 * t * 0.064);
  for (const double x0 : {-0.25, 0.0, 0.25})
    EXPECT_NEAR(section_stress(s, d, -1.0, 1.0, x0) * 2.0, t * 2 * w, 1e-8 * t) << x0;
  Eigen::Matrix2d moment = Eigen::Matrix2d::Zero();
  double area = 0.0;
  for (std::size_t p = 0; p < s.size(); ++p) {
    moment += d.external_force.segment<2>(static_cast<Eigen::Index>(3 * p)) * s.positions[p].transpose();
    area += s.area[p];
  }
  EXPECT_NEAR(area, 4 * w * w - std::numbers::pi * 0.01, 1e-12);
  const WindowAverage all = window_stress(s, d, Eigen::Vector2d::Zero(), 10.0);
  EXPECT_EQ(all.grains, s.size());
  const Eigen::Matrix2d sum = all.area * all.stress;
  EXPECT_LE((sum - moment).cwiseAbs().maxCoeff(), 1e-9 * moment.cwiseAbs().maxCoeff());
  EXPECT_GT(moment(0, 0), 0.8 * t * 4 * w * w);  // the loads' lever arms are about W
}

// The hole-free random plate: its apparent modulus is that of a loose packing (coordination
// about 4), well below the cubic lattice of the same kn and above zero.
TEST(Dns, AHoleFreeRandomPlateHasAnApparentModulus) {
  const GrainSpecimen s = random_plate(0.0);
  const LinearDnsSolution d = solve_linear_dns(s, 1e6);
  EXPECT_LT(d.residual, 1e-10);
  EXPECT_GT(d.apparent_modulus, 0.1 * 4e9);
  EXPECT_LT(d.apparent_modulus, 4e9);
  EXPECT_THROW(make_random_specimen({.radius = 0.032, .half_width = 0.5, .hole_radius = 0.0, .material = {}, .quarter = true},
                                    rve_generator::RandomPackingSettings{}),
               Error);
}

// `fem_driver dns CONFIG` end to end on generator configs written beside it: the windows of
// the config in summary.json, a random packing's config, and the keys' one-line errors.
std::filesystem::path dns_test_directory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("polargrain_dns_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_dns_json(const std::filesystem::path& path, const nlohmann::json& json) { std::ofstream(path) << json.dump(1); }

TEST(Dns, TheConfigsWindowsAndRandomPackingRunEndToEnd) {
  const auto dir = dns_test_directory("config");
  write_dns_json(dir / "lattice.json", {{"packing", {{"type", "square_lattice"}, {"nx", 5}, {"ny", 5}, {"radius", 0.05}}},
                                        {"material", bonded_law(1.05)}});
  const nlohmann::json dns = {{"specimen", {{"rve_generator", "lattice.json"}, {"half_width", 0.5}, {"hole_radius", 0.0}}},
                              {"traction", 1e6},
                              {"windows", {{{"point", {0.25, 0.25}}, {"radius", 0.1}}}},
                              {"output", {{"dir", (dir / "out").string()}}}};
  write_dns_json(dir / "dns.json", dns);
  const DnsRunResult run = run_dns(load_config(dir / "dns.json"));
  const nlohmann::json& window = run.summary.at("windows").at(0);
  EXPECT_EQ(window.at("grains").get<int>(), 5);  // (0.25, 0.25) is a grain: it and its 4 neighbours
  EXPECT_NEAR(window.at("stress").at("xx").get<double>(), 1e6, 1e-3);
  EXPECT_NEAR(window.at("stress").at("yy").get<double>(), 0.0, 1e-3);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "summary.json"));
  nlohmann::json empty_window = dns;
  empty_window["windows"] = {{{"point", {-0.25, 0.25}}, {"radius", 0.01}}};  // off the quarter
  write_dns_json(dir / "empty_window.json", empty_window);
  EXPECT_THROW(run_dns(load_config(dir / "empty_window.json")), Error);

  write_dns_json(dir / "random.json",
                 {{"packing",
                   {{"type", "random"},
                    {"seed", 3},
                    {"n_grains", 100},
                    {"radii", {{"distribution", "lognormal"}, {"median_radius", 0.05}, {"sigma", 0.25}}},
                    {"target", {{"porosity", 0.18}}}}},
                  {"material", {{"law", "cohesive_bond"}, {"interaction_radius_factor", 1.05}, {"kn", 4e9},
                                {"ks", 4e8}, {"kr", 2e5}, {"tensile_strength", 1e9}, {"shear_cohesion", 1e9},
                                {"friction", 0.5}}}});
  nlohmann::json random = dns;
  random["specimen"] = {{"rve_generator", "random.json"}, {"half_width", 0.5}, {"hole_radius", 0.1}};
  random["windows"] = nlohmann::json::array();
  random["section_widths"] = {0.2};
  write_dns_json(dir / "dns_random.json", random);
  const DnsRunResult r = run_dns(load_config(dir / "dns_random.json"));
  EXPECT_EQ(r.summary.at("specimen").at("packing"), "random");
  EXPECT_FALSE(r.summary.at("specimen").at("quarter").get<bool>());
  EXPECT_GT(r.summary.at("grains").get<int>(), 50);
  EXPECT_LT(r.summary.at("residual").get<double>(), 1e-10);
  EXPECT_GT(r.summary.at("apparent_modulus").get<double>(), 0.0);
  random["specimen"]["quarter"] = true;
  write_dns_json(dir / "dns_random_quarter.json", random);
  try {
    run_dns(load_config(dir / "dns_random_quarter.json"));
    ADD_FAILURE() << "a random quarter ran";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("specimen.quarter"), std::string::npos) << e.what();
  }
  std::filesystem::remove_all(dir);
}

TEST(Dns, BadSpecimensAreOneLineErrors) {
  EXPECT_THROW(
      make_lattice_specimen({.radius = 0.03, .half_width = 0.5, .hole_radius = 0.05, .material = bonded_law(1.05)}),
      Error);
  EXPECT_THROW(
      make_lattice_specimen({.radius = 0.01, .half_width = 0.5, .hole_radius = 0.6, .material = bonded_law(1.05)}),
      Error);
  // A law that bonds grains two cells apart: the quarter's one layer of images cannot hold it.
  EXPECT_THROW(
      make_lattice_specimen({.radius = 0.05, .half_width = 0.5, .hole_radius = 0.0, .material = bonded_law(2.1)}),
      Error);
}

}  // namespace
}  // namespace polargrain::fem_driver
