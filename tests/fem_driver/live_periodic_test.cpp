// Live DEM with the periodic cell at every Gauss point (material.boundary = "periodic",
// docs/dem.md §17, §18, docs/fem/models_coupling.md §5): the 5 x 5 cubic lattice's cell.
//  - a small plate in the linear range equals the linear model fed the cell's own condensed
//    tangent (micropolar_linear with D of dem/rve/elastic_tangent) to the solver tolerance;
//  - the Gauss-point stress of a uniform first-order strain is the infinite square
//    lattice's closed form (docs/dem.md §17.4), with Eringen's kappa = 0 (c1212 = c1221);
//  - theta decouples (kappa = 0): without theta held anywhere the system is singular and
//    the solver says so in one line;
//  - history: a periodic Gauss point of the weak-bond lattice breaks bonds, keeps them
//    broken in its committed history and answers as the RveState path does.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "core/config.hpp"
#include "core/error.hpp"
#include "database/database.hpp"
#include "database/sqlite_connection.hpp"
#include "database_fixture.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "fem_driver/coupling/dem_rve_model.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/nonlinear/static_solver.hpp"
#include "live_support.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"

namespace polargrain::fem_driver {
namespace live_periodic_test {

constexpr double kn = 4e9, ks = 4e8;  // configs/rve/cubic_5x5.json

struct PlateRun {
  Eigen::VectorXd d;
  std::vector<GeneralizedStress> stress;
  std::vector<StepReport> reports;
};

// A quarter plate with a hole under tension: symmetry planes (u normal and theta held) on
// the left and bottom, a traction on the right.
PlateRun run_plate(ConstitutiveModel& model, const Mesh& mesh, bool hold_theta) {
  LoadCase loads;
  loads.dirichlet = {{"left", NodalComponent::u1, constant(0.0)}, {"bottom", NodalComponent::u2, constant(0.0)}};
  if (hold_theta) {
    loads.dirichlet.push_back({"left", NodalComponent::theta3, constant(0.0)});
    loads.dirichlet.push_back({"bottom", NodalComponent::theta3, constant(0.0)});
  }
  loads.boundary_loads = {{"right", constant(Eigen::Vector3d(1e6, 0.0, 0.0))}};
  SolverOptions options;
  options.linear_solver = model.symmetric_tangent() ? LinearSolverKind::cholmod : LinearSolverKind::umfpack;
  options.steps = 2;
  options.tolerance = 1e-10;
  StaticSolver solver(mesh, loads, model, options);
  PlateRun out;
  out.reports = solver.run();
  out.d = solver.displacement();
  out.stress.assign(solver.stresses().begin(), solver.stresses().end());
  return out;
}

Mesh small_plate_mesh() {
  return plate_with_hole_mesh(
      {.half_width = 0.5, .hole_radius = 0.05, .n_radial = 6, .n_circumferential = 8, .radial_growth = 1.4});
}

nlohmann::json periodic_material() {
  return {{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}, {"boundary", "periodic"}};
}

// The periodic cell's condensed tangent, computed here from the RVE file (7x7, symmetrized
// as the model does for a symmetric K^e).
Matrix7 periodic_condensed_tangent() {
  const rve_generator::Rve rve = rve_generator::read_rve(
      testing::cubic_5x5_rve_file(), rve_generator::list_rve_keys(testing::cubic_5x5_rve_file()).at(0));
  const DemRve reference = make_dem_rve(rve, RveBoundary::periodic);
  EXPECT_TRUE(reference.state.periodic());
  Matrix7 D = dem::to_matrix7(dem::condensed_tangent(reference.state, *reference.law));
  return (0.5 * (D + D.transpose())).eval();
}

TEST(LivePeriodic, PlateAgreesWithTheLinearModelOfTheCellsCondensedTangent) {
  const Mesh mesh = small_plate_mesh();
  const std::size_t n_gauss = mesh.element_count() * gauss_points_per_element;
  const auto live = testing::model_from(periodic_material(), n_gauss);
  const auto& dem_model = dynamic_cast<const DemRveModel&>(*live);
  EXPECT_TRUE(dem_model.definition().periodic());
  EXPECT_EQ(dem_model.describe()["boundary"], "periodic");
  const Matrix7 D = periodic_condensed_tangent();
  EXPECT_LT((D - dem_model.elastic_tangent()).cwiseAbs().maxCoeff(), 1e-12 * D.cwiseAbs().maxCoeff());
  // A second-order cell: the couple moduli are there (theta is not free of energy).
  EXPECT_GT(D(component::kappa31, component::kappa31), 0.0);
  testing::GivenTangentModel lookup(D, n_gauss);

  const PlateRun a = run_plate(*live, mesh, true);
  const PlateRun b = run_plate(lookup, mesh, true);
  ASSERT_EQ(a.reports.size(), 2u);
  for (const auto& r : a.reports) {
    EXPECT_TRUE(r.converged) << r.failure;
    EXPECT_LE(r.iterations, 2) << "step " << r.step;  // linear cell: one correction (+ round-off)
    EXPECT_EQ(r.cuts, 0);
    EXPECT_LE(r.max_point_iterations, 1);  // each cell: one Newton step (linear)
  }
  ASSERT_TRUE(b.reports.back().converged);
  // The rotation field is not zero (it follows the couple stresses near the hole) and agrees too.
  double theta_top = 0.0;
  for (Eigen::Index i = 2; i < a.d.size(); i += 3) theta_top = std::max(theta_top, std::abs(b.d[i]));
  EXPECT_GT(theta_top, 0.0);
  EXPECT_LT((a.d - b.d).cwiseAbs().maxCoeff(), 1e-8 * b.d.cwiseAbs().maxCoeff());
  double top = 0.0, diff = 0.0, couple_top = 0.0, couple_diff = 0.0;
  for (std::size_t g = 0; g < a.stress.size(); ++g) {
    top = std::max(top, b.stress[g].values.head<5>().cwiseAbs().maxCoeff());
    diff = std::max(diff, (a.stress[g].values - b.stress[g].values).head<5>().cwiseAbs().maxCoeff());
    couple_top = std::max(couple_top, b.stress[g].values.tail<2>().cwiseAbs().maxCoeff());
    couple_diff = std::max(couple_diff, (a.stress[g].values - b.stress[g].values).tail<2>().cwiseAbs().maxCoeff());
  }
  EXPECT_LT(diff, 1e-8 * top);
  EXPECT_GT(couple_top, 0.0);
  EXPECT_LT(couple_diff, 1e-8 * couple_top);
  std::printf("periodic live DEM vs linear model of its condensed D: max |d| gap %.3e of %.3e, stress gap %.3e of "
              "%.3e, couple stress gap %.3e of %.3e\n",
              (a.d - b.d).cwiseAbs().maxCoeff(), b.d.cwiseAbs().maxCoeff(), diff, top, couple_diff, couple_top);
}

TEST(LivePeriodic, GaussPointStressOfAUniformStrainIsTheInfiniteLatticeClosedForm) {
  const std::size_t points = 3;
  const auto live = testing::model_from(periodic_material(), points);
  // docs/dem.md §17.4, diagonals bonded (range 1.5 > sqrt 2): the same for every cell size.
  const double c1111 = 2.0 * kn + ks / std::sqrt(2.0), c1122 = kn - ks / std::sqrt(2.0), c1212 = kn + ks / 2.0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1e-5, 1e-5);
  std::vector<GeneralizedStrain> strains(points);
  for (GeneralizedStrain& e : strains) {
    e.gamma11() = u(rng);
    e.gamma22() = u(rng);
    e.gamma12() = u(rng);
    e.gamma21() = u(rng);
  }
  std::vector<GeneralizedStress> stresses(points);
  std::vector<PointStatus> status(points);
  std::vector<Matrix7> tangents(points);
  live->update(strains, stresses, status, tangents);
  for (std::size_t g = 0; g < points; ++g) {
    ASSERT_TRUE(status[g].converged) << status[g].reason;
    const GeneralizedStrain& e = strains[g];
    const GeneralizedStress& s = stresses[g];
    const double scale = 1e-10 * kn * 1e-5;
    EXPECT_NEAR(s.sigma11(), c1111 * e.gamma11() + c1122 * e.gamma22(), scale) << g;
    EXPECT_NEAR(s.sigma22(), c1122 * e.gamma11() + c1111 * e.gamma22(), scale) << g;
    // kappa = 0: sigma12 = sigma21 = c1212 (gamma12 + gamma21), the antisymmetric part free.
    EXPECT_NEAR(s.sigma12(), c1212 * (e.gamma12() + e.gamma21()), scale) << g;
    EXPECT_NEAR(s.sigma21(), c1212 * (e.gamma12() + e.gamma21()), scale) << g;
    // (The couple stress of a uniform strain is the cell's corner-bond coupling, docs/dem.md
    // §18.3, not part of the first-order closed form.)
    const Matrix7& D = tangents[g];
    EXPECT_NEAR(D(component::gamma12, component::gamma12), c1212, 1e-10 * kn);
    EXPECT_NEAR(D(component::gamma12, component::gamma21), c1212, 1e-10 * kn);
  }
}

TEST(LivePeriodic, WithoutThetaHeldTheSystemIsSingularAndTheSolverSaysSo) {
  const Mesh mesh = small_plate_mesh();
  const auto live = testing::model_from(periodic_material(), mesh.element_count() * gauss_points_per_element);
  std::string message;
  try {
    const PlateRun a = run_plate(*live, mesh, false);
    if (!a.reports.empty() && !a.reports.back().converged) message = a.reports.back().failure;
  } catch (const Error& e) {
    message = e.what();
  }
  EXPECT_NE(message.find("singular"), std::string::npos) << message;
  EXPECT_EQ(message.find('\n'), std::string::npos) << message;
}

// The weak-bond lattice (configs/rve/cubic_5x5_weak.json) generated once.
std::filesystem::path weak_rve_file() {
  static const std::filesystem::path path = [] {
    const auto file = testing::cubic_5x5_rve_file().parent_path() / "cubic_5x5_weak.h5";
    const auto doc = load_config(std::string(POLARGRAIN_SOURCE_DIR) + "/configs/rve/cubic_5x5_weak.json");
    rve_generator::write_rve_file(file, rve_generator::generate_rves(doc).rves);
    return file;
  }();
  return path;
}

TEST(LivePeriodic, AGaussPointBreaksBondsAndKeepsThemInItsHistory) {
  const auto model = testing::model_from({{"model", "dem"}, {"file", weak_rve_file().string()}, {"boundary", "periodic"}},
                                         2);
  auto& live = dynamic_cast<DemRveModel&>(*model);
  const rve_generator::Rve rve =
      rve_generator::read_rve(weak_rve_file(), rve_generator::list_rve_keys(weak_rve_file()).at(0));
  DemRve reference = make_dem_rve(rve, RveBoundary::periodic);
  dem::QuasiStaticSolver solver(*reference.law);
  // Point 0 is stretched past the bond strength and then unloaded; point 1 only sees the small strain.
  GeneralizedStrain stretch, small;
  stretch.gamma11() = 4e-3;
  stretch.kappa31() = 2e-3 / 0.05;
  small.gamma11() = 1e-4;
  std::vector<GeneralizedStress> stresses(2);
  std::vector<PointStatus> status(2);
  const auto broken_bonds = [](const dem::RveHistory& h) {
    return std::count_if(h.flags.begin(), h.flags.end(), [](std::uint8_t f) { return (f & dem::pair_flag::broken) != 0; });
  };
  std::vector<GeneralizedStrain> strains = {stretch, small};
  live.update(strains, stresses, status);
  ASSERT_TRUE(status[0].converged && status[1].converged);
  live.commit();
  const auto broken = broken_bonds(live.committed(0));
  EXPECT_GT(broken, 0);
  EXPECT_EQ(broken_bonds(live.committed(1)), 0);
  ASSERT_TRUE(solver.apply(reference.state, stretch).converged);
  const dem::RveResponse stretched = dem::homogenize(reference.state, *reference.law);
  EXPECT_EQ(stretched.bonds_broken, static_cast<std::size_t>(broken));
  EXPECT_NEAR(stresses[0].sigma11(), stretched.boundary_stress.sigma11(), 1e-12 * std::abs(stretched.boundary_stress.sigma11()));
  // Unloaded to the small strain: the damaged point is softer than the intact one, as the
  // RveState path unloaded from the same broken state.
  strains = {small, small};
  live.update(strains, stresses, status);
  ASSERT_TRUE(status[0].converged && status[1].converged);
  live.commit();
  ASSERT_TRUE(solver.apply(reference.state, small).converged);
  const dem::RveResponse unloaded = dem::homogenize(reference.state, *reference.law);
  EXPECT_LT(stresses[0].sigma11(), 0.99 * stresses[1].sigma11());
  EXPECT_NEAR(stresses[0].sigma11(), unloaded.boundary_stress.sigma11(), 1e-12 * std::abs(stresses[1].sigma11()));
  EXPECT_NEAR(stresses[0].couple_stress31(), unloaded.boundary_stress.couple_stress31(),
              1e-12 * std::abs(stresses[1].sigma11()) * 0.05);
  EXPECT_EQ(broken_bonds(live.committed(0)), broken);  // the history keeps them broken
  std::printf("periodic Gauss point: %lld bonds broken at gamma11 = 4e-3; unloaded to 1e-4: sigma11 %.6e vs intact %.6e\n",
              static_cast<long long>(broken), stresses[0].sigma11(), stresses[1].sigma11());
}

// A database whose periodic identification is stale (key version 2: an older build's
// first-order periodic job) and a campaign source: the campaign runs again and K^e is the
// recomputed identification's, not the stale one's (the stale job stays listed).
TEST(LivePeriodic, ACampaignSourceRecomputesAStaleIdentification) {
  const auto dir = testing::scratch_directory("polargrain_live_periodic_stale");
  std::filesystem::remove_all(dir);
  const Matrix7 D7 = periodic_condensed_tangent();
  dem::Matrix6 D;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) D(i, j) = D7(dem::in_plane_components[i], dem::in_plane_components[j]);
  const EringenConstants fit{2e9, 2e9, 5e8, 1e7};
  const std::string key = testing::store_test_moduli(dir / "db", 0.5 * D, fit, "periodic");
  {
    database::SqliteConnection c(dir / "db" / "catalog.sqlite", false, "test");
    c.execute("UPDATE jobs SET key_version = 2");
  }
  int campaigns = 0;
  const CampaignRunner recompute = [&](const std::filesystem::path&, const std::filesystem::path& database) {
    ++campaigns;
    database::Database db(database, database::Database::Mode::write);
    database::JobRecord job = db.read_job("test_perturbation_periodic");
    job.key = "recomputed_periodic";
    job.key_version = job_key_version;
    job.moduli->D = D;
    db.store_job(job);
  };
  const nlohmann::json material = {
      {"model", "dem"},
      {"database", (dir / "db").string()},
      {"rve", key},
      {"campaign", std::string(POLARGRAIN_SOURCE_DIR) + "/configs/campaigns/identify_cubic_5x5.json"},
      {"boundary", "periodic"}};
  const ConfigNode node(&material, "test.json", "material", std::make_shared<ConfigState>());
  const auto model = make_constitutive_model(
      node, ModelContext{.gauss_points = 2, .config_dir = ".", .threads = 0, .run_campaign = recompute});
  EXPECT_EQ(campaigns, 1);
  const auto& live = dynamic_cast<const DemRveModel&>(*model);
  EXPECT_EQ(live.describe()["job"], "recomputed_periodic");
  EXPECT_LT((live.elastic_tangent() - D7).cwiseAbs().maxCoeff(), 1e-12 * D7.cwiseAbs().maxCoeff());
  const database::Database db(dir / "db", database::Database::Mode::read_only);
  EXPECT_EQ(db.identifications(key).size(), 2u);
  std::filesystem::remove_all(dir);
}

}  // namespace live_periodic_test
}  // namespace polargrain::fem_driver
