#pragma once
// One fem_driver run from a configuration: mesh, model, load steps, outputs
// (summary.json, VTU + PVD per step, results.h5) in <output.dir>.
#include <nlohmann/json.hpp>
#include <optional>

#include "core/config.hpp"
#include "fem_driver/mesh.hpp"

namespace polargrain::fem {

/// The node at the hole on the y axis, (0, r): the node of boundary `hole` with the
/// smallest |x|, required to be on x = 0 (to 1e-9 of the mesh size). Empty when the mesh
/// has no `hole` boundary or no hole node on the axis.
std::optional<int> hole_point_node(const Mesh& mesh);

/// Runs the configured problem, writes the outputs and returns summary.json's content.
/// Throws polargrain::Error on bad input or when a step does not converge (after writing
/// the summary with "converged": false).
nlohmann::json run_fem(const ConfigDocument& doc);

}  // namespace polargrain::fem
