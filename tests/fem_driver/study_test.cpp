// `fem_driver study` end to end (docs/fem/compare_study.md §5) on the README's reduced config
// (configs/studies/fig6_reduced.json: the five cubic 5 x 5 radii, both RVE boundary modes,
// live DEM + both lookups) with the mesh cut to 12 x 8 elements so that the test stays a
// few seconds also under ASan (the README's 48 x 32 run takes ~20 s in Release on 2 busy
// cores; the 12 x 8 mesh changes Kc by ~0.01, which no check below depends on). Checks the
// artefacts, not our own summaries alone: the CSV (read here and by /usr/bin/python3's csv
// module), table1.json, the PNG's signature, the cases' report.json. Then a rerun into the
// same folders on a plate 20 m wide computes no RVE job and puts the isotropic lookup within
// 1 % of the infinite-plate closed form (tests/fem_driver/hole_closed_form.hpp, independent
// of the library's fem_driver/problems/hole_closed_form.hpp, which is checked against it here too).
// Then a study that fails at its last output leaves the previous one untouched.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include <spdlog/fmt/fmt.h>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem_driver/problems/hole_closed_form.hpp"
#include "fem_driver/study/study_config.hpp"
#include "fem_driver/study/study_report.hpp"
#include "hole_closed_form.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;
const fs::path binary = fs::path(POLARGRAIN_BINARY_DIR) / "bin/fem_driver";
const fs::path source = POLARGRAIN_SOURCE_DIR;
const fs::path reduced = source / "configs/studies/fig6_reduced.json";

struct CliRun {
  int status;
  std::string out, err;
};

std::string text_of(const fs::path& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

CliRun run(const std::string& arguments, const fs::path& dir, const std::string& log_level = "warn") {
  fs::create_directories(dir);
  const std::string command = binary.string() + " " + arguments + " --log-level " + log_level + " > " +
                              (dir / "stdout.txt").string() + " 2> " + (dir / "stderr.txt").string();
  const int status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, text_of(dir / "stdout.txt"), text_of(dir / "stderr.txt")};
}

nlohmann::json json_of(const fs::path& path) { return nlohmann::json::parse(std::ifstream(path)); }

struct TempDir {
  fs::path dir = fs::temp_directory_path() / ("polargrain_study_" + std::to_string(::getpid()));
  TempDir() {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  ~TempDir() { fs::remove_all(dir); }
};

// The CSV parsed by header names (the writer is ours; the Python check below is not).
std::vector<std::map<std::string, std::string>> read_csv(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  const auto split = [](const std::string& s) {
    std::vector<std::string> out;
    std::stringstream ss(s);
    for (std::string cell; std::getline(ss, cell, ',');) out.push_back(cell);
    return out;
  };
  const auto header = split(line);
  std::vector<std::map<std::string, std::string>> rows;
  while (std::getline(in, line)) {
    const auto cells = split(line);
    EXPECT_EQ(cells.size(), header.size()) << line;
    std::map<std::string, std::string> row;
    for (std::size_t i = 0; i < std::min(cells.size(), header.size()); ++i) row[header[i]] = cells[i];
    rows.push_back(row);
  }
  return rows;
}

double number(const std::map<std::string, std::string>& row, const std::string& key) { return std::stod(row.at(key)); }

using Rows = std::vector<std::map<std::string, std::string>>;

/// Rows of one mode and boundary, sorted by r/l.
Rows select(const Rows& rows, const std::string& mode, const std::string& boundary) {
  Rows out;
  for (const auto& r : rows)
    if (r.at("mode") == mode && r.at("boundary") == boundary) out.push_back(r);
  std::sort(out.begin(), out.end(),
            [](const auto& a, const auto& b) { return number(a, "r_over_l") < number(b, "r_over_l"); });
  return out;
}

const std::string tiny_mesh =
    " --set problem.mesh.n_radial=12 --set problem.mesh.n_circumferential=8 --set problem.mesh.radial_growth=1.2";

TEST(Study, ReducedStudyEndToEndAndRerunReusesTheDatabase) {
  TempDir t;
  const fs::path out = t.dir / "study", db = t.dir / "db";
  const std::string where = " --set output.dir=" + out.string() + " --set database=" + db.string();
  const CliRun first = run("study " + reduced.string() + where + tiny_mesh, t.dir / "run1", "info");
  ASSERT_EQ(first.status, 0) << first.err;
  // Where the report and plot are; one progress line per stage and case (info level).
  EXPECT_NE(first.out.find("report: " + (out / "report.md").string()), std::string::npos) << first.out;
  EXPECT_NE(first.out.find("plot:   " + (out / "kc_vs_rl.png").string()), std::string::npos) << first.out;
  EXPECT_NE(first.err.find("study: identify: 10 job(s): 10 computed, 0 reused"), std::string::npos) << first.err;
  EXPECT_NE(first.err.find("study: case 10/10 R0.001_affine"), std::string::npos) << first.err;
  EXPECT_EQ(first.err.find("compare: mode"), std::string::npos) << "inner tools' info lines leak:\n" << first.err;

  const nlohmann::json study = json_of(out / "study.json");
  EXPECT_TRUE(study["converged"].get<bool>());
  EXPECT_EQ(study["jobs_total"], 10);
  EXPECT_EQ(study["jobs_run"], 10);
  EXPECT_EQ(study["jobs_reused"], 0);
  ASSERT_EQ(study["cases"].size(), 10u);
  for (const auto& c : study["cases"]) {
    EXPECT_TRUE(c["converged"].get<bool>()) << c["label"];
    const nlohmann::json report = json_of(out / c["report"].get<std::string>());
    for (const auto& [mode, m] : report["modes"].items()) {
      EXPECT_TRUE(m["converged"].get<bool>()) << c["label"] << " " << mode;
      EXPECT_TRUE(fs::exists(out / "cases" / c["label"].get<std::string>() / mode / "solution.pvd")) << mode;
    }
  }

  // Table 1: both boundary modes for every radius; nu and N the same for all radii and l
  // proportional to R (the RVEs are scaled copies; measured spreads ~1e-15).
  const nlohmann::json table1 = json_of(out / "table1.json");
  EXPECT_DOUBLE_EQ(table1["paper_table1"]["N"].get<double>(), 0.362);
  std::map<std::string, std::vector<nlohmann::json>> by_boundary;
  for (const auto& s : table1["identified"]) by_boundary[s["boundary"].get<std::string>()].push_back(s);
  ASSERT_EQ(by_boundary.size(), 2u);
  for (const auto& [boundary, sets] : by_boundary) {
    ASSERT_EQ(sets.size(), 5u) << boundary;
    std::vector<double> radii;
    for (const auto& s : sets) {
      radii.push_back(s["R"].get<double>());
      EXPECT_NEAR(s["nu"].get<double>(), sets[0]["nu"].get<double>(), 1e-12) << boundary;
      EXPECT_NEAR(s["N"].get<double>(), sets[0]["N"].get<double>(), 1e-12) << boundary;
      EXPECT_NEAR(s["l"].get<double>() / s["R"].get<double>(), sets[0]["l"].get<double>() / sets[0]["R"].get<double>(),
                  1e-12 * sets[0]["l_over_R"].get<double>())
          << boundary;
    }
    std::sort(radii.begin(), radii.end());
    const std::vector<double> expected = {0.001, 0.005, 0.01, 0.05, 0.1};
    for (std::size_t i = 0; i < 5; ++i) EXPECT_NEAR(radii[i], expected[i], 1e-12 * expected[i]);
  }
  // The affine N is Table 1's (docs/identification.md §4), the relaxed one is not.
  EXPECT_NEAR(by_boundary["affine"][0]["N"].get<double>(), 0.3628, 5e-4);
  EXPECT_LT(by_boundary["relaxed"][0]["N"].get<double>(), 0.25);
  // The readings of configs/identification/table1.json at R = 0.05 m: 2 boundaries x 2 forms
  // on the second-order map + 2 on the rotation-only map; the relaxed rotation-only couple
  // modulus is Table 1's within 5 % (docs/identification.md §4: -4.7 %), and every reading
  // has the same first-order block as the database's set of its boundary.
  ASSERT_EQ(table1["readings"].size(), 6u);
  for (const auto& reading : table1["readings"]) {
    ASSERT_TRUE(reading["converged"].get<bool>());
    const auto& set = by_boundary[reading["boundary"].get<std::string>()][1];  // R = 0.05
    EXPECT_NEAR(reading["kappa"].get<double>(), set["kappa"].get<double>(), 1e-9 * set["kappa"].get<double>());
    if (reading["boundary"] == "relaxed" && reading["curvature_map"] == "rotation_only") {
      EXPECT_NEAR(reading["gamma"].get<double>() / 1.163e7, 1.0, 0.05);
    }
  }

  // The CSV: contract header, one row per radius, boundary and mode.
  const std::string header = text_of(out / "kc_vs_rl.csv").substr(0, text_of(out / "kc_vs_rl.csv").find('\n'));
  EXPECT_EQ(header.rfind("mode,R,l,r_over_l,nu,N,Kc,Kc_closed_form,iterations,wall_seconds", 0), 0u) << header;
  const Rows rows = read_csv(out / "kc_vs_rl.csv");
  ASSERT_EQ(rows.size(), 30u);
  for (const std::string boundary : {"relaxed", "affine"}) {
    const Rows dem = select(rows, "dem", boundary), full = select(rows, "database_full", boundary),
               iso = select(rows, "database_isotropic", boundary);
    ASSERT_EQ(dem.size(), 5u);
    ASSERT_EQ(full.size(), 5u);
    ASSERT_EQ(iso.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
      EXPECT_EQ(dem[i].at("converged"), "true");
      // The closed-form column is the closed form of the row's own isotropic set.
      EXPECT_NEAR(number(iso[i], "Kc_closed_form"),
                  testing::closed_form_hole_kc(number(iso[i], "nu"), number(iso[i], "N"), number(iso[i], "l"), 0.05),
                  1e-12);
      EXPECT_NEAR(number(iso[i], "r_over_l"), 0.05 / number(iso[i], "l"), 1e-12 * number(iso[i], "r_over_l"));
      // Lookup of the full D and live DEM: the same linear response (solver tolerance 1e-8).
      EXPECT_NEAR(number(full[i], "Kc"), number(dem[i], "Kc"), 1e-6) << boundary << " R " << dem[i].at("R");
      EXPECT_LE(std::stoi(dem[i].at("iterations")), 2);
      if (i == 0) continue;
      // Kc grows with r/l in every mode ...
      for (const Rows* mode : {&dem, &full, &iso})
        EXPECT_GT(number((*mode)[i], "Kc"), number((*mode)[i - 1], "Kc")) << boundary << " " << (*mode)[i].at("mode");
    }
    // ... toward the classical 3: the live (= full) values on the 1 m plate get closer to it.
    // (The isotropic lookup passes 3 on this plate, whose finite width adds +0.088 in the
    // classical limit, docs/fem/formulation_mesh_solvers.md §8.3: its approach to 3 is checked on the wide plate.)
    EXPECT_LT(std::abs(3.0 - number(dem.back(), "Kc")), std::abs(3.0 - number(dem.front(), "Kc")) - 0.05) << boundary;
  }

  // The isotropic lookup equals micropolar_elastic fed the same moduli, on the same problem
  // (configs/fem/hole_elastic.json has the study's plate, supports and load).
  for (const auto& s : {by_boundary["relaxed"][1], by_boundary["affine"][4]}) {
    const std::string label = fmt::format("R{:g}_{}", s["R"].get<double>(), s["boundary"].get<std::string>());
    const nlohmann::json material = {{"model", "micropolar_elastic"},
                                     {"lambda", s["lambda"]},
                                     {"mu", s["mu"]},
                                     {"kappa", s["kappa"]},
                                     {"gamma", s["gamma"]}};
    const fs::path dir = t.dir / ("elastic_" + label);
    const CliRun elastic = run((source / "configs/fem/hole_elastic.json").string() +
                                   " --set 'material=" + material.dump() +
                                   "' --set solver.tolerance=1e-8 --set mesh.n_radial=12 --set mesh.n_circumferential=8"
                                   " --set mesh.radial_growth=1.2 --set output.hdf5=false --set output.dir=" +
                                   dir.string(),
                               t.dir / "elastic_run");
    ASSERT_EQ(elastic.status, 0) << elastic.err;
    const double kc_elastic = json_of(dir / "summary.json")["Kc"].get<double>();
    const double kc_lookup =
        json_of(out / "cases" / label / "report.json")["modes"]["database_isotropic"]["Kc"].get<double>();
    EXPECT_NEAR(kc_lookup, kc_elastic, 1e-10 * kc_elastic) << label;
  }

  // The plot exists and is a PNG; the CSV is read by Python's csv module.
  const std::string png = text_of(out / "kc_vs_rl.png");
  ASSERT_GT(png.size(), 1000u);
  EXPECT_EQ(png.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8));
  std::ofstream(t.dir / "check.py")
      << "import csv, math, sys\n"
         "rows = list(csv.DictReader(open(sys.argv[1], newline='')))\n"
         "assert len(rows) == 30, len(rows)\n"
         "assert {r['mode'] for r in rows} == {'dem', 'database_full', 'database_isotropic'}\n"
         "assert {r['boundary'] for r in rows} == {'relaxed', 'affine'}\n"
         "assert all(r['converged'] == 'true' for r in rows)\n"
         "for r in rows:\n"
         "    for k in ('R', 'l', 'r_over_l', 'nu', 'N', 'Kc', 'Kc_closed_form', 'wall_seconds'):\n"
         "        assert math.isfinite(float(r[k])), (k, r)\n"
         "    assert 2.0 < float(r['Kc']) < 3.5 and 2.0 < float(r['Kc_closed_form']) < 3.0, r\n";
  EXPECT_EQ(std::system(
                ("/usr/bin/python3 " + (t.dir / "check.py").string() + " " + (out / "kc_vs_rl.csv").string()).c_str()),
            0);
  const std::string report = text_of(out / "report.md");
  EXPECT_NE(report.find("**10 computed, 0 reused**"), std::string::npos);
  EXPECT_NE(report.find("(kc_vs_rl.png)"), std::string::npos);
  EXPECT_NE(report.find("cases/R0.05_relaxed/dem/solution.pvd"), std::string::npos);

  // Rerun into the same folders on a plate 20 m wide (half-width 200 r; the 30 x 12 mesh of
  // docs/fem/formulation_mesh_solvers.md §8.4 is within 0.4 % there), isotropic lookup only: the RVE file and
  // every identification job are reused, and the isotropic Kc lies within 1 % of the
  // infinite-plate closed form of its set and approaches 3 as r/l grows.
  const CliRun second = run("study " + reduced.string() + where +
                                " --set problem.mesh.half_width=10 --set problem.mesh.n_radial=30"
                                " --set problem.mesh.n_circumferential=12 --set problem.mesh.radial_growth=1.25"
                                " --set 'modes=[\"database_isotropic\"]'",
                            t.dir / "run2");
  ASSERT_EQ(second.status, 0) << second.err;
  const nlohmann::json again = json_of(out / "study.json");
  EXPECT_EQ(again["jobs_run"], 0);
  EXPECT_EQ(again["jobs_reused"], 10);
  EXPECT_TRUE(again["rve_file_reused"].get<bool>());
  EXPECT_NE(text_of(out / "report.md").find("**0 computed, 10 reused**"), std::string::npos);
  const Rows wide = read_csv(out / "kc_vs_rl.csv");
  ASSERT_EQ(wide.size(), 10u);
  for (const std::string boundary : {"relaxed", "affine"}) {
    const Rows iso = select(wide, "database_isotropic", boundary);
    ASSERT_EQ(iso.size(), 5u);
    for (std::size_t i = 0; i < 5; ++i) {
      const double closed = testing::closed_form_hole_kc(number(iso[i], "nu"), number(iso[i], "N"), number(iso[i], "l"),
                                                         0.05);
      EXPECT_NEAR(number(iso[i], "Kc") / closed, 1.0, 0.01) << boundary << " R " << iso[i].at("R");
      if (i > 0) {
        EXPECT_LT(std::abs(3.0 - number(iso[i], "Kc")), std::abs(3.0 - number(iso[i - 1], "Kc"))) << boundary;
      }
    }
    EXPECT_LT(std::abs(3.0 - number(iso.back(), "Kc")), 0.01) << boundary;  // r/l = 40: classical within 0.3 %
  }

  // A study that fails after its cases ran (here the plot script exits 3) leaves the previous
  // study's outputs byte for byte and its cases folder as it was; its own outputs, marked
  // failed, are in failed/, and no staging folder is left.
  const auto listing = [](const fs::path& dir) {
    std::vector<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir)) names.push_back(fs::relative(e.path(), dir).string());
    std::sort(names.begin(), names.end());
    return names;
  };
  const std::vector<std::string> before = listing(out / "cases");
  std::map<std::string, std::string> kept;
  for (const char* name : {"study.json", "report.md", "kc_vs_rl.csv", "table1.json"}) kept[name] = text_of(out / name);
  std::ofstream(t.dir / "failing_plot.py") << "import sys\nsys.exit(3)\n";
  const CliRun failing = run("study " + reduced.string() + where + tiny_mesh + " --set 'modes=[\"database_full\"]'" +
                                 " --set plot.script=" + (t.dir / "failing_plot.py").string(),
                             t.dir / "run3");
  EXPECT_EQ(failing.status, 1) << failing.err;
  EXPECT_NE(failing.err.find("failing_plot.py"), std::string::npos) << failing.err;
  for (const auto& [name, text] : kept)
    EXPECT_EQ(text_of(out / name), text) << name << " was touched by the failed study";
  EXPECT_EQ(listing(out / "cases"), before);
  const nlohmann::json failed = json_of(out / "failed/study.json");
  EXPECT_FALSE(failed["converged"].get<bool>());
  EXPECT_NE(failed["error"].get<std::string>().find("failing_plot.py"), std::string::npos) << failed.dump();
  EXPECT_TRUE(fs::exists(out / "failed/cases/R0.05_relaxed/database_full/summary.json"));
  for (const auto& e : fs::directory_iterator(out))
    EXPECT_NE(e.path().filename().string().rfind(".staging-", 0), 0u) << e.path();
  for (const auto& e : fs::directory_iterator(t.dir))  // the staging folder is beside out/
    EXPECT_NE(e.path().filename().string().rfind(".study.", 0), 0u) << e.path();

  // The next successful study replaces the outputs and removes failed/.
  const CliRun again_ok = run("study " + reduced.string() + where + tiny_mesh + " --set 'modes=[\"database_full\"]'",
                              t.dir / "run4");
  ASSERT_EQ(again_ok.status, 0) << again_ok.err;
  EXPECT_FALSE(fs::exists(out / "failed"));
  EXPECT_TRUE(fs::exists(out / "cases/R0.05_relaxed/database_full/summary.json"));
  EXPECT_FALSE(fs::exists(out / "cases/R0.05_relaxed/database_isotropic"))
      << "the older study's cases are replaced as a whole";
  for (const auto& e : fs::directory_iterator(t.dir))
    EXPECT_NE(e.path().filename().string().rfind(".study.", 0), 0u) << e.path();
}

// The library's closed form (what the study writes) against the tests' own copy and its limits.
// Every scalar probe of the problem reaches study.json (per case and mode) and report.md (a
// column each, Kc aside: it has the Kc table), on a result made by hand.
TEST(Study, ReportsEveryProbeOfTheProblem) {
  StudyResult r;
  r.config.name = "probes";
  r.config.file = "probes.json";
  r.config.boundaries = {"relaxed"};
  r.config.modes = {"database_full", "database_isotropic"};
  r.config.hole_radius = 0.05;
  r.config.half_width = 0.5;
  StudyCase sc;
  sc.label = "R0.05_relaxed";
  sc.boundary = "relaxed";
  sc.grain_radius = 0.05;
  sc.converged = true;
  sc.report = nlohmann::json::object();
  r.cases.push_back(sc);
  for (const std::string& mode : r.config.modes) {
    KcRow row{.mode = mode,
              .boundary = "relaxed",
              .case_label = sc.label,
              .grain_radius = 0.05,
              .l = 0.03,
              .r_over_l = 0.05 / 0.03,
              .nu = 0.2,
              .N = 0.3,
              .Kc = 2.5,
              .Kc_closed_form = 2.4,
              .converged = true};
    row.probe_values = {{"Kc", 2.5}, {"hole_side.sigma22", mode == "database_full" ? -0.75e6 : -0.8e6}};
    r.rows.push_back(row);
  }
  const fs::path dir = fs::temp_directory_path() / "polargrain_study_probes";
  fs::remove_all(dir);
  fs::create_directories(dir);
  write_study_report(r, dir);
  const nlohmann::json study = json_of(dir / "study.json");
  ASSERT_EQ(study["cases"].size(), 1u);
  EXPECT_EQ(study["cases"][0]["probes"]["database_full"]["hole_side.sigma22"], -0.75e6);
  EXPECT_EQ(study["cases"][0]["probes"]["database_isotropic"]["Kc"], 2.5);
  const std::string report = text_of(dir / "report.md");
  EXPECT_NE(report.find("## Probes"), std::string::npos) << report;
  EXPECT_NE(report.find("| case | mode | hole_side.sigma22 |"), std::string::npos) << report;
  EXPECT_NE(report.find("| R0.05_relaxed | database_isotropic | -800000 |"), std::string::npos) << report;
  fs::remove_all(dir);
}

TEST(Study, ClosedFormOfTheLibraryMatchesTheTestsAndItsLimits) {
  for (double nu : {0.0, 0.235, 0.45})
    for (double N : {0.05, 0.362, 0.9})
      for (double r_over_l : {0.01, 0.5, 1.39, 10.0, 300.0}) {
        const double l = 0.05 / r_over_l;
        EXPECT_NEAR(hole_kc_closed_form({1e9, nu, N, l}, 0.05), testing::closed_form_hole_kc(nu, N, l, 0.05), 1e-13)
            << nu << " " << N << " " << r_over_l;
      }
  // x = rN/l -> 0: F -> 2(1 - nu)N^2 (2x K0/K1 ~ -2x^2 ln x -> 0); x -> infinity: 3.
  const double nu = 0.235, N = 0.362, F0 = 2 * (1 - nu) * N * N;
  EXPECT_NEAR(hole_kc_closed_form({1e9, nu, N, 1e6}, 0.05), (3 + F0) / (1 + F0), 1e-6);
  EXPECT_NEAR(hole_kc_closed_form({1e9, nu, N, 1e-7}, 0.05), 3.0, 1e-6);
  EXPECT_NEAR(hole_kc_closed_form({1e9, nu, 1e-4, 0.01}, 0.05), 3.0, 1e-7);
  EXPECT_THROW(hole_kc_closed_form({1e9, nu, 0.0, 0.01}, 0.05), Error);
  EXPECT_THROW(hole_kc_closed_form({1e9, nu, N, 0.01}, -1.0), Error);
}

// The full-resolution config is the reduced one on a nested refinement of its mesh (each
// element cut into 4 x 4: n x 4, growth^(1/4)), so README's "one config away" holds.
TEST(Study, FullConfigIsTheReducedOneOnFourTimesFinerMeshes) {
  const StudyConfig small = parse_study_config(load_config(reduced));
  const StudyConfig full = parse_study_config(load_config(source / "configs/studies/fig6_kc_vs_rl.json"));
  EXPECT_EQ(full.generator, small.generator);
  EXPECT_EQ(full.campaign, small.campaign);
  EXPECT_EQ(full.database, small.database);
  EXPECT_EQ(full.boundaries, small.boundaries);
  EXPECT_EQ(full.modes, small.modes);
  EXPECT_EQ(full.hole_radius, 0.05);
  nlohmann::json a = small.problem, b = full.problem;
  EXPECT_EQ(b["mesh"]["n_radial"].get<int>(), 4 * a["mesh"]["n_radial"].get<int>());
  EXPECT_EQ(b["mesh"]["n_circumferential"].get<int>(), 4 * a["mesh"]["n_circumferential"].get<int>());
  EXPECT_NEAR(b["mesh"]["radial_growth"].get<double>(), std::pow(a["mesh"]["radial_growth"].get<double>(), 0.25), 1e-4);
  for (const char* key : {"n_radial", "n_circumferential", "radial_growth"}) {
    a["mesh"].erase(key);
    b["mesh"].erase(key);
  }
  EXPECT_EQ(a, b);
  // The same problem as the paper's example configs (configs/fem/hole_compare.json).
  const nlohmann::json compare = load_config(source / "configs/fem/hole_compare.json").resolved();
  for (const char* key : {"boundary_conditions", "loading", "solver"})
    EXPECT_EQ(small.problem[key], compare[key]) << key;
  EXPECT_EQ(small.problem["mesh"], compare["mesh"]);
}

// Bad input: one line naming the file and key, exit 1, before anything runs (no output folder).
TEST(Study, BadInputIsOneLineNamingTheKey) {
  TempDir t;
  const fs::path out = t.dir / "never";
  const std::string base = "study " + reduced.string() + " --set output.dir=" + out.string() +
                           " --set database=" + (t.dir / "db").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {" --set plot.python=/nonexistent/python3", "plot.python: no Python interpreter /nonexistent/python3"},
      {" --set colour=1", "colour"},
      {" --set 'boundaries=[\"sideways\"]'", "boundaries[0]: 'sideways' is not one of relaxed, affine"},
      {" --set 'modes=[]'", "modes: must list at least one entry"},
      {" --set 'problem.material={\"model\":\"dem\"}'", "problem.material: is set by the study"},
      {" --set problem.mesh.n_radial=-3", "mesh.n_radial"},
      {" --set problem.mesh.generator=rectangle", "problem.mesh: the study needs generator \"plate_with_hole\" or \"stepped_hole_plate\""},
      {" --set generator=missing.json", "generator: no such rve_generator config"},
      // the DNS study's keys: a stepped mesh's grain_radius is the study's, a section gives
      // one extent, meshes replace problem.mesh
      {" --set 'meshes={\"s\":{\"generator\":\"stepped_hole_plate\",\"half_width\":0.5,\"hole_radius\":0.05,"
       "\"grain_radius\":0.01}}' --set problem.mesh=null",
       "meshes.s.grain_radius: is set by the study to each case's grain radius R"},
      {" --set 'sections=[{\"name\":\"a\",\"cells\":1,\"width\":0.02}]'", "sections[0]: give exactly one of cells"},
      {" --set 'meshes={\"c\":{}}'", "problem.mesh: the study's `meshes` replace it"},
      // validated before rves.h5 is written: a campaign without a job the boundaries need, and
      // typos in the generator and the campaign the study refers to
      {" --set campaign=" + (t.dir / "relaxed_only.json").string(),
       "boundaries: 'affine' needs a perturbation job with that boundary in"},
      {" --set generator=" + (t.dir / "generator_typo.json").string(), "generator_typo.json: colour: unknown key"},
      {" --set campaign=" + (t.dir / "campaign_typo.json").string(), "campaign_typo.json: jobs[0].colour: unknown key"},
      {" --set table1_readings=" + (t.dir / "readings_bad.json").string(),
       "readings_bad.json: delta: must be > 0, got -1"},
  };
  std::ofstream(t.dir / "readings_bad.json") << R"({"boundaries": ["relaxed"], "delta": -1})";
  const std::string campaign = R"({"database": "db", "rves": [{"file": "none.h5"}], "jobs": [JOB]})";
  auto with_job = [&](const std::string& job) {
    std::string text = campaign;
    return text.replace(text.find("JOB"), 3, job);
  };
  std::ofstream(t.dir / "relaxed_only.json") << with_job(R"({"type": "perturbation", "boundary": "relaxed"})");
  std::ofstream(t.dir / "campaign_typo.json") << with_job(R"({"type": "perturbation", "colour": 1})");
  nlohmann::json generator = nlohmann::json::parse(std::ifstream(source / "configs/rve/cubic_series.json"));
  generator["colour"] = 1;
  std::ofstream(t.dir / "generator_typo.json") << generator.dump();
  for (const auto& [arguments, message] : cases) {
    const CliRun r = run(base + arguments, t.dir / "bad");
    EXPECT_EQ(r.status, 1) << arguments;
    EXPECT_NE(r.err.find(message), std::string::npos) << arguments << ": " << r.err;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << arguments << ": " << r.err;
    EXPECT_FALSE(fs::exists(out)) << arguments;
  }
}

}  // namespace
}  // namespace polargrain::fem_driver
