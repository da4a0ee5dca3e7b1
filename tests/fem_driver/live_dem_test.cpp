// Live DEM at every Gauss point (material.model = "dem") on the paper's linear RVE (the
// 5 x 5 cohesive array, elastic range): the semi-implicit scheme against a linear model fed
// the same D (the RVE's condensed tangent mapped to 7x7, i.e. the lookup of a full D).
// Fields and Kc agree to the solver tolerance and the scheme converges in one or two
// iterations per step. A small hole mesh: the live mode costs an RVE solve per Gauss point
// per iteration.
#include <gtest/gtest.h>

#include "core/error.hpp"
#include "database_fixture.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "fem_driver/assembly/stress_recovery.hpp"
#include "fem_driver/coupling/database_model.hpp"
#include "fem_driver/coupling/dem_rve_model.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/nonlinear/static_solver.hpp"
#include "live_support.hpp"
#include "rve_generator/rve_file.hpp"

namespace polargrain::fem_driver {
namespace {

constexpr double P = 1e6;  // [Pa]: bond forces ~1e3 N/m, far below the strengths (1e9 N/m)

struct HoleRun {
  Eigen::VectorXd d;
  std::vector<GeneralizedStress> stress;
  std::vector<StepReport> reports;
  double Kc = 0.0;
};

HoleRun run_hole(ConstitutiveModel& model, const Mesh& mesh, int steps,
                 Acceleration acceleration = Acceleration::none) {
  LoadCase loads;
  loads.dirichlet = {{"left", NodalComponent::u1, constant(0.0)},
                     {"left", NodalComponent::theta3, constant(0.0)},
                     {"bottom", NodalComponent::u2, constant(0.0)},
                     {"bottom", NodalComponent::theta3, constant(0.0)}};
  loads.boundary_loads = {{"right", constant(Eigen::Vector3d(P, 0.0, 0.0))}};
  SolverOptions options;
  options.linear_solver = model.symmetric_tangent() ? LinearSolverKind::cholmod : LinearSolverKind::umfpack;
  options.steps = steps;
  options.tolerance = 1e-10;
  options.acceleration = acceleration;
  StaticSolver solver(mesh, loads, model, options);
  HoleRun out;
  out.reports = solver.run();
  out.d = solver.displacement();
  out.stress.assign(solver.stresses().begin(), solver.stresses().end());
  std::vector<Vector7> gauss;
  for (const auto& s : out.stress) gauss.push_back(s.values);
  const auto nodal = recover_nodal_values(mesh, gauss);
  for (std::size_t n = 0; n < mesh.node_count(); ++n)
    if (mesh.nodes[n].x() == 0.0 && std::abs(mesh.nodes[n].y() - 0.05) < 1e-12)
      out.Kc = nodal[n][component::gamma11] / P;
  return out;
}

Mesh small_hole_mesh() {
  return plate_with_hole_mesh(
      {.half_width = 0.5, .hole_radius = 0.05, .n_radial = 6, .n_circumferential = 8, .radial_growth = 1.4});
}

TEST(LiveDem, LinearRveAgreesWithTheLookupOfItsCondensedTangent) {
  const Mesh mesh = small_hole_mesh();
  const std::size_t n_gauss = mesh.element_count() * gauss_points_per_element;
  const auto live = testing::model_from({{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}}, n_gauss);
  const auto& dem_model = dynamic_cast<const DemRveModel&>(*live);
  // The reference D built independently: condensed tangent of the RVE read here.
  const rve_generator::Rve rve = rve_generator::read_rve(
      testing::cubic_5x5_rve_file(), rve_generator::list_rve_keys(testing::cubic_5x5_rve_file()).at(0));
  const DemRve reference = make_dem_rve(rve, RveBoundary::relaxed);
  Matrix7 D = dem::to_matrix7(dem::condensed_tangent(reference.state, *reference.law));
  D = (0.5 * (D + D.transpose())).eval();
  EXPECT_LT((D - dem_model.elastic_tangent()).cwiseAbs().maxCoeff(), 1e-12 * D.cwiseAbs().maxCoeff());
  testing::GivenTangentModel lookup(D, n_gauss);

  const HoleRun a = run_hole(*live, mesh, 2);
  const HoleRun b = run_hole(lookup, mesh, 2);
  ASSERT_EQ(a.reports.size(), 2u);
  for (const auto& r : a.reports) {
    EXPECT_TRUE(r.converged) << r.failure;
    EXPECT_LE(r.iterations, 2) << "step " << r.step;  // linear RVE: one correction (+ round-off)
    EXPECT_EQ(r.cuts, 0);
    EXPECT_LE(r.force_residual, 1e-10);
    EXPECT_LE(r.moment_residual, 1e-10);
    EXPECT_LE(r.max_point_iterations, 1);  // each RVE: one Newton step (linear)
  }
  EXPECT_GT(a.d.norm(), 0.0);
  EXPECT_LT((a.d - b.d).cwiseAbs().maxCoeff(), 1e-8 * b.d.cwiseAbs().maxCoeff());
  double top = 0.0, diff = 0.0;
  for (std::size_t g = 0; g < a.stress.size(); ++g) {
    top = std::max(top, b.stress[g].values.head<5>().cwiseAbs().maxCoeff());
    diff = std::max(diff, (a.stress[g].values - b.stress[g].values).head<5>().cwiseAbs().maxCoeff());
  }
  EXPECT_LT(diff, 1e-8 * top);
  EXPECT_GT(a.Kc, 1.5);
  EXPECT_NEAR(a.Kc, b.Kc, 1e-8 * b.Kc);
  std::printf("live DEM Kc %.10f, lookup of the condensed D %.10f (coarse %zu-element mesh)\n", a.Kc, b.Kc,
              mesh.element_count());
}

TEST(LiveDem, FailingGaussPointsCutTheStepThenFailWithTheReason) {
  // An RVE whose Newton budget is one iteration with a tolerance it cannot meet in one
  // (the first residual check needs the second evaluation): every point reports failure.
  const Mesh mesh = small_hole_mesh();
  const std::size_t n_gauss = mesh.element_count() * gauss_points_per_element;
  const auto live = testing::model_from({{"model", "dem"},
                                         {"file", testing::cubic_5x5_rve_file().string()},
                                         {"quasi_static", {{"max_iterations", 1}, {"tolerance", 1e-300}}}},
                                        n_gauss);
  const HoleRun a = run_hole(*live, mesh, 1);
  ASSERT_EQ(a.reports.size(), 1u);
  EXPECT_FALSE(a.reports[0].converged);
  EXPECT_EQ(a.reports[0].cuts, SolverOptions{}.max_cuts + 1);
  EXPECT_NE(a.reports[0].failure.find("step 1/1"), std::string::npos) << a.reports[0].failure;
  EXPECT_NE(a.reports[0].failure.find("RVE Newton relaxation did not converge"), std::string::npos)
      << a.reports[0].failure;
}

// The same failing points with the adaptive solver on (quasi_static.adaptive): each is cut
// and relaxed dynamically within its bounds, then fails with the same verdict; the cuts and
// the relaxations are counted in the summary's sums.
TEST(LiveDem, FailingGaussPointsFailAfterBoundedAdaptiveWork) {
  const Mesh mesh = small_hole_mesh();
  const std::size_t n_gauss = mesh.element_count() * gauss_points_per_element;
  const auto live = testing::model_from(
      {{"model", "dem"},
       {"file", testing::cubic_5x5_rve_file().string()},
       {"quasi_static",
        {{"max_iterations", 1}, {"tolerance", 1e-300}, {"adaptive", {{"max_cuts", 2}, {"relaxation_steps", 200}}}}}},
      n_gauss);
  EXPECT_DOUBLE_EQ(live->describe()["adaptive"]["min_fraction"].get<double>(), 0.25);
  EXPECT_EQ(live->describe()["adaptive"]["relaxation"]["max_steps"].get<std::size_t>(), 200u);
  const HoleRun a = run_hole(*live, mesh, 1);
  ASSERT_EQ(a.reports.size(), 1u);
  EXPECT_FALSE(a.reports[0].converged);
  EXPECT_EQ(a.reports[0].cuts, SolverOptions{}.max_cuts + 1);
  EXPECT_NE(a.reports[0].failure.find("RVE Newton relaxation did not converge"), std::string::npos)
      << a.reports[0].failure;
  // A failing call stops at its first fallback (at 1/4 of the increment): at most one each.
  const auto d = live->describe();
  EXPECT_GT(d["rve_fallbacks"].get<std::size_t>(), 0u);
  EXPECT_LE(d["rve_fallbacks"].get<std::size_t>(), live->live_rve_calls());
  EXPECT_EQ(d["rve_substeps"].get<std::size_t>(), 0u);
}

// The RVE taken from a database (`database` + `rve`): same RVE, same solution as from its
// file; K^e is the database's identified D for that boundary mode when there (here 1.1 x the
// true tangent, so the fixed point needs more iterations but lands on the same fields), else
// the condensed tangent.
TEST(LiveDem, DatabaseSourceGivesTheFileSolutionWithTheStoredTangent) {
  const Mesh mesh = small_hole_mesh();
  const std::size_t n_gauss = mesh.element_count() * gauss_points_per_element;
  const rve_generator::Rve rve = rve_generator::read_rve(
      testing::cubic_5x5_rve_file(), rve_generator::list_rve_keys(testing::cubic_5x5_rve_file()).at(0));
  const DemRve reference = make_dem_rve(rve, RveBoundary::relaxed);
  const dem::Matrix6 D = dem::condensed_tangent(reference.state, *reference.law);
  const auto dir = testing::scratch_directory("polargrain_live_database");
  std::filesystem::remove_all(dir);
  const std::string key = testing::store_test_moduli(dir / "db", 1.1 * D, EringenConstants{2e9, 2e9, 5e8, 1e7});
  ASSERT_EQ(key, rve.key);

  const auto from_file = testing::model_from({{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}},
                                             n_gauss);
  const auto from_database = testing::model_from({{"model", "dem"}, {"database", (dir / "db").string()}, {"rve", key}},
                                                 n_gauss);
  const auto& live = dynamic_cast<const DemRveModel&>(*from_database);
  Matrix7 stored = embed_in_plane_tangent(1.1 * D);
  stored = (0.5 * (stored + stored.transpose())).eval();
  EXPECT_LT((live.elastic_tangent() - stored).cwiseAbs().maxCoeff(), 1e-12 * stored.cwiseAbs().maxCoeff());
  EXPECT_EQ(live.describe()["elastic_tangent"], "identified D of the database");

  const HoleRun a = run_hole(*from_file, mesh, 1);
  const HoleRun b = run_hole(*from_database, mesh, 1);
  ASSERT_TRUE(b.reports.at(0).converged) << b.reports.at(0).failure;
  EXPECT_GT(b.reports.at(0).iterations, a.reports.at(0).iterations);  // K^e is not the tangent
  EXPECT_LT((a.d - b.d).cwiseAbs().maxCoeff(), 1e-8 * a.d.cwiseAbs().maxCoeff());
  EXPECT_NEAR(a.Kc, b.Kc, 1e-8 * a.Kc);

  // No affine moduli stored: the condensed tangent of the affine RVE.
  const auto affine = testing::model_from(
      {{"model", "dem"}, {"database", (dir / "db").string()}, {"rve", key}, {"boundary", "affine"}}, 4);
  EXPECT_EQ(affine->describe()["elastic_tangent"], "dem condensed tangent at the reference state");
  // A key the database does not hold: one line naming both.
  try {
    testing::model_from({{"model", "dem"}, {"database", (dir / "db").string()}, {"rve", "0123abcd"}}, 4);
    ADD_FAILURE() << "an unknown RVE key was accepted";
  } catch (const Error& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("0123abcd"), std::string::npos) << m;
    EXPECT_NE(m.find((dir / "db").string()), std::string::npos) << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  std::filesystem::remove_all(dir);
}

TEST(LiveDem, ConfigErrorsNameTheKey) {
  const auto error_of = [](const nlohmann::json& material) {
    try {
      testing::model_from(material, 4);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  const std::string file = testing::cubic_5x5_rve_file().string();
  EXPECT_NE(error_of({{"model", "dem"}, {"file", "/nonexistent.h5"}})
                .find("test.json: material.file: '/nonexistent.h5' does not exist"),
            std::string::npos);
  EXPECT_NE(error_of({{"model", "dem"}, {"file", file}, {"rve", "nokey"}}).find("material.rve: no RVE 'nokey'"),
            std::string::npos);
  EXPECT_NE(error_of({{"model", "dem"}, {"file", file}, {"kn", 1}}).find("material.kn: unknown key"),
            std::string::npos);
}

}  // namespace
}  // namespace polargrain::fem_driver
