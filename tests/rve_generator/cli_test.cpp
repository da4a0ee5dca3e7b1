// End to end: every config in configs/rve/ runs through the rve_generator executable into a
// temporary directory; bad configs exit non-zero with one line naming file and key and leave
// an existing output file untouched.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>

#include "rve_generator/rve_file.hpp"

namespace polargrain::rve {
namespace {

namespace fs = std::filesystem;

const fs::path executable = fs::path(POLARGRAIN_BINARY_DIR) / "bin" / "rve_generator";
const fs::path config_dir = fs::path(POLARGRAIN_SOURCE_DIR) / "configs" / "rve";

struct Result {
  int status;
  std::string stderr_text;
};

/// Runs the CLI in `dir` with stderr captured.
Result run_cli(const fs::path& dir, const std::string& arguments) {
  const fs::path err = dir / "stderr.txt";
  // (ostringstream: GCC 12 gives a false -Wrestrict on chains of string +.)
  std::ostringstream command;
  command << "cd '" << dir.string() << "' && '" << executable.string() << "' " << arguments
          << " --log-level warn 2> '" << err.string() << "' > /dev/null";
  const int status = std::system(command.str().c_str());
  std::ifstream in(err);
  std::stringstream text;
  text << in.rdbuf();
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text.str()};
}

std::string bytes_of(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

fs::path fresh_directory(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("polargrain_rve_cli_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

TEST(Cli, EveryShippedConfigRuns) {
  const std::map<std::string, std::size_t> expected{
      {"cubic_5x5.json", 1}, {"cubic_series.json", 5}, {"random_400.json", 1}};
  std::size_t seen = 0;
  for (const auto& entry : fs::directory_iterator(config_dir)) {
    if (entry.path().extension() != ".json") continue;
    ++seen;
    const fs::path dir = fresh_directory(entry.path().stem().string());
    std::ostringstream quoted;
    quoted << "'" << entry.path().string() << "'";
    const Result r = run_cli(dir, quoted.str());
    ASSERT_EQ(r.status, 0) << entry.path() << ": " << r.stderr_text;
    // The output key names the file, relative to the working directory.
    const std::string name = entry.path().stem().string();
    const fs::path out = dir / "rves" / (name + ".h5");
    ASSERT_TRUE(fs::exists(out)) << out;
    const auto keys = list_rve_keys(out);
    if (expected.count(entry.path().filename().string())) {
      EXPECT_EQ(keys.size(), expected.at(entry.path().filename().string())) << name;
    }
    for (const auto& key : keys) EXPECT_EQ(read_rve(out, key).key, key);
    if (name == "cubic_5x5") {
      const Rve rve = read_rve(out, keys.front());
      EXPECT_EQ(rve.size(), 25u);
      EXPECT_EQ(rve.statistics.n_pairs, 72);
      EXPECT_EQ(rve.statistics.n_boundary, 16);
      EXPECT_DOUBLE_EQ(rve.volume, 0.25);
    }
    if (name == "random_400") {
      const Rve rve = read_rve(out, keys.front());
      EXPECT_EQ(rve.size(), 400u);
      EXPECT_NEAR(rve.statistics.porosity, rve.generator_config.at("packing").at("target").at("porosity").get<double>(), 1e-12);
    }
  }
  EXPECT_GE(seen, 3u);
}

TEST(Cli, BadConfigFailsCleanlyAndKeepsTheExistingFile) {
  const fs::path dir = fresh_directory("bad");
  std::ostringstream quoted;
  quoted << "'" << (config_dir / "cubic_5x5.json").string() << "'";
  const std::string config = quoted.str();
  ASSERT_EQ(run_cli(dir, config).status, 0);
  const fs::path out = dir / "rves" / "cubic_5x5.h5";
  const std::string before = bytes_of(out);
  struct Case {
    std::string set, expected;
  };
  const Case cases[] = {
      {"packing.radius=-0.05", "cubic_5x5.json: packing.radius: must be > 0, got -0.05"},
      {"packing.type=cubic", "cubic_5x5.json: packing.type: unknown value \"cubic\""},
      {"packing.colour=1", "cubic_5x5.json: packing.colour: unknown key"},
      {"material.ks=0", "cubic_5x5.json: material: ks: must be > 0"},
  };
  for (const Case& c : cases) {
    std::ostringstream arguments;
    arguments << config << " --set '" << c.set << "'";
    const Result r = run_cli(dir, arguments.str());
    EXPECT_NE(r.status, 0) << c.set;
    EXPECT_EQ(std::count(r.stderr_text.begin(), r.stderr_text.end(), '\n'), 1) << r.stderr_text;
    EXPECT_EQ(r.stderr_text.rfind("rve_generator: error: ", 0), 0u) << r.stderr_text;
    EXPECT_NE(r.stderr_text.find(c.expected), std::string::npos) << r.stderr_text;
    EXPECT_EQ(bytes_of(out), before) << c.set;
  }
  // Missing file and --help.
  EXPECT_NE(run_cli(dir, "no_such.json").status, 0);
  EXPECT_EQ(run_cli(dir, "--help").status, 0);
  for (const auto& entry : fs::directory_iterator(dir / "rves"))
    EXPECT_EQ(entry.path().filename(), "cubic_5x5.h5") << "left behind: " << entry.path();
}

}  // namespace
}  // namespace polargrain::rve
