// The nonlinear DNS (load steps, bond breaking, friction) against values it must reproduce:
//  - below the first break it is the linear DNS (the same stiffness: one Newton step per
//    load step) at every step's load;
//  - a hole-free nearest-neighbour plate stretches uniformly (every bond along x at N = kn
//    2R eps), so its first bond breaks where kn 2R eps = tensile_strength: under displacement
//    control in the step whose edge displacement first reaches U* = eps* (W - R), under
//    traction control at t* = tensile_strength / (2R), past which it has no equilibrium;
//  - after steps with breaks every grain is in equilibrium and every intact bond carries its
//    reference stiffness times its deformation, every open broken one nothing;
//  - a grain pressed between two held grains (overlap delta) and pushed along its contacts
//    sticks with the reaction 2 ks U until ks U = mu kn delta, then slides at 2 mu kn delta.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "core/error.hpp"
#include "fem_driver/dns/dns_run.hpp"
#include "fem_driver/dns/lattice_specimen.hpp"
#include "fem_driver/dns/linear_dns.hpp"
#include "fem_driver/dns/nonlinear_dns.hpp"

namespace polargrain::fem_driver {
namespace {

nlohmann::json breakable_law(double interaction_radius_factor, double tensile_strength, double shear_cohesion) {
  return {{"law", "cohesive_bond"},
          {"interaction_radius_factor", interaction_radius_factor},
          {"kr", 2e5},
          {"kn", 4e9},
          {"ks", 4e8},
          {"tensile_strength", tensile_strength},
          {"shear_cohesion", shear_cohesion},
          {"friction", 0.5}};
}

double nonlinear_dns_max_abs(const Eigen::VectorXd& v) { return v.cwiseAbs().maxCoeff(); }

TEST(NonlinearDns, BelowTheFirstBreakItIsTheLinearDns) {
  for (const bool quarter : {true, false}) {
    SCOPED_TRACE(quarter ? "quarter" : "full plate");
    const GrainSpecimen s = make_lattice_specimen({.radius = 0.025,
                                                   .half_width = 0.25,
                                                   .hole_radius = 0.06,
                                                   .material = breakable_law(1.5, 1e9, 1e9),
                                                   .quarter = quarter});
    const double t = 1e6;
    const int steps = 3;
    int checked = 0;
    const NonlinearDnsResult r = solve_nonlinear_dns(
        s, edge_load(s, DnsControl::traction, t), {.steps = steps}, [&](const NonlinearDnsResult& so_far) {
          const DnsStepRecord& step = so_far.steps.back();
          const LinearDnsSolution linear = solve_linear_dns(s, t * step.load_factor);
          const LinearDnsSolution& d = so_far.state;
          EXPECT_LT((d.dofs - linear.dofs).cwiseAbs().maxCoeff(), 1e-8 * nonlinear_dns_max_abs(linear.dofs))
              << step.step;
          for (std::size_t p = 0; p < s.size(); ++p)
            EXPECT_LT((d.grain_stress[p] - linear.grain_stress[p]).cwiseAbs().maxCoeff(), 1e-8 * t) << p;
          EXPECT_NEAR(d.apparent_modulus, linear.apparent_modulus, 1e-8 * linear.apparent_modulus);
          EXPECT_NEAR(step.edge_stress, t * step.load_factor, 1e-8 * t);
          EXPECT_EQ(step.broken_bonds, 0u);
          EXPECT_EQ(step.iterations, 1);  // the bonds are linear: one solve per step
          ++checked;
        });
    EXPECT_TRUE(r.completed);
    EXPECT_EQ(checked, steps);
  }
}

// Hole-free, nearest neighbours only: u_x = eps x, every bond along x at N = kn 2R eps.
GrainSpecimen stretched_uniform_plate(double tensile_strength) {
  return make_lattice_specimen({.radius = 0.05,
                                .half_width = 0.2,
                                .hole_radius = 0.0,
                                .material = breakable_law(1.05, tensile_strength, 1e12),
                                .quarter = true});
}

TEST(NonlinearDns, AStretchedPlateBreaksItsFirstBondAtTheBondStrength) {
  const double strength = 2e5, kn = 4e9, r = 0.05, w = 0.2;
  const GrainSpecimen s = stretched_uniform_plate(strength);
  const double strain = strength / (kn * 2 * r), critical = strain * (w - r);
  const int steps = 10;
  const double target = 1.73 * critical;  // U* in step 6 (0.173 U* per step)
  const NonlinearDnsResult result = solve_nonlinear_dns(s, edge_load(s, DnsControl::displacement, target),
                                                        {.steps = steps});
  ASSERT_TRUE(result.completed) << result.stopped;
  const int expected = static_cast<int>(std::ceil(critical / (target / steps)));
  ASSERT_EQ(expected, 6);
  for (const DnsStepRecord& step : result.steps) {
    SCOPED_TRACE(step.step);
    const double u = target * step.load_factor;
    EXPECT_NEAR(step.edge_displacement, u, 1e-12 * target);
    if (step.step < expected) {
      EXPECT_EQ(step.broken_bonds, 0u);
      EXPECT_NEAR(step.edge_stress, kn * u / (w - r), 1e-8 * strength / (2 * r));  // C11 = kn, nu = 0
    } else {
      EXPECT_GT(step.broken_bonds, 0u);
      EXPECT_LT(step.edge_stress, kn * u / (w - r) * (1 - 1e-3));  // softened
    }
  }

  // Under traction control the first break is the peak: the run stops just below t*.
  const double t_critical = strength / (2 * r);
  const NonlinearDnsSettings settings{.steps = 5, .max_cuts = 6};
  const NonlinearDnsResult traction = solve_nonlinear_dns(s, edge_load(s, DnsControl::traction, 1.5 * t_critical),
                                                          settings);
  EXPECT_FALSE(traction.completed);
  EXPECT_EQ(traction.steps.size(), 3u);  // 0.3, 0.6, 0.9 t*; step 4 (1.2 t*) has no equilibrium
  const double reached = 1.5 * traction.load_factor;
  EXPECT_LE(reached, 1.0);
  EXPECT_GE(reached, 1.0 - 1.5 * 0.2 / 64);  // within the smallest cut increment of t*
}

TEST(NonlinearDns, AfterBreaksEveryGrainIsInEquilibriumAndEveryBondObeysTheLaw) {
  const GrainSpecimen s = make_lattice_specimen({.radius = 0.025,
                                                 .half_width = 0.25,
                                                 .hole_radius = 0.06,
                                                 .material = breakable_law(1.5, 2e5, 2e5),
                                                 .quarter = true});
  int broken_steps = 0;
  const NonlinearDnsResult r = solve_nonlinear_dns(
      s, edge_load(s, DnsControl::displacement, 2.4e-4), {.steps = 12}, [&](const NonlinearDnsResult& so_far) {
        const DnsStepRecord& step = so_far.steps.back();
        if (step.broken_bonds == 0) return;
        ++broken_steps;
        const LinearDnsSolution& d = so_far.state;
        const double scale = nonlinear_dns_max_abs(d.internal_force);
        for (std::size_t p = 0; p < s.size(); ++p) {
          if (s.edge_length[p] == 0.0) {
            EXPECT_NEAR(d.internal_force(3 * p + 0), 0.0, 1e-8 * scale) << p;
          }
          EXPECT_NEAR(d.internal_force(3 * p + 1), 0.0, 1e-8 * scale) << p;
          EXPECT_NEAR(d.internal_force(3 * p + 2), 0.0, 1e-8 * scale * s.spec.radius) << p;
        }
        for (std::size_t c = 0; c < s.bonds.size(); ++c) {
          const SpecimenBond& bond = s.bonds[c];
          Eigen::Matrix<double, 6, 1> u;
          u << d.dofs.segment<3>(3 * bond.a), d.dofs.segment<3>(3 * bond.b);
          const dem::ContactState& state = so_far.bonds[c];
          if (state.bonded) {
            EXPECT_LT((d.bond_load[c] - s.stiffness(c) * u).cwiseAbs().maxCoeff(), 1e-8 * scale) << c;
          } else if (!state.active) {
            EXPECT_EQ(d.bond_load[c].cwiseAbs().maxCoeff(), 0.0) << c;
          }
        }
      });
  ASSERT_TRUE(r.completed) << r.stopped;
  EXPECT_GE(broken_steps, 4);  // from step 7 on (the curve in docs/fem/dns.md §5)
  EXPECT_GT(r.steps.back().broken_bonds, 0u);
}

// The quarter with its mirror bonds is the full plate past the first breaks too, while the
// full plate's breaks stay symmetric (its first two: the bonds across x = 0 above and below
// the hole, the quarter's one bond to its own image); later the full plate breaks one of
// two mirror bonds first and leaves the symmetric path.
TEST(NonlinearDns, TheQuarterBreaksAsTheFullPlate) {
  NonlinearDnsResult result[2];
  for (const bool quarter : {true, false}) {
    const GrainSpecimen s = make_lattice_specimen({.radius = 0.025,
                                                   .half_width = 0.25,
                                                   .hole_radius = 0.06,
                                                   .material = breakable_law(1.5, 2e5, 2e5),
                                                   .quarter = quarter});
    result[quarter ? 0 : 1] = solve_nonlinear_dns(s, edge_load(s, DnsControl::displacement, 1.6e-4), {.steps = 8});
  }
  ASSERT_TRUE(result[0].completed && result[1].completed);
  for (std::size_t k = 0; k < 8; ++k) {
    SCOPED_TRACE(k + 1);
    EXPECT_NEAR(result[1].steps[k].edge_stress, result[0].steps[k].edge_stress, 1e-8 * result[0].steps[k].edge_stress);
    EXPECT_EQ(result[1].steps[k].broken_bonds, 2 * result[0].steps[k].broken_bonds);
  }
  EXPECT_EQ(result[0].steps[6].broken_bonds, 1u);  // the first break, at 0.14 mm
  EXPECT_EQ(result[0].steps[5].broken_bonds, 0u);
}

// Conjugate gradients preconditioned by the last factor (the large specimens' directions)
// reach the states the factored directions reach: the same curve, the same breaks.
TEST(NonlinearDns, PreconditionedDirectionsGiveTheFactoredCurve) {
  const GrainSpecimen s = make_lattice_specimen({.radius = 0.025,
                                                 .half_width = 0.25,
                                                 .hole_radius = 0.06,
                                                 .material = breakable_law(1.5, 2e5, 2e5),
                                                 .quarter = true});
  const NonlinearDnsLoad load = edge_load(s, DnsControl::displacement, 2.4e-4);
  const NonlinearDnsResult factored = solve_nonlinear_dns(s, load, {.steps = 12});
  const NonlinearDnsResult preconditioned = solve_nonlinear_dns(s, load, {.steps = 12, .preconditioned_from_dofs = 0});
  EXPECT_EQ(factored.preconditioned_directions, 0);
  EXPECT_GT(preconditioned.preconditioned_directions, 0);
  EXPECT_LT(preconditioned.factorizations, factored.factorizations);
  ASSERT_EQ(preconditioned.steps.size(), factored.steps.size());
  for (std::size_t k = 0; k < factored.steps.size(); ++k) {
    EXPECT_EQ(preconditioned.steps[k].broken_bonds, factored.steps[k].broken_bonds) << k;
    EXPECT_NEAR(preconditioned.steps[k].edge_stress, factored.steps[k].edge_stress, 1e-8 * 3.5e6) << k;
  }
  EXPECT_GT(factored.steps.back().broken_bonds, 0u);
}

// Grain b between a (below) and c (above), both held, overlapping each by delta, and
// touching a held grain e on its right: a force F along x on b closes the contact with e and
// shears the two others (u_s = -u on the lower, +u on the upper). Sticking, u = F / (2 ks +
// kn); the contacts with a and c slide when ks u = mu kn delta, i.e. at F* = mu kn delta (2 ks
// + kn) / ks; past it u = (F - 2 mu kn delta) / kn. b neither moves along y nor turns (the
// mirror symmetry about its row).
TEST(NonlinearDns, AGrainBetweenTwoSlidesAtItsClosedFormThreshold) {
  const double radius = 0.05, delta = 1e-4, kn = 4e9, ks = 1e9, mu = 0.3;
  const double d = 2 * radius - delta;
  GrainSpecimen s;
  s.spec.radius = radius;
  s.spec.quarter = false;
  s.spec.material = {{"law", "linear_frictional"}, {"kn", kn}, {"ks", ks}, {"friction", mu}, {"kr", 1e5}};
  s.positions = {{0.0, 0.0}, {0.0, d}, {0.0, 2 * d}, {2 * radius, d}};
  s.radii.assign(4, radius);
  s.area.assign(4, 4 * radius * radius);
  s.edge_length.assign(4, 0.0);
  s.edge_offset.assign(4, 0.0);
  s.bond_stiffness.assign(1, BondStiffness::Zero());
  for (const auto& [a, b] : {std::pair<std::size_t, std::size_t>{0, 1}, {1, 2}, {1, 3}})
    s.bonds.push_back({.a = a, .b = b, .b_position = s.positions[b]});
  NonlinearDnsLoad load;
  load.force = Eigen::VectorXd::Zero(12);
  const double limit = mu * kn * delta, critical = limit * (2 * ks + kn) / ks;
  const double force = 2.05 * critical;  // slides in step 5 of 10
  load.force(3) = force;
  for (std::size_t dof : {0u, 1u, 2u, 6u, 7u, 8u, 9u, 10u, 11u}) {
    load.prescribed.push_back(dof);
    load.prescribed_value.push_back(0.0);
  }
  load.edge_dofs = {3};
  load.edge_length = 1.0;
  const NonlinearDnsResult r = solve_nonlinear_dns(s, load, {.steps = 10});
  ASSERT_TRUE(r.completed) << r.stopped;
  for (const DnsStepRecord& step : r.steps) {
    SCOPED_TRACE(step.step);
    const double f = force * step.load_factor;
    EXPECT_NEAR(step.edge_force, f, 1e-9 * force);
    if (f <= critical) {
      EXPECT_EQ(step.sliding_contacts, 0u);
      EXPECT_NEAR(step.edge_displacement, f / (2 * ks + kn), 1e-9 * critical / kn);
    } else {
      EXPECT_EQ(step.sliding_contacts, 2u);
      EXPECT_NEAR(step.edge_displacement, (f - 2 * limit) / kn, 1e-9 * critical / kn);
    }
  }
  EXPECT_NEAR(r.state.dofs(4), 0.0, 1e-12);    // b does not move along y
  EXPECT_NEAR(r.state.dofs(5), 0.0, 1e-12);    // nor turn
  EXPECT_GT(r.unsymmetric_factorizations, 0);  // the sliding tangent went through the LU
}

std::filesystem::path nonlinear_dns_directory(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() /
                   ("polargrain_nonlinear_dns_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void write_nonlinear_dns_json(const std::filesystem::path& path, const nlohmann::json& json) {
  std::ofstream(path) << json.dump(1);
}

// The shipped damage config, reduced (R = 0.025: 396 grains, 16 steps to 1.6 mm): linear at
// first, a first break, a peak and a lower edge stress past it.
TEST(NonlinearDns, TheShippedDamageConfigBreaksPastItsPeak) {
  const auto dir = nonlinear_dns_directory("shipped");
  const std::vector<std::string> overrides = {
      "specimen.radius=0.025",      "loading.steps=16", "output.every=16",
      "section_widths=[0.05, 0.1]", "windows=[]",       "output.dir=" + (dir / "out").string()};
  const DnsRunResult run = run_dns(
      load_config(std::string(POLARGRAIN_SOURCE_DIR) + "/configs/dns/plate_cubic_damage.json", overrides));
  const nlohmann::json& summary = run.summary;
  ASSERT_TRUE(summary.at("completed").get<bool>());
  const nlohmann::json& steps = summary.at("steps");
  ASSERT_EQ(steps.size(), 16u);
  EXPECT_EQ(steps.at(0).at("broken_bonds").get<int>(), 0);
  const double slope = steps.at(0).at("edge_stress").get<double>() / steps.at(0).at("edge_displacement").get<double>();
  const int first_broken = summary.at("first_break").at("step").at("step").get<int>();
  EXPECT_GT(first_broken, 1);
  for (int k = 0; k + 1 < first_broken; ++k)  // the linear range: edge stress proportional to u
    EXPECT_NEAR(steps.at(k).at("edge_stress").get<double>(), slope * steps.at(k).at("edge_displacement").get<double>(),
                1e-8 * steps.at(k).at("edge_stress").get<double>());
  const double peak = summary.at("peak").at("edge_stress").get<double>();
  EXPECT_LT(steps.at(15).at("edge_stress").get<double>(), 0.5 * peak);
  EXPECT_GT(steps.at(15).at("broken_bonds").get<int>(), 10);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "grains" / "step_0016.vtu"));
  // The contact network's bond states: VTK's reader counts the broken bonds the summary lists.
  const auto script = dir / "broken.py";
  std::ofstream(script) << "import sys, vtk\nfrom vtk.util.numpy_support import vtk_to_numpy\n"
                           "r = vtk.vtkXMLPolyDataReader(); r.SetFileName(sys.argv[1]); r.Update()\n"
                           "print(int(vtk_to_numpy(r.GetOutput().GetCellData().GetArray('broken')).sum()))\n";
  const std::string command = "/usr/bin/python3 " + script.string() + " " + (dir / "out" / "bonds.vtp").string() +
                              " > " + (dir / "broken.txt").string() + " 2>&1";
  ASSERT_EQ(std::system(command.c_str()), 0);
  std::ifstream in(dir / "broken.txt");
  int broken = -1;
  in >> broken;
  EXPECT_EQ(broken, steps.at(15).at("broken_bonds").get<int>());
  std::filesystem::remove_all(dir);
}

TEST(NonlinearDns, ADisplacementControlledConfigRunsAndBadLoadingIsAOneLineError) {
  const auto dir = nonlinear_dns_directory("config");
  write_nonlinear_dns_json(dir / "lattice.json",
                           {{"packing", {{"type", "square_lattice"}, {"nx", 5}, {"ny", 5}, {"radius", 0.025}}},
                            {"material", breakable_law(1.5, 2e5, 2e5)}});
  nlohmann::json dns = {{"specimen", {{"rve_generator", "lattice.json"}, {"half_width", 0.25}, {"hole_radius", 0.06}}},
                        {"displacement", 6e-4},
                        {"loading", {{"steps", 4}}},
                        {"section_widths", {0.05}},
                        {"output", {{"dir", (dir / "out").string()}, {"every", 2}}}};
  write_nonlinear_dns_json(dir / "dns.json", dns);
  const DnsRunResult run = run_dns(load_config(dir / "dns.json"));
  const nlohmann::json& summary = run.summary;
  EXPECT_TRUE(summary.at("completed").get<bool>());
  ASSERT_EQ(summary.at("steps").size(), 4u);
  EXPECT_EQ(summary.at("loading").at("control"), "displacement");
  EXPECT_TRUE(summary.contains("first_break"));
  EXPECT_GT(summary.at("steps").at(3).at("broken_bonds").get<int>(), 0);
  EXPECT_NEAR(summary.at("steps").at(3).at("edge_displacement").get<double>(), 6e-4, 1e-15);
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "grains.pvd"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "grains" / "step_0002.vtu"));
  EXPECT_FALSE(std::filesystem::exists(dir / "out" / "grains" / "step_0001.vtu"));  // every 2
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "grains" / "step_0004.vtu"));
  EXPECT_TRUE(std::filesystem::exists(dir / "out" / "summary.json"));

  auto expect_error_naming = [&](nlohmann::json config, const std::string& key) {
    write_nonlinear_dns_json(dir / "bad.json", config);
    try {
      run_dns(load_config(dir / "bad.json"));
      ADD_FAILURE() << "ran: " << config.dump();
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_EQ(std::string(e.what()).find('\n'), std::string::npos) << e.what();
    }
  };
  nlohmann::json no_steps = dns;
  no_steps.erase("loading");
  expect_error_naming(no_steps, "displacement");
  nlohmann::json both = dns;
  both["traction"] = 1e6;
  expect_error_naming(both, "traction");
  nlohmann::json zero_steps = dns;
  zero_steps["loading"]["steps"] = 0;
  expect_error_naming(zero_steps, "loading.steps");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver
