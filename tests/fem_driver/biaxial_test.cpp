// The drained biaxial test (docs/fem/biaxial.md) on a reduced specimen: 2 x 4 elements of
// live DEM (the 5 x 5 cohesive array, elastic under compression), confinement 100 kPa.
// What can fail: the consolidated state is in equilibrium with the confinement (no motion
// and no deviator when the top does not move); the lateral stress equals the confinement
// at every Gauss point of a homogeneous run; the homogeneous specimen follows one RVE
// driven along the same mixed path (axial strain given, lateral stress = -p), solved here
// independently; first-order kinematics symmetrize; the band-width measure of a known
// band; the load-balance report.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem_driver/assembly/assembly.hpp"
#include "fem_driver/assembly/dof_map.hpp"
#include "fem_driver/coupling/dem_rve_model.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/run/biaxial_problem.hpp"
#include "fem_driver/run/confined_specimen_model.hpp"
#include "fem_driver/run/fem_config.hpp"
#include "fem_driver/run/fem_run.hpp"
#include "live_support.hpp"

namespace polargrain::fem_driver {
namespace {

constexpr double confinement_pa = 1e5;  // [Pa]
constexpr double biaxial_rate = 1e-4;  // axial strain per step

nlohmann::json biaxial_config(const std::filesystem::path& out, const std::string& kinematics, int steps,
                              double axial_rate) {
  return {{"mesh", {{"generator", "rectangle"}, {"width", 0.05}, {"height", 0.1}, {"nx", 2}, {"ny", 4}}},
          {"material",
           {{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}, {"kinematics", kinematics}}},
          {"biaxial", {{"confinement", confinement_pa}, {"axial_strain_per_step", axial_rate}, {"prestrain", "auto"}}},
          {"loading", {{"steps", steps}}},
          {"solver", {{"tolerance", 1e-10}, {"max_iterations", 100}, {"threads", 2}}},
          {"output", {{"dir", out.string()}, {"hdf5", false}}}};
}

RunResult run_biaxial(const nlohmann::json& config) {
  return run_problem(parse_config(config.dump(), "biaxial_test.json"));
}

std::filesystem::path biaxial_scratch(const std::string& name) {
  return std::filesystem::temp_directory_path() / ("polargrain_biaxial_" + std::to_string(::getpid())) / name;
}

TEST(Biaxial, ConsolidatedStateIsInEquilibriumWithTheConfinement) {
  // (a) The reference stress is exact: the uniform sigma_c = -p I has, on the free dofs, the
  // internal force of the confinement traction on the sides (its platen part acts on the
  // prescribed u2 only), so "S - sigma_c = 0" is "in equilibrium with the confinement".
  Mesh mesh = rectangle_mesh({.width = 0.05, .height = 0.1, .nx = 2, .ny = 4});
  BiaxialConfig config;
  config.confinement = confinement_pa;
  add_biaxial_node_sets(mesh, config);
  const LoadCase fixed = biaxial_load_case(config, 0.1, 1);
  const DofMap dofs(mesh, fixed);
  const Assembler assembler(mesh, dofs, 1);
  std::vector<GeneralizedStress> sigma_c(assembler.gauss_point_count());
  for (auto& s : sigma_c) {
    s.values.setZero();
    s.values[0] = s.values[1] = -confinement_pa;
  }
  LoadCase confinement = fixed;
  confinement.boundary_loads = {{"left", constant(Eigen::Vector3d(confinement_pa, 0.0, 0.0))},
                                {"right", constant(Eigen::Vector3d(-confinement_pa, 0.0, 0.0))}};
  const Eigen::VectorXd internal = dofs.free_part(assembler.internal_force(sigma_c));
  const Eigen::VectorXd external = dofs.free_part(assembler.external_force(mesh, confinement));
  EXPECT_GT(external.norm(), 0.0);
  EXPECT_LT((internal - external).norm(), 1e-12 * external.norm());

  // (b) Every point consolidated: the model answers S - sigma_c = 0 at zero FEM strain, and
  // the RVE holds -p both ways.
  const auto dem = [](std::size_t n) {
    return testing::model_from({{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}}, n, 1);
  };
  ConfinedSpecimenModel model(8, confinement_pa, ConfinedPart{.make = dem, .prestrain = std::nullopt});
  model.consolidate();
  EXPECT_LT(model.base_prestrain().values[0] + model.base_prestrain().values[1], 0.0);
  std::vector<GeneralizedStrain> zero(8);
  for (auto& e : zero) e.values.setZero();
  std::vector<GeneralizedStress> s(8);
  std::vector<PointStatus> status(8);
  model.update(zero, s, status);
  ASSERT_TRUE(all_converged(status));
  for (const auto& x : s) EXPECT_LT(x.values.cwiseAbs().maxCoeff(), 1e-6 * confinement_pa);
  const nlohmann::json described = model.describe();
  const auto& o = described["specimen"]["ordinary"];
  EXPECT_NEAR(o["consolidated_sigma11"].get<double>(), -confinement_pa, 1e-6 * confinement_pa);
  EXPECT_NEAR(o["consolidated_sigma22"].get<double>(), -confinement_pa, 1e-6 * confinement_pa);

  // (c) The run's step 0 says the same: no deviator, axial = lateral = p.
  const RunResult r = run_biaxial(biaxial_config(biaxial_scratch("zero"), "second_order", 1, biaxial_rate));
  ASSERT_TRUE(r.converged());
  const auto& step0 = r.summary["biaxial"]["steps"][0];
  EXPECT_EQ(step0["step"].get<int>(), 0);
  EXPECT_NEAR(step0["axial_stress"].get<double>(), confinement_pa, 1e-6 * confinement_pa);
  EXPECT_NEAR(step0["deviator"].get<double>(), 0.0, 1e-6 * confinement_pa);
}

TEST(Biaxial, HomogeneousSpecimenFollowsOneRveOnTheSameMixedPath) {
  constexpr int steps = 3;
  const RunResult r = run_biaxial(biaxial_config(biaxial_scratch("homogeneous"), "second_order", steps, biaxial_rate));
  ASSERT_TRUE(r.converged()) << r.summary.dump(1);
  // Lateral stress = confinement at every Gauss point, and one strain everywhere.
  for (std::size_t g = 0; g < r.last.gauss_stress.size(); ++g) {
    EXPECT_NEAR(r.last.gauss_stress[g][0], -confinement_pa, 1e-6 * confinement_pa) << "Gauss point " << g;
    EXPECT_NEAR(r.last.gauss_strain[g][0], r.last.gauss_strain[0][0], 1e-9 * biaxial_rate) << "Gauss point " << g;
    EXPECT_NEAR(r.last.gauss_strain[g][1], -steps * biaxial_rate, 1e-9 * biaxial_rate) << "Gauss point " << g;
  }
  // One RVE, consolidated at the same eps0, driven step by step: gamma22 given, gamma11 such
  // that sigma11 = -p (secant), committed each step.
  const auto& e0 = r.summary["material"]["specimen"]["ordinary"]["prestrain"];
  const double eps11 = e0[0].get<double>(), eps22 = e0[1].get<double>();
  EXPECT_LT(std::abs(e0[2].get<double>()), 1e-12 * std::abs(eps11));  // the square array: no shear to consolidate
  auto rve = testing::model_from({{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}}, 1, 1);
  const auto stress_at = [&](double e11, double e22) {
    GeneralizedStrain e;
    e.values.setZero();
    e.values[0] = e11;
    e.values[1] = e22;
    GeneralizedStress s;
    PointStatus status;
    rve->update(std::span<const GeneralizedStrain>(&e, 1), std::span<GeneralizedStress>(&s, 1),
                std::span<PointStatus>(&status, 1));
    EXPECT_TRUE(status.converged);
    return s;
  };
  double e11 = eps11;
  const auto& rows = r.summary["biaxial"]["steps"];
  for (int n = 1; n <= steps; ++n) {
    const double e22 = eps22 - n * biaxial_rate;
    double a = e11, fa = stress_at(a, e22).values[0] + confinement_pa, b = a + 1e-5, fb = stress_at(b, e22).values[0] + confinement_pa;
    for (int it = 0; it < 20 && std::abs(fb) > 1e-9 * confinement_pa; ++it) {
      const double c = b - fb * (b - a) / (fb - fa);
      a = b;
      fa = fb;
      b = c;
      fb = stress_at(b, e22).values[0] + confinement_pa;
    }
    e11 = b;
    const GeneralizedStress s = stress_at(e11, e22);
    rve->commit();
    const auto& row = rows[static_cast<std::size_t>(n)];
    EXPECT_NEAR(row["axial_stress"].get<double>(), -s.values[1], 1e-6 * std::abs(s.values[1])) << "step " << n;
    EXPECT_NEAR(row["volumetric_strain"].get<double>(), (e11 - eps11) + (e22 - eps22), 1e-6 * biaxial_rate) << "step " << n;
    EXPECT_NEAR(row["axial_strain"].get<double>(), n * biaxial_rate, 1e-12);
  }
  EXPECT_NEAR(r.last.gauss_strain[0][0] + eps11, e11, 1e-6 * biaxial_rate);
  // Compression along 2 with the sides free to expand: a deviator, lateral strain > 0.
  EXPECT_GT(rows[static_cast<std::size_t>(steps)]["deviator"].get<double>(), 0.0);
  EXPECT_GT(r.last.gauss_strain[0][0], 0.0);
  // The live model's load balance: one entry per committed step (the consolidation and the
  // steps), each idle fraction in [0, 1).
  const auto& balance = r.summary["material"]["load_balance"];
  EXPECT_EQ(balance["steps"].size(), steps + 1);
  for (const auto& s : balance["steps"]) {
    EXPECT_GE(s["idle_fraction"].get<double>(), 0.0);
    EXPECT_LT(s["idle_fraction"].get<double>(), 1.0);
  }
  EXPECT_TRUE(std::filesystem::exists(biaxial_scratch("homogeneous") / "biaxial.csv"));
  EXPECT_TRUE(std::filesystem::exists(biaxial_scratch("homogeneous") / "biaxial_step_0003.vtu"));
}

TEST(Biaxial, FirstOrderRunFixesRotationsAndMatchesTheHomogeneousSecondOrderRun) {
  const RunResult first = run_biaxial(biaxial_config(biaxial_scratch("first"), "first_order", 2, biaxial_rate));
  const RunResult second = run_biaxial(biaxial_config(biaxial_scratch("second"), "second_order", 2, biaxial_rate));
  ASSERT_TRUE(first.converged() && second.converged());
  // theta3 fixed at every node: the free dofs are the u dofs less the bottom's u2 and one u1.
  const int nodes = 3 * 5, bottom_top = 2 * 3;
  EXPECT_EQ(first.summary["n_free_dofs"].get<int>(), 2 * nodes - bottom_top - 1);
  // Homogeneous and without rotation, the two kinematics see the same strain.
  const auto& a = first.summary["biaxial"]["steps"][2];
  const auto& b = second.summary["biaxial"]["steps"][2];
  EXPECT_NEAR(a["axial_stress"].get<double>(), b["axial_stress"].get<double>(), 1e-8 * confinement_pa);
  EXPECT_EQ(first.summary["material"]["kinematics"], "first_order");
}

TEST(Biaxial, FirstOrderKinematicsSeeOnlyTheSymmetricStrain) {
  auto model = testing::model_from(
      {{"model", "dem"}, {"file", testing::cubic_5x5_rve_file().string()}, {"kinematics", "first_order"}}, 2, 1);
  std::vector<GeneralizedStrain> e(2);
  for (auto& x : e) x.values.setZero();
  e[0].values << -1e-4, 2e-5, 0.0, 3e-5, -1e-5, 2e-4, -1e-4;  // skew part and curvature
  e[1].values << -1e-4, 2e-5, 0.0, 1e-5, 1e-5, 0.0, 0.0;      // their symmetric, flat part
  std::vector<GeneralizedStress> s(2);
  std::vector<PointStatus> status(2);
  std::vector<Matrix7> tangents(2);
  model->update(e, s, status, tangents);
  ASSERT_TRUE(all_converged(status));
  EXPECT_LT((s[0].values - s[1].values).norm(), 1e-9 * s[1].values.norm());
  EXPECT_DOUBLE_EQ(s[0].values[3], s[0].values[4]);  // sigma12 = sigma21
  EXPECT_EQ(s[0].values[5], 0.0);
  EXPECT_EQ(s[0].values[6], 0.0);
  // K^e: no stiffness on the skew strain (gamma12 - gamma21) and the curvature.
  Matrix7 k;
  model->elastic_tangents(std::span<Matrix7>(&k, 1));
  Vector7 skew = Vector7::Zero();
  skew[3] = 1.0;
  skew[4] = -1.0;
  EXPECT_LT((k * skew).norm(), 1e-12 * k.norm());
  EXPECT_EQ(k.col(5).norm() + k.col(6).norm(), 0.0);
  EXPECT_GT(k(0, 0), 0.0);
  EXPECT_LT((tangents[0] * skew).norm(), 1e-12 * tangents[0].norm());
}

TEST(Biaxial, BandWidthOfAKnownBand) {
  // A 45 degree band of width w through the centre of a fine grid of unit-weight points.
  const double w = 0.1, h = 0.005;
  std::vector<double> values, weights;
  std::vector<Eigen::Vector2d> positions;
  const Eigen::Vector2d normal = Eigen::Vector2d(1.0, -1.0).normalized(), centre(0.5, 0.5);
  for (double x = h / 2; x < 1.0; x += h)
    for (double y = h / 2; y < 1.0; y += h) {
      positions.emplace_back(x, y);
      weights.push_back(h * h);
      values.push_back(std::abs((positions.back() - centre).dot(normal)) < w / 2 ? 1.0 : 0.2);
    }
  const nlohmann::json band = shear_band_width(values, weights, positions, 1.0);
  EXPECT_NEAR(band["angle_degrees"].get<double>(), 45.0, 0.5);
  EXPECT_NEAR(band["width_area_over_length"].get<double>(), w, 0.05 * w);
  EXPECT_NEAR(band["width_second_moment"].get<double>(), w, 0.05 * w);
  EXPECT_NEAR(band["length"].get<double>(), std::sqrt(2.0), 0.05);
}

TEST(Biaxial, ConfigErrorsNameTheKey) {
  nlohmann::json c = biaxial_config(biaxial_scratch("bad"), "second_order", 1, biaxial_rate);
  c["biaxial"]["imperfection"] = {{"elements", {8}}, {"material", c["material"]}};
  EXPECT_THROW(
      {
        try {
          parse_fem_config(parse_config(c.dump(), "b.json"));
        } catch (const Error& e) {
          EXPECT_NE(std::string(e.what()).find("biaxial.imperfection"), std::string::npos) << e.what();
          throw;
        }
      },
      Error);
  c = biaxial_config(biaxial_scratch("bad"), "second_order", 1, biaxial_rate);
  c["boundary_conditions"] = {{"left", {{"u1", 0.0}}}};
  EXPECT_THROW(parse_fem_config(parse_config(c.dump(), "b.json")), Error);
  c = biaxial_config(biaxial_scratch("bad"), "second_order", 1, biaxial_rate);
  c["material"]["kinematics"] = "third_order";
  EXPECT_THROW(parse_fem_config(parse_config(c.dump(), "b.json")), Error);
}

}  // namespace
}  // namespace polargrain::fem_driver
