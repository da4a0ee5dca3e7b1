// `fem_driver study` with a dns mode (docs/fem/compare_study.md §5.1): the shipped
// configs/studies/dns_vs_continuum.json reduced to R = 0.01 and 0.005, the periodic boundary
// only and coarse meshes (about 4 s Release). Checks what can fail: the DNS column is there in
// every case, report and CSV; the ligament above the stepped hole (and the circular one where
// its top is a cell face) carries t W in the DNS and in both continua; the periodic cell's
// full D gives the DNS's apparent modulus within 1.5 % (measured +0.4 … +0.9 %; the relaxed
// RVE's D is 24 % low) on both holes; the DNS of a radius is the same specimen on both holes.
// And a study over an ensemble of random realizations reports their moduli's mean and 95 %
// confidence interval.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include <spdlog/fmt/fmt.h>

#include "core/config.hpp"
#include "fem_driver/study/study.hpp"

namespace polargrain::fem_driver {
namespace study_dns_test {  // named, not anonymous: a unity build joins files

namespace fs = std::filesystem;

constexpr double traction = 1e6, half_width = 0.5;

std::string file_text(const fs::path& path) {
  std::stringstream s;
  s << std::ifstream(path).rdbuf();
  return s.str();
}

struct ReducedDnsStudy : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("polargrain_study_dns_" + std::to_string(::getpid()));
  void SetUp() override {
    fs::remove_all(dir);
    fs::create_directories(dir);
  }
  void TearDown() override { fs::remove_all(dir); }

  // The shipped study with two radii, one boundary and coarse meshes, into `dir`.
  StudyResult run(const std::string& boundary = "periodic") {
    const fs::path source = POLARGRAIN_SOURCE_DIR;
    nlohmann::json generator = load_config(source / "configs/rve/cubic_dns_series.json").resolved();
    generator["scaling"]["mean_radii"] = {0.01, 0.005};
    std::ofstream(dir / "generator.json") << generator.dump(2);
    const ConfigDocument shipped = load_config(source / "configs/studies/dns_vs_continuum.json");
    nlohmann::json c = shipped.resolved();
    c["output"]["dir"] = (dir / "study").string();
    c["database"] = (dir / "database").string();
    c["generator"] = (dir / "generator.json").string();
    c["boundaries"] = {boundary};
    c["meshes"]["circular"].update({{"n_radial", 24}, {"n_circumferential", 16}, {"radial_growth", 1.2}});
    c["meshes"]["stepped"]["subdivisions"] = 1;
    return run_study(ConfigDocument(shipped.file(), c));
  }
};

const KcRow& row_of(const StudyResult& r, double R, const std::string& hole, const std::string& mode) {
  for (const KcRow& row : r.rows)
    if (row.grain_radius == R && row.hole == hole && row.mode == mode) return row;
  throw std::runtime_error("no row " + hole + " " + mode);
}

double probe(const StudyResult& r, double R, const std::string& hole, const std::string& mode,
             const std::string& column) {
  const nlohmann::json& v = row_of(r, R, hole, mode).probe_values[column];
  EXPECT_TRUE(v.is_number()) << hole << " " << mode << " " << column;
  return v.is_number() ? v.get<double>() : NAN;
}

TEST_F(ReducedDnsStudy, DnsBesideTheContinuaOnBothHoles) {
  const StudyResult r = run();
  ASSERT_TRUE(r.converged());
  ASSERT_EQ(r.cases.size(), 4u);  // 2 radii x 1 boundary x 2 meshes
  for (const StudyCase& sc : r.cases) {
    // The sections start on a cell face: the stepped outline's top (0.04 at R = 0.01, the DNS's
    // too) or the circular hole's first face at or above r.
    const double top = sc.grain_radius == 0.01 ? (sc.hole == "stepped" ? 0.04 : 0.06) : 0.05;
    EXPECT_NEAR(sc.hole_top, top, 1e-12) << sc.label;
    EXPECT_EQ(sc.report["modes"]["dns"]["material"]["model"], "dns") << sc.label;
    EXPECT_TRUE(fs::exists(dir / "study/cases" / sc.label / "dns/summary.json")) << sc.label;
    // The ligament [top, W] carries t W wherever nothing lies between the hole and `top`.
    if (sc.hole == "stepped" || sc.grain_radius == 0.005) {
      const double expected = traction * half_width / (half_width - top);
      for (const char* mode : {"dns", "database_full", "database_isotropic"})
        EXPECT_NEAR(probe(r, sc.grain_radius, sc.hole, mode, "ligament"), expected,
                    (std::string(mode) == "dns" ? 1e-6 : 1e-3) * expected)
            << sc.label << " " << mode;
    }
    // The periodic cell's full D gives the plate's stiffness; the DNS of a radius is the same
    // specimen on both holes (only the sections differ).
    const double dns = probe(r, sc.grain_radius, sc.hole, "dns", "apparent_modulus");
    EXPECT_NEAR(probe(r, sc.grain_radius, sc.hole, "database_full", "apparent_modulus"), dns, 0.015 * dns) << sc.label;
    EXPECT_EQ(dns, probe(r, sc.grain_radius, sc.hole == "stepped" ? "circular" : "stepped", "dns", "apparent_modulus"));
    EXPECT_TRUE(std::isnan(row_of(r, sc.grain_radius, sc.hole, "dns").Kc));  // no nodal Kc in a DNS
  }
  // Kc(2R) is the first cell's section: one cell of 2R above the top, so at R = 0.01 it is Kc(0.02).
  EXPECT_EQ(probe(r, 0.01, "stepped", "dns", "Kc_2R"), probe(r, 0.01, "stepped", "dns", "Kc_0.02"));
  EXPECT_NE(probe(r, 0.005, "stepped", "dns", "Kc_2R"), probe(r, 0.005, "stepped", "dns", "Kc_0.02"));

  const fs::path out = dir / "study";
  const std::string report = file_text(out / "report.md");
  EXPECT_NE(report.find("## The DNS against the continua"), std::string::npos);
  EXPECT_NE(report.find("### apparent_modulus — stepped hole"), std::string::npos);
  EXPECT_NE(report.find("| R [m] | from [m] | DNS | database_full periodic | database_isotropic periodic |"),
            std::string::npos);
  const std::string csv = file_text(out / "probes_vs_R.csv");
  EXPECT_EQ(csv.rfind("hole,R,boundary,mode,l,sections_from,probe,value,dns,relative\n", 0), 0u);
  EXPECT_NE(csv.find("stepped,0.01,periodic,dns,"), std::string::npos);
  EXPECT_EQ(file_text(out / "probes_vs_R.png").substr(1, 3), "PNG");
  const nlohmann::json study = nlohmann::json::parse(std::ifstream(out / "study.json"));
  EXPECT_GT(study["timings"]["dns_seconds"].get<double>(), 0.0);
  EXPECT_TRUE(study["cases"][0]["probes"]["dns"]["ligament"].is_number());
}

// A generator sweeping packing.seed (three 60-grain random packings, what a campaign's
// `realizations: 3` makes) is an ensemble: the report shows each modulus's mean and 95 %
// confidence interval over the realizations, recomputed here from the identified sets
// (t(0.975, 2) = 4.302653).
TEST_F(ReducedDnsStudy, EnsembleMeanAndConfidenceIntervalInTheReport) {
  const fs::path source = POLARGRAIN_SOURCE_DIR;
  nlohmann::json generator = load_config(source / "configs/rve/random_400.json").resolved();
  generator["packing"]["n_grains"] = 60;
  generator["sweep"] = {{"packing.seed", {1, 2, 3}}};
  std::ofstream(dir / "random.json") << generator.dump(2);
  const ConfigDocument shipped = load_config(source / "configs/studies/fig6_reduced.json");
  nlohmann::json c = shipped.resolved();
  c.erase("table1_readings");
  c["output"] = {{"dir", (dir / "study").string()}, {"vtu", false}};
  c["database"] = (dir / "database").string();
  c["generator"] = (dir / "random.json").string();
  c["boundaries"] = {"relaxed"};
  c["modes"] = {"database_full"};
  c["problem"]["mesh"].update({{"n_radial", 12}, {"n_circumferential", 8}, {"radial_growth", 1.3}});
  const StudyResult r = run_study(ConfigDocument(shipped.file(), c));
  ASSERT_TRUE(r.converged());
  ASSERT_EQ(r.cases.size(), 3u);  // every realization is a case
  ASSERT_EQ(r.ensembles.size(), 1u);
  const nlohmann::json& e = r.ensembles[0];
  EXPECT_EQ(e["boundary"], "relaxed");
  EXPECT_EQ(e["realizations"], 3u);
  std::vector<double> E;
  for (const IdentifiedSet& s : r.identified)
    if (s.moduli.boundary == "relaxed") E.push_back(s.moduli.engineering.E);
  ASSERT_EQ(E.size(), 3u);
  const double mean = (E[0] + E[1] + E[2]) / 3.0;
  double ss = 0.0;
  for (double x : E) ss += (x - mean) * (x - mean);
  const double half_width = 4.302653 * std::sqrt(ss / 2.0) / std::sqrt(3.0);
  ASSERT_GT(half_width, 1e-3 * mean);  // the realizations differ
  bool found = false;
  for (const nlohmann::json& m : e["moduli"])
    if (m["name"] == "E") {
      found = true;
      EXPECT_NEAR(m["mean"].get<double>(), mean, 1e-12 * mean);
      EXPECT_NEAR(m["half_width_95"].get<double>(), half_width, 1e-6 * half_width);
    }
  EXPECT_TRUE(found);
  const std::string report = file_text(dir / "study/report.md");
  EXPECT_NE(report.find("## Ensembles"), std::string::npos);
  EXPECT_NE(report.find("relaxed boundary: 3 realizations"), std::string::npos);
  EXPECT_NE(report.find(fmt::format("| E | 3 | {:.5g} ± {:.2g} |", mean, half_width)), std::string::npos) << report;
  const nlohmann::json study = nlohmann::json::parse(std::ifstream(dir / "study/study.json"));
  EXPECT_EQ(study["ensembles"].size(), 1u);
}

}  // namespace study_dns_test
}  // namespace polargrain::fem_driver
