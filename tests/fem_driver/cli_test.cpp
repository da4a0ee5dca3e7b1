// End to end: the built fem_driver on configs/fem/hole_elastic.json, and one-line errors
// with a non-zero exit status on bad input.
#include <gtest/gtest.h>

#include <algorithm>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/hdf5_file.hpp"
#include "core/micropolar_constants.hpp"
#include "core/vtk_xml_writer.hpp"
#include "fem_driver/assembly/memory_estimate.hpp"
#include "hole_closed_form.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;
const fs::path binary = fs::path(POLARGRAIN_BINARY_DIR) / "bin/fem_driver";
const fs::path source = POLARGRAIN_SOURCE_DIR;

struct CliRun {
  int status;
  std::string err;
};

CliRun run_cli(const std::string& arguments, const fs::path& dir) {
  fs::create_directories(dir);
  const fs::path err = dir / "stderr.txt";
  const std::string command = binary.string() + " " + arguments + " --log-level warn > " +
                              (dir / "stdout.txt").string() + " 2> " + err.string();
  const int status = std::system(command.c_str());
  std::stringstream text;
  text << std::ifstream(err).rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::string file_bytes(const fs::path& path) {
  std::stringstream text;
  text << std::ifstream(path, std::ios::binary).rdbuf();
  return text.str();
}

// A small rectangle run whose outputs a later failing run must not touch.
fs::path write_rectangle_config(const fs::path& dir, const fs::path& out) {
  fs::create_directories(dir);
  const fs::path config = dir / "rectangle.json";
  std::ofstream(config) << R"({
    "material": {"model": "micropolar_elastic", "E": 5.57e9, "nu": 0.235, "N": 0.362, "l": 0.0359},
    "mesh": {"generator": "rectangle", "width": 1, "height": 0.5, "nx": 4, "ny": 2},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}},
    "loading": {"traction": {"right": [1e6, 0]}, "steps": 2},
    "output": {"dir": ")"
                        << out.string() << R"("}
  })";
  return config;
}

TEST(FemDriverCli, FailedRunLeavesThePreviousResultsUntouchedAndNamesItsOwn) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_failed_run";
  fs::remove_all(dir);
  const fs::path out = dir / "out";
  const fs::path config = write_rectangle_config(dir, out);
  const CliRun good = run_cli(config.string(), dir);
  ASSERT_EQ(good.status, 0) << good.err;
  const std::vector<std::string> names = {"summary.json", "solution.pvd", "step_0001.vtu", "step_0002.vtu",
                                          "results.h5", "results.xdmf"};
  std::map<std::string, std::string> before;
  for (const auto& name : names) {
    ASSERT_TRUE(fs::exists(out / name)) << name;
    before[name] = file_bytes(out / name);
  }
  // An overflowing traction: the residual is not finite in the first step, after
  // results.h5 and the staging folder exist.
  const CliRun bad = run_cli(config.string() + " --set 'loading.traction.right=[1e308,0]'", dir);
  EXPECT_EQ(bad.status, 1) << bad.err;
  EXPECT_NE(bad.err.find("failed"), std::string::npos) << bad.err;
  for (const auto& name : names) EXPECT_TRUE(file_bytes(out / name) == before[name]) << name << " changed";
  ASSERT_TRUE(fs::exists(out / "failed/summary.json"));
  const nlohmann::json failed = nlohmann::json::parse(std::ifstream(out / "failed/summary.json"));
  EXPECT_EQ(failed["converged"], false);
  EXPECT_NE(failed["error"].get<std::string>().find("not finite"), std::string::npos) << failed.dump();
  EXPECT_TRUE(failed.contains("run_record"));
  for (const auto& entry : fs::directory_iterator(out))
    EXPECT_NE(entry.path().filename().string().rfind(".staging-", 0), 0u) << entry.path();
  // A later good run with fewer steps replaces the outputs wholly: no step_0002.vtu of the
  // older run, no failed/ of the failure before it.
  const CliRun again = run_cli(config.string() + " --set loading.steps=1", dir);
  ASSERT_EQ(again.status, 0) << again.err;
  EXPECT_FALSE(fs::exists(out / "step_0002.vtu"));
  EXPECT_FALSE(fs::exists(out / "failed"));
  EXPECT_EQ(nlohmann::json::parse(std::ifstream(out / "summary.json"))["steps"], 1);
  fs::remove_all(dir);
}

struct CliOutput {
  int status;
  std::string out, err;
};

CliOutput run_cli_with_stdout(const std::string& arguments, const fs::path& dir) {
  const CliRun r = run_cli(arguments, dir);
  return {r.status, file_bytes(dir / "stdout.txt"), r.err};
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + 1)) ++n;
  return n;
}

// Each message names what is wrong: one line, the tool's name once, no "0.000000" for a
// small number, nothing from the solver libraries on stdout.
TEST(FemDriverCli, MessagesSayWhatIsWrong) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_messages";
  fs::remove_all(dir);
  const std::string config = (source / "configs/fem/hole_elastic.json").string();
  const std::string out = " --set output.dir=" + (dir / "out").string();
  struct Case {
    std::string arguments;
    std::vector<std::string> expected;
  };
  const std::vector<Case> cases = {
      // overflowing moduli: not "rigid motions"
      {config + out +
           " --set material.lambda=1e305 --set material.mu=1e305 --set material.kappa=1e305 --set material.gamma=1e305",
       {"non-finite entries"}},
      // no boundary conditions at all: rigid motions (and CHOLMOD's warning on stderr only)
      {config + out + " --set boundary_conditions={}", {"rigid motions"}},
      {config + out + " --set solver.tolerance=1e-300", {"did not converge", "solver.tolerance = 1e-300", "e-16"}},
      {config + out + " --set mesh.hole_radius=1e-9",
       {"hole_elastic.json: mesh: ", "cannot resolve the hole", "h/r = ", "mesh.allow_coarse_hole"}},
      // absurd sizes: refused with the estimate before anything is allocated
      {config + out + " --set 'mesh={\"generator\":\"rectangle\",\"width\":1,\"height\":1,\"nx\":31623,\"ny\":31622}'",
       {"mesh.nx x mesh.ny = 31623 x 31622", "32-bit dof numbering", "of memory"}},
      {config + out + " --set 'mesh={\"generator\":\"rectangle\",\"width\":1,\"height\":1,\"nx\":20000,\"ny\":20000}'",
       {"mesh.nx x mesh.ny = 20000 x 20000", "of memory, more than the"}},
      {config + out + " --set mesh.n_radial=10000000",
       {"mesh.n_radial x mesh.n_circumferential = 10000000 x 32", "of memory"}},
      {config + out + " --set mesh.hole_radius=0.6", {"must be < half_width (0.5)"}},
      // a length past the range of a double's squares: the key, not "degenerate (det J = ...)"
      {config + out + " --set mesh.half_width=1e308",
       {"hole_elastic.json: mesh.half_width: must be <= 1e+50, got 1e+308"}},
      // outputs that cannot fit on the disk: refused with the estimate before the first step
      {config + out + " --set loading.steps=100000000",
       {"hole_elastic.json: loading.steps = 100000000: the outputs need about", "free in"}},
      // a node no element uses: named, not "rigid motions"
      {config + out + " --set mesh={\\\"generator\\\":\\\"gmsh\\\",\\\"file\\\":\\\"" +
           (source / "tests/fem_driver/data/unconnected_node.msh").string() + "\\\"}" +
           " --set boundary_conditions={\\\"left\\\":{\\\"u1\\\":0,\\\"u2\\\":0,\\\"theta3\\\":0}}" +
           " --set loading.traction={\\\"right\\\":[1e6,0]}",
       {"node 6 (at 3, 3) is not connected to any element"}},
  };
  for (const Case& c : cases) {
    const CliOutput r = run_cli_with_stdout(c.arguments, dir);
    EXPECT_EQ(r.status, 1) << c.arguments;
    EXPECT_EQ(occurrences(r.err, "fem_driver: error: "), 1u) << r.err;
    EXPECT_EQ(occurrences(r.err, "fem_driver:"), occurrences(r.err, "fem_driver: error: ")) << r.err;
    EXPECT_EQ(r.err.find("0.000000"), std::string::npos) << r.err;
    for (const auto& e : c.expected) EXPECT_NE(r.err.find(e), std::string::npos) << e << " in " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_EQ(r.out, "") << c.arguments;  // the libraries' messages go to the log (stderr)
  }
  fs::remove_all(dir);
}

// mesh.allow_coarse_hole runs the refused mesh and records the check's numbers.
TEST(FemDriverCli, CoarseHoleRunsWhenAllowedAndRecordsTheCheck) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_coarse_hole";
  fs::remove_all(dir);
  const CliRun r = run_cli((source / "configs/fem/hole_elastic.json").string() + " --set output.dir=" + dir.string() +
                               " --set mesh.hole_radius=1e-9 --set mesh.allow_coarse_hole=true --set output.vtu=false",
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("[warning]"), std::string::npos) << r.err;  // still warned, with the numbers
  EXPECT_NE(r.err.find("h/r = "), std::string::npos) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  EXPECT_EQ(s["mesh_check"]["verdict"], "coarse_allowed");
  EXPECT_DOUBLE_EQ(s["mesh_check"]["r"].get<double>(), 1e-9);
  EXPECT_GT(s["mesh_check"]["h_over_r"].get<double>(), 1.0);
  EXPECT_DOUBLE_EQ(s["mesh_check"]["h_over_l"].get<double>(),
                   s["mesh_check"]["h"].get<double>() / s["material"]["l"].get<double>());
  fs::remove_all(dir);
}

// Issue 24 item 4: a hole radius within 1e-7 m of the half-width used to give an unconverged
// Kc with exit 0; it is one line naming the ligament, and mesh.allow_thin_ligament runs it.
TEST(FemDriverCli, LigamentThinnerThanTheElementsIsRefusedUnlessAllowed) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_thin_ligament";
  fs::remove_all(dir);
  const std::string args = (source / "configs/fem/hole_elastic.json").string() + " --set output.dir=" + dir.string() +
                           " --set mesh.hole_radius=0.4999999 --set output.vtu=false";
  const CliRun refused = run_cli(args, dir);
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.err.find("hole_elastic.json: mesh: the mesh cannot resolve the ligament: ligament t = 1e-07 m"),
            std::string::npos)
      << refused.err;
  EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  EXPECT_FALSE(fs::exists(dir / "summary.json"));
  const CliRun allowed = run_cli(args + " --set mesh.allow_thin_ligament=true", dir);
  ASSERT_EQ(allowed.status, 0) << allowed.err;
  EXPECT_NE(allowed.err.find("[warning]"), std::string::npos) << allowed.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  const nlohmann::json& g = s["mesh_check"]["ligament"];
  EXPECT_EQ(g["verdict"], "thin_allowed");
  EXPECT_NEAR(g["t"].get<double>(), 1e-7, 1e-15);
  EXPECT_LT(g["t_over_h"].get<double>(), 1e-4);
  EXPECT_DOUBLE_EQ(g["t_over_l"].get<double>(), g["t"].get<double>() / s["material"]["l"].get<double>());
  fs::remove_all(dir);
}

TEST(FemDriverCli, HoleElasticWritesTheContractOutputs) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_hole";
  fs::remove_all(dir);
  const CliRun r = run_cli((source / "configs/fem/hole_elastic.json").string() + " --set output.dir=" + dir.string(),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "summary.json"));
  for (const char* key : {"Kc", "P", "mode", "n_elements", "n_dofs", "steps", "iterations", "converged", "wall_seconds",
                          "material", "run_record"})
    EXPECT_TRUE(s.contains(key)) << key;
  for (const char* key : {"lambda", "mu", "kappa", "gamma", "E", "nu", "N", "l"})
    EXPECT_TRUE(s["material"].contains(key)) << key;
  for (const char* key : {"config", "config_hash", "version", "dependencies"})
    EXPECT_TRUE(s["run_record"].contains(key)) << key;
  // Values, not only keys: a fallback ("unknown", 0, null) would satisfy the key checks.
  EXPECT_EQ(s["run_record"]["config_hash"].get<std::string>().size(), 64u);
  EXPECT_NE(s["run_record"]["version"].get<std::string>(), "unknown");
  EXPECT_EQ(s["run_record"]["config"]["output"]["dir"], dir.string());
  EXPECT_GT(s["wall_seconds"].get<double>(), 0.0);
  EXPECT_GT(s["n_dofs"].get<int>(), s["n_free_dofs"].get<int>());
  EXPECT_EQ(s["mesh_check"]["verdict"], "ok");
  EXPECT_EQ(s["mode"], "micropolar_elastic");
  EXPECT_EQ(s["converged"], true);
  EXPECT_DOUBLE_EQ(s["P"].get<double>(), 1e6);
  EXPECT_NEAR(s["material"]["lambda"].get<double>(), 2.000e9, 0.001e9);
  // Closed form (infinite plate) for Table 1 plus the finite-plate excess of the 1 m plate
  // (+0.061, measured with converged meshes, docs/fem/formulation_mesh_solvers.md §8.3): 2.7151 + 0.061 = 2.776.
  const EngineeringConstants e = to_engineering(to_eringen(paper_table1()));
  const double expected = testing::closed_form_hole_kc(e.nu, e.N, e.l, 0.05) + 0.061;
  EXPECT_NEAR(s["Kc"].get<double>(), expected, 0.01);
  EXPECT_TRUE(fs::exists(dir / "solution.pvd"));
  EXPECT_TRUE(fs::exists(dir / "step_0001.vtu"));
  // results.h5: shapes, conventions, and Kc recomputed from the stored nodal stress.
  {
    const Hdf5File h5(dir / "results.h5", Hdf5File::Mode::read_only);
    std::vector<std::size_t> node_dims, stress_dims, d_dims, gauss_dims;
    const auto nodes = h5.read_doubles("/mesh/nodes", &node_dims);
    const auto stress = h5.read_doubles("/steps/0001/nodal_stress", &stress_dims);
    h5.read_doubles("/steps/0001/d", &d_dims);
    h5.read_doubles("/steps/0001/gauss_stress", &gauss_dims);
    ASSERT_EQ(node_dims, (std::vector<std::size_t>{s["n_nodes"].get<std::size_t>(), 2}));
    EXPECT_EQ(stress_dims, (std::vector<std::size_t>{node_dims[0], 7}));
    EXPECT_EQ(d_dims, (std::vector<std::size_t>{node_dims[0], 3}));
    EXPECT_EQ(gauss_dims, (std::vector<std::size_t>{4 * s["n_elements"].get<std::size_t>(), 7}));
    EXPECT_NE(h5.read_string_attribute("/", "conventions").find("gamma12 = u1,2 + theta"), std::string::npos);
    EXPECT_EQ(h5.read_number_attribute("/steps/0001", "load_factor"), 1.0);
    bool found = false;
    for (std::size_t n = 0; n < node_dims[0]; ++n)
      if (nodes[2 * n] == 0.0 && std::abs(nodes[2 * n + 1] - 0.05) < 1e-12) {
        EXPECT_DOUBLE_EQ(stress[7 * n] / 1e6, s["Kc"].get<double>());
        found = true;
      }
    EXPECT_TRUE(found);
  }
  fs::remove_all(dir);
}

TEST(FemDriverCli, BadInputGivesOneLineAndNonZeroExit) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_bad";
  fs::remove_all(dir);
  const std::string config = (source / "configs/fem/hole_elastic.json").string();
  const std::string out = " --set output.dir=" + (dir / "out").string();
  struct Case {
    std::string arguments, expected;
  };
  const std::vector<Case> cases = {
      {config + out + " --set mesh.n_radiall=3", "hole_elastic.json: mesh.n_radiall: unknown key"},
      {config + out + " --set material.mu=NaN", "hole_elastic.json: material.mu"},
      {config + out + " --set material.model=plastic", "hole_elastic.json: material.model"},
      {config + out + " --set boundary_conditions.outer={\\\"u1\\\":0}", "unknown boundary 'outer'"},
      {config + out + " --set mesh={\\\"generator\\\":\\\"gmsh\\\",\\\"file\\\":\\\"" +
           (source / "tests/fem_driver/data/inverted_quad.msh").string() + "\\\"}",
       "element 1 (tag 2)"},
      {(dir / "absent.json").string(), "absent.json"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.arguments, dir);
    EXPECT_EQ(r.status, 1) << c.arguments;
    EXPECT_NE(r.err.find("fem_driver: error: "), std::string::npos) << r.err;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  fs::remove_all(dir);
}

// Inputs that are not files (devices), too large, or a pipe: refused at once in one line
// naming the file, or read up to the limit.
TEST(FemDriverCli, InputsAreBoundedAndDevicesRefusedAtOnce) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_inputs";
  fs::remove_all(dir);
  const fs::path out = dir / "out";
  const fs::path config = write_rectangle_config(dir, out);
  const fs::path sparse = dir / "sparse.json";
  std::ofstream(sparse) << "{}";
  fs::resize_file(sparse, 65ull << 20);
  struct Case {
    std::string arguments, expected;
  };
  const std::vector<Case> cases = {
      {"/dev/zero", "fem_driver: error: /dev/zero: is a character device"},
      {"/dev/urandom", "fem_driver: error: /dev/urandom: is a character device"},
      {sparse.string(), sparse.string() + ": configuration file is 65 MiB, over the limit of 64 MiB"},
      {config.string() + " --set mesh={\\\"generator\\\":\\\"gmsh\\\",\\\"file\\\":\\\"/dev/zero\\\"}",
       "fem_driver: error: /dev/zero: is a character device, expected a regular file or a pipe holding a mesh file"},
      {config.string() + " --set mesh={\\\"generator\\\":\\\"gmsh\\\",\\\"file\\\":\\\"/dev/urandom\\\"}",
       "fem_driver: error: /dev/urandom: is a character device"},
  };
  for (const Case& c : cases) {
    const CliRun r = run_cli(c.arguments, dir);
    EXPECT_EQ(r.status, 1) << c.arguments;
    EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  }
  EXPECT_FALSE(fs::exists(out));
  // bash's process substitution hands the config as a pipe (/dev/fd/N).
  const std::string piped = "bash -c '" + binary.string() + " <(cat " + config.string() + ") --log-level warn' > " +
                            (dir / "piped.txt").string() + " 2>&1";
  const int status = std::system(piped.c_str());
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << file_bytes(dir / "piped.txt");
  EXPECT_TRUE(fs::exists(out / "summary.json"));
  fs::remove_all(dir);
}

// A mesh cut along a line (coincident nodes) runs, warns, and records the count.
TEST(FemDriverCli, CoincidentNodesOfAGmshMeshAreWarnedAboutAndRecorded) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_crack";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path config = dir / "crack.json";
  std::ofstream(config) << R"({
    "material": {"model": "micropolar_elastic", "E": 5.57e9, "nu": 0.235, "N": 0.362, "l": 0.0359},
    "mesh": {"generator": "gmsh", "file": ")"
                        << (source / "tests/fem_driver/data/cracked_two_quads.msh").string() << R"("},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}, "right": {"u1": 0, "u2": 0, "theta3": 0}},
    "loading": {"traction": {"top": [0, -1e5]}},
    "output": {"dir": ")"
                        << (dir / "out").string() << R"("}
  })";
  const CliRun r = run_cli(config.string(), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("1 pair(s) of coincident nodes, e.g. nodes 2 and 7 at (1, 0)"), std::string::npos) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "out/summary.json"));
  EXPECT_EQ(s["mesh_check"]["coincident_nodes"], 1) << s.dump();
  fs::remove_all(dir);
}

TEST(FemDriverCli, GmshMeshRunsWithLoadSteps) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_gmsh";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path config = dir / "gmsh.json";
  std::ofstream(config) << R"({
    "material": {"model": "micropolar_elastic", "E": 5.57e9, "nu": 0.235, "N": 0.362, "l": 0.0359},
    "mesh": {"generator": "gmsh", "file": ")"
                        << (source / "tests/fem_driver/data/two_quads.msh").string() << R"("},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}},
    "loading": {"traction": {"right": [0, -1e5]}, "couple_traction": {"right": 10}, "steps": 3},
    "solver": {"linear": "umfpack"},
    "output": {"dir": ")"
                        << (dir / "out").string() << R"("}
  })";
  const CliRun r = run_cli(config.string(), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json s = nlohmann::json::parse(std::ifstream(dir / "out/summary.json"));
  EXPECT_EQ(s["steps"], 3);
  EXPECT_EQ(s["iterations"], 3);
  EXPECT_EQ(s["linear_solver"], "umfpack");
  EXPECT_EQ(s["factorizations"], 1);
  EXPECT_TRUE(s["Kc"].is_null());  // no hole
  std::stringstream pvd;
  pvd << std::ifstream(dir / "out/solution.pvd").rdbuf();
  EXPECT_NE(pvd.str().find("step_0003.vtu"), std::string::npos);
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver

namespace polargrain::fem_driver {
namespace {

// A mesh written by Gmsh itself (4.8.4, configs/fem/meshes/quarter_plate_hole.geo) with the
// same layering as the built-in plate_with_hole mesh of hole_elastic.json: the importer,
// the boundary names and the Kc point must give the same answer as the generator.
TEST(FemDriverCli, GmshWrittenHoleMeshMatchesTheBuiltInGenerator) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_hole_gmsh";
  fs::remove_all(dir);
  const CliRun gmsh = run_cli(
      (source / "configs/fem/hole_gmsh.json").string() + " --set output.dir=" + (dir / "gmsh").string(), dir);
  ASSERT_EQ(gmsh.status, 0) << gmsh.err;
  const CliRun built_in = run_cli(
      (source / "configs/fem/hole_elastic.json").string() + " --set output.dir=" + (dir / "built_in").string(), dir);
  ASSERT_EQ(built_in.status, 0) << built_in.err;
  const auto summary = [&](const char* name) {
    return nlohmann::json::parse(std::ifstream(dir / name / "summary.json"));
  };
  const nlohmann::json a = summary("gmsh"), b = summary("built_in");
  EXPECT_EQ(a["n_elements"], b["n_elements"]);
  // Same topology and grading; Gmsh places the nodes on the arc by angle like the generator
  // but splits the quarter at 45 degrees into two patches, so the meshes differ slightly.
  EXPECT_NEAR(a["Kc"].get<double>(), b["Kc"].get<double>(), 2e-3);
  EXPECT_NEAR(a["Kc"].get<double>(), 2.776, 0.01);  // converged 1 m plate value (docs §7.4)
  fs::remove_all(dir);
}

// The shipped random-packing DNS (configs/dns/plate_random.json, the full plate of a random
// bonded packing): it runs, every grain is in equilibrium, and the ligament above the hole
// carries load (each section a positive Kc).
TEST(FemDriverCli, DnsOfTheShippedRandomPlateRuns) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_dns_random";
  fs::remove_all(dir);
  const CliRun r = run_cli("dns " + (source / "configs/dns/plate_random.json").string() +
                               " --set output.dir=" + (dir / "out").string(),
                           dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(file_bytes(dir / "out/summary.json"));
  EXPECT_GT(summary["grains"].get<int>(), 100);
  EXPECT_LT(summary["residual"].get<double>(), 1e-10);
  ASSERT_EQ(summary["sections"].size(), 3u);
  for (const auto& section : summary["sections"]) EXPECT_GT(section["Kc"].get<double>(), 0.0);
  ASSERT_EQ(summary["windows"].size(), 1u);
  fs::remove_all(dir);
}

// `fem_driver dns` on the shipped config at R = 0.01 (621 grains): summary.json and a
// grains.vtu that meshio (an independent reader) opens with one vertex and its fields per grain.
TEST(FemDriverCli, DnsOfTheShippedPlateWritesItsSummaryAndGrains) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_dns";
  fs::remove_all(dir);
  const CliRun r = run_cli(
      "dns " + (source / "configs/dns/plate_cubic.json").string() + " --set output.dir=" + (dir / "out").string(), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto summary = nlohmann::json::parse(file_bytes(dir / "out/summary.json"));
  EXPECT_EQ(summary["grains"], 621);
  EXPECT_LT(summary["residual"].get<double>(), 1e-10);
  ASSERT_EQ(summary["sections"].size(), 3u);
  EXPECT_GT(summary["sections"][0]["Kc"].get<double>(), 1.0);
  const fs::path script = dir / "read.py";
  std::ofstream(script) << "import meshio, sys\nm = meshio.read(sys.argv[1])\n"
                           "print(len(m.points), m.cells[0].type, sorted(m.point_data))\n";
  const std::string command = "/usr/bin/python3 " + script.string() + " " + (dir / "out/grains.vtu").string() + " > " +
                              (dir / "meshio.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0) << file_bytes(dir / "meshio.txt");
  EXPECT_EQ(file_bytes(dir / "meshio.txt"), "621 vertex ['grain_stress', 'radius', 'theta', 'u']\n");
  // bonds.vtp through VTK's own reader: a line per bond, and every interior grain (two cells
  // from the symmetry planes and the edges: free, unloaded, no mirror bond) in force balance.
  const fs::path balance = dir / "balance.py";
  std::ofstream(balance) << R"(import sys, numpy, vtk
from vtk.util.numpy_support import vtk_to_numpy as np_
r = vtk.vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]); r.Update(); p = r.GetOutput()
cells = p.GetCellData()
first, second = np_(cells.GetArray("first")), np_(cells.GetArray("second"))
force = np_(cells.GetArray("force"))[:, :2]
x = np_(p.GetPoints().GetData())[0::2, :2]
net = {}
for c in range(p.GetNumberOfLines()):
    net[first[c]] = net.get(first[c], 0) + force[c]
    net[second[c]] = net.get(second[c], 0) - force[c]
centres = {first[c]: x[c] for c in range(len(first))}
interior = [g for g, xc in centres.items() if 0.04 < xc[0] < 0.46 and 0.04 < xc[1] < 0.46]
worst = max(numpy.abs(net[g]).max() for g in interior)
print(p.GetNumberOfLines(), len(interior) > 300, worst < 1e-6 * numpy.abs(force).max())
)";
  const std::string vtk_command = "/usr/bin/python3 " + balance.string() + " " + (dir / "out/bonds.vtp").string() +
                                  " > " + (dir / "vtk.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(vtk_command.c_str()), 0) << file_bytes(dir / "vtk.txt");
  EXPECT_EQ(file_bytes(dir / "vtk.txt"), std::to_string(summary["bonds"].get<int>()) + " True True\n");
  // Bad input: a specimen that does not tile the plate is one line.
  const CliRun bad = run_cli("dns " + (source / "configs/dns/plate_cubic.json").string() +
                                 " --set specimen.radius=0.03 --set output.dir=" + (dir / "bad").string(),
                             dir);
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("must be a whole number"), std::string::npos) << bad.err;
  EXPECT_EQ(std::count(bad.err.begin(), bad.err.end(), '\n'), 1) << bad.err;
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver

namespace polargrain::fem_driver {
namespace {

// The ParaView files of a 2-step run, binary (the default) and ASCII: VTK 9 and meshio read
// every VTU of the .pvd and meshio's TimeSeriesReader reads results.xdmf, all equal to
// results.h5 (tests/fem_driver/check_paraview_outputs.py); ASCII is the larger file.
TEST(FemDriverCli, ParaViewFilesEqualResultsH5InBinaryAndAscii) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_paraview";
  fs::remove_all(dir);
  std::map<std::string, std::uintmax_t> size;
  for (const char* encoding : {"binary", "ascii"}) {
    const fs::path out = dir / encoding;
    const fs::path config = write_rectangle_config(dir, out);
    const CliRun r = run_cli(config.string() + " --set output.vtu_encoding=" + encoding, dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const std::string command = "/usr/bin/python3 " + (source / "tests/fem_driver/check_paraview_outputs.py").string() +
                                " " + out.string() + " > " + (dir / "check.txt").string() + " 2>&1";
    EXPECT_EQ(std::system(command.c_str()), 0) << encoding << ": " << file_bytes(dir / "check.txt");
    size[encoding] = fs::file_size(out / "step_0002.vtu");
    EXPECT_EQ(file_bytes(out / "step_0002.vtu").find("AppendedData") != std::string::npos,
              std::string(encoding) == "binary");
  }
  EXPECT_LT(size["binary"], size["ascii"]);
  const CliRun bad = run_cli(write_rectangle_config(dir, dir / "bad").string() + " --set output.vtu_encoding=base64", dir);
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.err.find("output.vtu_encoding"), std::string::npos) << bad.err;
  fs::remove_all(dir);
}

// The output-size estimate that refuses a run before its first step, against the files
// hole_elastic.json writes: the binary VTU within 15 % (bench/RESULTS.md measures the zlib
// share on the shipped configs) and the ASCII one within 25 %.
TEST(FemDriverCli, OutputEstimateIsNearTheWrittenSizes) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_output_estimate";
  fs::remove_all(dir);
  for (const auto encoding : {vtk::Encoding::binary, vtk::Encoding::ascii}) {
    const fs::path out = dir / std::string(vtk::encoding_name(encoding));
    const CliRun r = run_cli((source / "configs/fem/hole_elastic.json").string() + " --set output.dir=" + out.string() +
                                 " --set loading.steps=1 --set output.hdf5=false --set output.vtu_encoding=" +
                                 std::string(vtk::encoding_name(encoding)),
                             dir);
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json s = nlohmann::json::parse(std::ifstream(out / "summary.json"));
    const double estimate = estimate_output_bytes(s["n_nodes"].get<double>(), s["n_elements"].get<double>(), 1.0,
                                                  true, false, encoding);
    const auto written = static_cast<double>(fs::file_size(out / "step_0001.vtu"));
    const double tolerance = encoding == vtk::Encoding::binary ? 0.15 : 0.25;
    EXPECT_NEAR(estimate / written, 1.0, tolerance)
        << vtk::encoding_name(encoding) << ": estimate " << estimate << " B, written " << written << " B";
  }
  fs::remove_all(dir);
}

// ParaView itself (Debian's pvpython under xvfb-run) opens solution.pvd and results.xdmf and
// finds the load factors as times and the fields of results.h5
// (tests/fem_driver/check_paraview_pvpython.py). Skipped when ParaView is not installed.
TEST(FemDriverCli, ParaViewOpensThePvdAndTheXdmf) {
  if (std::system("command -v pvpython > /dev/null 2>&1") != 0)
    GTEST_SKIP() << "pvpython not installed (Debian: apt-get install paraview python3-paraview xvfb)";
  const fs::path dir = fs::temp_directory_path() / "polargrain_fem_cli_pvpython";
  fs::remove_all(dir);
  const fs::path out = dir / "out";
  const CliRun r = run_cli(write_rectangle_config(dir, out).string(), dir);
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string xvfb = std::system("command -v xvfb-run > /dev/null 2>&1") == 0 ? "xvfb-run -a " : "";
  const std::string command = xvfb + "pvpython " + (source / "tests/fem_driver/check_paraview_pvpython.py").string() +
                              " " + out.string() + " > " + (dir / "check.txt").string() + " 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << file_bytes(dir / "check.txt");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver
