#pragma once
// A small RVE database for the lookup tests: the 5x5 cubic RVE of configs/rve/cubic_5x5.json
// (generated, no DEM run) with moduli records written through the database API, so the
// tests control D exactly.
#include <unistd.h>

#include <filesystem>
#include <string>

#include "core/config.hpp"
#include "core/micropolar_constants.hpp"
#include "database/database.hpp"
#include "rve_generator/generator.hpp"

namespace polargrain::fem::testing {

/// A scratch folder of this process: ctest runs every test of a fixture as its own process,
/// in parallel, so a fixed name would let two tests delete each other's database.
inline std::filesystem::path scratch_directory(const std::string& name) {
  return std::filesystem::temp_directory_path() / (name + "_" + std::to_string(::getpid()));
}

/// Stores the cubic 5x5 RVE and one perturbation job with moduli (D, fit) under `boundary`
/// in the database at `dir` (created). Returns the RVE key.
inline std::string store_test_moduli(const std::filesystem::path& dir, const Eigen::Matrix<double, 6, 6>& D,
                                     const EringenConstants& fit, const std::string& boundary = "relaxed") {
  const auto run = rve::generate_rves(load_config(std::filesystem::path(POLARGRAIN_SOURCE_DIR) / "configs/rve/cubic_5x5.json"));
  const rve::Rve& rve = run.rves.front();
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

}  // namespace polargrain::fem::testing
