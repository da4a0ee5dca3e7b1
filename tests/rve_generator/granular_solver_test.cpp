// The adaptive quasi-static solver on the consolidated granular_400 cell (docs/dem.md §20):
// it matches explicit dynamic relaxation on the same increments, cuts an increment Newton
// cannot take and falls back to dynamic relaxation, with the counts reported.
#include <gtest/gtest.h>

#include <iostream>
#include <string>

#include "core/config.hpp"
#include "core/rve_boundary.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "dem/solvers/explicit_solver.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::rve_generator {
namespace {

const Rve& granular_cell() {
  static const Rve rve = [] {
    const ConfigDocument doc = load_config(std::string(POLARGRAIN_SOURCE_DIR) + "/configs/rve/granular_400.json");
    return generate_rves(doc).rves.front();
  }();
  return rve;
}

GeneralizedStrain axial_strain(double strain) {
  GeneralizedStrain e;
  e.gamma22() = strain;
  return e;
}

constexpr double p0 = 1e5;
/// Dynamic relaxation's unbalanced-force criterion in these tests.
constexpr double relaxation_tolerance = 1e-7;

TEST(GranularSolver, QuasiStaticEqualsDynamicRelaxationOnTenAxialIncrements) {
  const Rve& rve = granular_cell();
  const auto law = make_rve_contact_law(rve);
  dem::RveState implicit_state = make_rve_state(rve, RveBoundary::periodic, *law);
  dem::RveState explicit_state = implicit_state;
  dem::AdaptiveQuasiStaticSolver newton(*law);
  dem::ExplicitSolver relaxation(*law, {.local_damping = 0.7,
                                        .density_scaling = true,
                                        .unbalanced_tolerance = relaxation_tolerance,
                                        .max_steps = 2000000});
  double worst = 0.0;
  for (int k = 1; k <= 10; ++k) {
    const GeneralizedStrain e = axial_strain(-1e-4 * k);
    const dem::QuasiStaticReport q = newton.apply(implicit_state, e);
    ASSERT_TRUE(q.converged) << "increment " << k;
    dem::apply_boundary(explicit_state, e);
    const dem::ExplicitReport x = relaxation.relax(explicit_state);
    ASSERT_TRUE(x.converged) << "increment " << k << " ratio " << x.unbalanced_ratio;
    const GeneralizedStress s_q = dem::homogenize(implicit_state, *law).stress;
    const GeneralizedStress s_x = dem::homogenize(explicit_state, *law).stress;
    const double difference = (s_q.values - s_x.values).cwiseAbs().maxCoeff();
    worst = std::max(worst, difference);
    std::cout << "increment " << k << ": sigma22 " << s_q.sigma22() << " (explicit " << s_x.sigma22() << "), sigma11 "
              << s_q.sigma11() << ", |diff| " << difference << " Pa, newton " << q.iterations << " iterations, "
              << q.substeps << " substeps, " << q.fallbacks << " fallbacks; explicit " << x.steps << " steps\n";
  }
  EXPECT_LT(worst, 2e-4 * p0);  // measured 9.1 Pa at increment 10 (a dynamic path, friction)
}

/// Stress after `n` adaptive increments of strain / n (a finer path to the same strain).
GeneralizedStress finer_path(const Rve& rve, const dem::ContactLaw& law, double strain, int n) {
  dem::RveState state = make_rve_state(rve, RveBoundary::periodic, law);
  dem::AdaptiveQuasiStaticSolver solver(law);
  for (int k = 1; k <= n; ++k) EXPECT_TRUE(solver.apply(state, axial_strain(strain * k / n)).converged);
  return dem::homogenize(state, law).stress;
}

TEST(GranularSolver, StalledIncrementIsCutAndEndsOnTheFinerPath) {
  const Rve& rve = granular_cell();
  const auto law = make_rve_contact_law(rve);
  dem::RveState state = make_rve_state(rve, RveBoundary::periodic, *law);
  // Plain Newton cannot take the first -1e-4 from the consolidated state (contacts switch
  // between sticking and sliding from one iterate to the next: 40 iterations, residual 2e-4)...
  dem::RveState plain_state = state;
  dem::QuasiStaticSolver plain(*law);
  EXPECT_FALSE(plain.apply(plain_state, axial_strain(-1e-4)).converged);
  // ...the adaptive solver cuts it, and ends where ten increments of -1e-5 end.
  dem::AdaptiveQuasiStaticSolver solver(*law);
  const dem::QuasiStaticReport r = solver.apply(state, axial_strain(-1e-4));
  ASSERT_TRUE(r.converged);
  EXPECT_GT(r.substeps, 0);
  EXPECT_EQ(r.fallbacks, 0);
  const GeneralizedStress s = dem::homogenize(state, *law).stress, reference = finer_path(rve, *law, -1e-4, 10);
  const double difference = (s.values - reference.values).cwiseAbs().maxCoeff();
  std::cout << "first -1e-4: " << r.substeps << " substeps, " << r.fallbacks << " fallbacks, " << r.iterations
            << " Newton iterations; sigma22 " << s.sigma22() << " against " << reference.sigma22() << ", |diff| "
            << difference << " Pa\n";
  EXPECT_LT(difference, 1e-4 * p0);
}

TEST(GranularSolver, StalledNewtonFallsBackToDynamicRelaxation) {
  const Rve& rve = granular_cell();
  const auto law = make_rve_contact_law(rve);
  dem::RveState state = make_rve_state(rve, RveBoundary::periodic, *law);
  dem::RveState reference = state;
  // Newton with two iterations and at most one halving: the first increment from the
  // consolidated state (6 halvings with the default options) must go to the fallback.
  dem::AdaptiveOptions adaptive;
  adaptive.min_fraction = 0.5;
  adaptive.polish = false;
  dem::AdaptiveQuasiStaticSolver solver(*law, {.max_iterations = 2}, adaptive);
  const dem::QuasiStaticReport r = solver.apply(state, axial_strain(-1e-4));
  ASSERT_TRUE(r.converged);
  EXPECT_GT(r.fallbacks, 0);
  EXPECT_GE(r.substeps, r.fallbacks);
  EXPECT_LT(r.residual_ratio, adaptive.relaxation.unbalanced_tolerance);
  dem::AdaptiveQuasiStaticSolver exact(*law);
  ASSERT_TRUE(exact.apply(reference, axial_strain(-1e-4)).converged);
  const GeneralizedStress s = dem::homogenize(state, *law).stress, s_ref = dem::homogenize(reference, *law).stress;
  const double difference = (s.values - s_ref.values).cwiseAbs().maxCoeff();
  std::cout << "fallback: " << r.substeps << " substeps, " << r.fallbacks << " fallbacks; sigma22 " << s.sigma22()
            << " against " << s_ref.sigma22() << ", |diff| " << difference << " Pa\n";
  EXPECT_LT(difference, 1e-4 * p0);  // measured 1.25 Pa
}

}  // namespace
}  // namespace polargrain::rve_generator
