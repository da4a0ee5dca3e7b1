#include "fem_driver/run/fem_run.hpp"

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/config_schema.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/log_capture.hpp"
#include "core/mpi_session.hpp"
#include "core/run_record.hpp"
#include "fem_driver/assembly/memory_estimate.hpp"
#include "fem_driver/assembly/stress_recovery.hpp"
#include "fem_driver/coupling/rve_snapshots.hpp"
#include "fem_driver/io/checkpoint.hpp"
#include "fem_driver/io/json_file.hpp"
#include "fem_driver/io/output_staging.hpp"
#include "fem_driver/io/probes.hpp"
#include "fem_driver/io/results_file.hpp"
#include "fem_driver/mesh/gmsh_reader.hpp"
#include "fem_driver/mesh/gmsh_writer.hpp"
#include "fem_driver/mesh/hole_resolution.hpp"
#include "fem_driver/nonlinear/static_solver.hpp"
#include "fem_driver/run/confined_specimen_model.hpp"
#include "fem_driver/run/fem_config.hpp"
#include "fem_driver/run/model_registry.hpp"

namespace polargrain::fem_driver {

namespace {

Mesh build_mesh(const MeshConfig& m, const std::string& source) {
  Mesh mesh;
  if (m.generator == "rectangle") mesh = rectangle_mesh(m.rectangle);
  else if (m.generator == "plate_with_hole") mesh = plate_with_hole_mesh(m.plate_with_hole);
  else if (m.generator == "stepped_hole_plate") mesh = stepped_hole_plate_mesh(m.stepped_hole_plate);
  else return read_gmsh(m.file);  // validated by the reader
  validate_mesh(mesh, source);
  return mesh;
}

LinearSolverKind choose_linear_solver(const std::string& configured, const ConstitutiveModel& model) {
  if (configured == "umfpack") return LinearSolverKind::umfpack;
  if (configured == "cholmod") return LinearSolverKind::cholmod;
  return model.symmetric_tangent() ? LinearSolverKind::cholmod : LinearSolverKind::umfpack;
}

/// `all_nodes`: every node as a degenerate edge (a node set for Dirichlet conditions).
void add_every_node_set(Mesh& mesh) {
  std::vector<BoundaryEdge> all;
  for (int n = 0; n < static_cast<int>(mesh.node_count()); ++n) all.push_back({n, n});
  mesh.boundaries["all_nodes"] = std::move(all);
}

/// First-order kinematics: the model answers the symmetric strain only, so theta3 carries
/// no stiffness; fixed at 0 at every node the element is the Cauchy element.
LoadCase with_rotations_fixed(LoadCase loads, bool first_order) {
  if (first_order) loads.dirichlet.push_back({"all_nodes", NodalComponent::theta3, constant(0.0)});
  return loads;
}

/// The biaxial specimen's model: the material at the ordinary points, the imperfection's at
/// its elements' points, both consolidated under the confinement (confined_specimen_model.hpp).
std::unique_ptr<ConstitutiveModel> make_biaxial_model(const FemConfig& config, std::size_t gauss_points,
                                                      const CampaignRunner& run_campaign) {
  const BiaxialConfig& b = *config.biaxial;
  ConfinedPart base{.make = [&config, run_campaign](std::size_t n) { return make_model(config, n, run_campaign); },
                    .prestrain = b.prestrain};
  std::vector<std::size_t> weak_points;
  std::optional<ConfinedPart> weak;
  if (!b.imperfection_elements.empty()) {
    for (const int e : b.imperfection_elements)
      for (int g = 0; g < gauss_points_per_element; ++g)
        weak_points.push_back(static_cast<std::size_t>(gauss_points_per_element * e + g));
    const auto spec = std::make_shared<nlohmann::json>(b.imperfection_material);
    const std::string file = config.material.file;
    const std::filesystem::path dir = config.material.config_dir;
    const int threads = config.threads;
    weak = ConfinedPart{.make =
                            [spec, file, dir, threads, run_campaign](std::size_t n) {
                              const ConfigNode node(spec.get(), file, "biaxial.imperfection.material",
                                                    std::make_shared<ConfigState>());
                              return make_constitutive_model(node, ModelContext{.gauss_points = n,
                                                                                .config_dir = dir,
                                                                                .threads = threads,
                                                                                .run_campaign = run_campaign});
                            },
                        .prestrain = b.imperfection_prestrain};
  }
  auto model = std::make_unique<ConfinedSpecimenModel>(gauss_points, b.confinement, std::move(base),
                                                       std::move(weak_points), std::move(weak));
  model->consolidate();
  return model;
}

template <class Generalized>
std::vector<Vector7> values_of(std::span<const Generalized> s) {
  std::vector<Vector7> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = s[i].values;
  return out;
}

// The per-step outputs: fields recovered at nodes, VTU + PVD, results.h5 (only on the
// writing rank, `dir` empty elsewhere); keeps the last step's fields for the probes and,
// for checkpoints, every step's.
class StepOutputs {
 public:
  StepOutputs(const FemConfig& config, const Mesh& mesh, const StaticSolver& solver, const ConstitutiveModel& model,
              const nlohmann::json& record, std::filesystem::path dir, bool keep_history,
              BiaxialObserver* biaxial = nullptr, Vector7 stress_offset = Vector7::Zero())
      : config_(config), mesh_(mesh), solver_(solver), model_(model), dir_(std::move(dir)),
        keep_history_(keep_history), biaxial_(biaxial), stress_offset_(stress_offset) {
    if (config.output.hdf5 && !dir_.empty())
      results_.emplace(dir_ / "results.h5", mesh, solver.assembler(), record["config_hash"].get<std::string>(),
                       record["version"].get<std::string>());
  }

  void operator()(const StepReport& report) {
    StepFields f;
    f.step = report.step;
    f.load_factor = report.load_factor;
    f.d = solver_.displacement();
    f.gauss_strain = values_of(solver_.strains());
    f.gauss_stress = values_of(solver_.stresses());
    // The biaxial specimen's model answers the stress measured from the confinement
    // (confined_specimen_model.hpp): the outputs carry the total stress.
    for (Vector7& s : f.gauss_stress) s += stress_offset_;
    f.nodal_strain = recover_nodal_values(mesh_, f.gauss_strain);
    f.nodal_stress = recover_nodal_values(mesh_, f.gauss_stress);
    const std::span<const double> distance = model_.distance_to_data();
    f.gauss_distance_to_data.assign(distance.begin(), distance.end());
    write(std::move(f), report);
  }

  /// A step of a checkpoint: written as when it was computed.
  void write(StepFields f, const StepReport& report) {
    if (config_.output.vtu && !dir_.empty()) {
      const std::string name = fmt::format("step_{:04d}.vtu", report.step);
      write_vtu(dir_ / name, mesh_, f, config_.output.vtu_encoding);
      pvd_entries_.emplace_back(report.load_factor, name);
      write_pvd(dir_ / "solution.pvd", pvd_entries_);
    }
    if (results_) results_->write_step(f, report);
    if (biaxial_) (*biaxial_)(f);
    if (keep_history_) history_.push_back(f);
    last_ = std::move(f);
  }

  StepFields take_last() { return std::move(last_); }
  const std::vector<StepFields>& history() const { return history_; }

  nlohmann::json files() const {
    nlohmann::json outputs = {{"summary", "summary.json"}};
    if (config_.output.vtu) outputs["pvd"] = "solution.pvd";
    if (config_.output.hdf5) {
      outputs["hdf5"] = "results.h5";
      outputs["xdmf"] = "results.xdmf";
    }
    if (config_.output.mesh_gmsh) outputs["mesh_gmsh"] = "mesh.msh";
    if (biaxial_) {
      outputs["biaxial_csv"] = "biaxial.csv";
      outputs["biaxial_pvd"] = "biaxial.pvd";
    }
    return outputs;
  }

 private:
  const FemConfig& config_;
  const Mesh& mesh_;
  const StaticSolver& solver_;
  const ConstitutiveModel& model_;
  std::filesystem::path dir_;
  std::optional<ResultsFile> results_;
  bool keep_history_;
  BiaxialObserver* biaxial_;
  Vector7 stress_offset_;
  std::vector<std::pair<double, std::string>> pvd_entries_;
  StepFields last_;
  std::vector<StepFields> history_;
};

// Steps, iterations and convergence of the run, as summary.json reports them.
void summarize_steps(const std::vector<StepReport>& reports, int steps, nlohmann::json& summary) {
  const bool converged = !reports.empty() && reports.back().converged && static_cast<int>(reports.size()) == steps;
  int iterations = 0;
  nlohmann::json step_list = nlohmann::json::array();
  for (const auto& r : reports) {
    iterations += r.iterations;
    step_list.push_back({{"step", r.step},
                         {"load_factor", r.load_factor},
                         {"iterations", r.iterations},
                         {"increments", r.increments},
                         {"cuts", r.cuts},
                         {"residual", r.residual},
                         {"force_residual", r.force_residual},
                         {"moment_residual", r.moment_residual},
                         {"converged", r.converged}});
  }
  summary["steps"] = steps;
  summary["iterations"] = iterations;
  summary["converged"] = converged;
  summary["step_reports"] = step_list;
  if (!converged) summary["failure"] = reports.empty() ? "no step ran" : reports.back().failure;
}

/// The built-in generators' sizes are known from the config: refuse an absurd one before
/// allocating it (fem_driver/assembly/memory_estimate.hpp).
void check_memory_before_meshing(const MeshConfig& m, const std::string& file) {
  if (m.generator == "rectangle") {
    const auto& r = m.rectangle;
    check_memory(estimate_memory((r.nx + 1.0) * (r.ny + 1.0), double(r.nx) * r.ny),
                 fmt::format("{}: mesh.nx x mesh.ny = {} x {}", file, r.nx, r.ny));
  } else if (m.generator == "plate_with_hole") {
    const auto& p = m.plate_with_hole;
    check_memory(
        estimate_memory((p.n_radial + 1.0) * (p.n_circumferential + 1.0), double(p.n_radial) * p.n_circumferential),
        fmt::format("{}: mesh.n_radial x mesh.n_circumferential = {} x {}", file, p.n_radial, p.n_circumferential));
  } else if (m.generator == "stepped_hole_plate") {
    const auto& p = m.stepped_hole_plate;
    const double side = (p.quarter ? 1.0 : 2.0) * stepped_hole_cells(p).cells_per_half * p.subdivisions;
    check_memory(estimate_memory((side + 1.0) * (side + 1.0), side * side),
                 fmt::format("{}: mesh.half_width / (2 mesh.grain_radius) x mesh.subdivisions = {:g} per side", file,
                             side));
  }
}

using ProbeList = std::vector<std::pair<std::string, std::unique_ptr<Probe>>>;

/// Checkpoints and restart of one run (checkpoint.hpp).
struct RestartPlan {
  std::string config_key;
  int every = 0;                 ///< output.checkpoint_every
  int stop_after = 0;            ///< RunControl::stop_after_step
  std::filesystem::path folder;  ///< where this run writes its checkpoints
  std::optional<Hdf5File> from;  ///< the checkpoint restarted from
  bool writer = true;            ///< this rank writes (rank 0)
  bool active() const { return every > 0 || stop_after > 0; }
};

/// The solve and every output of the run, written into `dir` (the staging folder; empty
/// on ranks that do not write); fills `result` (summary.json's content without mesh_check).
void solve_and_write(const FemConfig& config, const Mesh& mesh, const LoadCase& loads, ConstitutiveModel& model,
                     const SolverOptions& options, const ProbeList& probes, const nlohmann::json& record,
                     std::chrono::steady_clock::time_point start, const std::filesystem::path& dir, RestartPlan& plan,
                     bool keep_steps, RunResult& result);

/// The checkpoints of this run (output.checkpoint_every, --stop-after-step; rank 0 writes)
/// and the checkpoint of --restart, opened and checked against the config.
void plan_restart(const ConfigDocument& doc, const FemConfig& config, const RunControl& control, RestartPlan& plan) {
  plan.config_key = restart_key(doc.resolved());
  plan.every = config.output.checkpoint_every;
  plan.stop_after = control.stop_after_step;
  plan.folder = checkpoint_folder(config.output.dir);
  plan.writer = mpi_context().rank == 0;
  if (plan.stop_after < 0) throw Error("--stop-after-step must be >= 1");
  if (plan.stop_after > config.loading.steps)
    throw Error(fmt::format("--stop-after-step {}: {} has loading.steps = {}", plan.stop_after, doc.file(),
                            config.loading.steps));
  if (!control.restart.empty()) {
    plan.from.emplace(find_last_checkpoint(control.restart), Hdf5File::Mode::read_only);
    check_checkpoint_config(*plan.from, plan.config_key, doc.file());
    // A stop at or before the checkpoint's step would run no step and report nothing.
    const int restored = static_cast<int>(plan.from->read_number_attribute("/", "step"));
    if (plan.stop_after > 0 && plan.stop_after <= restored)
      throw Error(fmt::format("--stop-after-step {}: the checkpoint {} is already after step {}; stop after a "
                              "later step (up to loading.steps = {}) or drop --stop-after-step",
                              plan.stop_after, plan.from->path().string(), restored, config.loading.steps));
  }
}

}  // namespace

RunResult run_problem(const ConfigDocument& doc, const RunControl& control) {
  const auto start = std::chrono::steady_clock::now();
  // The run's log at info level, published as run.log with its outputs.
  const log::LogCapture run_log;
  const FemConfig config = parse_fem_config(doc);
  const nlohmann::json record = run_record(doc.resolved());
  // Before the checkpoint is read: a run still writing this folder (a rank of a killed
  // mpirun) would otherwise replace or remove it meanwhile.
  // Rank 0 holds it; every rank reads the checkpoint, so the others wait for it.
  std::optional<OutputDirLock> lock;
  if (mpi_context().rank == 0) lock.emplace(config.output.dir);
  mpi_barrier();
  RestartPlan plan;
  plan_restart(doc, config, control, plan);

  RunResult result;
  check_memory_before_meshing(config.mesh, doc.file());
  result.mesh = build_mesh(config.mesh, doc.file() + ": mesh");
  const Mesh& mesh = result.mesh;
  if (config.mesh.generator == "gmsh")
    check_memory(estimate_memory(static_cast<double>(mesh.node_count()), static_cast<double>(mesh.element_count())),
                 config.mesh.file.string());
  check_output_space(estimate_output_bytes(static_cast<double>(mesh.node_count()),
                                           static_cast<double>(mesh.element_count()), config.loading.steps,
                                           config.output.vtu, config.output.hdf5, config.output.vtu_encoding),
                     fmt::format("{}: loading.steps = {}", doc.file(), config.loading.steps), config.output.dir,
                     free_disk_bytes(config.output.dir));
  if (config.biaxial) add_biaxial_node_sets(result.mesh, *config.biaxial);
  else if (config.first_order) add_every_node_set(result.mesh);
  const LoadCase loads = config.biaxial ? biaxial_load_case(*config.biaxial, config.mesh.rectangle.height,
                                                            config.loading.steps)
                                        : with_rotations_fixed(make_load_case(config), config.first_order);
  check_boundaries_exist(mesh, loads, doc.file());
  // Probes are resolved against the mesh before the solve: a bad probe costs no run.
  const auto probes = make_probes(config.probes, ProbeSetup{mesh, config.loading.traction});

  const auto model = config.biaxial
                         ? make_biaxial_model(config, mesh.element_count() * gauss_points_per_element, control.run_campaign)
                         : make_model(config, mesh.element_count() * gauss_points_per_element, control.run_campaign);
  if ((plan.active() || plan.from) && !model->restartable())
    throw Error(doc.file() + ": material.model = " + model->name() +
                " cannot save its Gauss-point state: no checkpoints (output.checkpoint_every) or --restart");
  if (config.output.rve_snapshots.enabled()) {
    // Refused before any step: a model without live RVEs, an element outside the mesh.
    const RveSnapshots check(config.output.rve_snapshots, *model, mesh.element_count(), {});
    if (plan.from)
      throw Error(config.output.rve_snapshots.where +
                  ": not with --restart (the checkpoint holds the RVE states of its last step only, not of the "
                  "steps before it)");
  }
  SolverOptions options = config.solver;
  options.linear_solver = choose_linear_solver(config.linear_solver, *model);
  log::info("fem_driver: {} elements, {} nodes, model {}, solver {}", mesh.element_count(), mesh.node_count(),
            model->name(), solver_name(options.linear_solver));
  const std::optional<HoleResolution> hole_check = check_hole_resolution(
      mesh, model->material_length(), config.mesh.allow_coarse_hole, doc.file() + ": mesh",
      config.mesh.allow_thin_ligament);

  // Into a staging folder beside output.dir, swapped in only on success (fem_driver/io/output_staging.hpp):
  // a failed run never destroys or half-overwrites an earlier one.
  // Only rank 0 writes (the other ranks of an MPI run hold part of the Gauss points).
  if (!plan.writer) {
    solve_and_write(config, mesh, loads, *model, options, probes, record, start, {}, plan, control.keep_steps, result);
    if (hole_check) result.summary["mesh_check"] = hole_check->to_json();
    return result;
  }
  OutputStaging staging(config.output.dir, record);
  // The config as the run read it, every default filled in (docs/config.md §6); run.log is
  // written last, on success and on failure alike.
  write_json_file(staging.dir() / "config.resolved.json",
                  config_with_defaults(doc, [](const ConfigDocument& d) { parse_fem_config(d); }));
  const auto write_run_log = [&]() noexcept {
    try {
      write_file_atomically(staging.dir() / "run.log", run_log.text());
    } catch (const std::exception& e) {
      log::warn("fem_driver: run.log not written: {}", e.what());
    }
  };
  try {
    solve_and_write(config, mesh, loads, *model, options, probes, record, start, staging.dir(), plan,
                    control.keep_steps, result);
    if (hole_check) result.summary["mesh_check"] = hole_check->to_json();
    if (config.mesh.generator == "gmsh")
      result.summary["mesh_check"]["coincident_nodes"] = coincident_nodes(mesh).size();
    if (result.summary.contains("stopped_after_step")) return result;  // the staging folder goes; the checkpoint stays
    write_json_file(staging.dir() / "summary.json", result.summary);
  } catch (const Error& e) {
    write_run_log();
    const std::filesystem::path failed = staging.fail(e.what());
    if (failed.empty()) throw;
    throw Error(std::string(e.what()) + "; the partial outputs are in " + failed.string());
  } catch (const std::exception& e) {
    write_run_log();
    staging.fail(e.what());
    throw;
  }
  write_run_log();
  if (result.converged()) {
    staging.commit();
    // A finished run needs no checkpoint (they would only take space).
    std::error_code ec;
    std::filesystem::remove_all(plan.folder, ec);
  } else {
    const std::filesystem::path failed = staging.fail(result.summary["failure"].get<std::string>());
    result.summary["failed_outputs"] = failed.string();
  }
  return result;
}

namespace {

/// Restores the solver, the model's state and the steps already written from the checkpoint
/// of plan.from (their outputs are written again), then closes it.
void restore_checkpoint(RestartPlan& plan, const FemConfig& config, const Mesh& mesh, ConstitutiveModel& model,
                        StaticSolver& solver, StepOutputs& outputs, int steps, std::vector<StepReport>& reports,
                        nlohmann::json& summary) {
  Checkpoint c = read_checkpoint(*plan.from, plan.config_key, config.material.file, mesh);
  model.read_state(*plan.from, checkpoint_model_group);
  solver.restore(c.solver);
  for (std::size_t i = 0; i < c.fields.size(); ++i) outputs.write(std::move(c.fields[i]), c.reports[i]);
  reports = std::move(c.reports);
  summary["restart"] = {{"checkpoint", plan.from->path().string()}, {"step", c.solver.step}};
  log::info("fem_driver: restarted from {} after step {}/{}", plan.from->path().string(), c.solver.step, steps);
  plan.from.reset();
}

/// The sizes, steps, checkpoints, times and model figures of the solve, as summary.json
/// reports them; a run stopped after plan.stop_after is not a failure.
void summarize_solve(const Mesh& mesh, const StaticSolver& solver, const ConstitutiveModel& model,
                     const SolverOptions& options, const RestartPlan& plan, const std::vector<StepReport>& reports,
                     const nlohmann::json& checkpoints, nlohmann::json& summary) {
  summary["mode"] = model.name();
  summary["n_elements"] = mesh.element_count();
  summary["n_nodes"] = mesh.node_count();
  summary["n_dofs"] = solver.dofs().dof_count();
  summary["n_free_dofs"] = solver.dofs().free_count();
  summarize_steps(reports, options.steps, summary);
  if (plan.stop_after > 0 && plan.stop_after < options.steps && solver.state().step == plan.stop_after) {
    summary["stopped_after_step"] = plan.stop_after;
    summary["converged"] = false;
    summary.erase("failure");
  }
  if (plan.active()) summary["checkpoints"] = checkpoints;
  const SolverTimes& times = solver.times();
  summary["ranks"] = mpi_context().size;
  summary["time_split"] = {{"model_update_seconds", times.model},
                           {"assembly_seconds", times.assembly},
                           {"linear_solve_seconds", times.solve},
                           {"factor_seconds", times.factor}};
  summary["linear_solver"] = solver_name(options.linear_solver);
  summary["factorizations"] = solver.linear_solver().factorizations();
  summary["model_seconds"] = solver.model_seconds();
  summary["material"] = model.describe();
  summary["live_rve_calls"] = model.live_rve_calls();
  summary["max_distance_to_data"] = model.max_distance_to_data();
}

/// The probes (Kc, P, ...) on the last fields of a converged run and, with keep_steps, on
/// every converged step (a probe scales P with the step's load factor).
void evaluate_run_probes(const ProbeList& probes, const Mesh& mesh, const StaticSolver& solver,
                         const StepOutputs& outputs, bool keep_steps, RunResult& result) {
  nlohmann::json& summary = result.summary;
  summary["Kc"] = nullptr;
  summary["P"] = nullptr;
  if (result.converged()) {
    const auto positions = solver.assembler().gauss_point_positions();
    evaluate_probes(probes, ProbeInput{mesh, result.last, positions}, summary);
    if (summary["Kc"].is_number())
      log::info("Kc = {:.5f} (max over Gauss points {:.5f})", summary["Kc"].get<double>(),
                summary["Kc_max_gauss_point"].get<double>());
  }
  if (keep_steps) {
    const auto positions = solver.assembler().gauss_point_positions();
    result.steps = outputs.history();
    for (const StepFields& f : result.steps) {
      nlohmann::json keys = nlohmann::json::object();
      evaluate_probes(probes, ProbeInput{mesh, f, positions}, keys);
      result.step_probes.push_back(std::move(keys));
    }
  }
}

void solve_and_write(const FemConfig& config, const Mesh& mesh, const LoadCase& loads, ConstitutiveModel& model,
                     const SolverOptions& options, const ProbeList& probes, const nlohmann::json& record,
                     std::chrono::steady_clock::time_point start, const std::filesystem::path& dir, RestartPlan& plan,
                     bool keep_steps, RunResult& result) {
  StaticSolver solver(mesh, loads, model, options);
  std::optional<BiaxialObserver> biaxial;
  Vector7 stress_offset = Vector7::Zero();
  if (config.biaxial) {
    biaxial.emplace(mesh, solver.assembler().gauss_point_weights(), solver.assembler().gauss_point_positions(),
                    *config.biaxial, config.mesh.rectangle.height, dir, config.output.vtu_encoding);
    stress_offset = dynamic_cast<const ConfinedSpecimenModel&>(model).confinement_stress().values;
  }
  StepOutputs outputs(config, mesh, solver, model, record, dir, plan.active() || keep_steps,
                      biaxial ? &*biaxial : nullptr, stress_offset);
  if (config.output.mesh_gmsh && !dir.empty()) write_gmsh(mesh, dir / "mesh.msh");
  std::vector<StepReport> reports;  // every step of the run, also those before a restart
  nlohmann::json& summary = result.summary;
  if (plan.from) restore_checkpoint(plan, config, mesh, model, solver, outputs, options.steps, reports, summary);
  std::optional<RveSnapshots> snapshots;
  if (config.output.rve_snapshots.enabled())
    snapshots.emplace(config.output.rve_snapshots, model, mesh.element_count(), dir);
  nlohmann::json checkpoints = {{"written", 0}, {"write_seconds", 0.0}, {"last_bytes", 0}};
  const auto on_step = [&](const StepReport& report) {
    outputs(report);
    if (snapshots) snapshots->write(report.step, report.load_factor);  // collective
    reports.push_back(report);
    const bool due = (plan.every > 0 && report.step % plan.every == 0 && report.step < options.steps) ||
                     report.step == plan.stop_after;
    if (!due) return;
    model.gather_state();  // collective: every rank's points to rank 0
    if (!plan.writer) return;
    const CheckpointWrite w = write_checkpoint(
        plan.folder, mesh, Checkpoint{plan.config_key, options.steps, solver.state(), reports, outputs.history()},
        model, record["version"].get<std::string>());
    checkpoints["written"] = checkpoints["written"].get<int>() + 1;
    checkpoints["write_seconds"] = checkpoints["write_seconds"].get<double>() + w.seconds;
    checkpoints["last_bytes"] = w.bytes;
    checkpoints["last"] = w.path.string();
    log::info("fem_driver: checkpoint after step {}: {} ({:.3g} MB in {:.3g} s)", report.step, w.path.string(),
              static_cast<double>(w.bytes) / 1e6, w.seconds);
  };
  const std::vector<StepReport> ran = solver.run(on_step, plan.stop_after);
  if (!ran.empty() && !ran.back().converged) reports.push_back(ran.back());
  result.last = outputs.take_last();
  result.gauss_weights = solver.assembler().gauss_point_weights();

  summarize_solve(mesh, solver, model, options, plan, reports, checkpoints, summary);
  if (biaxial) summary["biaxial"] = biaxial->finish(summary);
  evaluate_run_probes(probes, mesh, solver, outputs, keep_steps, result);
  if (config.mesh.generator == "plate_with_hole") {
    summary["first_ring_thickness"] = first_ring_thickness(config.mesh.plate_with_hole);
    summary["hole_radius"] = config.mesh.plate_with_hole.hole_radius;
  }
  if (config.mesh.generator == "stepped_hole_plate") {
    const SteppedHolePlateOptions& p = config.mesh.stepped_hole_plate;
    const SteppedHoleCells cells = stepped_hole_cells(p);
    summary["hole_radius"] = p.hole_radius;
    summary["stepped_hole"] = {{"cells_per_half", cells.cells_per_half},
                               {"cell_size", 2.0 * p.grain_radius},
                               {"removed_cells", cells.removed},
                               {"kept_cells", cells.kept},
                               {"hole_top", cells.hole_top}};
  }
  summary["outputs"] = outputs.files();
  if (snapshots) summary["outputs"]["rve_snapshots"] = snapshots->files();
  summary["run_record"] = record;
  summary["wall_seconds"] = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

nlohmann::json run_fem(const ConfigDocument& doc, const RunControl& control) {
  RunResult result = run_problem(doc, control);
  if (result.summary.contains("stopped_after_step")) return std::move(result.summary);
  if (!result.converged())
    throw Error(result.summary["failure"].get<std::string>() +
                "; its summary (converged = false) and partial outputs are in " +
                result.summary.value("failed_outputs", std::string("the output folder")));
  return std::move(result.summary);
}

}  // namespace polargrain::fem_driver
