#pragma once
// A generated RVE's grains and contacts for ParaView and OVITO (`rve_generator --vtk DIR`):
// the packing as the DEM takes it (make_rve_state, nothing applied yet) written by dem's
// writer (dem/rve/rve_vtk.hpp, which documents the files and their arrays).
#include <filesystem>
#include <utility>

#include "core/rve_boundary.hpp"
#include "core/vtk_xml_writer.hpp"
#include "rve_generator/rve.hpp"

namespace polargrain::rve_generator {

/// Writes <stem>_grains.vtp and <stem>_contacts.vtp of `rve` (boundary mode `boundary`:
/// which grains are driven); returns the two paths.
std::pair<std::filesystem::path, std::filesystem::path> write_rve_vtk(const std::filesystem::path& stem,
                                                                      const Rve& rve,
                                                                      RveBoundary boundary = RveBoundary::relaxed,
                                                                      vtk::Encoding encoding = vtk::Encoding::binary);

}  // namespace polargrain::rve_generator
