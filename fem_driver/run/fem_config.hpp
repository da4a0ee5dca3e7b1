#pragma once
// The fem_driver configuration (docs/fem/outputs_restart_mpi.md §4 documents every key). Defaults live in
// the member initializers of these structs, and nowhere else.
#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <string>

#include "core/config.hpp"
#include "core/micropolar_constants.hpp"
#include "core/vtk_xml_writer.hpp"
#include "fem_driver/assembly/boundary_conditions.hpp"
#include "fem_driver/coupling/rve_snapshots.hpp"
#include "fem_driver/io/probes.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/models/constitutive_model.hpp"
#include "fem_driver/nonlinear/static_solver.hpp"
#include "fem_driver/run/biaxial_problem.hpp"

namespace polargrain::fem_driver {

struct MaterialConfig {
  std::string model = "micropolar_elastic";
  nlohmann::json spec;               ///< the `material` node, validated; the model is made from it
  std::string file;                  ///< config file (messages)
  std::filesystem::path config_dir;  ///< its folder (relative paths of the model)
  // micropolar_elastic only (zero otherwise):
  EringenConstants eringen;  ///< converted when E, nu, N, l are given
  EngineeringConstants engineering;
  std::string given = "eringen";  ///< which set the config gave: "eringen" or "engineering"
};

struct MeshConfig {
  std::string generator = "plate_with_hole";  ///< "rectangle", "plate_with_hole", "stepped_hole_plate", "gmsh"
  RectangleMeshOptions rectangle;
  PlateWithHoleOptions plate_with_hole;
  SteppedHolePlateOptions stepped_hole_plate;
  std::filesystem::path file;        ///< gmsh: resolved against the config file's folder
  bool allow_coarse_hole = false;    ///< run even when the first ring is not thinner than the hole radius
  bool allow_thin_ligament = false;  ///< run even when the ligament is thinner than the elements there
};

struct LoadingConfig {
  /// boundary -> [t1, t2] [Pa = N/m^2 per unit thickness]
  std::map<std::string, Eigen::Vector2d> traction;
  /// boundary -> m [N/m per unit thickness]
  std::map<std::string, double> couple_traction;
  Eigen::Vector2d body_force = Eigen::Vector2d::Zero();  ///< [N/m^3]
  double body_couple = 0.0;                              ///< [N/m^2]
  int steps = 1;
};

struct OutputConfig {
  std::filesystem::path dir;  ///< required
  bool vtu = true;
  vtk::Encoding vtu_encoding = vtk::Encoding::binary;  ///< output.vtu_encoding: "binary" (zlib) or "ascii"
  bool hdf5 = true;  ///< results.h5 and results.xdmf beside it
  bool mesh_gmsh = false;  ///< also the mesh as Gmsh MSH 4.1 (mesh.msh), e.g. to export a built-in one
  int checkpoint_every = 0;  ///< steps between checkpoints (docs/fem/outputs_restart_mpi.md §5); 0 = none
  RveSnapshotSpec rve_snapshots;  ///< output.rve_snapshots (live DEM only); none by default
};

struct FemConfig {
  MaterialConfig material;
  MeshConfig mesh;
  /// boundary -> (component -> prescribed value at the full load) [m, m, rad]
  std::map<std::string, std::map<NodalComponent, double>> boundary_conditions;
  LoadingConfig loading;
  std::string linear_solver = "auto";  ///< "auto" (cholmod when the tangent is symmetric), "cholmod", "umfpack"
  SolverOptions solver;
  int threads = 0;  ///< OpenMP threads of the model's updates (solver.threads); 0 = default
  OutputConfig output;
  /// The `probes` list, or std::nullopt for the default set (probes.hpp).
  std::optional<std::vector<ProbeSpec>> probes;
  /// `biaxial`: the drained biaxial test (biaxial_problem.hpp), which makes the boundary
  /// conditions and wraps the material.
  std::optional<BiaxialConfig> biaxial;
  /// material.kinematics = "first_order": theta3 = 0 at every node (docs/fem/biaxial.md §3).
  bool first_order = false;
};

/// Reads and validates the whole document (unknown keys are errors naming key and file).
FemConfig parse_fem_config(const ConfigDocument& doc);

/// The configured constitutive model for `gauss_points` states (model_registry.hpp).
std::unique_ptr<ConstitutiveModel> make_model(const FemConfig& config, std::size_t gauss_points,
                                              CampaignRunner run_campaign = {});

/// The load case of the config (constants on named boundaries).
LoadCase make_load_case(const FemConfig& config);

}  // namespace polargrain::fem_driver
