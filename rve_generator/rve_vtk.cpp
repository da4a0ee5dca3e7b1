#include "rve_generator/rve_vtk.hpp"

#include "dem/rve/rve_vtk.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::rve_generator {

std::pair<std::filesystem::path, std::filesystem::path> write_rve_vtk(const std::filesystem::path& stem,
                                                                      const Rve& rve, RveBoundary boundary,
                                                                      vtk::Encoding encoding) {
  const auto law = make_rve_contact_law(rve);
  const dem::RveState state = make_rve_state(rve, boundary, *law);
  return dem::write_rve_vtk(stem, state, *law, encoding);
}

}  // namespace polargrain::rve_generator
