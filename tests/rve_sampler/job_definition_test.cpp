// Job definitions and keys (rve_sampler/job_definition.hpp): the key hashes the normalized
// job (defaults filled, numbers as doubles, unit directions), so spellings of the same job
// share it and a real change does not; the low-discrepancy directions are unit vectors whose
// first and second moments are those of the uniform distribution on the sphere.
#include <gtest/gtest.h>

#include <cmath>

#include "core/config.hpp"
#include "core/error.hpp"
#include "database/job_key.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/lattice.hpp"
#include "rve_sampler/job_definition.hpp"
#include "rve_sampler/path_directions.hpp"

namespace polargrain::rve_sampler {
namespace {

rve_generator::Rve lattice() {
  return rve_generator::assemble_rve(rve_generator::square_lattice(0.05, 5, 5),
                                     {{"law", "linear_frictional"}, {"kn", 1e9}, {"ks", 5e8}, {"friction", 0.5}}, {});
}

std::vector<JobDefinition> jobs_of(const std::string& text) {
  const ConfigDocument doc = parse_config(text, "job.json");
  const JobSpec spec = read_job_spec(doc.root());
  doc.root().require_all_read();
  return expand(spec, lattice());
}

std::string key_of(const std::string& text, const dem::QuasiStaticOptions& solver = {}) {
  const auto jobs = jobs_of(text);
  EXPECT_EQ(jobs.size(), 1u);
  return job_key(lattice().key, jobs.at(0), solver);
}

std::string error_of(const std::string& text) {
  try {
    jobs_of(text);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

TEST(JobKey, SameJobSpelledDifferentlySharesTheKey) {
  const std::string key = key_of(R"({"type": "perturbation"})");
  EXPECT_EQ(key.size(), 64u);
  EXPECT_EQ(
      key_of(R"({"delta": 1e-6, "type": "perturbation", "boundary": "relaxed", "prestrain": [0, 0, 0, 0, 0, 0]})"),
      key);
  EXPECT_EQ(key_of(R"({"type": "perturbation", "delta": 0.000001})"), key);
  const std::string path = key_of(R"({"type": "paths", "directions": [[2, 0, 0, 0, 0, 0]], "amplitude": 1e-4})");
  EXPECT_EQ(key_of(R"({"type": "paths", "directions": [[1, 0, 0, 0, 0, 0]], "amplitude": 0.0001, "increments": 10,
                       "cycles": 0, "tangent": "auto", "length": 0.05, "boundary": "relaxed"})"),
            path);
}

TEST(JobKey, KeysOfStoredDatabasesFollowTheKeyVersion) {
  // configs/campaigns/identify_cubic_5x5.json's jobs (and one of its delta sweep). Under key
  // version 2 they are the keys the sampler stored them under (before the recipe moved to
  // database/job_key.hpp, and before version 3); version 3 changes them on purpose, so an
  // old database's jobs are recomputed, not reused (core/content_key.hpp).
  const std::string rve = "a47aeb2ca6c022dcb294412edb24a330141600778758969b16c8a3bc1cc14954";
  const PerturbationJob relaxed{}, affine{.boundary = RveBoundary::affine, .delta = 1e-5};
  EXPECT_EQ(database::job_content_key(rve, normalized_definition(relaxed), {}, 2),
            "cce4620b06409ea1fd441d5e5e231fa7a39513b1ba91ac8dafa63174e0db1ee5");
  EXPECT_EQ(database::job_content_key(rve, normalized_definition(affine), {}, 2),
            "722c0a3bf3b086a9761d857effe8231882a65f5781d0b8dde5ac6ee71a284e1d");
  ASSERT_EQ(job_key_version, 3);
  EXPECT_EQ(job_key(rve, relaxed, {}), "a841a02e0300b560c31dee9da7b8bc8f090336057df023f848be89de335beb8f");
  EXPECT_EQ(job_key(rve, affine, {}), "8b708e2065ff9a491ae8a1ab290e032e228282c9aff14c9f9e035ae1525faebf");
}

TEST(JobKey, PerturbationDefaultsAreTheDatabaseDefinition) {
  // What the catalog decodes from a default job is the default definition...
  const database::IdentificationDefinition defaults;
  EXPECT_EQ(database::IdentificationDefinition::from_job_definition(normalized_definition(PerturbationJob{}), "job"),
            defaults);
  const PerturbationJob affine{.boundary = RveBoundary::affine, .delta = 3e-6};
  const auto decoded = database::IdentificationDefinition::from_job_definition(normalized_definition(affine), "job");
  EXPECT_EQ(decoded.boundary, RveBoundary::affine);
  EXPECT_EQ(decoded.delta, 3e-6);
  // ... and the identification's own defaults are it too.
  const IdentificationOptions options;
  EXPECT_EQ(options.boundary, defaults.boundary);
  EXPECT_EQ(options.delta, defaults.delta);
  EXPECT_EQ(to_string(options.curvature_map), defaults.curvature_map);
  EXPECT_EQ(options.to_json()["couple_stress_form"], defaults.couple_stress_form);
}

TEST(JobKey, ARealChangeChangesTheKey) {
  const std::string key = key_of(R"({"type": "perturbation"})");
  EXPECT_NE(key_of(R"({"type": "perturbation", "delta": 2e-6})"), key);
  EXPECT_NE(key_of(R"({"type": "perturbation", "boundary": "affine"})"), key);
  EXPECT_NE(key_of(R"({"type": "perturbation", "prestrain": [1e-4, 0, 0, 0, 0, 0]})"), key);
  dem::QuasiStaticOptions tighter;
  tighter.tolerance = 1e-12;
  EXPECT_NE(key_of(R"({"type": "perturbation"})", tighter), key);
  const auto job = jobs_of(R"({"type": "perturbation"})").at(0);
  const rve_generator::Rve other = rve_generator::with_material(
      lattice(), {{"law", "linear_frictional"}, {"kn", 1.1e9}, {"ks", 5e8}, {"friction", 0.5}});
  EXPECT_NE(job_key(other.key, job, {}), key);
  const std::string path = key_of(R"({"type": "paths", "directions": [[1, 0, 0, 0, 0, 0]], "amplitude": 1e-4})");
  EXPECT_NE(key_of(R"({"type": "paths", "directions": [[1, 0, 0, 0, 0, 0]], "amplitude": 1e-4, "cycles": 1})"), path);
  EXPECT_NE(key_of(R"({"type": "paths", "directions": [[1, 0, 0, 0, 0, 0]], "amplitude": 1e-4, "length": 0.1})"), path);
}

TEST(JobSpec, PathsExpandToOneJobPerDirection) {
  const auto jobs = jobs_of(R"({"type": "paths", "n_directions": 5, "amplitude": 1e-4})");
  ASSERT_EQ(jobs.size(), 5u);
  const auto& first = std::get<PathJob>(jobs[0]);
  EXPECT_DOUBLE_EQ(first.length, 0.05);  // the RVE's mean radius by default
  EXPECT_NEAR(first.direction.norm(), 1.0, 1e-15);
  EXPECT_EQ(first.direction, halton_directions(5)[0]);
}

TEST(JobSpec, PeriodicPathsExpandWithTheirBoundary) {
  const auto jobs = jobs_of(R"({"type": "paths", "boundary": "periodic", "n_directions": 2, "amplitude": 1e-4})");
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(std::get<PathJob>(jobs[1]).boundary, RveBoundary::periodic);
}

TEST(JobSpec, BadEntriesGiveOneLineNamingTheKey) {
  EXPECT_EQ(error_of(R"({"type": "perturbation", "delta": -1})"), "job.json: delta: must be > 0, got -1");
  EXPECT_EQ(error_of(R"({"type": "relax"})"),
            "job.json: type: unknown value \"relax\" (expected one of: perturbation, paths)");
  EXPECT_EQ(error_of(R"({"type": "perturbation", "boundary": "mixed"})"),
            "job.json: boundary: unknown value \"mixed\" (expected one of: relaxed, affine, periodic)");
  EXPECT_EQ(error_of(R"({"type": "perturbation", "prestrain": [0, 0]})"),
            "job.json: prestrain: must have 6 entries, got 2");
  EXPECT_EQ(error_of(R"({"type": "paths", "amplitude": 1e-4})"),
            "job.json: directions: give exactly one of \"directions\" (a list of 6-vectors) or \"n_directions\"");
  EXPECT_EQ(error_of(R"({"type": "paths", "amplitude": 1e-4, "directions": [[0, 0, 0, 0, 0, 0]]})"),
            "job.json: directions[0]: must not be the zero vector");
  EXPECT_EQ(error_of(R"({"type": "paths", "amplitude": 1e-4, "n_directions": 2, "colour": 1})"),
            "job.json: colour: unknown key");
}

TEST(PathJob, LoadFactorsOfMonotonicAndCyclicPaths) {
  PathJob job;
  job.increments = 2;
  EXPECT_EQ(job.load_factors(), (std::vector<double>{0.5, 1.0}));
  job.cycles = 2;
  const std::vector<double> cycle{0.5, 1.0, 0.5, 0.0, -0.5, -1.0, -0.5, 0.0};
  std::vector<double> two = cycle;
  two.insert(two.end(), cycle.begin(), cycle.end());
  EXPECT_EQ(job.load_factors(), two);
}

TEST(PathJob, StrainScalesKappaByTheLength) {
  PathJob job;
  job.amplitude = 2e-3;
  job.length = 0.05;
  job.direction << 0.6, 0, 0, 0, 0.8, 0;
  const GeneralizedStrain E = job.strain_at(0.5);
  EXPECT_DOUBLE_EQ(E.gamma11(), 0.5 * 2e-3 * 0.6);
  EXPECT_DOUBLE_EQ(E.kappa31(), 0.5 * 2e-3 * 0.8 / 0.05);
  EXPECT_EQ(E.gamma33(), 0.0);
  EXPECT_EQ(E.gamma12(), 0.0);
}

TEST(PathDirections, RadicalInverseByHand) {
  EXPECT_DOUBLE_EQ(radical_inverse(1, 2), 0.5);
  EXPECT_DOUBLE_EQ(radical_inverse(3, 2), 0.75);
  EXPECT_DOUBLE_EQ(radical_inverse(6, 2), 0.375);                  // 110 -> .011
  EXPECT_DOUBLE_EQ(radical_inverse(5, 3), 2.0 / 3.0 + 1.0 / 9.0);  // 12 -> .21
}

// Uniform on S^5: E[d] = 0 and E[d d^T] = I/6. A quasi-random set reaches these far faster
// than random draws (whose error at n = 2000 would be ~ 1/sqrt(n) ~ 0.02 on the mean).
TEST(PathDirections, MomentsOfTheUniformDistributionOnTheSphere) {
  const auto d = halton_directions(2000);
  ASSERT_EQ(d.size(), 2000u);
  dem::Vector6 mean = dem::Vector6::Zero();
  dem::Matrix6 second = dem::Matrix6::Zero();
  for (const auto& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-14);
    mean += v / 2000.0;
    second += v * v.transpose() / 2000.0;
  }
  EXPECT_LT(mean.cwiseAbs().maxCoeff(), 5e-3);
  EXPECT_LT((second - dem::Matrix6::Identity() / 6.0).cwiseAbs().maxCoeff(), 5e-3);
  // Deterministic: the same n gives the same directions (shared keys across campaigns).
  EXPECT_EQ(halton_directions(3)[2], d[2]);
}

}  // namespace
}  // namespace polargrain::rve_sampler
