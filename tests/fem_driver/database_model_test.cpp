// Lookup mode material.model = "database" (fem_driver/coupling/database_model.hpp): the 6x6 -> 7x7
// map, the symmetry check that picks the linear solver, identity with micropolar_elastic
// when both are fed the same moduli, an anisotropic non-symmetric D through a patch test,
// and one-line errors for a missing database, RVE key or moduli record.
#include <gtest/gtest.h>
#include <spdlog/fmt/fmt.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/error.hpp"
#include "core/isotropic_law.hpp"
#include "database_fixture.hpp"
#include "fem_driver/coupling/database_model.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/nonlinear/static_solver.hpp"
#include "fem_driver/run/fem_run.hpp"
#include "test_support.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;

EringenConstants table1() { return to_eringen(paper_table1()); }

// The coarse plate with a hole of the paper (1 m plate, r = 0.05 m), material left open.
std::string hole_config(const std::string& material, const fs::path& out) {
  return R"({"material": )" + material + R"(,
    "mesh": {"generator": "plate_with_hole", "half_width": 0.5, "hole_radius": 0.05, "n_radial": 12, "n_circumferential": 8},
    "boundary_conditions": {"left": {"u1": 0, "theta3": 0}, "bottom": {"u2": 0, "theta3": 0}},
    "loading": {"traction": {"right": [1e6, 0]}},
    "output": {"dir": ")" +
         out.string() + R"(", "vtu": false, "hdf5": false}})";
}

struct LookupRun : ::testing::Test {
  fs::path dir = testing::scratch_directory("polargrain_database_model");
  void SetUp() override { fs::remove_all(dir); }
  void TearDown() override { fs::remove_all(dir); }
  RunResult run(const std::string& material, const std::string& label) {
    return run_problem(parse_config(hole_config(material, dir / label), (dir / "hole.json").string()));
  }
  std::string error_of(const std::string& material) {
    try {
      run(material, "error");
    } catch (const Error& e) {
      const std::string m = e.what();
      EXPECT_EQ(m.find('\n'), std::string::npos) << m;
      return m;
    }
    return "";
  }
};

TEST(DatabaseModel, InPlaneMapLeavesGamma33Empty) {
  InPlaneMatrix D;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) D(i, j) = 10 * i + j + 1;
  const Matrix7 D7 = embed_in_plane_tangent(D);
  EXPECT_EQ(D7.row(component::gamma33).norm(), 0.0);
  EXPECT_EQ(D7.col(component::gamma33).norm(), 0.0);
  EXPECT_EQ(D7(component::gamma12, component::gamma21), D(2, 3));  // gamma12 row, gamma21 column
  EXPECT_EQ(D7(component::kappa32, component::gamma11), D(5, 0));
  EXPECT_EQ(in_plane_block(D7), D);
  // The isotropic D: its gamma33 row is sigma33 = lambda (gamma11 + gamma22), left out.
  const Matrix7 iso = isotropic_elastic_matrix(table1());
  const Matrix7 back = embed_in_plane_tangent(in_plane_block(iso));
  EXPECT_EQ(back(component::gamma11, component::gamma22), iso(component::gamma11, component::gamma22));
  EXPECT_EQ(back(component::gamma33, component::gamma11), 0.0);
}

TEST(DatabaseModel, AsymmetryIsUnitFreeAndZeroForSymmetricD) {
  Matrix7 D = isotropic_elastic_matrix(table1());
  EXPECT_EQ(tangent_asymmetry(D), 0.0);
  // 1e-6 of sqrt(D_11 D_55) in the gamma11 / kappa31 coupling (units Pa m).
  const double scale = std::sqrt(D(0, 0) * D(5, 5));
  D(0, 5) += 1e-6 * scale;
  EXPECT_NEAR(tangent_asymmetry(D), 1e-6, 1e-15);
  EXPECT_FALSE(DatabaseModel(D, 4, {}).symmetric_tangent());
  EXPECT_TRUE(DatabaseModel(isotropic_elastic_matrix(table1()), 4, {}).symmetric_tangent());
}

// Matrix identity: the full lookup of D = the in-plane block of the isotropic law, and the
// isotropic lookup of the same constants, give micropolar_elastic's solution to round-off.
TEST_F(LookupRun, LookupsEqualMicropolarElasticFedTheSameModuli) {
  const EringenConstants e = table1();
  const std::string key = testing::store_test_moduli(dir / "db", in_plane_block(isotropic_elastic_matrix(e)), e);
  const std::string db = (dir / "db").string();
  const auto elastic = run(fmt::format(R"({{"model":"micropolar_elastic","lambda":{},"mu":{},"kappa":{},"gamma":{}}})",
                                       e.lambda, e.mu, e.kappa, e.gamma),
                           "elastic");
  const auto full = run(R"({"model":"database","database":")" + db + R"(","rve":")" + key + R"(","lookup":"full"})",
                        "full");
  const auto iso = run(R"({"model":"database","database":")" + db + R"(","rve":")" + key + R"(","lookup":"isotropic"})",
                       "iso");
  for (const RunResult* r : {&full, &iso}) {
    ASSERT_TRUE(r->converged());
    EXPECT_EQ(r->summary["linear_solver"], "cholmod");
    EXPECT_EQ(r->summary["material"]["rve"], key);
    EXPECT_EQ(r->summary["material"]["boundary"], "relaxed");
    EXPECT_LE((r->last.d - elastic.last.d).cwiseAbs().maxCoeff(), 1e-12 * elastic.last.d.cwiseAbs().maxCoeff());
    double worst = 0.0, scale = 0.0;
    for (std::size_t g = 0; g < elastic.last.gauss_stress.size(); ++g)
      for (int c : in_plane_components) {
        worst = std::max(worst, std::abs(r->last.gauss_stress[g][c] - elastic.last.gauss_stress[g][c]));
        scale = std::max(scale, std::abs(elastic.last.gauss_stress[g][c]));
      }
    EXPECT_LE(worst, 1e-12 * scale);
    EXPECT_NEAR(r->summary["Kc"].get<double>(), elastic.summary["Kc"].get<double>(), 1e-12);
  }
  // sigma33: zero for the full lookup (no gamma33 row), lambda (gamma11 + gamma22) for the
  // isotropic one, as for micropolar_elastic.
  const auto& E = elastic.last.gauss_strain[0];
  EXPECT_EQ(full.last.gauss_stress[0][component::gamma33], 0.0);
  EXPECT_NEAR(iso.last.gauss_stress[0][component::gamma33], e.lambda * (E[0] + E[1]), 1e-9 * e.lambda * std::abs(E[0]));
  EXPECT_EQ(iso.summary["material"]["lambda"].get<double>(), e.lambda);
}

// The lookup of a database the run may not write (root's, 0755 directories and 0644 files,
// cleanly closed), run by 'nobody': it reads read-only and changes nothing.
TEST_F(LookupRun, AnotherUsersDatabaseIsLookedUpReadOnly) {
  if (::geteuid() != 0 || std::system("command -v setpriv > /dev/null") != 0)
    GTEST_SKIP() << "needs root and setpriv to run as another user";
  const EringenConstants e = table1();
  const std::string key = testing::store_test_moduli(dir / "db", in_plane_block(isotropic_elastic_matrix(e)), e);
  fs::remove(dir / "db" / ".lock");
  fs::permissions(dir / "db", fs::perms(0755));
  for (const auto& entry : fs::recursive_directory_iterator(dir / "db"))
    fs::permissions(entry.path(), entry.is_directory() ? fs::perms(0755) : fs::perms(0644));
  std::size_t files_before = 0;
  for ([[maybe_unused]] const auto& entry : fs::recursive_directory_iterator(dir / "db")) ++files_before;
  const fs::path work = dir / "as_nobody";
  fs::create_directories(work);
  fs::permissions(work, fs::perms::all);
  std::ofstream(work / "hole.json") << hole_config(
      R"({"model":"database","database":")" + (dir / "db").string() + R"(","rve":")" + key + R"(","lookup":"full"})",
      work / "out");
  const fs::path binary = fs::path(POLARGRAIN_BINARY_DIR) / "bin" / "fem_driver";
  const std::string command = "cd '" + work.string() + "' && setpriv --reuid=65534 --regid=65534 --clear-groups '" +
                              binary.string() + "' hole.json --log-level warn > stdout.txt 2> stderr.txt";
  const int status = std::system(command.c_str());
  std::stringstream errors;
  errors << std::ifstream(work / "stderr.txt").rdbuf();
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << errors.str();
  EXPECT_TRUE(fs::exists(work / "out")) << errors.str();
  std::size_t files_after = 0;
  for ([[maybe_unused]] const auto& entry : fs::recursive_directory_iterator(dir / "db")) ++files_after;
  EXPECT_EQ(files_after, files_before);
}

// An anisotropic, non-symmetric D (cubic-like with an extra gamma12-gamma21 and a
// gamma-kappa coupling): homogeneous strain with theta = theta0 is an exact FE solution when
// the supports prescribe it on the whole boundary and the body couple c = sigma12 - sigma21
// balances the moment (mu constant). The auto choice must take UMFPACK.
TEST(DatabaseModel, NonSymmetricAnisotropicPatchTestOnUmfpack) {
  Matrix7 D = embed_in_plane_tangent(in_plane_block(isotropic_elastic_matrix(table1())));
  D(component::gamma11, component::gamma11) *= 1.3;  // cubic: different axial and shear moduli
  D(component::gamma12, component::gamma21) += 2e8;  // non-symmetric
  D(component::kappa31, component::gamma12) += 5e6;  // gamma-kappa coupling, one way [Pa m]
  DatabaseModel model(D, 5 * 4 * 4, {});
  ASSERT_FALSE(model.symmetric_tangent());
  const Mesh mesh = testing::distorted_rectangle(5, 4, 1.0, 0.8, 0.2);
  const double A11 = 1e-4, A12 = -3e-5, A21 = 7e-5, A22 = -2e-5, theta0 = 4e-5;
  Vector7 E;
  E << A11, A22, 0.0, A12 + theta0, A21 - theta0, 0.0, 0.0;
  const Vector7 S = D * E;
  LoadCase loads;
  for (const char* b : {"left", "right", "bottom", "top"}) {
    loads.dirichlet.push_back(
        {b, NodalComponent::u1, [&](const Eigen::Vector2d& x) { return A11 * x.x() + A12 * x.y(); }});
    loads.dirichlet.push_back(
        {b, NodalComponent::u2, [&](const Eigen::Vector2d& x) { return A21 * x.x() + A22 * x.y(); }});
    loads.dirichlet.push_back({b, NodalComponent::theta3, constant(theta0)});
  }
  loads.body_load = constant(Eigen::Vector3d(0.0, 0.0, S[component::gamma12] - S[component::gamma21]));
  SolverOptions options;
  options.linear_solver = LinearSolverKind::umfpack;
  StaticSolver solver(mesh, loads, model, options);
  const auto reports = solver.run();
  ASSERT_TRUE(reports.back().converged) << reports.back().failure;
  for (const auto& strain : solver.strains()) EXPECT_LE((strain.values - E).cwiseAbs().maxCoeff(), 1e-12);
  for (const auto& stress : solver.stresses()) EXPECT_LE((stress.values - S).norm(), 1e-9 * S.norm());
}

TEST_F(LookupRun, MissingDatabaseKeyOrModuliAreOneLineErrors) {
  const std::string db = (dir / "db").string();
  const std::string where = (dir / "hole.json").string() + ": material.";
  EXPECT_EQ(error_of(R"({"model":"database","database":")" + db + R"(","rve":"cubic_5x5"})"),
            where + "database: no RVE database at " + db +
                " (fill it with rve_sampler, e.g. `rve_sampler configs/campaigns/identify_cubic_5x5.json`)");
  { database::Database empty(dir / "db", database::Database::Mode::write); }
  EXPECT_EQ(error_of(R"({"model":"database","database":")" + db + R"(","rve":"cubic_5x5"})"),
            where + "rve: no RVE 'cubic_5x5' in database " + db + " (the database is empty)");
  const EringenConstants e = table1();
  const std::string key = testing::store_test_moduli(dir / "db", in_plane_block(isotropic_elastic_matrix(e)), e);
  EXPECT_EQ(error_of(R"({"model":"database","database":")" + db + R"(","rve":"cubic_5x5"})"),
            where + "rve: no RVE 'cubic_5x5' in database " + db + " (it holds: " + key + ")");
  EXPECT_EQ(error_of(R"({"model":"database","database":")" + db + R"(","rve":")" + key + R"(","boundary":"affine"})"),
            where + "boundary: no affine moduli for RVE '" + key + "' in database " + db +
                " (run a perturbation job with \"boundary\": \"affine\")");
  EXPECT_NE(error_of(R"({"model":"database","database":")" + db + R"(","rve":")" + key + R"(","lookup":"nearest"})")
                .find("material.lookup"),
            std::string::npos);
  EXPECT_EQ(error_of(R"({"model":"database","database":")" + db + R"(","rve":")" + key + R"(","mu":1})"),
            where + "mu: unknown key");
  // Relative paths are relative to the config file's folder.
  EXPECT_EQ(error_of(R"({"model":"database","database":"db","rve":")" + key + R"(","lookup":"nearest"})")
                .find("no RVE database"),
            std::string::npos);
}

// Two relaxed identifications of one RVE (another delta): the lookup names both instead of
// taking the newest.
TEST_F(LookupRun, SeveralIdentificationsAreAOneLineErrorListingThem) {
  const EringenConstants e = table1();
  const std::string key = testing::store_test_moduli(dir / "db", in_plane_block(isotropic_elastic_matrix(e)), e);
  {
    database::Database db(dir / "db", database::Database::Mode::write);
    database::JobRecord job = db.read_job("test_perturbation_relaxed");
    job.key = "test_perturbation_relaxed_delta_2e-6";
    job.definition["delta"] = 2e-6;
    db.store_job(job);
  }
  const std::string message = error_of(R"({"model":"database","database":")" + (dir / "db").string() + R"(","rve":")" +
                                       key + R"("})");
  EXPECT_NE(message.find("material.boundary: database " + (dir / "db").string() + ": RVE " + key +
                         ": 2 identifications match relaxed: job test_perturb (relaxed, delta 1e-06, second_order, "
                         "consistent), job test_perturb (relaxed, delta 2e-06, second_order, consistent)"),
            std::string::npos)
      << message;
}

// With two identifications of one RVE and boundary (two deltas, the second D twice the
// first), naming the delta picks that one: its D reaches the solve (the displacement halves
// under the same traction), and summary.json names the RVE, the job and the database.
TEST_F(LookupRun, NamingTheIdentificationPicksItAndTheSummaryNamesIt) {
  const EringenConstants e = table1();
  const std::string key = testing::store_test_moduli(dir / "db", in_plane_block(isotropic_elastic_matrix(e)), e);
  const std::string second = "test_perturbation_relaxed_delta_2e-6";
  {
    database::Database db(dir / "db", database::Database::Mode::write);
    database::JobRecord job = db.read_job("test_perturbation_relaxed");
    job.key = second;
    job.definition["delta"] = 2e-6;
    job.moduli->D *= 2.0;
    db.store_job(job);
  }
  const std::string material = R"({"model":"database","database":")" + (dir / "db").string() + R"(","rve":")" +
                               key.substr(0, 12) + R"(","identification":{"delta":)";
  const RunResult first = run(material + "1e-6}}", "first");
  const RunResult doubled = run(material + "2e-6}}", "doubled");
  EXPECT_EQ(first.summary["material"]["job"], "test_perturbation_relaxed");
  EXPECT_EQ(doubled.summary["material"]["job"], second);
  EXPECT_EQ(doubled.summary["material"]["rve"], key);  // the 12-character prefix resolved
  EXPECT_EQ(doubled.summary["material"]["database"], (dir / "db").string());
  EXPECT_EQ(doubled.summary["material"]["identification"], "relaxed, delta 2e-06, second_order, consistent");
  const double u_first = first.last.d.cwiseAbs().maxCoeff();
  const double u_doubled = doubled.last.d.cwiseAbs().maxCoeff();
  EXPECT_NEAR(u_doubled / u_first, 0.5, 1e-9);
  // A delta no identification has is an error naming the key and listing what there is.
  const std::string message = error_of(material + "5e-6}}");
  EXPECT_NE(message.find("material.identification: "), std::string::npos) << message;
  EXPECT_NE(message.find("delta 2e-06"), std::string::npos) << message;
}

// A periodic cell's moduli (docs/identification.md §8-§9): the cubic lattice's D with
// c1212 = c1221 (kappa = 0: the skew strain carries no stress) and a couple-stress gamma; the
// isotropic fit has kappa = 0. The FEM is definite as long as theta3 is fixed somewhere.
struct PeriodicLookup : LookupRun {
  static constexpr double c1111 = 8.2828e9, c1122 = 3.7172e9, c1212 = 4.2e9, gamma = 4.2e7;
  static Eigen::Matrix<double, 6, 6> periodic_D(double skew = 0.0) {
    Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
    D(0, 0) = D(1, 1) = c1111;
    D(0, 1) = D(1, 0) = c1122;
    D(2, 2) = D(3, 3) = c1212 + skew;
    D(2, 3) = D(3, 2) = c1212;
    D(4, 4) = D(5, 5) = gamma;
    return D;
  }
  static EringenConstants periodic_fit() { return {.lambda = 2.7586e9, .mu = 3.2414e9, .kappa = 0.0, .gamma = gamma}; }
  std::string store() {
    key = testing::store_test_moduli(dir / "db", periodic_D(), periodic_fit(), "periodic");
    return key;
  }
  std::string lookup(const std::string& which) const {
    return R"({"model":"database","database":")" + (dir / "db").string() + R"(","rve":")" + key +
           R"(","boundary":"periodic","lookup":")" + which + R"("})";
  }
  // The hole-free square [0, 0.5]^2 pulled by t = 1e6 Pa on the right (a uniform uniaxial
  // stress), its apparent modulus t W / u of the loaded edge.
  RunResult run_hole_free(const std::string& material, const std::string& label) {
    const std::string text = R"({"material": )" + material + R"(,
      "mesh": {"generator": "rectangle", "width": 0.5, "height": 0.5, "nx": 4, "ny": 4},
      "boundary_conditions": {"left": {"u1": 0, "theta3": 0}, "bottom": {"u2": 0, "theta3": 0}},
      "loading": {"traction": {"right": [1e6, 0]}},
      "probes": [{"type": "apparent_modulus", "boundary": "right"}],
      "output": {"dir": ")" + (dir / label).string() + R"(", "vtu": false, "hdf5": false}})";
    return run_problem(parse_config(text, (dir / "square.json").string()));
  }
  std::string key;
};

// The full lookup of a periodic D is that D: equal to micropolar_linear fed the same D, but
// for the skew stiffness micropolar_linear needs to be definite (1 Pa on c1212 against 4.2e9:
// a 1e-9 effect, far below the 1e-7 asserted; without it micropolar_linear refuses the D).
TEST_F(PeriodicLookup, FullLookupIsMicropolarLinearWithTheSameD) {
  store();
  const RunResult full = run(lookup("full"), "full");
  const Matrix7 D = embed_in_plane_tangent(periodic_D(1.0));
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < 7; ++i) {
    rows.push_back(nlohmann::json::array());
    for (int j = 0; j < 7; ++j) rows.back().push_back(i == 2 && j == 2 ? 1.0 : D(i, j));  // gamma33 row: 1 Pa
  }
  const RunResult linear = run(nlohmann::json({{"model", "micropolar_linear"}, {"D", rows}}).dump(), "linear");
  ASSERT_TRUE(full.converged());
  ASSERT_TRUE(linear.converged());
  EXPECT_EQ(full.summary["material"]["boundary"], "periodic");
  EXPECT_EQ(full.summary["material"]["kappa"], 0.0);
  EXPECT_NEAR(full.summary["material"]["l"].get<double>(), std::sqrt(gamma / (4 * 3.2414e9)), 1e-15);
  const double scale = linear.last.d.cwiseAbs().maxCoeff();
  EXPECT_LE((full.last.d - linear.last.d).cwiseAbs().maxCoeff(), 1e-7 * scale);
  EXPECT_NEAR(full.summary["Kc"].get<double>(), linear.summary["Kc"].get<double>(), 1e-7);
}

// Hole-free uniaxial stress: the full lookup's apparent modulus is c1111 - c1122^2 / c1111,
// the isotropic one's (kappa = 0) the plane-strain 4 mu (lambda + mu) / (lambda + 2 mu).
TEST_F(PeriodicLookup, HoleFreeApparentModulusIsTheClosedForm) {
  store();
  const RunResult full = run_hole_free(lookup("full"), "full");
  const RunResult iso = run_hole_free(lookup("isotropic"), "iso");
  const double full_closed = c1111 - c1122 * c1122 / c1111;
  const EringenConstants e = periodic_fit();
  const double iso_closed = 4 * e.mu * (e.lambda + e.mu) / (e.lambda + 2 * e.mu);
  EXPECT_NEAR(full.summary["probes"]["apparent_modulus"]["value"].get<double>(), full_closed, 1e-9 * full_closed);
  EXPECT_NEAR(iso.summary["probes"]["apparent_modulus"]["value"].get<double>(), iso_closed, 1e-9 * iso_closed);
}

// Without a theta3 support the rotation of kappa = 0 is free: the solver refuses in one line
// naming the rotation.
TEST_F(PeriodicLookup, FreeRotationIsAOneLineError) {
  store();
  std::string text = hole_config(lookup("full"), dir / "free");
  const std::string support = R"(, "theta3": 0})";
  for (int k = 0; k < 2; ++k) {  // the left and the bottom edge's
    const std::size_t at = text.find(support);
    ASSERT_NE(at, std::string::npos) << text;
    text = text.substr(0, at) + "}" + text.substr(at + support.size());
  }
  try {
    run_problem(parse_config(text, (dir / "free.json").string()));
    ADD_FAILURE() << "a free rotation solved";
  } catch (const Error& error) {
    const std::string m = error.what();
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
    EXPECT_NE(m.find("rotation"), std::string::npos) << m;
  }
}

}  // namespace
}  // namespace polargrain::fem_driver
