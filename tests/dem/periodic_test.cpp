// Periodic RVEs (docs/dem.md §17): the n x n periodic square array against the bond sums of
// the infinite lattice (independent of n), the particle rotations of a uniform strain, the
// Hill-Mandel condition on a disordered cell, the condensed tangent against the solver, and
// the refusals (the shared definition, a cell smaller than the pair reach). The second-order
// cell (curvature) is periodic_second_order_test.cpp.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/error.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/rve/rve_definition.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/solvers/explicit_solver.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "lattice.hpp"

namespace polargrain::dem {
namespace periodic_test {

using testing::cohesive_spec;
using testing::square_lattice;

constexpr double radius = 0.05;

RveState periodic_lattice(int n, const ContactLaw& law) {
  const double cell = 2.0 * radius * n;
  return make_periodic_rve_state(square_lattice(n, radius), cell, cell, law);
}

// The infinite square array with spacing a = 2R: per cell one bond in each of e1, e2 (kn, ks)
// and, when the reach takes them, one in each diagonal (kn, ks a/L = ks/sqrt 2). Under a
// uniform strain every disc rotates with the continuum (docs/dem.md §17), so the bonds see
// the symmetric strain only: c1111 = 2 kn + ks/sqrt2, c1122 = kn - ks/sqrt2,
// c1212 = c1221 = kn + ks/2 (nearest neighbours only: kn, 0, ks/2, ks/2).
Matrix6 infinite_lattice_tangent(double kn, double ks, bool diagonals) {
  const double c1111 = diagonals ? 2.0 * kn + ks / std::sqrt(2.0) : kn;
  const double c1122 = diagonals ? kn - ks / std::sqrt(2.0) : 0.0;
  const double c1212 = diagonals ? kn + 0.5 * ks : 0.5 * ks;
  Matrix6 d = Matrix6::Zero();
  d(0, 0) = d(1, 1) = c1111;
  d(0, 1) = d(1, 0) = c1122;
  d(2, 2) = d(3, 3) = d(2, 3) = d(3, 2) = c1212;
  return d;
}

GeneralizedStrain first_order_strain(std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GeneralizedStrain e;
  for (int i = 0; i < 4; ++i) e.values[in_plane_components[i]] = amplitude * u(rng);
  return e;
}

Vector6 in_plane(const GeneralizedStress& s) {
  Vector6 v;
  for (int i = 0; i < 6; ++i) v[i] = s.values[in_plane_components[i]];
  return v;
}

Vector6 in_plane(const GeneralizedStrain& s) {
  Vector6 v;
  for (int i = 0; i < 6; ++i) v[i] = s.values[in_plane_components[i]];
  return v;
}

// sum over active pairs of Q . q, q = (u_n, u_s, theta_r) from the displacements (images
// included) by the kinematics of docs/dem.md §2: twice the stored energy of a linear step.
double contact_work(const RveState& rve, const ContactLaw& law) {
  RveEvaluation e;
  evaluate_rve(law, rve, rve.displacement_x, rve.displacement_y, rve.particles.rotation, e);
  double work = 0.0;
  for (std::size_t c = 0; c < rve.contacts.size(); ++c) {
    if (!e.trial[c].active) continue;
    const auto a = rve.contacts.first[c], b = rve.contacts.second[c];
    const double dx = rve.reference_x[b] - rve.reference_x[a], dy = rve.reference_y[b] - rve.reference_y[a];
    const double d = std::hypot(dx, dy), nx = dx / d, ny = dy / d, tx = -ny, ty = nx;
    const double ra = rve.particles.radius[a], rb = rve.particles.radius[b];
    const double arm_a = d * ra / (ra + rb), arm_b = d - arm_a;
    const double ux = rve.displacement_x[b] - rve.displacement_x[a];
    const double uy = rve.displacement_y[b] - rve.displacement_y[a];
    const double un = nx * ux + ny * uy;
    const double us = tx * ux + ty * uy - arm_a * rve.particles.rotation[a] - arm_b * rve.particles.rotation[b];
    const double tr = rve.particles.rotation[b] - rve.particles.rotation[a];
    const ContactOutput& q = e.pairs[c].q;
    work += q.normal_force * un + q.shear_force * us + q.rolling_moment * tr;
  }
  return work;
}

TEST(Periodic, SquareArrayEqualsTheInfiniteLatticeBondSumsForEveryCellSize) {
  const double kn = 1e10, ks = 2e9;
  for (const double factor : {1.5, 1.1}) {
    // Nearest neighbours only, kr = 0 and n even: alternating disc rotations (a checkerboard,
    // theta_a + theta_b = 0 on every bond) are a zero-energy mode. A rolling spring removes
    // it and leaves D alone: under a uniform strain every disc has the same rotation.
    nlohmann::json spec = cohesive_spec(factor);
    if (factor < std::sqrt(2.0)) spec["kr"] = 0.3 * ks * radius * radius;
    auto law = make_contact_law(spec, "test");
    const Matrix6 expected = infinite_lattice_tangent(kn, ks, factor > std::sqrt(2.0));
    for (const int n : {2, 3, 5, 9}) {
      SCOPED_TRACE(::testing::Message() << "n = " << n << ", reach factor " << factor);
      RveState rve = periodic_lattice(n, *law);
      // Every disc has 2 (nearest) + 2 (diagonal) bonds of its own: n^2 of each direction.
      EXPECT_EQ(rve.contacts.size(), static_cast<std::size_t>((factor > std::sqrt(2.0) ? 4 : 2) * n * n));
      EXPECT_EQ(rve.real_count(), static_cast<std::size_t>(n * n));
      EXPECT_DOUBLE_EQ(rve.volume, std::pow(2.0 * radius * n, 2));
      // The first-order block (the curvature block is periodic_second_order_test.cpp's).
      const Matrix6 d = condensed_tangent(rve, *law);
      const Matrix6 gap = d - expected;
      EXPECT_LE(gap.topLeftCorner(4, 4).cwiseAbs().maxCoeff(), 1e-10 * kn) << d;
      // The quasi-static solver on a random first-order strain: S = D E with the closed form.
      std::mt19937 rng(static_cast<unsigned>(n));
      const GeneralizedStrain e = first_order_strain(rng, 1e-5);
      QuasiStaticSolver solver(*law);
      const QuasiStaticReport report = solver.apply(rve, e);
      ASSERT_TRUE(report.converged);
      const Vector6 s = in_plane(homogenize(rve, *law).boundary_stress);
      const Vector6 s_expected = expected * in_plane(e);
      EXPECT_LE((s - s_expected).head<4>().cwiseAbs().maxCoeff(), 1e-10 * s_expected.cwiseAbs().maxCoeff());
    }
  }
}

// By translation symmetry the fluctuation of a one-disc-per-cell lattice is uniform (0 with
// disc 0 pinned); by moment balance each disc rotates with the continuum, (gamma21 - gamma12)/2.
TEST(Periodic, UniformStrainMovesTheArrayAffinelyWithTheContinuumRotation) {
  auto law = make_contact_law(cohesive_spec(1.5), "test");
  RveState rve = periodic_lattice(5, *law);
  GeneralizedStrain e;
  e.gamma11() = 2e-5;
  e.gamma22() = -1e-5;
  e.gamma12() = 3e-5;
  e.gamma21() = -4e-5;
  QuasiStaticSolver solver(*law);
  ASSERT_TRUE(solver.apply(rve, e).converged);
  const double omega = 0.5 * (e.gamma21() - e.gamma12());
  for (std::size_t p = 0; p < rve.size(); ++p) {  // images included
    const double X = rve.reference_x[p], Y = rve.reference_y[p];
    EXPECT_NEAR(rve.displacement_x[p], e.gamma11() * X + e.gamma12() * Y, 1e-14) << p;
    EXPECT_NEAR(rve.displacement_y[p], e.gamma21() * X + e.gamma22() * Y, 1e-14) << p;
    EXPECT_NEAR(rve.particles.rotation[p], omega, 1e-10 * std::abs(omega)) << p;
  }
}

// A disordered cell (discs moved off the lattice sites): a real fluctuation, and still
// E.S A = sum Q.q (Hill-Mandel), S = D E with the condensed D, D symmetric, the
// antisymmetric shear a zero mode (a rigid rotation of the cell with its discs).
TEST(Periodic, HillMandelAndCondensedTangentOnADisorderedCell) {
  auto law = make_contact_law(cohesive_spec(1.5), "test");
  const int n = 5;
  Particles p = square_lattice(n, radius);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> jitter(-0.03 * radius, 0.03 * radius);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += jitter(rng);
    p.y[i] += jitter(rng);
  }
  const double cell = 2.0 * radius * n;
  RveState rve = make_periodic_rve_state(p, cell, cell, *law);
  const Matrix6 d = condensed_tangent(rve, *law);
  const GeneralizedStrain e = first_order_strain(rng, 1e-5);
  QuasiStaticSolver solver(*law);
  ASSERT_TRUE(solver.apply(rve, e).converged);
  const Vector6 s = in_plane(homogenize(rve, *law).boundary_stress);
  const double work = contact_work(rve, *law);
  EXPECT_NEAR(s.dot(in_plane(e)) * rve.volume, work, 1e-10 * std::abs(work));
  EXPECT_LE((s - d * in_plane(e)).cwiseAbs().maxCoeff(), 1e-9 * s.cwiseAbs().maxCoeff());
  // The fluctuation is not zero here (the affine field is not in equilibrium).
  double fluctuation = 0.0;
  for (std::size_t i = 0; i < rve.real_count(); ++i)
    fluctuation = std::max(fluctuation, std::abs(rve.displacement_x[i] - (e.gamma11() * rve.reference_x[i] +
                                                                          e.gamma12() * rve.reference_y[i])));
  EXPECT_GT(fluctuation, 1e-4 * 1e-5 * radius);
  EXPECT_LE((d - d.transpose()).cwiseAbs().maxCoeff(), 1e-10 * d.cwiseAbs().maxCoeff());
  Vector6 rotation = Vector6::Zero();
  rotation[2] = -1.0;
  rotation[3] = 1.0;
  EXPECT_LE((d * rotation).cwiseAbs().maxCoeff(), 1e-10 * d.cwiseAbs().maxCoeff());
  // The perturbation tangent through the solver agrees on the first-order block.
  RveState reference = make_periodic_rve_state(p, cell, cell, *law);
  const Matrix6 perturbed = perturbation_tangent(reference, *law, 1e-6);
  const Matrix6 gap = perturbed - d;
  EXPECT_LE(gap.topLeftCorner(4, 4).cwiseAbs().maxCoeff(), 1e-7 * d.cwiseAbs().maxCoeff());
}

// Dynamic relaxation on the periodic cell (ExplicitSolver::relax: image loads folded onto
// their masters, the pinned translations held, images moved with their masters) reaches the
// quasi-static solver's equilibrium on the disordered cell: same stress to the relaxation
// tolerance, same fluctuation.
TEST(Periodic, DynamicRelaxationReachesTheQuasiStaticEquilibriumOfTheCell) {
  auto law = make_contact_law(cohesive_spec(1.5), "test");
  const int n = 5;
  Particles p = square_lattice(n, radius);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> jitter(-0.03 * radius, 0.03 * radius);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += jitter(rng);
    p.y[i] += jitter(rng);
  }
  const double cell = 2.0 * radius * n;
  RveState implicit_rve = make_periodic_rve_state(p, cell, cell, *law), explicit_rve = implicit_rve;
  const GeneralizedStrain e = first_order_strain(rng, 1e-5);
  QuasiStaticSolver solver(*law);
  ASSERT_TRUE(solver.apply(implicit_rve, e).converged);
  ExplicitSolver relaxation(
      *law, {.local_damping = 0.7, .density_scaling = true, .unbalanced_tolerance = 1e-11, .max_steps = 400000});
  apply_boundary(explicit_rve, e);
  const ExplicitReport report = relaxation.relax(explicit_rve);
  ASSERT_TRUE(report.converged) << report.unbalanced_ratio;
  const Vector6 a = in_plane(homogenize(implicit_rve, *law).stress), b = in_plane(homogenize(explicit_rve, *law).stress);
  EXPECT_LE((a - b).cwiseAbs().maxCoeff(), 1e-6 * a.cwiseAbs().maxCoeff());
  double gap = 0.0, fluctuation = 0.0;
  for (std::size_t i = 0; i < implicit_rve.real_count(); ++i) {
    gap = std::max(gap, std::abs(implicit_rve.displacement_x[i] - explicit_rve.displacement_x[i]));
    fluctuation = std::max(fluctuation, std::abs(implicit_rve.displacement_x[i] -
                                                 (e.gamma11() * implicit_rve.reference_x[i] +
                                                  e.gamma12() * implicit_rve.reference_y[i])));
  }
  EXPECT_LE(gap, 1e-4 * fluctuation);
  // Particle 0's translation is pinned at the macro field (no fluctuation) in both.
  EXPECT_EQ(explicit_rve.displacement_x[0], implicit_rve.displacement_x[0]);
  EXPECT_EQ(explicit_rve.displacement_y[0], implicit_rve.displacement_y[0]);
  RecordProperty("explicit_steps", static_cast<int>(report.steps));
}

TEST(Periodic, RefusesTooSmallACell) {
  auto law = make_contact_law(cohesive_spec(1.5), "test");
  // One disc of 2R: the reach 1.5 x 2R (+ skin) exceeds the cell.
  EXPECT_THROW(periodic_lattice(1, *law), Error);
}

}  // namespace periodic_test
}  // namespace polargrain::dem
