// The shared-definition / per-point-history path (dem/rve/rve_definition.hpp) against the
// RveState path it replaces for the FEM: same histories bit for bit, same stresses to
// round-off, over elastic, sliding and bond-breaking load paths; trials never change the
// committed history; rollback (a new trial from the committed history) restores exactly.
#include <gtest/gtest.h>

#include <random>

#include "core/error.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/rve/rve_definition.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "lattice.hpp"

namespace polargrain::dem {
namespace rve_definition_test {  // named, not anonymous: a unity build (docs/design.md §5) joins files

constexpr double R = 0.05;

GeneralizedStrain random_strain(std::mt19937& rng, double amplitude) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  GeneralizedStrain e;
  for (int c : in_plane_components) e.values[c] = amplitude * u(rng);
  e.kappa31() /= R;
  e.kappa32() /= R;
  return e;
}

RveState disordered_rve(const ContactLaw& law) {
  std::mt19937 rng(2024);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p;
  const int n = 8;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const auto k = p.add(2 * R * i + 0.02 * R * u(rng), 2 * R * j + 0.02 * R * u(rng), R * (1.03 + 0.03 * u(rng)),
                           2650);
      p.driven[k] = (i == 0 || j == 0 || i == n - 1 || j == n - 1);
    }
  return make_rve_state(p, testing::lattice_volume(n, R), law);
}

double stress_scale(const GeneralizedStress& s) {
  double top = 0.0;
  for (int c : in_plane_components)
    top = std::max(top, std::abs(s.values[c]) * (c >= component::kappa31 ? 1.0 / R : 1.0));
  return top;
}

// Drives both paths along `path`, committing each converged step, and compares.
void expect_same_path(std::shared_ptr<const ContactLaw> law, RveState rve, const std::vector<GeneralizedStrain>& path,
                      int* sliding_steps = nullptr, int* broken_steps = nullptr) {
  const auto definition = make_rve_definition(rve, law);
  QuasiStaticSolver old_solver(*law);
  RveSolver solver;
  RveHistory committed = initial_history(*definition), trial;
  EXPECT_EQ(committed, history_of(*definition, rve));
  for (std::size_t k = 0; k < path.size(); ++k) {
    const QuasiStaticReport old_report = old_solver.apply(rve, path[k]);
    const RveTrial t = solver.solve(*definition, committed, path[k], trial);
    ASSERT_TRUE(old_report.converged) << k;
    ASSERT_TRUE(t.report.converged) << k;
    EXPECT_EQ(t.report.iterations, old_report.iterations) << k;
    EXPECT_EQ(trial, history_of(*definition, rve)) << "step " << k;  // bit for bit
    const RveResponse h = homogenize(rve, *law);
    const double scale = stress_scale(h.boundary_stress);
    for (int c : in_plane_components)
      EXPECT_NEAR(t.stress.values[c], h.boundary_stress.values[c], 1e-14 * scale * (c >= component::kappa31 ? R : 1.0))
          << "step " << k << " component " << c;
    if (sliding_steps && h.sliding_contacts > 0) ++*sliding_steps;
    if (broken_steps && h.bonds_broken > 0) ++*broken_steps;
    committed = std::move(trial);  // commit by move
  }
}

TEST(RveDefinition, DisorderedCohesiveRveMatchesTheRveStatePath) {
  nlohmann::json spec = testing::cohesive_spec(1.05);
  spec["kr"] = 1e6;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  std::mt19937 rng(8);
  std::vector<GeneralizedStrain> path;
  for (int k = 0; k < 4; ++k) path.push_back(random_strain(rng, 1e-4));
  expect_same_path(law, disordered_rve(*law), path);
}

TEST(RveDefinition, FrictionalSlidingPathMatches) {
  std::shared_ptr<const ContactLaw> law = make_contact_law(
      {{"law", "linear_frictional"}, {"kn", 1e9}, {"ks", 5e8}, {"friction", 0.3}}, "test");
  std::vector<GeneralizedStrain> path;
  GeneralizedStrain e;
  e.gamma11() = e.gamma22() = -1e-4;
  path.push_back(e);
  const double slip = 0.3 * 1e9 * 1e-4 / 5e8;
  // Up to the onset of sliding: beyond it the unperturbed lattice hits a mechanism that
  // rve_test.cpp avoids by perturbing the free discs (not possible from a committed history).
  for (int k = 1; k <= 5; ++k) {
    e.gamma12() = e.gamma21() = 0.25 * slip * k;
    path.push_back(e);
  }
  int sliding = 0;
  expect_same_path(law, make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *law), path,
                   &sliding);
  EXPECT_GE(sliding, 1);  // the path did exercise the Coulomb limit
}

TEST(RveDefinition, BondBreakagePathMatches) {
  nlohmann::json spec = testing::cohesive_spec(1.5);
  spec["tensile_strength"] = 5e4;
  spec["shear_cohesion"] = 5e4;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  std::vector<GeneralizedStrain> path;
  for (int k = 1; k <= 4; ++k) {
    GeneralizedStrain e;
    e.gamma11() = 0.4e-4 * k;
    e.gamma12() = 0.1e-4 * k;
    path.push_back(e);
  }
  int broken = 0;
  expect_same_path(law, make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *law), path,
                   nullptr, &broken);
  EXPECT_GT(broken, 0);
}

// The periodic cell (docs/dem.md §17, §18) shared by Gauss points: the image pairs in the
// definition, every real disc's DOFs in the history. A jittered cell with rolling
// stiffness under random second-order strains (curvature included), and the 5 x 5 lattice's
// cell breaking bonds: histories, Newton counts and stresses equal the RveState path's.
RveState disordered_periodic_cell(const ContactLaw& law) {
  std::mt19937 rng(77);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Particles p = testing::square_lattice(4, R);
  for (std::size_t i = 0; i < p.size(); ++i) {
    p.x[i] += 0.02 * R * u(rng);
    p.y[i] += 0.02 * R * u(rng);
  }
  return make_periodic_rve_state(p, 8 * R, 8 * R, law);
}

TEST(RveDefinition, PeriodicCellMatchesTheRveStatePathUnderCurvature) {
  nlohmann::json spec = testing::cohesive_spec(1.5);
  spec["kr"] = 0.5 * 2e9 * R * R;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  const RveState rve = disordered_periodic_cell(*law);
  ASSERT_TRUE(rve.periodic());
  ASSERT_GT(rve.image_master.size(), 0u);
  std::mt19937 rng(9);
  std::vector<GeneralizedStrain> path;
  for (int k = 0; k < 4; ++k) path.push_back(random_strain(rng, 1e-4));
  expect_same_path(law, rve, path);
  // The condensed tangent at a history: the RveState one, curvature block included.
  const auto definition = make_rve_definition(rve, law);
  EXPECT_TRUE(definition->periodic());
  EXPECT_EQ(definition->real_count(), 16u);
  RveSolver solver;
  RveHistory committed = initial_history(*definition), trial;
  ASSERT_TRUE(solver.solve(*definition, committed, path[0], trial).report.converged);
  RveState reference = rve;
  QuasiStaticSolver old_solver(*law);
  ASSERT_TRUE(old_solver.apply(reference, path[0]).converged);
  const Matrix6 d = condensed_tangent(*definition, trial), expected = condensed_tangent(reference, *law);
  EXPECT_LE((d - expected).cwiseAbs().maxCoeff(), 1e-12 * expected.cwiseAbs().maxCoeff());
  EXPECT_GT(std::abs(expected(4, 4)), 0.0);
}

TEST(RveDefinition, PeriodicBondBreakagePathMatches) {
  nlohmann::json spec = testing::cohesive_spec(1.5);
  spec["tensile_strength"] = 5e4;
  spec["shear_cohesion"] = 5e4;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  std::vector<GeneralizedStrain> path;
  for (int k = 1; k <= 4; ++k) {
    GeneralizedStrain e;
    e.gamma11() = 0.4e-4 * k;
    e.gamma12() = 0.1e-4 * k;
    e.kappa31() = 1e-4 * k / R;
    path.push_back(e);
  }
  int broken = 0;
  expect_same_path(law, make_periodic_rve_state(testing::square_lattice(5, R), 10 * R, 10 * R, *law), path, nullptr,
                   &broken);
  EXPECT_GT(broken, 0);
}

TEST(RveDefinition, TrialNeverChangesTheCommittedHistoryAndRollbackIsExact) {
  nlohmann::json spec = testing::cohesive_spec(1.05);
  spec["kr"] = 1e6;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  const auto definition = make_rve_definition(disordered_rve(*law), law);
  RveSolver solver;
  std::mt19937 rng(3);
  RveHistory committed = initial_history(*definition), trial;
  ASSERT_TRUE(solver.solve(*definition, committed, random_strain(rng, 1e-4), trial).report.converged);
  committed = std::move(trial);
  const RveHistory saved = committed;
  const GeneralizedStrain a = random_strain(rng, 1e-4), b = random_strain(rng, 1e-4);
  RveHistory first, other, again;
  const RveTrial ta = solver.solve(*definition, committed, a, first);
  EXPECT_EQ(committed, saved);
  solver.solve(*definition, committed, b, other);  // a rejected trial elsewhere
  const RveTrial tb = solver.solve(*definition, committed, a, again);
  EXPECT_EQ(committed, saved);
  EXPECT_EQ(again, first);
  EXPECT_EQ(ta.stress.values, tb.stress.values);
  EXPECT_EQ(ta.report.iterations, tb.report.iterations);
  // A second solver (another thread's workspace) gives the same bits.
  RveSolver fresh;
  RveHistory from_fresh;
  EXPECT_EQ(fresh.solve(*definition, committed, a, from_fresh).stress.values, ta.stress.values);
  EXPECT_EQ(from_fresh, first);
}

TEST(RveDefinition, CondensedTangentAtAHistoryEqualsTheRveStateOne) {
  nlohmann::json spec = testing::cohesive_spec(1.05);
  spec["kr"] = 1e6;
  std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
  RveState rve = disordered_rve(*law);
  const auto definition = make_rve_definition(rve, law);
  EXPECT_EQ(condensed_tangent(*definition, initial_history(*definition)), condensed_tangent(rve, *law));
  std::mt19937 rng(5);
  QuasiStaticSolver old_solver(*law);
  ASSERT_TRUE(old_solver.apply(rve, random_strain(rng, 1e-4)).converged);
  const Matrix6 expected = condensed_tangent(rve, *law);
  const Matrix6 got = condensed_tangent(*definition, history_of(*definition, rve));
  EXPECT_LT((got - expected).cwiseAbs().maxCoeff(), 1e-14 * expected.cwiseAbs().maxCoeff());
}

TEST(RveDefinition, BytesPerGaussPointOfThe5x5CohesiveArray) {
  std::shared_ptr<const ContactLaw> law = make_contact_law(testing::cohesive_spec(1.5), "test");
  const auto definition = make_rve_definition(
      make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *law), law);
  ASSERT_EQ(definition->pair_count(), 72u);
  ASSERT_EQ(definition->free_indices.size(), 9u);
  RveHistory h = initial_history(*definition);
  // 27 free DOFs, 72 x (shear, flags), the strain and the vector headers: k_r = 0, so no
  // rolling springs (they would do no work).
  EXPECT_FALSE(definition->rolling_spring);
  const std::size_t expected = sizeof(RveHistory) + 27 * 8 + 72 * (8 + 1);
  EXPECT_EQ(h.bytes(), expected);
  EXPECT_LE(h.bytes(), 1024u);  // issue 11: history <= 1 kB for 5 x 5
  // A bond or a contact with rolling stiffness keeps them: 72 x (shear, rolling, flags).
  for (const char* key : {"kr", "contact_kr"}) {
    nlohmann::json spec = testing::cohesive_spec(1.5);
    spec[key] = 1e5;
    std::shared_ptr<const ContactLaw> rolling_law = make_contact_law(spec, "test");
    const auto with_rolling = make_rve_definition(
        make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *rolling_law), rolling_law);
    EXPECT_TRUE(with_rolling->rolling_spring) << key;
    EXPECT_EQ(initial_history(*with_rolling).bytes(), sizeof(RveHistory) + 27 * 8 + 72 * (8 + 8 + 1)) << key;
  }
  std::printf("5x5 cohesive RVE: history %zu bytes per Gauss point (definition %zu bytes, shared)\n", h.bytes(),
              definition->bytes());
}

// The workspace keeps its last factorization and reuses it when the next direction's pair
// data are the same bits: a solver that ran other points first answers with the same bits
// as a fresh one, elastic (reused) or breaking bonds (refactored).
TEST(RveDefinition, KeptFactorizationGivesTheSameBitsAsAFreshSolver) {
  for (const double strength : {1e12, 5e4}) {
    SCOPED_TRACE(strength);
    nlohmann::json spec = testing::cohesive_spec(1.5);
    spec["tensile_strength"] = strength;
    spec["shear_cohesion"] = strength;
    std::shared_ptr<const ContactLaw> law = make_contact_law(spec, "test");
    const auto definition = make_rve_definition(
        make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *law), law);
    const RveHistory committed = initial_history(*definition);
    std::mt19937 rng(3);
    RveSolver warm;
    RveHistory warm_trial, fresh_trial;
    warm.solve(*definition, committed, random_strain(rng, 1e-5), warm_trial);
    for (int k = 0; k < 3; ++k) {
      const GeneralizedStrain e = random_strain(rng, strength > 1e6 ? 1e-5 : 1e-4);
      RveSolver fresh;
      const RveTrial a = warm.solve(*definition, committed, e, warm_trial);
      const RveTrial b = fresh.solve(*definition, committed, e, fresh_trial);
      ASSERT_TRUE(a.report.converged && b.report.converged) << k;
      EXPECT_EQ(warm_trial, fresh_trial) << k;  // bit for bit
      EXPECT_EQ(a.report.iterations, b.report.iterations) << k;
      for (int c = 0; c < 7; ++c) EXPECT_EQ(a.stress.values[c], b.stress.values[c]) << k << " component " << c;
    }
    if (strength > 1e6) {
      EXPECT_EQ(warm.workspace().reuses, 3u);  // intact bonds: the first point's factor served all
      EXPECT_EQ(warm.workspace().factorizations, 1u);
      // The same workspace on an RVE with stiffer bonds (the same active set, other
      // tangents): factored anew, the bits of a fresh solver.
      nlohmann::json stiffer = spec;
      stiffer["kn"] = 2.0 * spec["kn"].get<double>();
      std::shared_ptr<const ContactLaw> stiff_law = make_contact_law(stiffer, "test");
      const auto stiff = make_rve_definition(
          make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *stiff_law), stiff_law);
      const GeneralizedStrain e = random_strain(rng, 1e-5);
      RveSolver fresh;
      const RveTrial a = warm.solve(*stiff, initial_history(*stiff), e, warm_trial);
      const RveTrial b = fresh.solve(*stiff, initial_history(*stiff), e, fresh_trial);
      EXPECT_EQ(warm_trial, fresh_trial);
      for (int c = 0; c < 7; ++c) EXPECT_EQ(a.stress.values[c], b.stress.values[c]) << "component " << c;
      EXPECT_EQ(warm.workspace().factorizations, 2u);
    } else {
      EXPECT_GE(warm.workspace().factorizations, 3u);  // bonds broke: other K_ff, factored anew
    }
  }
}

TEST(RveDefinition, HistoryOfAnotherRveIsRefused) {
  std::shared_ptr<const ContactLaw> law = make_contact_law(testing::cohesive_spec(1.5), "test");
  const auto five = make_rve_definition(
      make_rve_state(testing::square_lattice(5, R), testing::lattice_volume(5, R), *law), law);
  const auto four = make_rve_definition(
      make_rve_state(testing::square_lattice(4, R), testing::lattice_volume(4, R), *law), law);
  RveSolver solver;
  RveHistory trial;
  EXPECT_THROW(solver.solve(*five, initial_history(*four), GeneralizedStrain{}, trial), Error);
}

}  // namespace rve_definition_test
}  // namespace polargrain::dem
