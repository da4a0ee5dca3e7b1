#include "fem_driver/fem_run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "fem_driver/fem_config.hpp"
#include "fem_driver/field_output.hpp"
#include "fem_driver/gmsh_reader.hpp"
#include "fem_driver/hole_resolution.hpp"
#include "fem_driver/memory_estimate.hpp"
#include "fem_driver/micropolar_elastic_model.hpp"
#include "fem_driver/output_staging.hpp"
#include "fem_driver/results_file.hpp"
#include "fem_driver/static_solver.hpp"
#include "fem_driver/stress_recovery.hpp"

namespace polargrain::fem {

namespace {

Mesh build_mesh(const MeshConfig& m, const std::string& source) {
  Mesh mesh;
  if (m.generator == "rectangle") mesh = rectangle_mesh(m.rectangle);
  else if (m.generator == "plate_with_hole") mesh = plate_with_hole_mesh(m.plate_with_hole);
  else return read_gmsh(m.file);  // validated by the reader
  validate_mesh(mesh, source);
  return mesh;
}

std::vector<Vector7> values_of(std::span<const GeneralizedStrain> s) {
  std::vector<Vector7> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = s[i].values;
  return out;
}
std::vector<Vector7> values_of(std::span<const GeneralizedStress> s) {
  std::vector<Vector7> out(s.size());
  for (std::size_t i = 0; i < s.size(); ++i) out[i] = s[i].values;
  return out;
}

void write_json(const std::filesystem::path& path, const nlohmann::json& j) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp);
    if (!out) throw Error(path.string() + ": cannot write");
    out << j.dump(2) << '\n';
    if (!out) throw Error(path.string() + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

/// The built-in generators' sizes are known from the config: refuse an absurd one before
/// allocating it (fem_driver/memory_estimate.hpp).
void check_memory_before_meshing(const MeshConfig& m, const std::string& file) {
  if (m.generator == "rectangle") {
    const auto& r = m.rectangle;
    check_memory(estimate_memory((r.nx + 1.0) * (r.ny + 1.0), double(r.nx) * r.ny),
                 fmt::format("{}: mesh.nx x mesh.ny = {} x {}", file, r.nx, r.ny));
  } else if (m.generator == "plate_with_hole") {
    const auto& p = m.plate_with_hole;
    check_memory(estimate_memory((p.n_radial + 1.0) * (p.n_circumferential + 1.0), double(p.n_radial) * p.n_circumferential),
                 fmt::format("{}: mesh.n_radial x mesh.n_circumferential = {} x {}", file, p.n_radial,
                             p.n_circumferential));
  }
}

/// The solve and every output file, written into `dir` (the staging folder).
nlohmann::json solve_and_write(const FemConfig& config, const Mesh& mesh, const LoadCase& loads,
                               MicropolarElasticModel& model, const SolverOptions& options,
                               const nlohmann::json& record, const nlohmann::json& mesh_check,
                               std::chrono::steady_clock::time_point start,
                               const std::filesystem::path& dir);

}  // namespace

std::optional<int> hole_point_node(const Mesh& mesh) {
  if (!mesh.has_boundary("hole")) return std::nullopt;
  double extent = 0.0;
  for (const auto& x : mesh.nodes) extent = std::max(extent, x.cwiseAbs().maxCoeff());
  std::optional<int> best;
  for (int n : mesh.boundary_nodes("hole"))
    if (!best || std::abs(mesh.nodes[n].x()) < std::abs(mesh.nodes[*best].x())) best = n;
  if (!best || std::abs(mesh.nodes[*best].x()) > 1e-9 * extent || mesh.nodes[*best].y() <= 0.0)
    return std::nullopt;
  return best;
}

nlohmann::json run_fem(const ConfigDocument& doc) {
  const auto start = std::chrono::steady_clock::now();
  const FemConfig config = parse_fem_config(doc);
  const nlohmann::json record = run_record(doc.resolved());

  check_memory_before_meshing(config.mesh, doc.file());
  const Mesh mesh = build_mesh(config.mesh, doc.file() + ": mesh");
  if (config.mesh.generator == "gmsh")
    check_memory(estimate_memory(static_cast<double>(mesh.node_count()), static_cast<double>(mesh.element_count())),
                 config.mesh.file.string());
  const LoadCase loads = make_load_case(config);
  check_boundaries_exist(mesh, loads, doc.file());
  const std::optional<HoleResolution> hole_check =
      check_hole_resolution(mesh, config.material.engineering.l, config.mesh.allow_coarse_hole, doc.file() + ": mesh");

  MicropolarElasticModel model(config.material.eringen, mesh.element_count() * gauss_points_per_element);
  SolverOptions options = config.solver;
  options.linear_solver = config.linear_solver == "umfpack" ? LinearSolverKind::umfpack
                          : config.linear_solver == "cholmod" ? LinearSolverKind::cholmod
                          : model.symmetric_tangent()          ? LinearSolverKind::cholmod
                                                               : LinearSolverKind::umfpack;
  log::info("fem_driver: {} elements, {} nodes, model {}, solver {}", mesh.element_count(),
            mesh.node_count(), model.name(), solver_name(options.linear_solver));

  // Into a staging folder, moved into place only on success (fem_driver/output_staging.hpp).
  OutputStaging staging(config.output.dir, record);
  try {
    nlohmann::json summary = solve_and_write(config, mesh, loads, model, options, record,
                                             hole_check ? hole_check->to_json() : nlohmann::json(), start,
                                             staging.dir());
    staging.commit();
    return summary;
  } catch (const Error& e) {
    const std::filesystem::path failed = staging.fail(e.what());
    if (failed.empty()) throw;
    throw Error(std::string(e.what()) + "; the partial outputs are in " + failed.string());
  } catch (const std::exception& e) {
    staging.fail(e.what());
    throw;
  }
}

namespace {

nlohmann::json solve_and_write(const FemConfig& config, const Mesh& mesh, const LoadCase& loads,
                               MicropolarElasticModel& model, const SolverOptions& options,
                               const nlohmann::json& record, const nlohmann::json& mesh_check,
                               std::chrono::steady_clock::time_point start,
                               const std::filesystem::path& dir) {
  StaticSolver solver(mesh, loads, model, options);
  std::optional<ResultsFile> results;
  if (config.output.hdf5)
    results.emplace(dir / "results.h5", mesh, solver.assembler(),
                    record["config_hash"].get<std::string>(), record["version"].get<std::string>());

  std::vector<std::pair<double, std::string>> pvd_entries;
  StepFields last;
  auto on_step = [&](const StepReport& report) {
    StepFields f;
    f.step = report.step;
    f.load_factor = report.load_factor;
    f.d = solver.displacement();
    f.gauss_strain = values_of(solver.strains());
    f.gauss_stress = values_of(solver.stresses());
    f.nodal_strain = recover_nodal_values(mesh, f.gauss_strain);
    f.nodal_stress = recover_nodal_values(mesh, f.gauss_stress);
    if (config.output.vtu) {
      char name[32];
      std::snprintf(name, sizeof name, "step_%04d.vtu", report.step);
      write_vtu(dir / name, mesh, f);
      pvd_entries.emplace_back(report.load_factor, name);
      write_pvd(dir / "solution.pvd", pvd_entries);
    }
    if (results) results->write_step(f, report);
    last = std::move(f);
  };
  const std::vector<StepReport> reports = solver.run(on_step);

  nlohmann::json summary;
  const bool converged = !reports.empty() && reports.back().converged &&
                         static_cast<int>(reports.size()) == options.steps;
  int iterations = 0;
  nlohmann::json step_list = nlohmann::json::array();
  for (const auto& r : reports) {
    iterations += r.iterations;
    step_list.push_back({{"step", r.step}, {"load_factor", r.load_factor},
                         {"iterations", r.iterations}, {"residual", r.residual},
                         {"converged", r.converged}});
  }
  summary["mode"] = model.name();
  summary["n_elements"] = mesh.element_count();
  summary["n_nodes"] = mesh.node_count();
  summary["n_dofs"] = solver.dofs().dof_count();
  summary["n_free_dofs"] = solver.dofs().free_count();
  summary["steps"] = options.steps;
  summary["iterations"] = iterations;
  summary["converged"] = converged;
  summary["step_reports"] = step_list;
  summary["linear_solver"] = solver_name(options.linear_solver);
  summary["factorizations"] = solver.linear_solver().factorizations();
  const auto& e = config.material.eringen;
  const auto& g = config.material.engineering;
  summary["material"] = {{"model", config.material.model}, {"given", config.material.given},
                         {"lambda", e.lambda}, {"mu", e.mu}, {"kappa", e.kappa}, {"gamma", e.gamma},
                         {"E", g.E}, {"nu", g.nu}, {"G", shear_modulus(e)}, {"N", g.N}, {"l", g.l}};
  // Kc = sigma11 at (0, r) / P with P the x traction on `right` (docs/fem_driver.md §4).
  const auto right = config.loading.traction.find("right");
  summary["P"] = right != config.loading.traction.end() ? nlohmann::json(right->second.x()) : nlohmann::json();
  summary["Kc"] = nullptr;
  if (const auto node = hole_point_node(mesh); node && converged && right != config.loading.traction.end() &&
                                               right->second.x() != 0.0) {
    const double P = right->second.x();
    summary["Kc"] = last.nodal_stress[*node][component::gamma11] / P;
    summary["Kc_point"] = {mesh.nodes[*node].x(), mesh.nodes[*node].y()};
    summary["Kc_method"] = "nodal sigma11 at (0, r), Gauss-point extrapolation + nodal averaging, / P";
    // The paper reads max(sigma_xx)/P; from Gauss points (no recovery) this is lower on a
    // coarse mesh, which is one candidate explanation of its "about 2.6" (docs/fem_driver.md §4).
    std::size_t best = 0;
    for (std::size_t g = 0; g < last.gauss_stress.size(); ++g)
      if (last.gauss_stress[g][component::gamma11] > last.gauss_stress[best][component::gamma11]) best = g;
    const auto positions = solver.assembler().gauss_point_positions();
    summary["Kc_max_gauss_point"] = last.gauss_stress[best][component::gamma11] / P;
    summary["Kc_max_gauss_point_position"] = {positions[best].x(), positions[best].y()};
    log::info("Kc = {:.5f} (max over Gauss points {:.5f})", summary["Kc"].get<double>(),
              summary["Kc_max_gauss_point"].get<double>());
  }
  if (config.mesh.generator == "plate_with_hole") {
    summary["first_ring_thickness"] = first_ring_thickness(config.mesh.plate_with_hole);
    summary["hole_radius"] = config.mesh.plate_with_hole.hole_radius;
  }
  summary["mesh_check"] = mesh_check;
  nlohmann::json outputs = {{"summary", "summary.json"}};
  if (config.output.vtu) outputs["pvd"] = "solution.pvd";
  if (config.output.hdf5) outputs["hdf5"] = "results.h5";
  summary["outputs"] = outputs;
  summary["run_record"] = record;
  summary["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_json(dir / "summary.json", summary);
  if (!converged)
    throw Error(fmt::format("step {} did not converge: relative residual {:.3e} after {} iterations, "
                            "above solver.tolerance = {:g}{}",
                            reports.back().step, reports.back().residual, reports.back().iterations,
                            options.tolerance,
                            // Round-off bounds the relative residual from below at about
                            // n_dofs * 1e-16: a smaller tolerance cannot be met.
                            options.tolerance < 1e-13 ? " (below about 1e-13 round-off decides whether it can be met)" : ""));
  return summary;
}

}  // namespace

}  // namespace polargrain::fem
