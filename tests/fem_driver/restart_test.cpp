// Checkpoints, `--restart` and distributed Gauss points, end to end with the built
// fem_driver (docs/fem/outputs_restart_mpi.md §5–§6):
//  - a run of 2N steps and a run stopped after N steps (its checkpoint) then restarted for
//    the other N give bit-identical results.h5 datasets, VTU files and summary fields (wall
//    times aside), for micropolar_elastic and for the live DEM model on a tiny mesh whose
//    RVEs break bonds during the second half (so the restored history decides the answer);
//  - a restart with a changed config is refused with one line; a crashed run's leftovers
//    (staging folder, temporary checkpoint) do not stop the restart;
//  - `mpirun -n 2` gives the one-rank results, and a checkpoint written by two ranks
//    restarts on one;
//  - the hybrid lookup on 2 ranks gives the one-rank results, live_rve_calls and
//    write-back jobs (same keys), the database stays valid, a second run on 2 ranks
//    makes as few live calls as on one, and its 2-rank checkpoint restarts on one.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <map>
#include <random>
#include <thread>
#include <vector>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/hdf5_file.hpp"
#include "database/database.hpp"
#include "database_fixture.hpp"
#include "fem_driver/coupling/dem_rve_model.hpp"
#include "fem_driver/coupling/gauss_point_partition.hpp"
#include "live_support.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
const fs::path binary = fs::path(POLARGRAIN_BINARY_DIR) / "bin/fem_driver";

struct Cli {
  int status;
  std::string out, err;
};

std::string slurp(const fs::path& path) {
  std::stringstream text;
  text << std::ifstream(path, std::ios::binary).rdbuf();
  return text.str();
}

/// Runs `prefix fem_driver arguments` in `dir`.
Cli run(const fs::path& dir, const std::string& arguments, const std::string& prefix = "") {
  const std::string command = "cd '" + dir.string() + "' && " + prefix + binary.string() + " " + arguments +
                              " --log-level warn > stdout.txt 2> stderr.txt";
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(dir / "stdout.txt"), slurp(dir / "stderr.txt")};
}

/// This process's scratch folder, removed when the tests end.
const fs::path& scratch() {
  struct Scratch {
    fs::path path = fs::temp_directory_path() / ("polargrain_restart_" + std::to_string(::getpid()));
    ~Scratch() {
      std::error_code ec;
      fs::remove_all(path, ec);
    }
  };
  static const Scratch folder;
  return folder.path;
}

fs::path fresh(const std::string& name) {
  const fs::path dir = scratch() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

void write_config(const fs::path& dir, const json& config) { std::ofstream(dir / "c.json") << config.dump(2); }

json elastic_config() {
  return json::parse(R"({
    "material": {"model": "micropolar_elastic", "E": 5.57e9, "nu": 0.235, "N": 0.362, "l": 0.0359},
    "mesh": {"generator": "rectangle", "width": 1, "height": 0.5, "nx": 4, "ny": 2},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}},
    "loading": {"traction": {"right": [1e6, 2e5]}, "steps": 4},
    "output": {"dir": "out", "checkpoint_every": 1}
  })");
}

/// A 5 x 5 array of weakly bonded discs (configs/rve/cubic_5x5.json with strengths 2e5):
/// its bonds break under the load below, so the second half of the run depends on the
/// broken-bond flags and the shear history of the first.
fs::path weak_rve_file() {
  static const fs::path path = [] {
    const fs::path file = fresh("rve") / "weak_5x5.h5";
    const ConfigDocument doc("weak_5x5.json", json::parse(R"({
      "output": "weak_5x5.h5",
      "packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
      "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4e9, "ks": 4e8,
                   "tensile_strength": 2e5, "shear_cohesion": 2e5, "friction": 0.5}})"));
    rve_generator::write_rve_file(file, rve_generator::generate_rves(doc).rves);
    return file;
  }();
  return path;
}

json dem_config() {
  json c = json::parse(R"({
    "material": {"model": "dem", "quasi_static": {"tolerance": 1e-9, "max_iterations": 80}},
    "mesh": {"generator": "rectangle", "width": 1, "height": 0.5, "nx": 2, "ny": 1},
    "boundary_conditions": {"left": {"u1": 0, "u2": 0, "theta3": 0}, "right": {"u1": 6e-4}},
    "loading": {"steps": 4},
    "solver": {"tolerance": 1e-8, "max_iterations": 200, "threads": 1},
    "output": {"dir": "out", "checkpoint_every": 2}
  })");
  c["material"]["file"] = weak_rve_file().string();
  return c;
}

/// Every dataset under `group` of a and b, recursively, compared with `tolerance`
/// (relative to the dataset's largest magnitude; 0 = bit for bit).
void expect_same_datasets(const Hdf5File& a, const Hdf5File& b, const std::string& group, double tolerance) {
  const auto members = a.members(group);
  ASSERT_EQ(members, b.members(group)) << group;
  for (const std::string& m : members) {
    const std::string path = (group == "/" ? "" : group) + "/" + m;
    bool is_group = true;
    try {
      a.members(path);
    } catch (const Error&) {
      is_group = false;
    }
    if (is_group) {
      expect_same_datasets(a, b, path, tolerance);
      continue;
    }
    std::vector<std::size_t> da, db;
    const auto x = a.read_doubles(path, &da), y = b.read_doubles(path, &db);
    ASSERT_EQ(da, db) << path;
    double scale = 0.0, worst = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      scale = std::max(scale, std::abs(x[i]));
      worst = std::max(worst, std::abs(x[i] - y[i]));
    }
    if (tolerance == 0.0) {
      EXPECT_EQ(x, y) << path;
    } else {
      EXPECT_LE(worst, tolerance * scale) << path;
    }
  }
}

/// summary.json without what may differ between equal runs (times, restart records).
json comparable(json summary) {
  for (const char* key : {"wall_seconds", "model_seconds", "time_split", "restart", "checkpoints", "ranks"})
    summary.erase(key);
  summary["material"].erase("distributed");
  summary["material"].erase("timing");
  summary["material"].erase("load_balance");  // seconds, and the steps of this run only
  return summary;
}

/// Results of `a` and `b` (output folders): results.h5 datasets, VTU files, summary.
void expect_same_outputs(const fs::path& a, const fs::path& b, double tolerance) {
  ASSERT_TRUE(fs::exists(a / "summary.json")) << a;
  ASSERT_TRUE(fs::exists(b / "summary.json")) << b;
  {
    const Hdf5File ha(a / "results.h5", Hdf5File::Mode::read_only), hb(b / "results.h5", Hdf5File::Mode::read_only);
    expect_same_datasets(ha, hb, "/", tolerance);
    for (const std::string& step : ha.members("/steps"))
      for (const char* attribute : {"load_factor", "iterations", "residual"})
        EXPECT_EQ(ha.read_number_attribute("/steps/" + step, attribute),
                  hb.read_number_attribute("/steps/" + step, attribute))
            << step << " " << attribute;
  }
  if (tolerance == 0.0) {
    for (const auto& entry : fs::directory_iterator(a)) {
      if (entry.path().extension() == ".vtu" || entry.path().extension() == ".pvd" ||
          entry.path().extension() == ".xdmf") {
        EXPECT_EQ(slurp(entry.path()), slurp(b / entry.path().filename())) << entry.path().filename();
      }
    }
  }
  const json sa = json::parse(std::ifstream(a / "summary.json")), sb = json::parse(std::ifstream(b / "summary.json"));
  EXPECT_TRUE(sa["converged"].get<bool>());
  if (tolerance == 0.0) {
    EXPECT_EQ(comparable(sa), comparable(sb));
  } else {
    EXPECT_EQ(comparable(sa)["iterations"], comparable(sb)["iterations"]);
  }
}

/// Run `config` whole in <dir>/full, then stopped after `stop` steps and restarted in
/// <dir>/split; both must give the same outputs bit for bit. Returns the full summary.
json full_and_split(const fs::path& dir, const json& config, int stop) {
  const fs::path full = dir / "full", split = dir / "split";
  fs::create_directories(full);
  fs::create_directories(split);
  write_config(full, config);
  write_config(split, config);
  const Cli a = run(full, "c.json");
  EXPECT_EQ(a.status, 0) << a.err;
  // A finished run removes its checkpoints.
  EXPECT_FALSE(fs::exists(full / "out/checkpoints"));

  const Cli first = run(split, "c.json --stop-after-step " + std::to_string(stop));
  EXPECT_EQ(first.status, 0) << first.err;
  EXPECT_NE(first.out.find("stopped after step " + std::to_string(stop)), std::string::npos) << first.out;
  // Stopped: no outputs committed, the checkpoint of the stop in place.
  EXPECT_FALSE(fs::exists(split / "out/summary.json"));
  char name[40];
  std::snprintf(name, sizeof name, "checkpoint_%06d.h5", stop);
  EXPECT_TRUE(fs::exists(split / "out/checkpoints" / name));

  const Cli second = run(split, "c.json --restart out");
  EXPECT_EQ(second.status, 0) << second.err;
  expect_same_outputs(full / "out", split / "out", 0.0);
  const json s = json::parse(std::ifstream(split / "out/summary.json"));
  EXPECT_EQ(s["restart"]["step"], stop);
  return json::parse(std::ifstream(full / "out/summary.json"));
}

TEST(Restart, ElasticRunOfTwoHalvesEqualsTheWholeRun) {
  const fs::path dir = fresh("elastic");
  full_and_split(dir, elastic_config(), 2);
  // The checkpoint is plain HDF5 for another reader too (h5py).
  const fs::path split = dir / "split";
  ASSERT_EQ(run(split, "c.json --stop-after-step 3").status, 0);
  const std::string check =
      "cd '" + split.string() +
      "' && /usr/bin/python3 -c \"import h5py; f = h5py.File('out/checkpoints/"
      "checkpoint_000003.h5', 'r'); assert int(f.attrs['step']) == 3 and int(f.attrs['steps']) == 4; "
      "assert f['solver/d'].shape == (15, 3); assert sorted(f['steps'].keys()) == ['0001', '0002', '0003']; "
      "assert f['model'].attrs['model'] in (b'micropolar_elastic', 'micropolar_elastic')\"";
  EXPECT_EQ(std::system(check.c_str()), 0);
}

TEST(Restart, LiveDemRunOfTwoHalvesEqualsTheWholeRunWhileBondsBreak) {
  const fs::path dir = fresh("dem");
  const json summary = full_and_split(dir, dem_config(), 2);
  // The second half is nonlinear (more than the one or two iterations of the elastic
  // range): the restart had to restore broken bonds and slip to match.
  const auto& steps = summary["step_reports"];
  ASSERT_EQ(steps.size(), 4u);
  EXPECT_GT(steps[3]["iterations"].get<int>(), 3) << summary.dump();
}

// Under the monotonic loading of the CLI runs a bond that broke before the checkpoint
// breaks again at the same strain, so the CLI test cannot tell whether the broken-bond
// flags were restored. Unloading can: after the restore, a point unloaded from beyond
// the strength must answer as the original (bonds still broken), not as a fresh RVE.
TEST(Restart, DemStateKeepsBrokenBondsThroughUnloading) {
  const json material = {{"model", "dem"}, {"file", weak_rve_file().string()}};
  constexpr std::size_t points = 3;
  auto original = testing::model_from(material, points, 1);
  auto fresh_model = testing::model_from(material, points, 1);
  std::vector<GeneralizedStrain> loaded(points), unloaded(points);
  for (std::size_t i = 0; i < points; ++i) {
    loaded[i].gamma11() = 1.5e-3 * static_cast<double>(i + 1);
    loaded[i].gamma12() = 2e-4;
    unloaded[i].gamma11() = 1e-4;
  }
  std::vector<GeneralizedStress> s(points), s_restored(points), s_fresh(points);
  std::vector<PointStatus> status(points);
  original->update(loaded, s, status);
  ASSERT_TRUE(all_converged(status));
  original->commit();
  const auto& dem_model = dynamic_cast<const DemRveModel&>(*original);
  std::size_t broken = 0;
  for (std::size_t i = 0; i < points; ++i)
    for (std::uint8_t f : dem_model.committed(i).flags) broken += (f & dem::pair_flag::broken) != 0;
  ASSERT_GT(broken, 0u) << "the load must break bonds for this test to mean anything";
  const fs::path file = fresh("state") / "state.h5";
  {
    Hdf5File out(file, Hdf5File::Mode::create_truncate);
    original->write_state(out, "/model");
  }
  auto restored = testing::model_from(material, points, 1);
  restored->read_state(Hdf5File(file, Hdf5File::Mode::read_only), "/model");
  original->update(unloaded, s, status);
  restored->update(unloaded, s_restored, status);
  fresh_model->update(unloaded, s_fresh, status);
  for (std::size_t i = 0; i < points; ++i) {
    EXPECT_EQ(s[i].values, s_restored[i].values) << i;
    // The history matters here: a fresh RVE answers otherwise (intact bonds).
    EXPECT_GT((s[i].values - s_fresh[i].values).norm(), 1e-3 * s_fresh[i].values.norm()) << i;
  }
}

TEST(Restart, ChangedConfigMissingCheckpointAndCrashLeftovers) {
  const fs::path dir = fresh("refusals");
  write_config(dir, elastic_config());
  const Cli none = run(dir, "c.json --restart out");
  EXPECT_NE(none.status, 0);
  EXPECT_NE(none.err.find("no checkpoint"), std::string::npos) << none.err;

  ASSERT_EQ(run(dir, "c.json --stop-after-step 1").status, 0);
  const Cli changed = run(dir, "c.json --restart out --set loading.steps=5");
  EXPECT_NE(changed.status, 0);
  EXPECT_NE(changed.err.find("does not match the checkpoint"), std::string::npos) << changed.err;
  EXPECT_EQ(std::count(changed.err.begin(), changed.err.end(), '\n'), 1) << changed.err;
  const Cli material = run(dir, "c.json --restart out --set material.E=5e9");
  EXPECT_NE(material.status, 0);
  EXPECT_NE(material.err.find("does not match the checkpoint"), std::string::npos) << material.err;

  // Leftovers of a run killed while writing: its staging folder (a pid that no longer
  // runs) and a half-written checkpoint. The output keys may change on restart.
  fs::create_directories(dir / "out/.staging-999999999");
  std::ofstream(dir / "out/checkpoints/.checkpoint_000002.h5.tmp") << "half a file";
  std::ofstream(dir / "out/checkpoints/checkpoint_000003.h5.tmp") << "not a checkpoint name";
  const Cli resumed = run(dir, "c.json --restart out --set output.vtu=false");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
  const json s = json::parse(std::ifstream(dir / "out/summary.json"));
  EXPECT_EQ(s["restart"]["step"], 1);
  EXPECT_EQ(s["step_reports"].size(), 4u);
  EXPECT_FALSE(fs::exists(dir / "out/.staging-999999999"));

  // A model without restart support: none in the registry today, so the message is
  // exercised through a bad --stop-after-step instead.
  const Cli beyond = run(dir, "c.json --stop-after-step 9");
  EXPECT_NE(beyond.status, 0);
  EXPECT_NE(beyond.err.find("loading.steps = 4"), std::string::npos) << beyond.err;
}

/// Runs `statement` (Python, with f the checkpoint opened r+ by h5py) on `checkpoint`.
void edit_checkpoint(const fs::path& checkpoint, const std::string& statement) {
  const std::string command = "/usr/bin/python3 -c \"import h5py, numpy; f = h5py.File('" + checkpoint.string() +
                              "', 'r+'); " + statement + "; f.close()\"";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
}

TEST(Restart, EditedOrNonFiniteCheckpointIsRefusedNamingTheFile) {
  const fs::path dir = fresh("edited_checkpoint");
  write_config(dir, elastic_config());
  ASSERT_EQ(run(dir, "c.json --stop-after-step 2").status, 0);
  const fs::path checkpoint = dir / "out/checkpoints/checkpoint_000002.h5", kept = dir / "kept.h5";
  fs::copy_file(checkpoint, kept);
  {
    const Hdf5File file(checkpoint, Hdf5File::Mode::read_only);
    EXPECT_EQ(file.read_string_attribute("/", "checksum").size(), 64u);  // SHA-256, hex
  }
  const auto expect_refused = [&](const std::string& statement, const std::string& reason) {
    fs::copy_file(kept, checkpoint, fs::copy_options::overwrite_existing);
    edit_checkpoint(checkpoint, statement);
    const Cli refused = run(dir, "c.json --restart out");
    EXPECT_EQ(refused.status, 1) << statement;
    EXPECT_NE(refused.err.find("out/checkpoints/checkpoint_000002.h5: " + reason), std::string::npos) << refused.err;
    EXPECT_EQ(std::count(refused.err.begin(), refused.err.end(), '\n'), 1) << refused.err;
  };
  const std::string changed = "the checkpoint's content does not match its checksum";
  expect_refused("f['solver/d'][3, 0] = f['solver/d'][3, 0] * (1 + 1e-12)", changed);
  expect_refused("f['steps/0001/gauss_stress'][0, 0] = 0.0", changed);
  expect_refused("f.attrs['load_factor'] = 0.25", changed);
  expect_refused("f['model'].create_dataset('strain', data=numpy.zeros((32, 7)))", changed);
  expect_refused("f['solver/d'][3, 0] = numpy.nan", "/solver/d holds nan at index 9");
  expect_refused("f['steps/0002/d'][0, 1] = numpy.inf", "/steps/0002/d holds inf at index 1");
  expect_refused("del f.attrs['checksum']", "the checkpoint has no checksum attribute");
  // The untouched checkpoint restarts.
  fs::copy_file(kept, checkpoint, fs::copy_options::overwrite_existing);
  const Cli resumed = run(dir, "c.json --restart out");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
}

// A checkpoint describes itself to h5py (step and steps int, strings str, units on the
// fields), and one of the earlier form (counts float64, no units) still restarts: its
// checksum reads the counts as numbers either way.
TEST(Restart, CheckpointCountsAreIntegersAndOldCheckpointsRestart) {
  const fs::path dir = fresh("checkpoint_types");
  write_config(dir, elastic_config());
  ASSERT_EQ(run(dir, "c.json --stop-after-step 2").status, 0);
  const fs::path checkpoint = dir / "out/checkpoints/checkpoint_000002.h5";
  const std::string script = std::string(POLARGRAIN_SOURCE_DIR) + "/tests/fem_driver/check_checkpoint_types.py";
  const auto python = [&](const char* mode) {
    return std::system(("/usr/bin/python3 " + script + " " + mode + " '" + checkpoint.string() + "'").c_str());
  };
  EXPECT_EQ(python("check"), 0);
  ASSERT_EQ(python("age"), 0);
  EXPECT_NE(python("check"), 0);  // the aged checkpoint is of the old form
  const Cli resumed = run(dir, "c.json --restart out");
  EXPECT_EQ(resumed.status, 0) << resumed.err;
}

TEST(Restart, StopAtOrBeforeTheCheckpointStepIsOneClearLine) {
  const fs::path dir = fresh("stop_before_checkpoint");
  json config = elastic_config();
  config["loading"]["steps"] = 10;
  write_config(dir, config);
  ASSERT_EQ(run(dir, "c.json --stop-after-step 8").status, 0);
  for (const char* stop : {"4", "8"}) {
    const Cli early = run(dir, std::string("c.json --restart out --stop-after-step ") + stop);
    EXPECT_EQ(early.status, 1);
    EXPECT_NE(early.err.find(std::string("--stop-after-step ") + stop + ": the checkpoint "), std::string::npos)
        << early.err;
    EXPECT_NE(early.err.find("checkpoint_000008.h5 is already after step 8"), std::string::npos) << early.err;
    EXPECT_EQ(std::count(early.err.begin(), early.err.end(), '\n'), 1) << early.err;
  }
  // A later stop still runs from the checkpoint.
  const Cli later = run(dir, "c.json --restart out --stop-after-step 9");
  EXPECT_EQ(later.status, 0) << later.err;
  EXPECT_TRUE(fs::exists(dir / "out/checkpoints/checkpoint_000009.h5"));
}

/// Starts fem_driver CONFIG in `dir` (output discarded) and returns its pid.
pid_t spawn(const fs::path& dir, const std::string& config) {
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    FILE* null_out = freopen("/dev/null", "w", stdout);
    FILE* null_err = freopen("/dev/null", "w", stderr);
    (void)null_out;
    (void)null_err;
    execl(binary.c_str(), binary.c_str(), config.c_str(), "--log-level", "warn", static_cast<char*>(nullptr));
    _exit(127);
  }
  return pid;
}

/// Newest complete checkpoint step in `folder`, or 0.
int newest_checkpoint(const fs::path& folder) {
  int newest = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind("checkpoint_", 0) == 0 && name.ends_with(".h5"))
      newest = std::max(newest, std::stoi(name.substr(11, 6)));
  }
  return newest;
}

// A real crash: SIGKILL once the third checkpoint is there (the run may be anywhere: in a
// step, writing its outputs or half-way through the next checkpoint); the restart must
// find the newest complete checkpoint and finish with the uninterrupted run's outputs.
TEST(Restart, KillMinus9ThenRestartGivesTheUninterruptedResults) {
  const fs::path dir = fresh("kill");
  json config = elastic_config();
  config["mesh"]["nx"] = 16;
  config["mesh"]["ny"] = 8;
  config["loading"]["steps"] = 12;
  fs::create_directories(dir / "full");
  fs::create_directories(dir / "killed");
  write_config(dir / "full", config);
  write_config(dir / "killed", config);
  ASSERT_EQ(run(dir / "full", "c.json").status, 0);

  const pid_t pid = spawn(dir / "killed", "c.json");
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (newest_checkpoint(dir / "killed/out/checkpoints") < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before the kill; make it longer";
  const int kept = newest_checkpoint(dir / "killed/out/checkpoints");
  ASSERT_GE(kept, 3);
  EXPECT_FALSE(fs::exists(dir / "killed/out/summary.json"));  // nothing committed

  const Cli resumed = run(dir / "killed", "c.json --restart out");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  expect_same_outputs(dir / "full/out", dir / "killed/out", 0.0);
  const json s = json::parse(std::ifstream(dir / "killed/out/summary.json"));
  EXPECT_GE(s["restart"]["step"].get<int>(), kept);  // the newest complete one (maybe one more than seen)
  // The killed run's staging folder (beside out/) went with the restart.
  for (const auto& entry : fs::directory_iterator(dir / "killed"))
    EXPECT_NE(entry.path().filename().string().rfind(".out.", 0), 0u) << entry.path();
  for (const auto& entry : fs::directory_iterator(dir / "killed/out"))
    EXPECT_NE(entry.path().filename().string().rfind(".staging-", 0), 0u) << entry.path();
}

/// The names in `folder` (sorted; checkpoints/ left out: a killed run keeps its own there).
std::vector<std::string> run_file_names(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(folder))
    if (entry.path().filename() != "checkpoints") names.push_back(entry.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// Leftovers of a publish beside `out` (".out.staging-PID", ".out.old-PID") or inside it.
std::vector<std::string> publish_leftovers(const fs::path& dir) {
  std::vector<std::string> names;
  for (const fs::path& folder : {dir, dir / "out"})
    for (const auto& entry : fs::directory_iterator(folder)) {
      const std::string name = entry.path().filename().string();
      if (name.starts_with(".out.") || name.starts_with(".staging-")) names.push_back(name);
    }
  return names;
}

// kill -9 while fem_driver publishes its outputs (and at seeded random moments of the
// run): output.dir afterwards holds exactly the complete old run or exactly the complete
// new one (file lists and summary.json's step count), with the files and folders of the
// user kept, and the next run leaves nothing stranded.
TEST(Restart, KillMinus9WhilePublishingLeavesTheOldOrTheNewRun) {
  const fs::path dir = fresh("publish");
  const auto config_of = [](int steps) {
    json config = elastic_config();
    config["mesh"]["nx"] = 16;
    config["mesh"]["ny"] = 8;
    config["loading"]["steps"] = steps;
    config["output"]["checkpoint_every"] = 10;
    return config;
  };
  const auto add_user_files = [](const fs::path& out) {
    fs::create_directories(out / "notes");
    std::ofstream(out / "notes" / "a.txt") << "kept";
    std::ofstream(out / "README.txt") << "mine";
  };
  // The two complete sets, from runs nobody kills.
  std::map<int, std::vector<std::string>> complete;
  for (int steps : {40, 60}) {
    const fs::path ref = dir / ("ref" + std::to_string(steps));
    fs::create_directories(ref);
    write_config(ref, config_of(steps));
    ASSERT_EQ(run(ref, "c.json").status, 0);
    add_user_files(ref / "out");
    complete[steps] = run_file_names(ref / "out");
  }
  ASSERT_NE(complete[40], complete[60]);

  const fs::path work = dir / "work";
  fs::create_directories(work);
  write_config(work, config_of(40));
  ASSERT_EQ(run(work, "c.json").status, 0);
  add_user_files(work / "out");
  const auto steps_in = [&] { return json::parse(std::ifstream(work / "out/summary.json"))["step_reports"].size(); };
  int current = 40;
  std::mt19937 random(20261225);
  int killed_while_publishing = 0, outcomes_new = 0, outcomes_old = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const int next = current == 40 ? 60 : 40;
    write_config(work, config_of(next));
    const pid_t pid = spawn(work, "c.json");
    ASSERT_GT(pid, 0);
    const fs::path staged_summaries[] = {work / (".out.staging-" + std::to_string(pid)) / "summary.json",
                                         work / "out" / (".staging-" + std::to_string(pid)) / "summary.json"};
    int status = 0;
    bool exited = false;
    if (trial % 4 == 3) {
      // Anywhere in the run.
      std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 400000)(random)));
    } else {
      // The run's last file is written: publishing begins; kill a random moment later.
      const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
      while (!fs::exists(staged_summaries[0]) && !fs::exists(staged_summaries[1]) &&
             std::chrono::steady_clock::now() < deadline) {
        if (::waitpid(pid, &status, WNOHANG) == pid) {
          exited = true;
          break;
        }
        std::this_thread::yield();
      }
      std::this_thread::sleep_for(std::chrono::microseconds(std::uniform_int_distribution<int>(0, 20000)(random)));
    }
    if (!exited) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
    }
    if (WIFSIGNALED(status) && trial % 4 != 3) ++killed_while_publishing;
    const std::vector<std::string> names = run_file_names(work / "out");
    const std::size_t steps = steps_in();
    if (names == complete[current] && steps == static_cast<std::size_t>(current)) {
      ++outcomes_old;
    } else {
      ASSERT_EQ(names, complete[next]) << "trial " << trial << ": neither the old nor the new set";
      ASSERT_EQ(steps, static_cast<std::size_t>(next)) << "trial " << trial;
      ++outcomes_new;
      current = next;
    }
    EXPECT_EQ(slurp(work / "out/notes/a.txt"), "kept") << "trial " << trial;
  }
  EXPECT_GE(killed_while_publishing, 4);
  // The next run tidies whatever the kills left.
  write_config(work, config_of(60));
  ASSERT_EQ(run(work, "c.json").status, 0);
  EXPECT_EQ(run_file_names(work / "out"), complete[60]);
  EXPECT_EQ(publish_leftovers(work), std::vector<std::string>{});
  EXPECT_FALSE(fs::exists(work / "out/checkpoints"));
  std::printf("publish kills: %d while publishing, %d left the old run, %d the new\n", killed_while_publishing,
              outcomes_old, outcomes_new);
}

// A full disk (a file size limit of 64 KiB; the outputs outgrow it) during a run: one line,
// exit status 1 (not a crash at exit), the earlier run byte for byte, nothing beside out/.
TEST(Restart, AFailedWriteKeepsTheEarlierRun) {
  const fs::path dir = fresh("full_disk");
  json config = elastic_config();
  config["mesh"]["nx"] = 16;
  config["mesh"]["ny"] = 8;
  config["loading"]["steps"] = 3;
  config["output"].erase("checkpoint_every");
  write_config(dir, config);
  ASSERT_EQ(run(dir, "c.json").status, 0);
  std::map<std::string, std::string> earlier;
  for (const auto& entry : fs::directory_iterator(dir / "out"))
    if (entry.path().filename() != ".lock")  // the output.dir lock: it holds the last run's pid
      earlier[entry.path().filename().string()] = slurp(entry.path());
  ASSERT_EQ(earlier.size(), 9u);  // summary, pvd, results.h5, results.xdmf, 3 VTU, run.log, config.resolved.json
  // VTU files on: a VTU write fails first; off: results.h5 (HDF5's close fails too).
  for (const char* vtu : {"true", "false"}) {
    const Cli full = run(dir, std::string("c.json --set loading.steps=5 --set output.vtu=") + vtu,
                         "ulimit -f 64; exec ");
    EXPECT_EQ(full.status, 1) << vtu << ": " << full.err;
    EXPECT_EQ(std::count(full.err.begin(), full.err.end(), '\n'), 1) << full.err;
    EXPECT_NE(full.err.find("the partial outputs are in out/failed"), std::string::npos) << full.err;
    if (std::string(vtu) == "false") {
      EXPECT_NE(full.err.find("results.h5"), std::string::npos) << full.err;
    }
    for (const auto& [name, text] : earlier) EXPECT_EQ(slurp(dir / "out" / name), text) << name;
    EXPECT_EQ(publish_leftovers(dir), std::vector<std::string>{});
  }
  EXPECT_TRUE(fs::is_directory(dir / "out/failed"));
}

TEST(DistributedGaussPoints, RoundRobinPartitionHoldsEveryPointOnce) {
  for (std::size_t count : {0u, 1u, 7u, 8u, 6144u})
    for (int ranks : {1, 2, 3, 5}) {
      std::vector<int> owner(count, -1);
      std::size_t total = 0;
      for (int rank = 0; rank < ranks; ++rank) {
        const GaussPointPartition p{.rank = rank, .ranks = ranks, .count = count};
        total += p.local_count();
        for (std::size_t j = 0; j < p.local_count(); ++j) {
          ASSERT_LT(p.global(j), count);
          EXPECT_EQ(owner[p.global(j)], -1) << count << " " << ranks;
          owner[p.global(j)] = rank;
          EXPECT_EQ(static_cast<int>(p.global(j) % static_cast<std::size_t>(ranks)), rank);
          EXPECT_EQ(p.owner(p.global(j)), rank);
          EXPECT_TRUE(p.owns(p.global(j)));
          EXPECT_EQ(p.local_index(p.global(j)), j);
        }
      }
      EXPECT_EQ(total, count) << ranks;
    }
  // One rank: no exchange, the values come back as given.
  const GaussPointPartition one{.rank = 0, .ranks = 1, .count = 2};
  const std::vector<double> values = {1, 2, 3, 4};
  EXPECT_EQ(gather_points(one, values, 2, false), values);
  EXPECT_THROW(gather_points(one, values, 3, false), Error);
  // A listed subset on one rank: the values of the listed points, in list order.
  const GaussPointPartition five{.rank = 0, .ranks = 1, .count = 5};
  const std::vector<std::size_t> listed = {4, 1};
  EXPECT_EQ(gather_listed_points(five, listed, values, 2), values);
  EXPECT_THROW(gather_listed_points(five, listed, values, 1), Error);  // 4 values for 2 points x 1
  const std::vector<std::size_t> outside = {5};
  EXPECT_THROW(gather_listed_points(five, outside, std::vector<double>{1.0}, 1), Error);
  EXPECT_TRUE(same_on_every_rank(five, 3.0));
}

TEST(DistributedGaussPoints, TwoRanksGiveTheOneRankResultsAndTheirCheckpointRestartsOnOne) {
#ifndef POLARGRAIN_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = fresh("mpi");
  const json config = dem_config();
  for (const char* sub : {"one", "two", "two_then_one"}) {
    fs::create_directories(dir / sub);
    write_config(dir / sub, config);
  }
  // Root in CI containers: OpenMPI refuses without these (set for this command only);
  // OpenMPI leaks at exit, which LeakSanitizer would report in the ASan build.
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 '" +
                             std::string(POLARGRAIN_MPIEXEC) + "' -n 2 --oversubscribe ";
  ASSERT_EQ(run(dir / "one", "c.json").status, 0);
  const Cli two = run(dir / "two", "c.json", mpirun);
  ASSERT_EQ(two.status, 0) << two.err << two.out;
  const json s = json::parse(std::ifstream(dir / "two/out/summary.json"));
  EXPECT_EQ(s["ranks"], 2);
  EXPECT_EQ(s["material"]["distributed"]["points_on_rank_0"], 4);  // 8 Gauss points, round-robin
  expect_same_outputs(dir / "one/out", dir / "two/out", 1e-12);

  const Cli stopped = run(dir / "two_then_one", "c.json --stop-after-step 2", mpirun);
  ASSERT_EQ(stopped.status, 0) << stopped.err << stopped.out;
  const Cli resumed = run(dir / "two_then_one", "c.json --restart out");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  expect_same_outputs(dir / "one/out", dir / "two_then_one/out", 1e-12);
#endif
}

// output.rve_snapshots under mpirun: the chosen points live on both ranks (round-robin:
// point 0 on rank 0, points 1 and 7 on rank 1); rank 0 gathers their histories and writes
// every file, byte for byte the one-rank run's (a point's history does not depend on where
// it is relaxed).
TEST(DistributedGaussPoints, RveSnapshotsOfTwoRanksAreTheOneRankFiles) {
#ifndef POLARGRAIN_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = fresh("mpi_snapshots");
  json config = dem_config();
  config["output"].erase("checkpoint_every");
  config["output"]["rve_snapshots"] = {{"gauss_points", {{0, 0}, {0, 1}, {1, 3}}}, {"every", 2}};
  for (const char* sub : {"one", "two"}) {
    fs::create_directories(dir / sub);
    write_config(dir / sub, config);
  }
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 '" +
                             std::string(POLARGRAIN_MPIEXEC) + "' -n 2 --oversubscribe ";
  const Cli one = run(dir / "one", "c.json");
  ASSERT_EQ(one.status, 0) << one.err;
  const Cli two = run(dir / "two", "c.json", mpirun);
  ASSERT_EQ(two.status, 0) << two.err << two.out;
  std::size_t files = 0;
  for (const char* point : {"e0_g0", "e0_g1", "e1_g3"})
    for (const char* name : {"step_0002_grains.vtp", "step_0002_contacts.vtp", "step_0004_grains.vtp",
                             "step_0004_contacts.vtp", "grains.pvd", "contacts.pvd"}) {
      const fs::path a = dir / "one/out/rve_snapshots" / point / name, b = dir / "two/out/rve_snapshots" / point / name;
      ASSERT_TRUE(fs::exists(a) && fs::exists(b)) << a << " " << b;
      EXPECT_EQ(slurp(a), slurp(b)) << point << "/" << name;
      ++files;
    }
  EXPECT_EQ(files, 18u);
  EXPECT_FALSE(fs::exists(dir / "two/out/rve_snapshots/e0_g0/step_0001_grains.vtp"));  // every 2
#endif
}

/// The command prefix of a 2-rank run. Root in CI containers: OpenMPI refuses without the
/// two variables (set for this command only); OpenMPI leaks at exit, which LeakSanitizer
/// would report in the ASan build.
std::string mpirun_two() {
#ifdef POLARGRAIN_MPIEXEC
  return "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 '" +
         std::string(POLARGRAIN_MPIEXEC) + "' -n 2 --oversubscribe ";
#else
  return "";
#endif
}

/// A database filled by the sampler (library) on the 5 x 5 cohesive RVE: the relaxed
/// moduli and 12 radial paths of amplitude 1e-5 (linear range), 2 increments each (as in
/// surrogate_test.cpp).
fs::path linear_sampler_database() {
  static const fs::path dir = [] {
    const fs::path d = fresh("sampler") / "db";
    testing::run_linear_sampler_campaign(d);
    return d;
  }();
  return dir;
}

/// The hybrid lookup on the plate with a hole (the 5 x 5 RVE's cell is 0.5 m: plate 10 m,
/// 24 elements = 96 Gauss points), P ~ 10x the sampled amplitude near the hole in 2 steps:
/// some points leave the data in each step. `db` is the run's own database copy.
json hybrid_config(const fs::path& db) {
  json c = json::parse(R"({
    "material": {"model": "database", "rve": {}, "lookup": "hybrid", "max_distance": 2e-6,
                 "quasi_static": {"tolerance": 1e-9}},
    "mesh": {"generator": "plate_with_hole", "half_width": 10.0, "hole_radius": 1.0, "n_radial": 6,
             "n_circumferential": 4, "allow_coarse_hole": true},
    "boundary_conditions": {"left": {"u1": 0, "theta3": 0}, "bottom": {"u2": 0, "theta3": 0}},
    "loading": {"traction": {"right": [4e4, 0]}, "steps": 2},
    "solver": {"threads": 1},
    "output": {"dir": "out", "vtu": false}
  })");
  c["material"]["database"] = db.string();
  c["material"]["rve"]["generator"] = (fs::path(POLARGRAIN_SOURCE_DIR) / "configs/rve/cubic_5x5.json").string();
  return c;
}

/// Keys of the write-back jobs in `db`, sorted.
std::vector<std::string> hybrid_job_keys(const fs::path& db) {
  const database::Database store(db, database::Database::Mode::read_only);
  const auto report = store.verify();
  for (const auto& p : report.problems) ADD_FAILURE() << db << ": " << p;
  std::vector<std::string> keys;
  for (const auto& j : store.list_jobs())
    if (j.definition.value("origin", std::string()) == "fem_hybrid") keys.push_back(j.key);
  std::sort(keys.begin(), keys.end());
  return keys;
}

// kill -9 of `mpirun -n 2 fem_driver` leaves rank 0 running for a moment, with its staging
// folder; a --restart begun meanwhile cannot remove it at its start (the pid runs), and
// removes it when it publishes, once that rank is gone.
TEST(DistributedGaussPoints, KilledMpirunLeavesNoStagingFolderAfterTheRestart) {
#ifndef POLARGRAIN_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = fresh("mpi_kill");
  json config = elastic_config();
  config["mesh"]["nx"] = 16;
  config["mesh"]["ny"] = 8;
  config["loading"]["steps"] = 100;
  write_config(dir, config);
  const std::string mpirun = "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 ASAN_OPTIONS=detect_leaks=0 '" +
                             std::string(POLARGRAIN_MPIEXEC) + "' -n 2 --oversubscribe ";
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(dir.c_str()) != 0) _exit(127);
    const std::string command = "exec env " + mpirun + binary.string() +
                                " c.json --log-level warn > /dev/null 2> /dev/null";
    execl("/bin/sh", "sh", "-c", command.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  ASSERT_GT(pid, 0);
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (newest_checkpoint(dir / "out/checkpoints") < 3 && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status)) << "the run ended before the kill; make it longer";

  const Cli resumed = run(dir, "c.json --restart out", mpirun);
  ASSERT_EQ(resumed.status, 0) << resumed.err << resumed.out;
  const json s = json::parse(std::ifstream(dir / "out/summary.json"));
  EXPECT_GE(s["restart"]["step"].get<int>(), 3);
  EXPECT_EQ(s["step_reports"].size(), 100u);
  EXPECT_EQ(publish_leftovers(dir), std::vector<std::string>{});
#endif
}

TEST(DistributedGaussPoints, HybridOnTwoRanksEqualsOneRankAndItsRerunIsAsCheap) {
#ifndef POLARGRAIN_MPIEXEC
  GTEST_SKIP() << "built without MPI";
#else
  const fs::path dir = fresh("hybrid_mpi");
  for (const char* sub : {"one", "two", "one_again", "two_again"}) fs::create_directories(dir / sub);
  fs::copy(linear_sampler_database(), dir / "db_one", fs::copy_options::recursive);
  fs::copy(linear_sampler_database(), dir / "db_two", fs::copy_options::recursive);
  write_config(dir / "one", hybrid_config(dir / "db_one"));
  write_config(dir / "one_again", hybrid_config(dir / "db_one"));
  write_config(dir / "two", hybrid_config(dir / "db_two"));
  write_config(dir / "two_again", hybrid_config(dir / "db_two"));

  const Cli one = run(dir / "one", "c.json");
  ASSERT_EQ(one.status, 0) << one.err;
  const Cli two = run(dir / "two", "c.json", mpirun_two());
  ASSERT_EQ(two.status, 0) << two.err << two.out;
  const json s1 = json::parse(std::ifstream(dir / "one/out/summary.json"));
  const json s2 = json::parse(std::ifstream(dir / "two/out/summary.json"));
  EXPECT_EQ(s2["ranks"], 2);
  EXPECT_EQ(s2["material"]["distributed"]["ranks"], 2);
  // The global count, and some points live in both steps (else the test means nothing).
  const std::size_t calls = s1["live_rve_calls"];
  std::printf("hybrid: live_rve_calls 1 rank %zu, 2 ranks %zu; samples written %zu; 2 ranks' exchange %.3g s\n", calls,
              s2["live_rve_calls"].get<std::size_t>(), s1["material"]["samples_written"].get<std::size_t>(),
              s2["material"]["distributed"]["exchange_seconds_rank_0"].get<double>());
  EXPECT_GT(calls, 1u + 2u * 8u) << s1.dump();
  EXPECT_EQ(s2["live_rve_calls"], s1["live_rve_calls"]);
  EXPECT_EQ(s2["material"]["samples_written"], s1["material"]["samples_written"]);
  EXPECT_EQ(s2["material"]["live_points"], s1["material"]["live_points"]);
  EXPECT_EQ(s2["material"]["jobs_written"], 2);
  expect_same_outputs(dir / "one/out", dir / "two/out", 1e-12);
  // One writer: the same write-back jobs (their keys hash the rows) in both databases.
  const auto keys = hybrid_job_keys(dir / "db_one");
  EXPECT_EQ(keys.size(), 2u);
  EXPECT_EQ(hybrid_job_keys(dir / "db_two"), keys);

  // The rerun of the same problem finds every response: only the reference relaxation.
  const Cli one_again = run(dir / "one_again", "c.json");
  ASSERT_EQ(one_again.status, 0) << one_again.err;
  const Cli two_again = run(dir / "two_again", "c.json", mpirun_two());
  ASSERT_EQ(two_again.status, 0) << two_again.err << two_again.out;
  const json r1 = json::parse(std::ifstream(dir / "one_again/out/summary.json"));
  const json r2 = json::parse(std::ifstream(dir / "two_again/out/summary.json"));
  EXPECT_EQ(r1["live_rve_calls"], 1);
  EXPECT_EQ(r2["live_rve_calls"], r1["live_rve_calls"]);
  expect_same_outputs(dir / "one_again/out", dir / "two_again/out", 1e-12);
  EXPECT_EQ(hybrid_job_keys(dir / "db_two"), keys);

  // A checkpoint of 2 ranks (live flags + the RVE histories gathered on rank 0) restarts
  // on one: the one-rank run's results, live calls and write-backs.
  fs::create_directories(dir / "split");
  fs::copy(linear_sampler_database(), dir / "db_split", fs::copy_options::recursive);
  write_config(dir / "split", hybrid_config(dir / "db_split"));
  const Cli stopped = run(dir / "split", "c.json --stop-after-step 1", mpirun_two());
  ASSERT_EQ(stopped.status, 0) << stopped.err << stopped.out;
  const Cli resumed = run(dir / "split", "c.json --restart out");
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  expect_same_outputs(dir / "one/out", dir / "split/out", 1e-12);
  const json r = json::parse(std::ifstream(dir / "split/out/summary.json"));
  EXPECT_EQ(r["live_rve_calls"], s1["live_rve_calls"]);
  EXPECT_EQ(r["material"]["live_points"], s1["material"]["live_points"]);
  EXPECT_EQ(hybrid_job_keys(dir / "db_split"), keys);
#endif
}
}  // namespace
}  // namespace polargrain::fem_driver
