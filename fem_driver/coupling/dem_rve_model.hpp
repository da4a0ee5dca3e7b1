#pragma once
// Live DEM at every Gauss point (material.model = "dem", docs/fem/models_coupling.md §5):
// one shared dem::RveDefinition, one committed and one trial dem::RveHistory per Gauss
// point. update() relaxes every point's RVE at its trial strain (OpenMP over points, one
// dem::RveSolver workspace per thread; results do not depend on the thread count since a
// point's answer depends only on its committed history and strain); commit swaps trial and
// committed (a move, no copy); rollback just forgets the trial.
// Under mpirun the points are split over the ranks (gauss_point_partition.hpp): each rank
// holds and relaxes only its own points' histories, and update() all-gathers the stresses
// and statuses so every rank returns every point's answer (bitwise the one-rank answer: a
// point's result does not depend on where it runs). gather_state() collects the histories
// on rank 0 for a checkpoint; read_state() reads each rank's own points. update_points()
// (the hybrid lookup's live subset) relaxes the listed points each rank holds and
// all-gathers their answers in list order.
//
// Config (`material`):
//   "model": "dem",
//   "file": RVE file (rve_generator's HDF5, relative to the config's folder),
//   "rve": key of the RVE in the file (may be omitted when the file holds one RVE),
//   "boundary": "relaxed" (default: outer particles driven, interior relaxed) | "affine"
//               (every particle follows the second-order map) | "periodic" (the packing's
//               periodic cell with its image pairs and the quadratic macro field,
//               docs/dem.md §17, §18: Eringen's kappa = 0, so theta decouples from u and the
//               FEM needs theta held somewhere, e.g. on a symmetry plane),
//   "quasi_static": {tolerance, max_iterations, max_line_search, dense_limit} (dem's),
//   "density": grain density [kg/m^3] (default 2650; no effect on a quasi-static RVE),
//   "kinematics": "second_order" (default: the whole micropolar strain) | "first_order"
//               (Cauchy: the RVE sees only the symmetric strain, curvature 0, and returns
//               the symmetrized stress and no couple stress; the FEM then fixes theta3 at
//               every node, docs/fem/biaxial.md §3).
// update() schedules the points longest-first by their cost in the last update (dynamic,
// one point at a time) and records the threads' busy and idle time per committed step.
// The contact law comes with the RVE. K^e of eq 28 is dem::condensed_tangent at the
// reference state, computed once at start (exact for the linear regime: intact bonds and
// sticking contacts), mapped to 7x7 (zero gamma33 row and column). "database" as the RVE
// source is refused until the database API is in the build.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "core/rve_boundary.hpp"
#include "dem/rve/rve_definition.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "fem_driver/coupling/gauss_point_partition.hpp"
#include "fem_driver/models/constitutive_model.hpp"
#include "rve_generator/rve.hpp"

namespace polargrain::fem_driver {

/// What the RVE sees of the Gauss point's strain (docs/fem/biaxial.md §3).
enum class RveKinematics { second_order, first_order };

/// first_order: P E with P the projection on the symmetric in-plane strain (gamma12 and
/// gamma21 to their mean, kappa to 0); second_order: E. P is its own transpose, so the
/// first-order stress is P S and the tangent P D P.
Matrix7 kinematics_projection(RveKinematics kinematics);

class DemRveModel final : public ConstitutiveModel {
 public:
  /// `elastic_tangent`: the 7x7 K^e (its symmetric part is used when it is symmetric to
  /// 1e-10 relative). `threads` 0 = OpenMP's default.
  DemRveModel(std::shared_ptr<const dem::RveDefinition> definition, const Matrix7& elastic_tangent,
              std::size_t gauss_points, int threads = 0);
  static std::unique_ptr<ConstitutiveModel> from_config(const ConfigNode& material, const ModelContext& context);
  /// Reads and checks the keys of `material` (files and databases exist, the RVE is there)
  /// without building the RVE, its tangent or running a campaign.
  static void validate(const ConfigNode& material, const ModelContext& context);

  std::string name() const override { return "dem"; }
  std::size_t state_count() const override { return partition_.count; }
  void update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
              std::span<PointStatus> status, std::span<Matrix7> tangents = {}) override;
  void elastic_tangents(std::span<Matrix7> tangents) const override;
  bool symmetric_tangent() const override { return symmetric_; }
  /// update() of the listed points only (arrays of state_count(), indexed by point; the
  /// other entries untouched): the hybrid lookup's live points. commit() then commits
  /// only those points (the others keep their committed history). Collective under MPI:
  /// `points` (global) must be the same list on every rank; each rank relaxes the listed
  /// points it holds and every rank gets every listed point's answer.
  void update_points(std::span<const std::size_t> points, std::span<const GeneralizedStrain> strains,
                     std::span<GeneralizedStress> stresses, std::span<PointStatus> status,
                     std::span<Matrix7> tangents = {});
  std::size_t live_rve_calls() const override { return rve_solves_; }
  void commit() override;
  void rollback() override;
  void write_state(Hdf5File& file, const std::string& group) const override;
  void read_state(const Hdf5File& file, const std::string& group) override;
  void gather_state() override;
  nlohmann::json describe() const override;
  std::size_t bytes_per_point() const override;

  const dem::RveDefinition& definition() const { return *definition_; }
  /// Committed history of local point `point` (= the global point on one rank; global
  /// point g is local point partition().local_index(g) on rank partition().owner(g)).
  const dem::RveHistory& committed(std::size_t point) const { return committed_[point]; }
  const GaussPointPartition& partition() const { return partition_; }
  const Matrix7& elastic_tangent() const { return elastic_; }
  /// Source of the RVE for describe() (file, key, boundary); set by from_config.
  void set_source(nlohmann::json source) { source_ = std::move(source); }
  /// first_order: the RVE sees P E and returns P S (and P D P); K^e becomes P K^e P.
  void set_kinematics(RveKinematics kinematics);
  RveKinematics kinematics() const { return kinematics_; }
  /// A point whose Newton stalls is cut and relaxed dynamically (dem::AdaptiveQuasiStaticSolver)
  /// within these bounds; without it such a point fails at once.
  void set_adaptive(const dem::AdaptiveOptions& adaptive) { adaptive_ = adaptive; }

 private:
  std::shared_ptr<const dem::RveDefinition> definition_;
  Matrix7 elastic_;
  bool symmetric_ = true;
  double asymmetry_ = 0.0;
  int threads_;
  GaussPointPartition partition_;
  std::vector<dem::RveHistory> committed_, trial_;  ///< this rank's points
  std::vector<dem::RveHistory> gathered_;           ///< rank 0, after gather_state(): every point
  double exchange_seconds_ = 0.0;                   ///< in the all-gathers (waiting for the slowest rank included)
  double solve_cpu_seconds_ = 0.0;                  ///< process CPU (std::clock) in this rank's RVE relaxations
  std::vector<dem::RveSolver> solvers_;             ///< one per thread
  std::optional<dem::AdaptiveOptions> adaptive_;    ///< set: stalled points go through the adaptive solver
  bool has_trial_ = false;
  std::vector<std::size_t> trial_points_;  ///< update_points' last points held here (global)
  bool trial_is_subset_ = false;
  std::size_t rve_solves_ = 0;  ///< RVE relaxations run (summary.json's live_rve_calls)
  /// This rank's RVE sub-increments after a cut and dynamic-relaxation fallbacks (dem's
  /// AdaptiveQuasiStaticSolver), trials included.
  std::size_t rve_substeps_ = 0, rve_fallbacks_ = 0;
  void solve_point(std::size_t k, const GeneralizedStrain& strain, GeneralizedStress& stress, PointStatus& status,
                   Matrix7* tangent);
  /// Local point k (global g): its answer into stresses/status/tangents[g], or packed into
  /// `packed` (a result row for the all-gather) when the points are distributed.
  void solve_point_into(std::size_t k, std::size_t g, std::span<const GeneralizedStrain> strains,
                        std::span<GeneralizedStress> stresses, std::span<PointStatus> status,
                        std::span<Matrix7> tangents, double* packed);
  nlohmann::json source_ = nlohmann::json::object();
  RveKinematics kinematics_ = RveKinematics::second_order;
  // Load balance of update(): each local point's wall seconds in the last update (the
  // order of the next), and the busy / wall seconds of the updates since the last commit.
  std::vector<double> point_seconds_;
  double step_busy_seconds_ = 0.0, step_wall_seconds_ = 0.0;
  int step_updates_ = 0;
  nlohmann::json balance_steps_ = nlohmann::json::array();
};

/// The dem state of an RVE of rve_generator (driven flags from the RVE, or all driven for
/// affine) and its law (from rve.material, dem's registry).
struct DemRve {
  std::shared_ptr<const dem::ContactLaw> law;
  dem::RveState state;
};
DemRve make_dem_rve(const rve_generator::Rve& rve, RveBoundary mode, double density = 2650.0);

}  // namespace polargrain::fem_driver
