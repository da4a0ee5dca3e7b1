// Live DEM past the first bond break (issue 13, docs/fem_driver.md §17): the hole plate of
// configs/fem/hole_damage_displacement.json (weak-bond 5 x 5 RVE, the right edge's u1
// prescribed and scaled by the load factor) on a coarse 24-element mesh, u1 = 6e-4 m in 4
// steps. Under traction control live DEM cannot pass the peak (no equilibrium beyond it);
// under displacement control it converges past the first break, and there it parts ways
// with the identified D of the same RVE, which it equals exactly before the break.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "core/config.hpp"
#include "database_fixture.hpp"
#include "fem_driver/compare.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem {
namespace damage_displacement_test {  // named, not anonymous: a unity build joins files

namespace fs = std::filesystem;
const fs::path source_dir = POLARGRAIN_SOURCE_DIR;

TEST(LiveDemPastTheFirstBreak, EqualsTheElasticDBeforeAndPartsWaysAfterUnderDisplacementControl) {
  const fs::path dir = testing::scratch_directory("polargrain_damage_displacement");
  fs::remove_all(dir);
  // The full lookup needs only the identified D: the shipped campaign's perturbation job.
  const std::vector<std::string> campaign_set = {
      "database=" + (dir / "db").string(), "threads=1",
      R"(jobs=[{"type": "perturbation", "boundary": "relaxed", "delta": 1e-6}])"};
  sampler::run_campaign(sampler::load_campaign(load_config(source_dir / "configs/campaigns/paths_cubic_5x5_weak.json",
                                                           campaign_set)),
                        sampler::RunOptions{.threads = 1, .progress = false});
  const std::vector<std::string> set = {"compare.rve.database=" + (dir / "db").string(),
                                        R"(compare.modes=["dem","database_full"])",
                                        "output.dir=" + (dir / "cmp").string(),
                                        "output.hdf5=false",
                                        "mesh.n_radial=6",
                                        "mesh.n_circumferential=4",
                                        "boundary_conditions.right.u1=6e-4",
                                        "loading.steps=4"};
  const nlohmann::json report =
      run_comparison(load_config(source_dir / "configs/fem/hole_damage_displacement.json", set));
  // Live DEM converged at every step, the last one past the first break.
  ASSERT_TRUE(report["converged"].get<bool>());
  const auto& full = report["per_step"]["database_full"];
  ASSERT_EQ(full.size(), 4u);
  for (const auto& row : full)
    std::printf("s = %.2f: sigma L2 (full vs dem) %.3e, u L2 %.3e, |sigma_dem| L2 %.4e, dem iterations %d\n",
                row["load_factor"].get<double>(), row["sigma"]["L2"].get<double>(), row["u"]["L2"].get<double>(),
                row["sigma"]["reference_L2"].get<double>(), row["reference_iterations"].get<int>());
  // Before the break (u1 <= 4.5e-4: every bond intact) live DEM is the identified D to
  // round-off, one (or two) global iterations per step (K^e is exact there).
  for (std::size_t k = 0; k < 3; ++k) {
    EXPECT_LE(full[k]["sigma"]["L2"].get<double>(), 1e-10) << "at " << full[k]["load_factor"];
    EXPECT_LE(full[k]["u"]["L2"].get<double>(), 1e-10) << "at " << full[k]["load_factor"];
    EXPECT_LE(full[k]["reference_iterations"].get<int>(), 2);
  }
  // After it (u1 = 6e-4) bonds near the hole have broken: the fields differ at order one, the
  // live model needed many initial-stiffness iterations, and its stress grew less than the
  // load (the elastic ratio from step 3 to 4 would be exactly 4/3): softening.
  const auto& last = full[3];
  EXPECT_GT(last["sigma"]["L2"].get<double>(), 0.1);
  EXPECT_GT(last["u"]["L2"].get<double>(), 0.05);
  EXPECT_GT(last["reference_iterations"].get<int>(), 10);
  const double growth = last["sigma"]["reference_L2"].get<double>() / full[2]["sigma"]["reference_L2"].get<double>();
  EXPECT_LT(growth, 0.9 * 4.0 / 3.0);
  const nlohmann::json summary = nlohmann::json::parse(std::ifstream(dir / "cmp/dem/summary.json"));
  EXPECT_TRUE(summary["converged"].get<bool>());
  EXPECT_TRUE(summary["Kc"].is_null());  // no traction on `right`: no Kc probe (docs §4)
  fs::remove_all(dir);
}

}  // namespace damage_displacement_test
}  // namespace polargrain::fem
