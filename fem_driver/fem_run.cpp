#include "fem_driver/fem_run.hpp"

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "fem_driver/fem_config.hpp"
#include "fem_driver/field_output.hpp"
#include "fem_driver/gmsh_reader.hpp"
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

  const Mesh mesh = build_mesh(config.mesh, doc.file() + ": mesh");
  const LoadCase loads = make_load_case(config);
  check_boundaries_exist(mesh, loads, doc.file());

  const auto model_owner = make_model(config, mesh.element_count() * gauss_points_per_element);
  ConstitutiveModel& model = *model_owner;
  SolverOptions options = config.solver;
  options.linear_solver = config.linear_solver == "umfpack" ? LinearSolverKind::umfpack
                          : config.linear_solver == "cholmod" ? LinearSolverKind::cholmod
                          : model.symmetric_tangent()          ? LinearSolverKind::cholmod
                                                               : LinearSolverKind::umfpack;
  log::info("fem_driver: {} elements, {} nodes, model {}, solver {}", mesh.element_count(),
            mesh.node_count(), model.name(), solver_name(options.linear_solver));

  std::filesystem::create_directories(config.output.dir);
  StaticSolver solver(mesh, loads, model, options);
  std::optional<ResultsFile> results;
  if (config.output.hdf5)
    results.emplace(config.output.dir / "results.h5", mesh, solver.assembler(),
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
      write_vtu(config.output.dir / name, mesh, f);
      pvd_entries.emplace_back(report.load_factor, name);
      write_pvd(config.output.dir / "solution.pvd", pvd_entries);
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
                         {"force_residual", r.force_residual}, {"moment_residual", r.moment_residual},
                         {"increments", r.increments}, {"cuts", r.cuts}, {"converged", r.converged}});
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
  summary["material"] = model.describe();
  // Kc = sigma11 at (0, r) / P with P the x traction on `right` (DESIGN.md §6).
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
    // coarse mesh, which is one candidate explanation of its "about 2.6" (DESIGN.md §8).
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
  nlohmann::json outputs = {{"summary", "summary.json"}};
  if (config.output.vtu) outputs["pvd"] = "solution.pvd";
  if (config.output.hdf5) outputs["hdf5"] = "results.h5";
  summary["outputs"] = outputs;
  summary["run_record"] = record;
  summary["wall_seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  write_json(config.output.dir / "summary.json", summary);
  if (!converged)
    throw Error("fem_driver: " + reports.back().failure + "; summary written with converged = false");
  return summary;
}

}  // namespace polargrain::fem
