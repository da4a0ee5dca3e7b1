#pragma once
// A small RVE database for the lookup tests: the 5x5 cubic RVE of configs/rve/cubic_5x5.json
// (generated, no DEM run) with moduli records written through the database API, so the
// tests control D exactly.
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "core/config.hpp"
#include "core/error.hpp"
#include "core/micropolar_constants.hpp"
#include "database/database.hpp"
#include "rve_generator/generator.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem_driver::testing {

/// A scratch folder of this process: ctest runs every test of a fixture as its own process,
/// in parallel, so a fixed name would let two tests delete each other's database.
inline std::filesystem::path scratch_directory(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

/// Stores the cubic 5x5 RVE and one perturbation job with moduli (D, fit) under `boundary`
/// in the database at `dir` (created). Returns the RVE key.
inline std::string store_test_moduli(const std::filesystem::path& dir, const Eigen::Matrix<double, 6, 6>& D,
                                     const EringenConstants& fit, const std::string& boundary = "relaxed") {
  const auto run = rve_generator::generate_rves(
      load_config(std::filesystem::path(POLARGRAIN_SOURCE_DIR) / "configs/rve/cubic_5x5.json"));
  const rve_generator::Rve& rve = run.rves.front();
  database::Database db(dir, database::Database::Mode::write);
  db.store_rve(rve);
  database::JobRecord job;
  job.key = "test_perturbation_" + boundary;
  job.rve_key = rve.key;
  job.kind = database::job_kind_perturbation;
  job.definition = {{"type", "perturbation"}, {"boundary", boundary}, {"delta", 1e-6}};
  database::ModuliRecord m;
  m.boundary = boundary;
  m.D = D;
  m.isotropic = fit;
  m.engineering = to_engineering(fit);
  m.G = shear_modulus(fit);
  m.l_over_R = m.engineering.l / rve.statistics.mean_radius;
  m.fit_residual = 0.0;
  job.moduli = m;
  db.store_job(job);
  return rve.key;
}

/// Stores one done path job of linear samples S_i = D E_i, D_i = D (D 7x7) of the RVE `rve_key`
/// under `boundary`: E_i = +-amplitude along each scaled axis (kappa components / R).
inline void store_linear_path_samples(const std::filesystem::path& dir, const std::string& rve_key, const Matrix7& D,
                                      double amplitude, double R, const std::string& boundary = "relaxed") {
  database::Database db(dir, database::Database::Mode::write);
  database::JobRecord job;
  job.key = "test_linear_paths_" + boundary;
  job.rve_key = rve_key;
  job.kind = database::job_kind_paths;
  job.definition = {{"type", "paths"}, {"boundary", boundary}, {"origin", "test"}};
  database::PathData path;
  constexpr std::array<int, 6> axes = {0, 1, 3, 4, 5, 6};
  path.E.resize(12, 7);
  path.S.resize(12, 7);
  for (int a = 0; a < 6; ++a)
    for (int sign = 0; sign < 2; ++sign) {
      Vector7 E = Vector7::Zero();
      E[axes[a]] = (sign == 0 ? amplitude : -amplitude) / (axes[a] >= 5 ? R : 1.0);
      path.E.row(2 * a + sign) = E.transpose();
      path.S.row(2 * a + sign) = (D * E).transpose();
      path.tangent.push_back(D);
    }
  job.path = path;
  db.store_job(job);
}

/// Fills the database at `dir` by the sampler (library) on the 5 x 5 cohesive RVE: the
/// moduli and 12 radial paths of amplitude 1e-5 (linear range), 2 increments each, under
/// `boundary`. The campaign file is written beside `dir`. Throws when a job fails.
inline void run_linear_sampler_campaign(const std::filesystem::path& dir, const std::string& boundary = "relaxed") {
  const nlohmann::json campaign = {
      {"name", "linear_5x5"},
      {"database", dir.string()},
      {"rves",
       {{{"generator", (std::filesystem::path(POLARGRAIN_SOURCE_DIR) / "configs/rve/cubic_5x5.json").string()}}}},
      {"jobs",
       {{{"type", "perturbation"}, {"boundary", boundary}, {"delta", 1e-6}},
        {{"type", "paths"}, {"boundary", boundary}, {"n_directions", 12}, {"amplitude", 1e-5}, {"increments", 2}}}},
      {"threads", 1}};
  const std::filesystem::path file = dir.parent_path() / "campaign.json";
  std::ofstream(file) << campaign.dump(2);
  const auto summary = rve_sampler::run_campaign(rve_sampler::load_campaign(load_config(file)),
                                                 rve_sampler::RunOptions{.threads = 1, .progress = false});
  if (summary.paths.failed != 0 || summary.perturbation.failed != 0) throw Error("the test campaign failed");
}

}  // namespace polargrain::fem_driver::testing
