#include "fem_driver/run/biaxial_problem.hpp"

#include <spdlog/fmt/fmt.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "fem_driver/element/quad4.hpp"
#include "fem_driver/run/model_registry.hpp"

namespace polargrain::fem_driver {

namespace {

std::optional<double> read_prestrain(const ConfigNode& node) {
  if (!node.has("prestrain")) return std::nullopt;
  if (node.json().at("prestrain").is_string()) {
    if (node.string("prestrain") != "auto") node.fail("prestrain", "must be a number (the isotropic strain) or \"auto\"");
    return std::nullopt;
  }
  return node.number("prestrain", NumberRange{.at_least = -0.5, .at_most = 0.5});
}

}  // namespace

BiaxialConfig parse_biaxial_config(const ConfigNode& node, const nlohmann::json& material) {
  BiaxialConfig c;
  c.confinement = node.number_or("confinement", c.confinement, NonNegative);
  c.axial_strain_per_step =
      node.number_or("axial_strain_per_step", c.axial_strain_per_step, NumberRange{.at_least = -0.1, .at_most = 0.1});
  c.prestrain = read_prestrain(node);
  c.first_order = material.value("kinematics", std::string("second_order")) == "first_order";
  if (auto imperfection = node.optional_child("imperfection")) {
    for (const double e : imperfection->numbers("elements", std::nullopt, NonNegative)) {
      if (e != std::floor(e)) imperfection->fail("elements", "element numbers must be whole numbers");
      c.imperfection_elements.push_back(static_cast<int>(e));
    }
    if (c.imperfection_elements.empty()) imperfection->fail("elements", "lists no element");
    const ConfigNode m = imperfection->child("material");
    validate_constitutive_model(m, ModelContext{.gauss_points = 0,
                                                .config_dir = std::filesystem::path(node.file()).parent_path()});
    const bool weak_first_order = m.json().value("kinematics", std::string("second_order")) == "first_order";
    if (weak_first_order != c.first_order)
      m.fail_here("the imperfection's kinematics must be the material's (first_order or second_order alike)");
    c.imperfection_material = m.json();
    (void)m.raw_self();
    c.imperfection_prestrain = read_prestrain(*imperfection);
  }
  return c;
}

void add_biaxial_node_sets(Mesh& mesh, const BiaxialConfig& config) {
  const std::vector<int> bottom = mesh.boundary_nodes("bottom");
  int corner = bottom.front();
  for (const int n : bottom)
    if (mesh.nodes[static_cast<std::size_t>(n)].x() < mesh.nodes[static_cast<std::size_t>(corner)].x()) corner = n;
  mesh.boundaries["bottom_left_corner"] = {BoundaryEdge{corner, corner}};
  if (config.first_order) {
    std::vector<BoundaryEdge> all;
    for (int n = 0; n < static_cast<int>(mesh.node_count()); ++n) all.push_back({n, n});
    mesh.boundaries["all_nodes"] = std::move(all);
  }
}

LoadCase biaxial_load_case(const BiaxialConfig& config, double height, int steps) {
  LoadCase loads;
  loads.dirichlet.push_back({"bottom", NodalComponent::u2, constant(0.0)});
  loads.dirichlet.push_back({"bottom_left_corner", NodalComponent::u1, constant(0.0)});
  loads.dirichlet.push_back({"top", NodalComponent::u2, constant(-config.axial_strain_per_step * height * steps)});
  if (config.first_order) loads.dirichlet.push_back({"all_nodes", NodalComponent::theta3, constant(0.0)});
  return loads;
}

BiaxialObserver::BiaxialObserver(const Mesh& mesh, std::vector<double> weights, std::vector<Eigen::Vector2d> positions,
                                 const BiaxialConfig& config, double height, std::filesystem::path dir,
                                 vtk::Encoding encoding)
    : mesh_(mesh), weights_(std::move(weights)), positions_(std::move(positions)), config_(config), height_(height),
      dir_(std::move(dir)), encoding_(encoding) {
  for (const double w : weights_) area_ += w;
  top_node_ = mesh.boundary_nodes("top").front();
  last_strain_.assign(weights_.size(), Vector7::Zero());
  accumulated_.assign(weights_.size(), 0.0);
  last_time_ = std::chrono::steady_clock::now();
}

void BiaxialObserver::operator()(const StepFields& f) {
  const std::size_t n = weights_.size();
  if (f.gauss_strain.size() != n || f.gauss_stress.size() != n)
    throw Error("biaxial: the step's fields do not have the mesh's Gauss points");
  Vector7 mean_stress = Vector7::Zero(), mean_strain = Vector7::Zero();
  for (std::size_t i = 0; i < n; ++i) {
    const Vector7 d = f.gauss_strain[i] - last_strain_[i];
    // The increment's largest engineering shear strain of the symmetric in-plane strain:
    // sqrt((d11 - d22)^2 + (d12 + d21)^2), summed over the steps.
    accumulated_[i] += std::hypot(d[0] - d[1], d[3] + d[4]);
    last_strain_[i] = f.gauss_strain[i];
    mean_stress += weights_[i] * f.gauss_stress[i];
    mean_strain += weights_[i] * f.gauss_strain[i];
  }
  mean_stress /= area_;
  mean_strain /= area_;
  const double top_u2 = f.d[3 * top_node_ + 1];
  const double axial_stress = -mean_stress[1], lateral_stress = -mean_stress[0];
  const double max_accumulated = *std::max_element(accumulated_.begin(), accumulated_.end());
  // The step's wall time: since the previous step's fields (the first: since the solver
  // was set up, after the consolidation).
  const auto now = std::chrono::steady_clock::now();
  const double wall = std::chrono::duration<double>(now - last_time_).count();
  last_time_ = now;
  rows_.push_back({{"step", f.step},
                   {"axial_strain", -top_u2 / height_},
                   {"axial_stress", axial_stress},
                   {"lateral_stress", lateral_stress},
                   {"deviator", axial_stress - lateral_stress},
                   {"mean_shear_stress", 0.5 * (mean_stress[3] + mean_stress[4])},
                   {"volumetric_strain", mean_strain[0] + mean_strain[1]},
                   {"max_accumulated_deviatoric_strain", max_accumulated},
                   {"wall_seconds", wall}});
  if (dir_.empty()) return;
  vtk::Dataset grid = mesh_dataset(mesh_);
  grid.set_time(f.load_factor);
  constexpr auto per = static_cast<std::size_t>(gauss_points_per_element);
  std::vector<double> cell_max(mesh_.element_count());
  for (std::size_t e = 0; e < cell_max.size(); ++e)
    cell_max[e] = *std::max_element(accumulated_.begin() + static_cast<std::ptrdiff_t>(per * e),
                                    accumulated_.begin() + static_cast<std::ptrdiff_t>(per * (e + 1)));
  grid.add_cell_data("accumulated_deviatoric_strain", static_cast<int>(per), accumulated_);
  grid.add_cell_data("accumulated_deviatoric_strain_max", 1, cell_max);
  const std::string name = fmt::format("biaxial_step_{:04d}.vtu", f.step);
  grid.write(dir_ / name, encoding_);
  pvd_.emplace_back(f.load_factor, name);
  vtk::write_pvd(dir_ / "biaxial.pvd", pvd_);
}

nlohmann::json BiaxialObserver::finish(const nlohmann::json& summary) const {
  const nlohmann::json& material = summary.at("material");
  nlohmann::json steps = nlohmann::json::array();
  // Step 0: the consolidated state (the ordinary points' stress at zero strain).
  if (material.contains("specimen")) {
    const auto& o = material["specimen"]["ordinary"];
    const double axial = -o["consolidated_sigma22"].get<double>(), lateral = -o["consolidated_sigma11"].get<double>();
    steps.push_back({{"step", 0},
                     {"axial_strain", 0.0},
                     {"axial_stress", axial},
                     {"lateral_stress", lateral},
                     {"deviator", axial - lateral},
                     {"mean_shear_stress", o["consolidated_sigma12"].get<double>()},
                     {"volumetric_strain", 0.0},
                     {"max_accumulated_deviatoric_strain", 0.0}});
  }
  for (const auto& r : rows_) steps.push_back(r);
  // Global iterations of each step (its linear solves, cut increments included).
  if (summary.contains("step_reports"))
    for (const auto& report : summary["step_reports"])
      for (auto& row : steps)
        if (row["step"] == report["step"]) row["iterations"] = report["iterations"];
  // The load balance of the live model's committed steps beside each row: the last entries
  // are the steps, one before them the consolidation (when it ran an update).
  if (material.contains("load_balance")) {
    const auto& balance = material["load_balance"]["steps"];
    const std::ptrdiff_t offset = static_cast<std::ptrdiff_t>(balance.size()) - static_cast<std::ptrdiff_t>(steps.size());
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const std::ptrdiff_t k = offset + static_cast<std::ptrdiff_t>(i);
      if (k >= 0) steps[i]["idle_fraction"] = balance[static_cast<std::size_t>(k)]["idle_fraction"];
    }
  }
  nlohmann::json out = {{"confinement", config_.confinement},
                        {"axial_strain_per_step", config_.axial_strain_per_step},
                        {"kinematics", config_.first_order ? "first_order" : "second_order"},
                        {"imperfection_elements", config_.imperfection_elements},
                        {"steps", steps}};
  if (material.contains("specimen")) out["consolidation_seconds"] = material["specimen"]["consolidation_seconds"];
  out["band"] = shear_band_width(accumulated_, weights_, positions_, area_);
  if (!dir_.empty()) {
    std::ostringstream csv;
    csv << "step,axial_strain,axial_stress,lateral_stress,deviator,volumetric_strain,max_accumulated_deviatoric_strain,"
           "idle_fraction\n";
    for (const auto& r : steps)
      csv << fmt::format("{},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{:.10g},{}\n", r["step"].get<int>(),
                         r["axial_strain"].get<double>(), r["axial_stress"].get<double>(),
                         r["lateral_stress"].get<double>(), r["deviator"].get<double>(),
                         r["volumetric_strain"].get<double>(), r["max_accumulated_deviatoric_strain"].get<double>(),
                         r.contains("idle_fraction") ? fmt::format("{:.4f}", r["idle_fraction"].get<double>()) : "");
    write_file_atomically(dir_ / "biaxial.csv", csv.str());
  }
  return out;
}

nlohmann::json shear_band_width(std::span<const double> values, std::span<const double> weights,
                                std::span<const Eigen::Vector2d> positions, double specimen_area) {
  const double top = values.empty() ? 0.0 : *std::max_element(values.begin(), values.end());
  nlohmann::json out = {{"max", top}, {"threshold", 0.5 * top}};
  if (!(top > 0.0)) {
    out["points_above"] = 0;
    return out;
  }
  double area = 0.0;
  Eigen::Vector2d centre = Eigen::Vector2d::Zero();
  std::vector<std::size_t> above;
  for (std::size_t i = 0; i < values.size(); ++i)
    if (values[i] >= 0.5 * top) {
      above.push_back(i);
      area += weights[i];
      centre += weights[i] * positions[i];
    }
  centre /= area;
  Eigen::Matrix2d moment = Eigen::Matrix2d::Zero();
  for (const std::size_t i : above) {
    const Eigen::Vector2d r = positions[i] - centre;
    moment += weights[i] * r * r.transpose();
  }
  moment /= area;
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(moment);
  const Eigen::Vector2d along = eig.eigenvectors().col(1), across = eig.eigenvectors().col(0);
  double lo = 0.0, hi = 0.0;
  bool first = true;
  for (const std::size_t i : above) {
    const double s = (positions[i] - centre).dot(along);
    lo = first ? s : std::min(lo, s);
    hi = first ? s : std::max(hi, s);
    first = false;
  }
  // The points' extent along the band misses about one point spacing (each point stands
  // for its share of the area), added back as the square root of the mean area per point.
  const double length = hi - lo + std::sqrt(area / static_cast<double>(above.size()));
  double angle = std::atan2(along.y(), along.x()) * 180.0 / 3.14159265358979323846;
  if (angle < 0.0) angle += 180.0;
  if (angle >= 180.0) angle -= 180.0;
  out["points_above"] = above.size();
  out["area_above"] = area;
  out["area_fraction"] = area / specimen_area;
  out["angle_degrees"] = angle;  // of the band's direction to the x axis, in [0, 180)
  out["length"] = length;
  out["width_area_over_length"] = area / length;
  out["width_second_moment"] = std::sqrt(12.0 * std::max(0.0, eig.eigenvalues()[0]));
  out["centre"] = {centre.x(), centre.y()};
  (void)across;
  return out;
}

}  // namespace polargrain::fem_driver
