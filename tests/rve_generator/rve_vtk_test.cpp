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

TEST(RveVtk, Vtk9ReadsGrainsAndContactsWhoseStressesSumToTheHomogenizedStress) {
  const fs::path dir = fs::temp_directory_path() / "polargrain_rve_vtk";
  fs::remove_all(dir);
  fs::create_directories(dir);
  // A 6 x 6 bonded lattice under shear and curvature, relaxed: the interior moves, the
  // contacts carry normal and shear forces.
  const Rve rve = assemble_rve(square_lattice(0.05, 6, 6), testing::bonded(1.5), {});
  const auto law = make_rve_contact_law(rve);
  dem::RveState state = make_rve_state(rve, RveBoundary::relaxed, *law);
  GeneralizedStrain E;
  E.gamma11() = 1e-4;
  E.gamma12() = 3e-4;
  E.gamma21() = -1e-4;
  E.kappa31() = 2e-3;
  dem::QuasiStaticSolver solver(*law);
  solver.apply(state, E);
  const dem::RveResponse response = dem::homogenize(state, *law);

  dem::RveEvaluation e;
  dem::evaluate_rve(*law, state, state.displacement_x, state.displacement_y, state.particles.rotation, e);
  nlohmann::json expected = {{"grains", state.size()}, {"pairs", state.contacts.size()}, {"volume", state.volume}};
  expected["sigma"] = {{response.stress.sigma11(), response.stress.sigma12()},
                       {response.stress.sigma21(), response.stress.sigma22()}};
  expected["boundary_sigma"] = {{response.boundary_stress.sigma11(), response.boundary_stress.sigma12()},
                                {response.boundary_stress.sigma21(), response.boundary_stress.sigma22()}};
  expected["sliding"] = response.sliding_contacts;
  expected["mean_contact_force"] = e.mean_contact_force();
  expected["bonded"] = response.bonds_intact;
  expected["broken"] = response.bonds_broken;
  expected["active"] = response.active_contacts;
  for (std::size_t i = 0; i < state.size(); ++i) {
    expected["centres"].push_back({state.particles.x[i], state.particles.y[i], 0.0});
    expected["radius"].push_back(state.particles.radius[i]);
    expected["u"].push_back({state.displacement_x[i], state.displacement_y[i]});
    expected["theta"].push_back(state.particles.rotation[i]);
    expected["resultant"].push_back({e.force_x[i], e.force_y[i]});
  }
  for (std::size_t c = 0; c < state.contacts.size(); ++c) {
    expected["first"].push_back(state.contacts.first[c]);
    expected["second"].push_back(state.contacts.second[c]);
    const bool on = e.trial[c].active != 0;
    expected["normal_shear"].push_back({on ? e.pairs[c].q.normal_force : 0.0, on ? e.pairs[c].q.shear_force : 0.0});
  }
  ASSERT_GT(response.active_contacts, 0u);
  ASSERT_GT(std::abs(response.stress.sigma12()), 0.0);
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
    EXPECT_EQ(status, 0) << vtk::encoding_name(encoding) << ": " << log.str();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::rve_generator
