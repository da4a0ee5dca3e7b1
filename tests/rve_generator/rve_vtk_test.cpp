// A DEM state's grains and contacts as VTK PolyData (dem/rve/rve_vtk.hpp), read back by VTK 9
// (tests/rve_generator/check_rve_vtk.py): positions, radii, DOFs, the contact forces and
// flags, the balance of every free grain, and the grain stresses, whose area-weighted sum is
// dem's homogenized stress (contact sum exactly, boundary form at equilibrium).
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "dem/rve/homogenization.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "rve_generator/assemble.hpp"
#include "rve_generator/lattice.hpp"
#include "rve_generator/rve_state.hpp"
#include "dem/rve/rve_vtk.hpp"
#include "test_materials.hpp"

namespace polargrain::rve_generator {
namespace {

namespace fs = std::filesystem;

/// A 6 x 6 bonded lattice under shear (and, not periodic, curvature), relaxed: the interior
/// moves, the contacts carry normal and shear forces. Written in both encodings and checked
/// by check_rve_vtk.py; returns the image pairs' count.
std::size_t check_relaxed_lattice(RveBoundary boundary, const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("polargrain_rve_vtk_" + name);
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Rve rve = assemble_rve(square_lattice(0.05, 6, 6), testing::bonded(1.5), {});
  const auto law = make_rve_contact_law(rve);
  dem::RveState state = make_rve_state(rve, boundary, *law);
  GeneralizedStrain E;
  E.gamma11() = 1e-4;
  E.gamma12() = 3e-4;
  E.gamma21() = -1e-4;
  if (boundary != RveBoundary::periodic) E.kappa31() = 2e-3;
  dem::QuasiStaticOptions options;
  options.tolerance = 1e-12;
  dem::QuasiStaticSolver solver(*law, options);
  EXPECT_TRUE(solver.apply(state, E).converged);
  const dem::RveResponse response = dem::homogenize(state, *law);
  const std::size_t n = state.real_count();
  const auto owner = [&](std::uint32_t i) -> std::size_t { return i < n ? i : state.image_master[i - n]; };

  dem::RveEvaluation e;
  dem::evaluate_rve(*law, state, state.displacement_x, state.displacement_y, state.particles.rotation, e);
  nlohmann::json expected = {{"grains", n}, {"pairs", state.contacts.size()}, {"volume", state.volume}};
  expected["sigma"] = {{response.stress.sigma11(), response.stress.sigma12()},
                       {response.stress.sigma21(), response.stress.sigma22()}};
  // Periodic: no driven grains, the stress is the contact sum (docs/dem.md §17.3).
  const GeneralizedStress& boundary_form = boundary == RveBoundary::periodic ? response.stress : response.boundary_stress;
  expected["boundary_sigma"] = {{boundary_form.sigma11(), boundary_form.sigma12()},
                                {boundary_form.sigma21(), boundary_form.sigma22()}};
  expected["sliding"] = response.sliding_contacts;
  expected["mean_contact_force"] = e.mean_contact_force();
  expected["images"] = 0;
  expected["translation_invariant"] = boundary == RveBoundary::periodic;
  expected["bonded"] = response.bonds_intact;
  expected["broken"] = response.bonds_broken;
  expected["active"] = response.active_contacts;
  for (std::size_t i = 0; i < n; ++i) {
    expected["centres"].push_back({state.particles.x[i], state.particles.y[i], 0.0});
    expected["radius"].push_back(state.particles.radius[i]);
    expected["u"].push_back({state.displacement_x[i], state.displacement_y[i]});
    expected["theta"].push_back(state.particles.rotation[i]);
    expected["resultant"].push_back({e.force_x[i], e.force_y[i]});
  }
  for (std::size_t c = 0; c < state.contacts.size(); ++c) {
    expected["first"].push_back(owner(state.contacts.first[c]));
    expected["second"].push_back(owner(state.contacts.second[c]));
    // The line's ends: the particles' places (an image's, not its master's).
    const auto a = state.contacts.first[c], b = state.contacts.second[c];
    expected["ends"].push_back({state.particles.x[a], state.particles.y[a], 0.0, state.particles.x[b],
                                state.particles.y[b], 0.0});
    expected["images"] = expected["images"].get<int>() + (a >= n || b >= n ? 1 : 0);
    const bool on = e.trial[c].active != 0;
    expected["normal_shear"].push_back({on ? e.pairs[c].q.normal_force : 0.0, on ? e.pairs[c].q.shear_force : 0.0});
  }
  EXPECT_GT(response.active_contacts, 0u);
  EXPECT_GT(std::abs(response.stress.sigma12()), 0.0);
  std::ofstream(dir / "expected.json") << expected.dump();

  for (const vtk::Encoding encoding : {vtk::Encoding::binary, vtk::Encoding::ascii}) {
    const auto [grains, contacts] =
        dem::write_rve_vtk(dir / std::string(vtk::encoding_name(encoding)), state, *law, encoding, 0.5);
    const std::string command = "/usr/bin/python3 " + std::string(POLARGRAIN_SOURCE_DIR) +
                                "/tests/rve_generator/check_rve_vtk.py " + grains.string() + " " + contacts.string() +
                                " " + (dir / "expected.json").string() + " > " + (dir / "log.txt").string() + " 2>&1";
    std::stringstream log;
    const int status = std::system(command.c_str());
    log << std::ifstream(dir / "log.txt").rdbuf();
    EXPECT_EQ(status, 0) << name << ", " << vtk::encoding_name(encoding) << ": " << log.str();
  }
  fs::remove_all(dir);
  return expected["images"].get<std::size_t>();
}

TEST(RveVtk, Vtk9ReadsGrainsAndContactsWhoseStressesSumToTheHomogenizedStress) {
  EXPECT_EQ(check_relaxed_lattice(RveBoundary::relaxed, "relaxed"), 0u);
}

// Periodic: the pairs across the cell join a grain to an image; the lines end at the image,
// `second` names its master, which gets the image's share of the grain stress and loads.
TEST(RveVtk, PeriodicImagesFoldOntoTheirMasters) {
  EXPECT_GT(check_relaxed_lattice(RveBoundary::periodic, "periodic"), 0u);
}

}  // namespace
}  // namespace polargrain::rve_generator
