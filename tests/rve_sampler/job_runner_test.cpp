// Path and perturbation jobs (rve_sampler/job_runner.hpp) against independent values: in the
// intact-bond (linear) regime S_k = D E_k with D the condensed tangent of the reference
// state, the recorded tangents are that D, and a closed cycle returns to S = 0; with weak
// bonds the bonds break along the path and the secant softens; a solve that does not
// converge is a failed job with its reason and no data.
#include <gtest/gtest.h>

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/rve/elastic_tangent.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/lattice.hpp"
#include "rve_generator/rve_state.hpp"
#include "rve_sampler/job_runner.hpp"

namespace polargrain::rve_sampler {
namespace {

constexpr double R = 0.05;

rve_generator::Rve bonded_lattice(double strength) {
  return rve_generator::assemble_rve(rve_generator::square_lattice(R, 5, 5),
                                     {{"law", "cohesive_bond"},
                                      {"interaction_radius_factor", 1.5},
                                      {"kn", 4e9},
                                      {"ks", 4e8},
                                      {"kr", 1e5},
                                      {"tensile_strength", strength},
                                      {"shear_cohesion", strength},
                                      {"friction", 0.5}},
                                     {});
}

dem::Matrix6 reference_tangent(const rve_generator::Rve& rve, RveBoundary boundary) {
  const auto law = rve_generator::make_rve_contact_law(rve);
  return dem::condensed_tangent(rve_generator::make_rve_state(rve, boundary, *law), *law);
}

dem::Vector6 in_plane(const Eigen::Matrix<double, 1, 7>& row) {
  dem::Vector6 v;
  for (int i = 0; i < 6; ++i) v[i] = row[dem::in_plane_components[i]];
  return v;
}

PathJob path(double amplitude, int increments, int cycles) {
  PathJob job;
  job.direction << 0.3, -0.5, 0.4, 0.2, 0.6, -0.3;
  job.direction.normalize();
  job.amplitude = amplitude;
  job.length = R;
  job.increments = increments;
  job.cycles = cycles;
  return job;
}

TEST(PathJobRun, LinearRegimeFollowsTheReferenceTangentAndClosesTheCycle) {
  const rve_generator::Rve rve = bonded_lattice(1e12);
  for (RveBoundary boundary : {RveBoundary::relaxed, RveBoundary::affine}) {
    PathJob job = path(1e-4, 3, 1);
    job.boundary = boundary;
    const auto record = run_path_job(rve, job, "k", {});
    ASSERT_EQ(record.status, "done") << record.failure_reason;
    ASSERT_TRUE(record.path.has_value());
    const auto& data = *record.path;
    ASSERT_EQ(data.size(), 12u);
    ASSERT_EQ(data.tangent.size(), 12u);
    const dem::Matrix6 D = reference_tangent(rve, boundary);
    double max_stress = 0.0;
    for (std::size_t k = 0; k < data.size(); ++k) {
      const auto r = static_cast<Eigen::Index>(k);
      const dem::Vector6 E = in_plane(data.E.row(r)), S = in_plane(data.S.row(r));
      EXPECT_DOUBLE_EQ(data.E(r, 2), 0.0);
      const dem::Vector6 expected = D * E;
      max_stress = std::max(max_stress, expected.cwiseAbs().maxCoeff());
      for (int i = 0; i < 6; ++i)
        EXPECT_NEAR(S[i], expected[i], 1e-8 * 4e9 * 1e-4 * (i >= 4 ? R : 1.0)) << k << " " << i;
      EXPECT_NEAR((dem::to_matrix7(D) - data.tangent[k]).cwiseAbs().maxCoeff(), 0.0, 1e-6 * D.cwiseAbs().maxCoeff());
      EXPECT_EQ(data.micro_state.at("broken_bonds")[k], 0.0);
      EXPECT_EQ(data.micro_state.at("intact_bonds")[k], 72.0);  // 40 neighbour + 32 diagonal bonds
    }
    // After 0 -> +A -> -A -> 0 an elastic RVE is back at rest.
    const dem::Vector6 last = in_plane(data.S.row(11));
    EXPECT_LT(last.cwiseAbs().maxCoeff(), 1e-9 * max_stress);
    EXPECT_EQ(in_plane(data.E.row(11)).cwiseAbs().maxCoeff(), 0.0);
  }
}

// The 5 x 5 lattice with the material of configs/rve/cubic_5x5.json (diagonals bonded, kr = 0).
rve_generator::Rve cubic_5x5_lattice() {
  return rve_generator::assemble_rve(rve_generator::square_lattice(R, 5, 5),
                                     {{"law", "cohesive_bond"},
                                      {"interaction_radius_factor", 1.5},
                                      {"kn", 4e9},
                                      {"ks", 4e8},
                                      {"tensile_strength", 1e9},
                                      {"shear_cohesion", 1e9},
                                      {"friction", 0.5}},
                                     {});
}

// A periodic path with curvature (docs/dem.md §18): in the linear range every stored S_k is
// the periodic cell's condensed tangent times E_k, strain and curvature rows alike, the
// stored tangents are that D, and the closed cycle returns to rest.
TEST(PathJobRun, PeriodicPathWithCurvatureFollowsTheCondensedPeriodicTangent) {
  const rve_generator::Rve rve = cubic_5x5_lattice();
  const dem::Matrix6 D = reference_tangent(rve, RveBoundary::periodic);
  PathJob curved = path(1e-5, 3, 1);  // gamma and kappa mixed
  PathJob bending = path(1e-5, 2, 0);
  bending.direction << 0.0, 0.0, 0.0, 0.0, 0.6, -0.8;  // curvature only
  for (PathJob job : {curved, bending}) {
    job.boundary = RveBoundary::periodic;
    const auto record = run_path_job(rve, job, "k", {});
    ASSERT_EQ(record.status, "done") << record.failure_reason;
    ASSERT_TRUE(record.path.has_value());
    const auto& data = *record.path;
    ASSERT_EQ(data.tangent.size(), data.size());
    // Each row relative to the size of its terms at the path's peak, so a wrong coupling
    // entry cannot hide behind a large diagonal one (and E = 0 rows get a tolerance too).
    dem::Vector6 peak = dem::Vector6::Zero();
    for (Eigen::Index r = 0; r < data.E.rows(); ++r) peak = peak.cwiseMax(in_plane(data.E.row(r)).cwiseAbs());
    const dem::Vector6 scale = D.cwiseAbs() * peak;
    double max_couple = 0.0;
    for (std::size_t k = 0; k < data.size(); ++k) {
      const auto r = static_cast<Eigen::Index>(k);
      const dem::Vector6 E = in_plane(data.E.row(r)), S = in_plane(data.S.row(r));
      const dem::Vector6 expected = D * E;
      for (int i = 0; i < 6; ++i) EXPECT_NEAR(S[i], expected[i], 1e-8 * scale[i]) << k << " " << i;
      max_couple = std::max(max_couple, std::abs(S[4]) + std::abs(S[5]));
      EXPECT_NEAR((dem::to_matrix7(D) - data.tangent[k]).cwiseAbs().maxCoeff(), 0.0, 1e-6 * D.cwiseAbs().maxCoeff());
      EXPECT_EQ(data.micro_state.at("broken_bonds")[k], 0.0);
    }
    // The curvature increments were applied: the couple stress is that of D(kappa), not 0.
    EXPECT_GT(max_couple, 0.1 * D(4, 4) * job.amplitude * 0.6 / R);
  }
}

TEST(PathJobRun, WeakBondsBreakAndTheSecantSoftens) {
  // Bond tension at gamma11 = 1e-3: about kn x 1e-3 x 2R = 4e5 N/m; strength 1e5 breaks them.
  const rve_generator::Rve rve = bonded_lattice(1e5);
  PathJob job = path(1e-3, 10, 0);
  job.direction << 1, 0, 0, 0, 0, 0;
  const auto record = run_path_job(rve, job, "k", {});
  ASSERT_EQ(record.status, "done") << record.failure_reason;
  const auto& broken = record.path->micro_state.at("broken_bonds");
  for (std::size_t k = 1; k < broken.size(); ++k) EXPECT_GE(broken[k], broken[k - 1]);
  EXPECT_GT(broken.back(), 0.0);
  const dem::Matrix6 D = reference_tangent(rve, RveBoundary::relaxed);
  const double secant = record.path->S(9, 0) / record.path->E(9, 0);
  EXPECT_LT(secant, 0.9 * D(0, 0));
}

// rve_sampler --vtk: the RVE after every increment of a path (weak bonds: they break along
// it), read back by VTK 9 (tests/dem/check_rve_series.py) against the job's record: the
// grains and radii of the RVE, the driven grains at the boundary map of E_k, every free
// grain in balance and sum pi R^2 grain_stress / V = S_k.
TEST(PathJobRun, VtkDirWritesTheRveAfterEveryIncrementMatchingTheRecord) {
  const rve_generator::Rve rve = bonded_lattice(1e5);
  PathJob job = path(1e-3, 4, 0);
  job.direction << 1, 0, 0.3, -0.2, 0, 0;
  job.direction.normalize();
  const std::filesystem::path dir = std::filesystem::temp_directory_path() /
                                    ("polargrain_path_vtk_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  dem::QuasiStaticOptions solver;
  solver.tolerance = 1e-10;
  const std::string key = "0123456789abcdef";
  const auto record = run_path_job(rve, job, key, solver, dir);
  ASSERT_EQ(record.status, "done") << record.failure_reason;
  EXPECT_GT(record.path->micro_state.at("broken_bonds").back(), 0.0);
  const std::filesystem::path series = dir / key.substr(0, 12);
  EXPECT_TRUE(std::filesystem::exists(series / "step_0000_grains.vtp"));  // the reference
  nlohmann::json expected = {{"volume", rve.volume}, {"radius", rve.radii}, {"points", nlohmann::json::array()}};
  for (int k = 1; k <= 4; ++k) {
    const auto E = record.path->E.row(k - 1), S = record.path->S.row(k - 1);
    expected["points"].push_back(
        {{"dir", series.string()},
         {"step", k},
         {"load_factor", static_cast<double>(k)},
         {"strain", {E[component::gamma11], E[component::gamma22], E[component::gamma12], E[component::gamma21],
                     E[component::kappa31], E[component::kappa32]}},
         {"stress", {{S[component::gamma11], S[component::gamma12]}, {S[component::gamma21], S[component::gamma22]}}}});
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
  std::filesystem::remove_all(dir);
}

TEST(PathJobRun, NonConvergenceIsAFailedJobWithItsReason) {
  const rve_generator::Rve rve = bonded_lattice(1e5);
  PathJob job = path(1e-3, 2, 0);
  job.direction << 1, 0, 0, 0, 0, 0;
  // A tolerance below round-off cannot be met.
  dem::QuasiStaticOptions one_iteration;
  one_iteration.tolerance = 1e-30;
  one_iteration.max_iterations = 3;
  const auto record = run_path_job(rve, job, "k", one_iteration);
  EXPECT_EQ(record.status, "failed");
  EXPECT_NE(record.failure_reason.find("did not converge"), std::string::npos) << record.failure_reason;
  EXPECT_FALSE(record.path.has_value());
}

TEST(PerturbationJobRun, StoresTheIdentifiedTangentAndFits) {
  const rve_generator::Rve rve = bonded_lattice(1e12);
  PerturbationJob job;
  job.boundary = RveBoundary::affine;
  const auto record = run_perturbation_job(rve, job, "k", {});
  ASSERT_EQ(record.status, "done") << record.failure_reason;
  ASSERT_TRUE(record.moduli.has_value());
  const dem::Matrix6 D = reference_tangent(rve, RveBoundary::affine);
  EXPECT_LT((record.moduli->D - D).cwiseAbs().maxCoeff(), 1e-8 * D.cwiseAbs().maxCoeff());
  EXPECT_EQ(record.moduli->boundary, "affine");
  EXPECT_EQ(record.definition["type"], "perturbation");
  EXPECT_GT(record.moduli->G, 0.0);
}

// The periodic perturbation job stores the first-order moduli, the second-order cell's gamma
// and l, and N unset (kappa = 0 by the cell's kinematics).
TEST(PerturbationJobRun, PeriodicStoresTheModuliWithNUnset) {
  const rve_generator::Rve rve = bonded_lattice(1e12);
  PerturbationJob job;
  job.boundary = RveBoundary::periodic;
  const auto record = run_perturbation_job(rve, job, "k", {});
  ASSERT_EQ(record.status, "done") << record.failure_reason;
  ASSERT_TRUE(record.moduli.has_value());
  EXPECT_EQ(record.moduli->boundary, "periodic");
  const double kn = 4e9, ks = 4e8;
  EXPECT_NEAR(record.moduli->D(0, 0), 2 * kn + ks / std::sqrt(2.0), 1e-8 * kn);
  EXPECT_NEAR(record.moduli->D(2, 3), kn + ks / 2, 1e-8 * kn);
  EXPECT_GT(record.moduli->isotropic.gamma, 0.0);
  EXPECT_NEAR(record.moduli->engineering.l, std::sqrt(record.moduli->isotropic.gamma / (4 * record.moduli->G)),
              1e-9 * record.moduli->engineering.l);
  EXPECT_TRUE(std::isnan(record.moduli->engineering.N));
  EXPECT_GT(record.moduli->G, 0.0);
}

}  // namespace
}  // namespace polargrain::rve_sampler
