#pragma once
// The RVEs of chosen Gauss points of a live DEM run (material.model = "dem") as grains and
// contacts for ParaView/OVITO at chosen load steps (`output.rve_snapshots`,
// docs/fem/outputs_restart_mpi.md §3):
//   "rve_snapshots": {"elements": [E, ...],            every Gauss point of these elements
//                     "gauss_points": [[E, G], ...],   and/or single points (G = 0..3)
//                     "steps": [n, ...] | "every": k,  steps 1..loading.steps (default every 1)
//                     "encoding": "binary" | "ascii"}
// writes, after each chosen step converged,
//   <output.dir>/rve_snapshots/e<E>_g<G>/step_NNNN_{grains,contacts}.vtp
// (dem/rve/rve_vtk.hpp: the point's committed DEM state, dem::to_rve_state of its history)
// and grains.pvd, contacts.pvd there listing them with the load factor as TimeValue.
// Under mpirun the chosen points' histories are gathered to rank 0, which writes
// (gather_listed_points: collective, every rank calls write()).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "core/config.hpp"
#include "core/vtk_xml_writer.hpp"
#include "dem/rve/rve_vtk.hpp"
#include "fem_driver/models/constitutive_model.hpp"

namespace polargrain::fem_driver {

class DemRveModel;

struct RveSnapshotSpec {
  std::vector<std::size_t> elements;
  std::vector<std::pair<std::size_t, std::size_t>> gauss_points;  ///< (element, Gauss point of it)
  std::vector<int> steps;  ///< explicit steps (sorted, unique); empty: every `every`-th step
  int every = 1;
  vtk::Encoding encoding = vtk::Encoding::binary;
  std::string where;  ///< "file: output.rve_snapshots" (messages)

  bool enabled() const { return !elements.empty() || !gauss_points.empty(); }
  bool due(int step) const;
};

/// Reads `output.rve_snapshots`; refuses, in one line naming the key, an empty point list,
/// both `steps` and `every`, a step outside 1..load_steps, a Gauss point outside 0..3.
RveSnapshotSpec read_rve_snapshot_spec(const ConfigNode& node, int load_steps);

class RveSnapshots {
 public:
  /// Refuses (polargrain::Error naming spec.where) a model without live RVEs and an
  /// element outside the mesh's `element_count`. `dir`: the output folder (empty on the
  /// ranks that do not write).
  RveSnapshots(const RveSnapshotSpec& spec, const ConstitutiveModel& model, std::size_t element_count,
               const std::filesystem::path& dir);
  /// After a converged step: when due, writes every chosen point's committed RVE.
  /// Collective under MPI (call it on every rank).
  void write(int step, double load_factor);
  /// summary.json's outputs.rve_snapshots: the folders (relative to output.dir), steps written.
  nlohmann::json files() const;

 private:
  RveSnapshotSpec spec_;
  const DemRveModel& model_;
  std::vector<std::size_t> points_;  ///< global Gauss points, in the order of series_
  std::vector<std::string> names_;   ///< e<E>_g<G>
  std::vector<dem::RveVtkSeries> series_;
  std::vector<int> written_;
  bool writer_;
};

}  // namespace polargrain::fem_driver
