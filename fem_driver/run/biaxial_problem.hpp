#pragma once
// The drained biaxial test of a rectangular specimen (docs/fem/biaxial.md), the FE²-DEM
// workload of YADE FEMxDEM's biaxialSmooth.py: config key `biaxial` beside a `rectangle`
// mesh, e.g.
//   "biaxial": {"confinement": 1e5, "axial_strain_per_step": 1e-3, "prestrain": "auto",
//               "imperfection": {"elements": [52], "material": {...}, "prestrain": "auto"}}
// The boundary conditions are made here (the config gives none): bottom u2 = 0, the
// bottom-left corner u1 = 0, top u2 = -axial_strain_per_step x H x step (smooth platens:
// u1 free on both), the lateral edges under the confinement p (through the reference
// stress of confined_specimen_model.hpp); with first-order kinematics theta3 = 0 at every
// node (the Cauchy element). Per step: axial strain, axial and lateral stress, deviator,
// volumetric strain (summary.json `biaxial.steps`, biaxial.csv); per Gauss point the
// accumulated deviatoric strain (biaxial_step_NNNN.vtu, biaxial.pvd); after the run the
// shear band's width (summary.json `biaxial.band`).
#include <chrono>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "core/config.hpp"
#include "core/vtk_xml_writer.hpp"
#include "fem_driver/assembly/boundary_conditions.hpp"
#include "fem_driver/io/field_output.hpp"
#include "fem_driver/mesh/mesh.hpp"
#include "fem_driver/run/confined_specimen_model.hpp"

namespace polargrain::fem_driver {

struct BiaxialConfig {
  double confinement = 1e5;            ///< p [Pa], compression positive
  double axial_strain_per_step = 1e-3;  ///< compression positive
  std::optional<double> prestrain;     ///< eps0 of the ordinary points; std::nullopt = "auto"
  std::vector<int> imperfection_elements;
  nlohmann::json imperfection_material;  ///< a `material` node; null without imperfection
  std::optional<double> imperfection_prestrain;
  bool first_order = false;  ///< material.kinematics = "first_order"
};

/// Reads and validates `biaxial` (the imperfection's material by the registry, building nothing).
BiaxialConfig parse_biaxial_config(const ConfigNode& node, const nlohmann::json& material);

/// The node sets the load case uses, added to a rectangle mesh: `bottom_left_corner` (one
/// node) and, with first-order kinematics, `all_nodes` (every node), as degenerate edges.
void add_biaxial_node_sets(Mesh& mesh, const BiaxialConfig& config);

/// The load case (Dirichlet only). `height`: H, `steps`: loading.steps.
LoadCase biaxial_load_case(const BiaxialConfig& config, double height, int steps);

/// Accumulates the biaxial measures over the steps, from each step's fields (total stresses).
class BiaxialObserver {
 public:
  BiaxialObserver(const Mesh& mesh, std::vector<double> weights, std::vector<Eigen::Vector2d> positions,
                  const BiaxialConfig& config, double height, std::filesystem::path dir, vtk::Encoding encoding);
  void operator()(const StepFields& fields);
  /// summary.json's `biaxial` (steps, band), and biaxial.csv written (when dir is set);
  /// `summary`: the run's summary so far (material, step_reports).
  nlohmann::json finish(const nlohmann::json& summary) const;
  const std::vector<double>& accumulated_deviatoric_strain() const { return accumulated_; }

 private:
  const Mesh& mesh_;
  std::vector<double> weights_;
  std::vector<Eigen::Vector2d> positions_;
  BiaxialConfig config_;
  double height_, area_ = 0.0;
  int top_node_ = 0;
  std::filesystem::path dir_;
  vtk::Encoding encoding_;
  std::vector<Vector7> last_strain_;
  std::vector<double> accumulated_;
  nlohmann::json rows_ = nlohmann::json::array();
  std::vector<std::pair<double, std::string>> pvd_;
  std::chrono::steady_clock::time_point last_time_;
};

/// The shear band of a field of Gauss-point values (docs/fem/biaxial.md §5): the points
/// above half the maximum, their area A, the band's direction (the major axis of their
/// area-weighted second moment), its length L along it and the widths A / L and
/// sqrt(12 var_n) (var_n: the second moment across the band).
nlohmann::json shear_band_width(std::span<const double> values, std::span<const double> weights,
                                std::span<const Eigen::Vector2d> positions, double specimen_area);

}  // namespace polargrain::fem_driver
