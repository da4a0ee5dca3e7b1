// Live DEM past the first bond break (issue 13, docs/fem_driver.md §17): the hole plate of
// configs/fem/hole_damage_displacement.json (weak-bond 5 x 5 RVE, the right edge's u1
// prescribed and scaled by the load factor) on a coarse 24-element mesh, u1 = 6.4e-4 m in 32
// and in 64 steps, the first break in the last step. Under traction control live DEM cannot pass the peak (no equilibrium beyond it);
// under displacement control it converges past the first break, and there it parts ways
// with the identified D of the same RVE, which it equals exactly before the break.
#include <gtest/gtest.h>
#include <spdlog/fmt/fmt.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/config.hpp"
#include "database_fixture.hpp"
#include "fem_driver/compare.hpp"
#include "fem_driver/fem_config.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem {
namespace damage_displacement_test {  // named, not anonymous: a unity build joins files

namespace fs = std::filesystem;
const fs::path source_dir = POLARGRAIN_SOURCE_DIR;

// The shipped weak-bond campaign's perturbation job alone: the RVE and its identified D.
void build_weak_bond_database(const fs::path& database) {
  const std::vector<std::string> campaign_set = {
      "database=" + database.string(), "threads=1",
      R"(jobs=[{"type": "perturbation", "boundary": "relaxed", "delta": 1e-6}])"};
  sampler::run_campaign(sampler::load_campaign(load_config(source_dir / "configs/campaigns/paths_cubic_5x5_weak.json",
                                                           campaign_set)),
                        sampler::RunOptions{.threads = 1, .progress = false});
}

// One comparison of dem and the full D on the 24-element mesh, u1 = 6.4e-4 m in `steps`
// equal steps; returns report.json.
nlohmann::json compare_to(const fs::path& dir, int steps) {
  const std::vector<std::string> set = {"compare.rve.database=" + (dir / "db").string(),
                                        R"(compare.modes=["dem","database_full"])",
                                        "output.dir=" + (dir / fmt::format("cmp{}", steps)).string(),
                                        "output.hdf5=false",
                                        "mesh.n_radial=6",
                                        "mesh.n_circumferential=4",
                                        "boundary_conditions.right.u1=6.4e-4",
                                        fmt::format("loading.steps={}", steps)};
  return run_comparison(load_config(source_dir / "configs/fem/hole_damage_displacement.json", set));
}

// configs/fem/hole_damage_dem.json is hole_damage.json's live mode alone (for `fem_driver
// CONFIG` and mpirun, bench/RESULTS.md): the same problem, and the material its compare block
// derives for "dem". It must parse as a fem_driver config and stay in step with the other.
TEST(LiveDemPastTheFirstBreak, TheLiveModeConfigIsHoleDamagesDemMode) {
  const auto read = [](const char* name) { return nlohmann::json::parse(std::ifstream(source_dir / "configs/fem" / name)); };
  const nlohmann::json live = read("hole_damage_dem.json"), compare = read("hole_damage.json");
  for (const char* key : {"mesh", "boundary_conditions", "loading", "solver"}) EXPECT_EQ(live[key], compare[key]) << key;
  nlohmann::json material = compare["compare"]["rve"];
  material["model"] = "dem";
  EXPECT_EQ(live["material"], material);
  // It parses against a database the shipped campaign builds (its perturbation job alone:
  // the dem model reads the RVE and its identified D from it), as `fem_driver` would after
  // `rve_sampler configs/campaigns/paths_cubic_5x5_weak.json`.
  const fs::path dir = testing::scratch_directory("polargrain_damage_dem_config");
  fs::remove_all(dir);
  build_weak_bond_database(dir / "db");
  const std::vector<std::string> set = {"material.database=" + (dir / "db").string()};
  EXPECT_NO_THROW(parse_fem_config(load_config(source_dir / "configs/fem/hole_damage_dem.json", set)));
}

TEST(LiveDemPastTheFirstBreak, EqualsTheElasticDBeforeAndPartsWaysAfterUnderDisplacementControl) {
  const fs::path dir = testing::scratch_directory("polargrain_damage_displacement");
  fs::remove_all(dir);
  // The full lookup needs only the identified D.
  build_weak_bond_database(dir / "db");
  // Increments of 2e-5 and 1e-5 m: small enough that the first break does not depend on
  // them (it falls in (6.35e-4, 6.4e-4] with 5e-6 too; with increments of 1.5e-4 bonds break
  // earlier, at 6e-4: the RVE relaxation starts its interior discs at their committed
  // positions and a bond broken at an iterate stays broken, docs/fem_driver.md §17).
  const nlohmann::json coarse = compare_to(dir, 32), fine = compare_to(dir, 64);
  for (const nlohmann::json* report : {&coarse, &fine}) {
    // Live DEM converged at every step, the last one past the first break.
    ASSERT_TRUE((*report)["converged"].get<bool>());
    const auto& full = (*report)["per_step"]["database_full"];
    const std::size_t n = full.size();
    ASSERT_TRUE(n == 32u || n == 64u);
    // Before the break (every bond intact) live DEM is the identified D to round-off, one
    // global iteration per step (K^e is exact there).
    for (std::size_t k = 0; k + 1 < n; ++k) {
      EXPECT_LE(full[k]["sigma"]["L2"].get<double>(), 1e-10) << "at " << full[k]["load_factor"];
      EXPECT_LE(full[k]["u"]["L2"].get<double>(), 1e-10) << "at " << full[k]["load_factor"];
      EXPECT_EQ(full[k]["reference_iterations"].get<int>(), 1) << "at " << full[k]["load_factor"];
    }
    // In the last step bonds near the hole break: the fields differ at order one (0.92 in
    // sigma, 0.40 in u), the live model needs many initial-stiffness iterations, and its
    // stress falls although the edge is pulled further (elastic: it would grow by n/(n-1)).
    const auto& last = full[n - 1];
    const auto& before = full[n - 2];
    std::printf("%zu steps: sigma L2 (full vs dem) %.3e before the break, %.4f after; u L2 %.4f; dem |sigma| L2 "
                "%.4e -> %.4e; %d iterations\n",
                n, before["sigma"]["L2"].get<double>(), last["sigma"]["L2"].get<double>(),
                last["u"]["L2"].get<double>(), before["sigma"]["reference_L2"].get<double>(),
                last["sigma"]["reference_L2"].get<double>(), last["reference_iterations"].get<int>());
    EXPECT_GT(last["sigma"]["L2"].get<double>(), 0.5);
    EXPECT_GT(last["u"]["L2"].get<double>(), 0.2);
    EXPECT_GT(last["reference_iterations"].get<int>(), 10);
    EXPECT_LT(last["sigma"]["reference_L2"].get<double>(), before["sigma"]["reference_L2"].get<double>());
  }
  // The state past the break does not depend on the increment (to 1 % in sigma and u).
  const auto& a = coarse["per_step"]["database_full"].back();
  const auto& b = fine["per_step"]["database_full"].back();
  EXPECT_NEAR(a["sigma"]["L2"].get<double>(), b["sigma"]["L2"].get<double>(), 0.01);
  EXPECT_NEAR(a["u"]["L2"].get<double>(), b["u"]["L2"].get<double>(), 0.01);
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir / "cmp64/dem/summary.json"));
  EXPECT_TRUE(summary["converged"].get<bool>());
  EXPECT_TRUE(summary["Kc"].is_null());  // no traction on `right`: no Kc probe (docs §4)
  fs::remove_all(dir);
}

}  // namespace damage_displacement_test
}  // namespace polargrain::fem
