// Perturbation identification (rve_sampler/identification.hpp): D against dem's condensed
// tangent, the hand-derived lattice tangents of docs/dem.md §10 through the whole pipeline
// (perturbation + fit), the paper's 5x5 array, and the RVE-size scaling of the couple
// modulus (docs/identification.md §5).
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "core/config.hpp"
#include "core/error.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "rve_generator/rve_state.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/lattice.hpp"
#include "rve_sampler/identification.hpp"
#include "rve_sampler/strain_response.hpp"

namespace polargrain::rve_sampler {
namespace {

constexpr double R = 0.05;

nlohmann::json nearest_neighbour_law(double kn, double ks, double kr) {
  return {{"law", "cohesive_bond"},   {"interaction_radius_factor", 1.1}, {"kn", kn},       {"ks", ks}, {"kr", kr},
          {"tensile_strength", 1e12}, {"shear_cohesion", 1e12},           {"friction", 0.5}};
}

rve_generator::Rve paper_rve() {
  const auto doc = load_config(std::string(POLARGRAIN_SOURCE_DIR) + "/configs/rve/cubic_5x5.json");
  return rve_generator::generate_rves(doc).rves.at(0);
}

IdentificationOptions with_boundary(RveBoundary b) {
  IdentificationOptions o;
  o.boundary = b;
  return o;
}

/// Tolerance per block: entries of D are in Pa, Pa m and Pa m^2.
double block_scale(int i, int j, double length) { return (i >= 4 ? length : 1.0) * (j >= 4 ? length : 1.0); }

TEST(Identification, PerturbationTangentEqualsCondensedTangentBothBoundaries) {
  const rve_generator::Rve rve = paper_rve();
  for (RveBoundary b : {RveBoundary::relaxed, RveBoundary::affine}) {
    const Identification id = identify(rve, with_boundary(b));
    ASSERT_TRUE(id.converged) << id.reason;
    EXPECT_LT(id.condensed_difference, 1e-8) << to_string(b);
    for (int i = 0; i < 6; ++i)
      for (int j = 0; j < 6; ++j)
        EXPECT_NEAR(id.D(i, j), id.D_condensed(i, j), 1e-8 * 4e9 * block_scale(i, j, R)) << i << "," << j;
    EXPECT_LT(id.asymmetry, 1e-9) << to_string(b);
    // The square array is D4-symmetric: the cubic law represents D to the differencing error.
    EXPECT_LT(id.cubic.residual, 1e-8) << to_string(b);
    EXPECT_GT(id.isotropic.residual, 1e-3) << to_string(b);
    EXPECT_TRUE(id.isotropic.admissibility.empty()) << id.isotropic.admissibility;
  }
}

// docs/dem.md §17: the periodic 5x5 cell of the paper's array is the infinite lattice
// (kn = 4e9, ks = 4e8, diagonals bonded): c1111 = 2 kn + ks/sqrt2, c1122 = kn - ks/sqrt2,
// c1212 = c1221 = kn + ks/2. The second-order cell (§18) gives gamma = D(kappa31) and
// l = sqrt(gamma / 4G); Eringen's kappa is 0 by the cell's kinematics, so N is left unset.
TEST(Identification, PeriodicArrayIsTheInfiniteLatticeWithTheSecondOrderCellsGamma) {
  const double kn = 4e9, ks = 4e8;
  const rve_generator::Rve rve = paper_rve();
  const Identification id = identify(rve, with_boundary(RveBoundary::periodic));
  ASSERT_TRUE(id.converged) << id.reason;
  const double c1111 = 2 * kn + ks / std::sqrt(2.0), c1122 = kn - ks / std::sqrt(2.0), c1212 = kn + ks / 2;
  EXPECT_NEAR(id.D_condensed(0, 0), c1111, 1e-10 * kn);
  EXPECT_NEAR(id.D_condensed(0, 1), c1122, 1e-10 * kn);
  EXPECT_NEAR(id.D_condensed(2, 2), c1212, 1e-10 * kn);
  EXPECT_NEAR(id.D_condensed(2, 3), c1212, 1e-10 * kn);
  EXPECT_NEAR(id.cubic.c1111, c1111, 1e-8 * kn);
  EXPECT_NEAR(id.cubic.c1122, c1122, 1e-8 * kn);
  EXPECT_NEAR(id.cubic.c1212, c1212, 1e-8 * kn);
  EXPECT_NEAR(id.cubic.c1221, c1212, 1e-8 * kn);
  EXPECT_LT(id.condensed_difference, 1e-8);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(id.D(i, j), id.D_condensed(i, j), 1e-8 * kn * block_scale(i, j, R)) << i << "," << j;
  // The two curvature entries differ only through the diagonal bonds at the cell's corners,
  // which no placement keeps symmetric (docs/dem.md §18.3): a few % at n = 5.
  EXPECT_GT(id.D_condensed(4, 4), 0.0);
  EXPECT_NEAR(id.D_condensed(5, 5), id.D_condensed(4, 4), 0.05 * id.D_condensed(4, 4));
  // The isotropic projection of that cubic D (docs/identification.md §3): kappa = 0.
  const double delta = (c1111 - c1122) - 2 * c1212;
  const double lambda = c1122 + delta / 4, mu = c1212 + delta / 4;
  EXPECT_NEAR(id.isotropic.eringen.lambda, lambda, 1e-8 * kn);
  EXPECT_NEAR(id.isotropic.eringen.mu, mu, 1e-8 * kn);
  EXPECT_NEAR(id.isotropic.eringen.kappa, 0.0, 1e-8 * kn);
  EXPECT_NEAR(id.isotropic.G, mu, 1e-8 * kn);
  EXPECT_NEAR(id.isotropic.engineering.nu, lambda / (2 * lambda + 2 * mu), 1e-8);
  EXPECT_NEAR(id.isotropic.engineering.E, 2 * mu * (1 + lambda / (2 * lambda + 2 * mu)), 1e-8 * kn);
  // Cubic and isotropic: gamma is the mean of the two curvature entries.
  const double gamma = 0.5 * (id.D_condensed(4, 4) + id.D_condensed(5, 5));
  EXPECT_NEAR(id.cubic.gamma, gamma, 1e-7 * gamma);
  EXPECT_NEAR(id.isotropic.eringen.gamma, gamma, 1e-7 * gamma);
  EXPECT_NEAR(id.isotropic.engineering.l, std::sqrt(gamma / (4 * mu)), 1e-6 * std::sqrt(gamma / (4 * mu)));
  EXPECT_TRUE(std::isnan(id.isotropic.engineering.N));
  EXPECT_NE(id.isotropic.admissibility.find("N not identified"), std::string::npos) << id.isotropic.admissibility;
  const nlohmann::json j = id.to_json();
  EXPECT_EQ(j["boundary"], "periodic");
  EXPECT_NEAR(j["isotropic"]["gamma"].get<double>(), gamma, 1e-7 * gamma);
  EXPECT_TRUE(j["isotropic"]["N"].is_null());
  // The cut-out RVE lacks the bonds across its boundary: softer than the periodic cell.
  const Identification relaxed = identify(rve, with_boundary(RveBoundary::relaxed));
  EXPECT_LT(relaxed.cubic.c1111, 0.75 * id.cubic.c1111);
  // The rotation-only curvature map has no periodic form: refused in one line.
  IdentificationOptions rotation_only = with_boundary(RveBoundary::periodic);
  rotation_only.curvature_map = CurvatureMap::rotation_only;
  try {
    identify(rve, rotation_only);
    FAIL() << "rotation_only accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "periodic boundary: the rotation_only curvature map is not available (second_order only)");
  }
}

// strain_response takes curvature on the periodic cell (docs/dem.md §18): in the linear
// range its stress is the cell's condensed tangent (from the reference state) times E, and
// the tangent it reports is that D.
TEST(StrainResponse, PeriodicCurvatureIsTheCondensedPeriodicTangentTimesTheStrain) {
  const rve_generator::Rve rve = paper_rve();
  const auto law = rve_generator::make_rve_contact_law(rve);
  const dem::Matrix6 D =
      dem::condensed_tangent(rve_generator::make_rve_state(rve, RveBoundary::periodic, *law), *law);
  const std::array<double, 6> strain = {2e-7, -1e-7, 3e-7, 1e-7, 1e-5, -2e-5};
  const StrainResponse r = strain_response(rve, RveBoundary::periodic, strain, {}, 2);
  dem::Vector6 E, S;
  for (int i = 0; i < 6; ++i) {
    E[i] = strain[static_cast<std::size_t>(i)];
    S[i] = r.stress.values[dem::in_plane_components[i]];
  }
  const dem::Vector6 scale = D.cwiseAbs() * E.cwiseAbs();
  const dem::Vector6 expected = D * E;
  for (int i = 0; i < 6; ++i) EXPECT_NEAR(S[i], expected[i], 1e-8 * scale[i]) << i;
  EXPECT_GT(std::abs(S[4]), 0.1 * D(4, 4) * 1e-5);  // the curvature was applied
  EXPECT_LT((r.tangent - D).cwiseAbs().maxCoeff(), 1e-9 * D.cwiseAbs().maxCoeff());
}

TEST(Identification, AffineIsStifferThanRelaxed) {
  // Relaxation of the interior can only lower the energy of every mode: D_aff - D_rel >= 0.
  const rve_generator::Rve rve = paper_rve();
  const Identification relaxed = identify(rve, with_boundary(RveBoundary::relaxed));
  const Identification affine = identify(rve, with_boundary(RveBoundary::affine));
  const dem::Matrix6 gap = affine.D - relaxed.D;
  Eigen::SelfAdjointEigenSolver<dem::Matrix6> eig(0.5 * (gap + gap.transpose()));
  EXPECT_GT(eig.eigenvalues().minCoeff(), -1e-9 * affine.D.norm());
  EXPECT_GT(affine.isotropic.eringen.gamma, relaxed.isotropic.eringen.gamma);
}

// docs/dem.md §10: the relaxed 3x3 nearest-neighbour lattice, every entry by hand; its
// cubic constants are those entries and the isotropic fit follows from the cubic closed form.
TEST(Identification, RelaxedThreeByThreeLatticeMatchesHandDerivation) {
  const double kn = 1e10, ks = 2e9, kr = 0.3 * ks * R * R;
  const rve_generator::Rve rve = rve_generator::assemble_rve(rve_generator::square_lattice(R, 3, 3),
                                                             nearest_neighbour_law(kn, ks, kr), {});
  const Identification id = identify(rve, with_boundary(RveBoundary::relaxed));
  ASSERT_TRUE(id.converged) << id.reason;
  const double rho = R * R * ks * ks / (9.0 * (ks * R * R + kr));
  EXPECT_NEAR(id.cubic.c1111, 2 * kn / 3, 1e-9 * kn);
  EXPECT_NEAR(id.cubic.c1122, 0.0, 1e-9 * kn);
  EXPECT_NEAR(id.cubic.c1212, 2 * ks / 3 - rho, 1e-9 * kn);
  EXPECT_NEAR(id.cubic.c1221, rho, 1e-9 * kn);
  const double gamma = 4 * (kn + ks) * R * R / 9 + 2 * kr / 3;
  EXPECT_NEAR(id.cubic.gamma, gamma, 1e-9 * gamma);
  const double delta = 2 * kn / 3 - 2 * ks / 3;  // (c1111 - c1122) - (c1212 + c1221)
  EXPECT_NEAR(id.isotropic.eringen.lambda, delta / 4, 1e-9 * kn);
  EXPECT_NEAR(id.isotropic.eringen.mu, rho + delta / 4, 1e-9 * kn);
  EXPECT_NEAR(id.isotropic.eringen.kappa, 2 * ks / 3 - 2 * rho, 1e-9 * kn);
}

/// docs/dem.md §10, affine n x n nearest-neighbour lattice: the couple modulus in closed form.
double affine_gamma(int n, double kn, double ks, double kr) {
  const double a = 2 * R, v = std::pow(n * a, 2), s2 = a * a * n * (n * n - 1.0) / 12.0;
  return (0.25 * kn * a * a * (n - 1) * s2 + ks * R * R * (n - 1) * s2 + kr * a * a * n * (n - 1.0)) / v;
}

TEST(Identification, AffineLatticeCoupleModulusGrowsWithTheSquareOfTheWidth) {
  const double kn = 1e10, ks = 2e9, kr = 0.2 * ks * R * R;
  double gamma[2];
  const int sizes[2] = {5, 9};
  for (int k = 0; k < 2; ++k) {
    const int n = sizes[k];
    const rve_generator::Rve rve = rve_generator::assemble_rve(rve_generator::square_lattice(R, n, n),
                                                               nearest_neighbour_law(kn, ks, kr), {});
    const Identification id = identify(rve, with_boundary(RveBoundary::affine));
    ASSERT_TRUE(id.converged) << id.reason;
    gamma[k] = id.isotropic.eringen.gamma;
    EXPECT_NEAR(gamma[k], affine_gamma(n, kn, ks, kr), 1e-9 * gamma[k]) << n;
    EXPECT_NEAR(id.cubic.c1221, 0.0, 1e-9 * kn);  // no gamma12-gamma21 coupling when affine
  }
  // Without kr the closed form is proportional to (n-1)^2 (n+1)/n: 3.70 from 5 to 9 (the
  // bare width^2 ratio is 3.24); the kr term, independent of n, lowers it slightly.
  EXPECT_NEAR(gamma[1] / gamma[0], affine_gamma(9, kn, ks, kr) / affine_gamma(5, kn, ks, kr), 1e-9);
  EXPECT_NEAR(gamma[1] / gamma[0], (64.0 * 10 / 9) / (16.0 * 6 / 5), 0.02 * 3.7);
}

// docs/identification.md §5: under the second-order map the couple modulus of the cohesive
// square array grows as (W - w0)^2 with the RVE width W, relaxed and affine: sqrt(gamma) is
// linear in n, so gamma(9) follows from gamma(5) and gamma(7). The relaxed Eringen kappa
// (the antisymmetric shear) falls as 1/n, the affine one does not.
TEST(Identification, CoupleModulusFollowsTheRveWidth) {
  const nlohmann::json material = paper_rve().material;
  for (RveBoundary b : {RveBoundary::relaxed, RveBoundary::affine}) {
    double gamma[3], kappa[3];
    const int sizes[3] = {5, 7, 9};
    for (int k = 0; k < 3; ++k) {
      const rve_generator::Rve rve = rve_generator::assemble_rve(rve_generator::square_lattice(R, sizes[k], sizes[k]),
                                                                 material, {});
      const Identification id = identify(rve, with_boundary(b));
      ASSERT_TRUE(id.converged) << id.reason;
      gamma[k] = id.cubic.gamma;
      kappa[k] = id.isotropic.eringen.kappa;
    }
    const double predicted = std::pow(2 * std::sqrt(gamma[1]) - std::sqrt(gamma[0]), 2);
    EXPECT_NEAR(gamma[2] / predicted, 1.0, 0.01) << to_string(b);
    // Much faster than the width^2 ratio alone (w0 > 0): gamma(9)/gamma(5) = 4.4, 81/25 = 3.24.
    EXPECT_GT(gamma[2] / gamma[0], 4.0) << to_string(b);
    if (b == RveBoundary::relaxed) {
      EXPECT_NEAR(kappa[2] * 9 / (kappa[0] * 5), 1.0, 0.15);
    } else {
      EXPECT_NEAR(kappa[2] / kappa[0], 1.0, 0.2);
      EXPECT_GT(kappa[2], kappa[0]);
    }
  }
}

TEST(Identification, PaperEquation9ChangesOnlyTheCoupleStressRows) {
  const rve_generator::Rve rve = paper_rve();
  IdentificationOptions o = with_boundary(RveBoundary::relaxed);
  const Identification consistent = identify(rve, o);
  o.couple_stress_form = dem::CoupleStressForm::paper_eq9;
  const Identification eq9 = identify(rve, o);
  ASSERT_TRUE(eq9.converged) << eq9.reason;
  // sigma by eq 8 equals the boundary sigma at equilibrium: the first four rows agree.
  EXPECT_LT((eq9.D.topRows<4>() - consistent.D.topRows<4>()).norm(), 1e-8 * consistent.D.topRows<4>().norm());
  // eq 9 lacks the 1/2 X x f part of the couple stress: a smaller couple modulus.
  EXPECT_LT(eq9.cubic.gamma, 0.5 * consistent.cubic.gamma);
  EXPECT_GT(eq9.cubic.gamma, 0.0);
}

// Rotation-only curvature map on the affine nearest-neighbour lattice: with u = 0 and
// theta = kappa1 X every bond shears by u_s = -R (theta_a + theta_b) = -2 R kappa1 X_m
// (X_m its midpoint abscissa) and horizontal bonds turn by kappa1 a, so
// gamma = [4 R^2 ks (sum_h X_m^2 + sum_v X_m^2) + kr a^2 n(n-1)] / V with
// sum_h = n a^2 (n-1) n (n-2) / 12 (midpoints between columns), sum_v = (n-1) a^2 n (n^2-1) / 12.
TEST(Identification, RotationOnlyMapMatchesTheBondSumOnTheAffineLattice) {
  const double kn = 1e10, ks = 2e9, kr = 0.2 * ks * R * R;
  const int n = 5;
  const rve_generator::Rve rve = rve_generator::assemble_rve(rve_generator::square_lattice(R, n, n),
                                                             nearest_neighbour_law(kn, ks, kr), {});
  IdentificationOptions o = with_boundary(RveBoundary::affine);
  o.curvature_map = CurvatureMap::rotation_only;
  const Identification id = identify(rve, o);
  ASSERT_TRUE(id.converged) << id.reason;
  const double a = 2 * R, v = std::pow(n * a, 2);
  const double sum_h = n * a * a * (n - 1) * n * (n - 2) / 12.0, sum_v = (n - 1) * a * a * n * (n * n - 1.0) / 12.0;
  const double gamma = (4 * R * R * ks * (sum_h + sum_v) + kr * a * a * n * (n - 1.0)) / v;
  EXPECT_NEAR(id.D(4, 4), gamma, 1e-9 * gamma);
  EXPECT_NEAR(id.D(5, 5), gamma, 1e-9 * gamma);
  // The first-order block does not see the curvature map.
  const Identification second_order = identify(rve, with_boundary(RveBoundary::affine));
  EXPECT_LT((id.D.topLeftCorner<4, 4>() - second_order.D.topLeftCorner<4, 4>()).norm(), 1e-10 * kn);
  EXPECT_LT(id.asymmetry, 1e-9);
  EXPECT_THROW(parse_curvature_map("cubic", "x"), Error);
}

TEST(Identification, PrestrainedElasticStateHasTheSameTangent) {
  // The bonds are linear below their strength: D about a prestrain equals D at rest.
  const rve_generator::Rve rve = paper_rve();
  const Identification at_rest = identify(rve, with_boundary(RveBoundary::relaxed));
  IdentificationOptions o = with_boundary(RveBoundary::relaxed);
  o.prestrain.gamma11() = 2e-5;
  o.prestrain.gamma21() = -1e-5;
  o.prestrain.kappa32() = 1e-4;
  const Identification pre = identify(rve, o);
  ASSERT_TRUE(pre.converged) << pre.reason;
  EXPECT_GT(pre.solver_iterations, at_rest.solver_iterations);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      EXPECT_NEAR(pre.D(i, j), at_rest.D(i, j), 1e-7 * 4e9 * block_scale(i, j, R)) << i << "," << j;
}

TEST(Identification, NonConvergenceIsReportedWithoutModuli) {
  IdentificationOptions o = with_boundary(RveBoundary::relaxed);
  o.solver.tolerance = 1e-300;  // unreachable: round-off stays above it
  o.solver.max_iterations = 2;
  o.solver.max_line_search = 0;
  const Identification id = identify(paper_rve(), o);
  EXPECT_FALSE(id.converged);
  EXPECT_NE(id.reason.find("did not converge"), std::string::npos) << id.reason;
  const nlohmann::json j = id.to_json();
  EXPECT_FALSE(j.contains("D"));
  EXPECT_FALSE(j.contains("isotropic"));
}

TEST(Identification, JsonHoldsTheMatrixAndTheFits) {
  const Identification id = identify(paper_rve(), with_boundary(RveBoundary::affine));
  const nlohmann::json j = id.to_json();
  EXPECT_EQ(j.at("boundary"), "affine");
  EXPECT_DOUBLE_EQ(j.at("D").at(4).at(4).get<double>(), id.D(4, 4));
  EXPECT_DOUBLE_EQ(j.at("isotropic").at("N").get<double>(), id.isotropic.engineering.N);
  EXPECT_DOUBLE_EQ(j.at("cubic").at("c1111").get<double>(), id.cubic.c1111);
}

TEST(Identification, BadOptionsAreRefused) {
  EXPECT_THROW(parse_rve_boundary("mixed", "job 3"), Error);
  EXPECT_EQ(parse_rve_boundary("periodic", "x"), RveBoundary::periodic);
  EXPECT_EQ(parse_rve_boundary("affine", "x"), RveBoundary::affine);
  IdentificationOptions o;
  o.delta = 0.0;
  EXPECT_THROW(identify(paper_rve(), o), Error);
}

// The variants of the Table 1 readings and the size study: every map x form x boundary in
// that nesting, the form only once under rotation_only (2 x 2 x 2 - 2 = 6), the rest of the
// options kept.
TEST(Identification, VariantsTakeTheFormOnceUnderRotationOnly) {
  IdentificationOptions base;
  base.delta = 3e-7;
  const std::vector<CurvatureMap> maps = {CurvatureMap::second_order, CurvatureMap::rotation_only};
  const std::vector<dem::CoupleStressForm> forms = {dem::CoupleStressForm::consistent,
                                                    dem::CoupleStressForm::paper_eq9};
  const std::vector<RveBoundary> boundaries = {RveBoundary::relaxed, RveBoundary::affine};
  const std::vector<IdentificationOptions> v = identification_variants(base, maps, forms, boundaries);
  ASSERT_EQ(v.size(), 6u);
  const auto is = [](const IdentificationOptions& o, CurvatureMap m, dem::CoupleStressForm f, RveBoundary b) {
    return o.curvature_map == m && o.couple_stress_form == f && o.boundary == b;
  };
  using F = dem::CoupleStressForm;
  EXPECT_TRUE(is(v[0], CurvatureMap::second_order, F::consistent, RveBoundary::relaxed));
  EXPECT_TRUE(is(v[1], CurvatureMap::second_order, F::consistent, RveBoundary::affine));
  EXPECT_TRUE(is(v[2], CurvatureMap::second_order, F::paper_eq9, RveBoundary::relaxed));
  EXPECT_TRUE(is(v[3], CurvatureMap::second_order, F::paper_eq9, RveBoundary::affine));
  EXPECT_TRUE(is(v[4], CurvatureMap::rotation_only, F::consistent, RveBoundary::relaxed));
  EXPECT_TRUE(is(v[5], CurvatureMap::rotation_only, F::consistent, RveBoundary::affine));
  for (const IdentificationOptions& o : v) EXPECT_EQ(o.delta, 3e-7);
}

}  // namespace
}  // namespace polargrain::rve_sampler
