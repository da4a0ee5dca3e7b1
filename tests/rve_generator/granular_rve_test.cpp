// The consolidated frictional RVE of configs/rve/granular_400.json (docs/rve_generator.md
// §2 "Consolidation"): isotropic at p0 within the tolerance, every free grain balanced,
// deterministic, and its contact history survives the RVE file.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <iostream>
#include <string>
#include <unistd.h>

#include "core/config.hpp"
#include "core/rve_boundary.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::rve_generator {
namespace {

const std::string granular_config = std::string(POLARGRAIN_SOURCE_DIR) + "/configs/rve/granular_400.json";

Rve generate_granular() {
  const ConfigDocument doc = load_config(granular_config);
  return generate_rves(doc).rves.front();
}

/// The shipped granular RVE, generated once for the suite.
const Rve& granular() {
  static const Rve rve = generate_granular();
  return rve;
}

/// The periodic stress (eq 8) of `rve` after one quasi-static increment `e`.
GeneralizedStress first_increment_stress(const Rve& rve, const GeneralizedStrain& e) {
  const auto law = make_rve_contact_law(rve);
  dem::RveState state = make_rve_state(rve, RveBoundary::periodic, *law);
  dem::AdaptiveQuasiStaticSolver solver(*law);
  const dem::QuasiStaticReport report = solver.apply(state, e);
  EXPECT_TRUE(report.converged);
  return dem::homogenize(state, *law).stress;
}

GeneralizedStrain axial(double strain) {
  GeneralizedStrain e;
  e.gamma22() = strain;
  return e;
}

TEST(GranularRve, ConsolidatedCellIsIsotropicAtTheTargetPressure) {
  const Rve& rve = granular();
  const double target_pressure = 1e5, tolerance = 0.01;
  ASSERT_EQ(rve.size(), 400u);
  ASSERT_FALSE(rve.contact_history.empty());
  const auto law = make_rve_contact_law(rve);
  const dem::RveState state = make_rve_state(rve, RveBoundary::periodic, *law);
  // The RVE's own homogenization (small-displacement kinematics about the stored positions,
  // the stored springs), independent of the explicit solver's stress read-out.
  const dem::RveResponse r = dem::homogenize(state, *law);
  EXPECT_NEAR(-r.stress.sigma11(), target_pressure, tolerance * target_pressure);
  EXPECT_NEAR(-r.stress.sigma22(), target_pressure, tolerance * target_pressure);
  EXPECT_NEAR(-0.5 * (r.stress.sigma11() + r.stress.sigma22()), rve.initial_pressure, 1e-9 * target_pressure);
  // Shear stresses: not servo-controlled by the rectangular cell, small in an isotropic packing.
  EXPECT_LT(std::abs(r.stress.sigma12()), 0.05 * target_pressure);
  EXPECT_NEAR(r.stress.sigma12(), r.stress.sigma21(), 1e-6 * target_pressure);
  std::cout << "granular_400: sigma11 " << r.stress.sigma11() << " sigma22 " << r.stress.sigma22() << " sigma12 "
            << r.stress.sigma12() << " contacts " << r.active_contacts << " sliding " << r.sliding_contacts
            << " porosity " << rve.statistics.porosity << " rattlers " << rve.statistics.n_rattlers << "\n";
}

TEST(GranularRve, EveryFreeGrainIsInEquilibriumWithItsContactHistory) {
  const Rve& rve = granular();
  const auto law = make_rve_contact_law(rve);
  const dem::RveResponse with = dem::homogenize(make_rve_state(rve, RveBoundary::periodic, *law), *law);
  EXPECT_LT(with.unbalanced_ratio, 1e-4);  // consolidation.unbalanced_force
  // The moments too (the ratio above counts forces): mean |resultant moment| on the grains
  // over (mean contact force x mean radius), from one evaluation at the stored state.
  const dem::RveState state = make_rve_state(rve, RveBoundary::periodic, *law);
  dem::RveEvaluation e;
  dem::evaluate_rve(*law, state, state.displacement_x, state.displacement_y,
                    std::span<const double>(state.particles.rotation.data(), state.particles.rotation.size()), e);
  double moments = 0.0;
  for (std::size_t i = 0; i < state.real_count(); ++i) moments += std::abs(e.moment[i]);
  const double moment_ratio = moments / static_cast<double>(state.real_count()) /
                              (e.mean_contact_force() * rve.statistics.mean_radius);
  std::cout << "moment ratio " << moment_ratio << "\n";
  EXPECT_LT(moment_ratio, 1e-3);
  // Without the tangential and rolling springs the same positions are out of balance.
  Rve bare = rve;
  bare.contact_history.clear();
  const dem::RveResponse without = dem::homogenize(make_rve_state(bare, RveBoundary::periodic, *law), *law);
  EXPECT_GT(without.unbalanced_ratio, 10.0 * with.unbalanced_ratio);
  std::cout << "unbalanced ratio with history " << with.unbalanced_ratio << ", without " << without.unbalanced_ratio
            << "\n";
}

TEST(GranularRve, RerunGivesTheSameKeyAndTheHistoryIsPartOfIt) {
  const Rve again = generate_granular();
  EXPECT_TRUE(again == granular());
  EXPECT_EQ(again.key, granular().key);
  Rve changed = granular();
  changed.contact_history[0].shear *= 1.0 + 1e-9;
  EXPECT_NE(rve_content_hash(changed), granular().key);
}

TEST(GranularRve, ReloadedRveResumesWithTheSameContactHistory) {
  const Rve& rve = granular();
  const std::filesystem::path path =
      std::filesystem::temp_directory_path() / ("granular_rve_test_" + std::to_string(::getpid()) + ".h5");
  const Rve one[] = {rve};
  write_rve_file(path, one);
  const Rve reloaded = read_rve(path, rve.key);
  std::filesystem::remove(path);
  EXPECT_TRUE(reloaded == rve);
  const GeneralizedStrain e = axial(-1e-4);
  const GeneralizedStress direct = first_increment_stress(rve, e), resumed = first_increment_stress(reloaded, e);
  EXPECT_EQ(direct.values, resumed.values);  // the same bits
  // The history matters: without it the first increment responds otherwise.
  Rve bare = rve;
  bare.contact_history.clear();
  const GeneralizedStress fresh = first_increment_stress(bare, e);
  std::cout << "first increment sigma22 with history " << direct.sigma22() << ", without " << fresh.sigma22() << "\n";
  EXPECT_GT((fresh.values - direct.values).cwiseAbs().maxCoeff(), 1e-3 * 1e5);
}

}  // namespace
}  // namespace polargrain::rve_generator
