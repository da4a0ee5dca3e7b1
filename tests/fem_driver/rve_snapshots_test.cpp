// output.rve_snapshots of a live DEM run (fem_driver/coupling/rve_snapshots.hpp): the RVEs of
// chosen Gauss points at chosen steps as grains and contacts, read back by VTK 9
// (tests/dem/check_rve_series.py) and checked against the run itself: the grain
// count and radii of the RVE file, the driven grains at the boundary map of the point's
// strain (so the files are the right point's), every free grain in balance, and the grain
// stresses' area-weighted mean equal to the point's stress (the boundary form). And the
// refusals, one line each.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <spdlog/fmt/fmt.h>
#include <sstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem_driver/element/quad4.hpp"
#include "fem_driver/run/fem_run.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

fs::path snapshot_scratch(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("polargrain_rve_snapshots_" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

/// A 5 x 5 array of weakly bonded discs (strengths 2e5 N/m): the load below breaks bonds, so
/// the snapshots show broken and sliding contacts.
fs::path weak_rve(const fs::path& dir) {
  const ConfigDocument doc("weak_5x5.json", json::parse(R"({
    "output": "weak_5x5.h5",
    "packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
    "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4e9, "ks": 4e8,
                 "tensile_strength": 2e5, "shear_cohesion": 2e5, "friction": 0.5}})"));
  const fs::path file = dir / "weak_5x5.h5";
  rve_generator::write_rve_file(file, rve_generator::generate_rves(doc).rves);
  return file;
}

json live_config(const fs::path& rve, const fs::path& out) {
  json c = json::parse(R"({
    "material": {"model": "dem", "quasi_static": {"tolerance": 1e-10, "max_iterations": 80}},
    "mesh": {"generator": "rectangle", "width": 1, "height": 0.5, "nx": 2, "ny": 1},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}, "right": {"u1": 6e-4}},
    "loading": {"steps": 4},
    "solver": {"tolerance": 1e-8, "max_iterations": 200, "threads": 1},
    "output": {"vtu": false, "hdf5": false,
               "rve_snapshots": {"elements": [0], "gauss_points": [[1, 3]], "steps": [2, 4]}}
  })");
  c["material"]["file"] = rve.string();
  c["output"]["dir"] = out.string();
  return c;
}

TEST(RveSnapshots, Vtk9ReadsTheRvesOfTheChosenPointsWhichMatchTheRun) {
  const fs::path dir = snapshot_scratch("run");
  const fs::path rve_file = weak_rve(dir);
  const ConfigDocument doc((dir / "c.json").string(), live_config(rve_file, dir / "out"));
  RunControl control;
  control.keep_steps = true;  // every step's Gauss strains and stresses, to compare with
  const RunResult result = run_problem(doc, control);
  ASSERT_TRUE(result.converged()) << result.summary.dump();
  const json& files = result.summary["outputs"]["rve_snapshots"];
  EXPECT_EQ(files["points"], json({"rve_snapshots/e0_g0", "rve_snapshots/e0_g1", "rve_snapshots/e0_g2",
                                   "rve_snapshots/e0_g3", "rve_snapshots/e1_g3"}));
  EXPECT_EQ(files["steps"], json({2, 4}));
  const rve_generator::Rve rve = rve_generator::read_rve(rve_file, rve_generator::list_rve_keys(rve_file).at(0));

  json expected = {{"volume", rve.volume}, {"points", json::array()}};
  for (const double r : rve.radii) expected["radius"].push_back(r);
  const std::vector<std::pair<int, int>> points = {{0, 0}, {0, 1}, {0, 2}, {0, 3}, {1, 3}};
  for (const auto& [element, gauss] : points) {
    const std::size_t g = static_cast<std::size_t>(element * gauss_points_per_element + gauss);
    for (const int step : {2, 4}) {
      const StepFields& f = result.steps.at(static_cast<std::size_t>(step - 1));
      ASSERT_EQ(f.step, step);
      const Vector7& E = f.gauss_strain[g];
      const Vector7& S = f.gauss_stress[g];
      expected["points"].push_back(
          {{"dir", (dir / "out" / "rve_snapshots" / fmt::format("e{}_g{}", element, gauss)).string()},
           {"step", step},
           {"load_factor", f.load_factor},
           {"strain", {E[component::gamma11], E[component::gamma22], E[component::gamma12], E[component::gamma21],
                       E[component::kappa31], E[component::kappa32]}},
           {"stress", {{S[component::gamma11], S[component::gamma12]}, {S[component::gamma21], S[component::gamma22]}}}});
    }
  }
  std::ofstream(dir / "expected.json") << expected.dump();
  const std::string command = "/usr/bin/python3 " + std::string(POLARGRAIN_SOURCE_DIR) +
                              "/tests/dem/check_rve_series.py " + (dir / "expected.json").string() + " > " +
                              (dir / "log.txt").string() + " 2>&1";
  const int status = std::system(command.c_str());
  std::stringstream log;
  log << std::ifstream(dir / "log.txt").rdbuf();
  EXPECT_EQ(status, 0) << log.str();
  std::printf("%s", log.str().c_str());
  const auto bytes = [&](const char* name) { return fs::file_size(dir / "out/rve_snapshots/e1_g3" / name); };
  std::printf("one snapshot (25 grains): grains %ju B, contacts %ju B\n",
              static_cast<std::uintmax_t>(bytes("step_0004_grains.vtp")),
              static_cast<std::uintmax_t>(bytes("step_0004_contacts.vtp")));
  fs::remove_all(dir);
}

std::string refusal(const json& config) {
  try {
    run_problem(ConfigDocument("c.json", config));
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    return m;
  }
  return "(ran)";
}

TEST(RveSnapshots, BadInputIsRefusedInOneLine) {
  const fs::path dir = snapshot_scratch("refusals");
  const fs::path rve_file = weak_rve(dir);
  const json good = live_config(rve_file, dir / "out");
  const auto with = [&](const json& snapshots) {
    json c = good;
    c["output"]["rve_snapshots"] = snapshots;
    return refusal(c);
  };
  EXPECT_NE(with({{"elements", {2}}}).find("c.json: output.rve_snapshots: element 2 is not in the mesh (elements 0..1)"),
            std::string::npos);
  EXPECT_NE(with({{"gauss_points", {{1, 4}}}}).find("output.rve_snapshots.gauss_points: Gauss point 4 of element 1"),
            std::string::npos);
  EXPECT_NE(with({{"gauss_points", {1, 2}}}).find("output.rve_snapshots.gauss_points: each entry is [element, Gauss"),
            std::string::npos);
  EXPECT_NE(with({{"elements", {0}}, {"steps", {1, 5}}})
                .find("output.rve_snapshots.steps: step 5: the load steps are 1..4 (loading.steps)"),
            std::string::npos);
  EXPECT_NE(with({{"elements", {0}}, {"every", 5}}).find("output.rve_snapshots.every: 5 is beyond the 4 load step"),
            std::string::npos);
  EXPECT_NE(with({{"elements", {0}}, {"steps", {2}}, {"every", 2}}).find("give either `steps` or `every`"),
            std::string::npos);
  EXPECT_NE(with({{"steps", {2}}}).find("output.rve_snapshots: names no point"), std::string::npos);
  EXPECT_NE(with({{"elements", {0}}, {"when", 2}}).find("output.rve_snapshots.when"), std::string::npos);
  json elastic = good;
  elastic["material"] = {{"model", "micropolar_elastic"}, {"E", 5.57e9}, {"nu", 0.235}, {"N", 0.362}, {"l", 0.0359}};
  EXPECT_NE(refusal(elastic).find("c.json: output.rve_snapshots: material.model = micropolar_elastic has no live RVE"),
            std::string::npos)
      << refusal(elastic);
  EXPECT_FALSE(fs::exists(dir / "out")) << "a refused run writes nothing";
  // --restart: the checkpoint holds the RVE states of its own step only.
  json checkpointed = good;
  checkpointed["output"]["checkpoint_every"] = 1;
  RunControl stop;
  stop.stop_after_step = 1;
  run_problem(ConfigDocument("c.json", checkpointed), stop);
  RunControl restart;
  restart.restart = dir / "out";
  try {
    run_problem(ConfigDocument("c.json", checkpointed), restart);
    ADD_FAILURE() << "a restart with rve_snapshots ran";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("c.json: output.rve_snapshots: not with --restart"), std::string::npos)
        << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver
