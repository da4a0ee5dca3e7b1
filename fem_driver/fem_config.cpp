#include "fem_driver/fem_config.hpp"

#include <array>
#include <spdlog/fmt/fmt.h>
#include <string_view>

#include "core/error.hpp"

namespace polargrain::fem {

namespace {

constexpr std::array<std::string_view, 3> model_names = {"micropolar_elastic", "dem", "database"};
constexpr std::array<std::string_view, 3> generator_names = {"rectangle", "plate_with_hole", "gmsh"};
constexpr std::array<std::string_view, 3> linear_solver_names = {"auto", "cholmod", "umfpack"};

int positive_int(const ConfigNode& node, std::string_view key, long long fallback) {
  const long long v = node.integer_or(key, fallback, NumberRange{.at_least = 1});
  if (v > 100000000) node.fail(key, "is unreasonably large (" + std::to_string(v) + ")");
  return static_cast<int>(v);
}

MaterialConfig parse_material(const ConfigNode& m) {
  MaterialConfig out;
  out.model = m.choice("model", model_names);
  if (out.model != "micropolar_elastic")
    m.fail("model", "'" + out.model + "' is not available yet (only micropolar_elastic is implemented)");
  const bool eringen = m.has("lambda") || m.has("mu") || m.has("kappa") || m.has("gamma");
  const bool engineering = m.has("E") || m.has("nu") || m.has("N") || m.has("l");
  if (eringen && engineering)
    m.fail_here("give either {lambda, mu, kappa, gamma} or {E, nu, N, l}, not a mix");
  if (!eringen && !engineering)
    m.fail_here("needs the moduli: either {lambda, mu, kappa, gamma} [Pa, Pa, Pa, N] or {E, nu, N, l} [Pa, -, -, m]");
  if (eringen) {
    out.given = "eringen";
    out.eringen = {m.number("lambda"), m.number("mu"), m.number("kappa", Positive),
                   m.number("gamma", Positive)};  // mu may be negative (docs/conventions.md §2)
    require_positive_definite(out.eringen, m.file() + ": material");
    out.engineering = to_engineering(out.eringen);
  } else {
    out.given = "engineering";
    out.engineering = {m.number("E", Positive), m.number("nu", NumberRange{.greater_than = -1.0, .less_than = 0.5}),
                       m.number("N", NumberRange{.greater_than = 0.0, .less_than = 1.0}),
                       m.number("l", Positive)};
    out.eringen = to_eringen(out.engineering);
    require_positive_definite(out.eringen, m.file() + ": material");
  }
  return out;
}

MeshConfig parse_mesh(const ConfigNode& m) {
  MeshConfig out;
  out.generator = m.choice("generator", generator_names);
  out.allow_coarse_hole = m.boolean_or("allow_coarse_hole", out.allow_coarse_hole);
  if (out.generator == "rectangle") {
    auto& r = out.rectangle;
    r.width = m.number("width", Positive);
    r.height = m.number("height", Positive);
    r.nx = positive_int(m, "nx", r.nx);
    r.ny = positive_int(m, "ny", r.ny);
    if (m.has("origin")) {
      const auto o = m.numbers("origin", 2);
      r.origin = {o[0], o[1]};
    }
  } else if (out.generator == "plate_with_hole") {
    auto& p = out.plate_with_hole;
    p.half_width = m.number("half_width", Positive);
    p.hole_radius = m.number("hole_radius", Positive);
    if (!(p.hole_radius < p.half_width))
      m.fail("hole_radius", fmt::format("must be < half_width ({:g})", p.half_width));
    p.n_radial = positive_int(m, "n_radial", p.n_radial);
    p.n_circumferential = positive_int(m, "n_circumferential", p.n_circumferential);
    if (p.n_circumferential < 2 || p.n_circumferential % 2 != 0)
      m.fail("n_circumferential", "must be even and >= 2, got " + std::to_string(p.n_circumferential));
    p.radial_growth = m.number_or("radial_growth", p.radial_growth, NumberRange{.at_least = 1.0, .at_most = 10.0});
  } else {
    std::filesystem::path file = m.string("file");
    if (file.is_relative()) file = std::filesystem::path(m.file()).parent_path() / file;
    out.file = file;
  }
  return out;
}

NodalComponent parse_component(const ConfigNode& node, const std::string& key) {
  if (key == "u1") return NodalComponent::u1;
  if (key == "u2") return NodalComponent::u2;
  if (key == "theta3") return NodalComponent::theta3;
  node.fail(key, "unknown component (use u1, u2 or theta3)");
}

}  // namespace

FemConfig parse_fem_config(const ConfigDocument& doc) {
  const ConfigNode root = doc.root();
  FemConfig c;
  c.material = parse_material(root.child("material"));
  c.mesh = parse_mesh(root.child("mesh"));

  if (auto bcs = root.optional_child("boundary_conditions")) {
    for (const std::string& boundary : bcs->keys()) {
      const ConfigNode b = bcs->child(boundary);
      for (const std::string& key : b.keys())
        c.boundary_conditions[boundary][parse_component(b, key)] = b.number(key);
    }
  }
  if (auto l = root.optional_child("loading")) {
    if (auto t = l->optional_child("traction"))
      for (const std::string& boundary : t->keys()) {
        const auto v = t->numbers(boundary, 2);
        c.loading.traction[boundary] = {v[0], v[1]};
      }
    if (auto m = l->optional_child("couple_traction"))
      for (const std::string& boundary : m->keys()) c.loading.couple_traction[boundary] = m->number(boundary);
    if (l->has("body_force")) {
      const auto b = l->numbers("body_force", 2);
      c.loading.body_force = {b[0], b[1]};
    }
    c.loading.body_couple = l->number_or("body_couple", c.loading.body_couple);
    c.loading.steps = positive_int(*l, "steps", c.loading.steps);
  }
  if (auto s = root.optional_child("solver")) {
    c.linear_solver = s->choice_or("linear", c.linear_solver, linear_solver_names);
    c.solver.tolerance = s->number_or("tolerance", c.solver.tolerance, Positive);
    c.solver.max_iterations = positive_int(*s, "max_iterations", c.solver.max_iterations);
  }
  c.solver.steps = c.loading.steps;
  const ConfigNode out = root.child("output");
  c.output.dir = out.string("dir");
  if (c.output.dir.empty()) out.fail("dir", "must not be empty");
  c.output.vtu = out.boolean_or("vtu", c.output.vtu);
  c.output.hdf5 = out.boolean_or("hdf5", c.output.hdf5);
  root.require_all_read();
  return c;
}

LoadCase make_load_case(const FemConfig& config) {
  LoadCase loads;
  for (const auto& [boundary, components] : config.boundary_conditions)
    for (const auto& [component, value] : components)
      loads.dirichlet.push_back({boundary, component, constant(value)});
  std::map<std::string, Eigen::Vector3d> boundary_loads;
  auto load_of = [&](const std::string& boundary) -> Eigen::Vector3d& {
    return boundary_loads.try_emplace(boundary, Eigen::Vector3d::Zero()).first->second;
  };
  for (const auto& [boundary, t] : config.loading.traction) load_of(boundary).head<2>() += t;
  for (const auto& [boundary, m] : config.loading.couple_traction) load_of(boundary)[2] += m;
  for (auto& [boundary, T] : boundary_loads) loads.boundary_loads.push_back({boundary, constant(T)});
  if (config.loading.body_force.squaredNorm() > 0.0 || config.loading.body_couple != 0.0)
    loads.body_load = constant(Eigen::Vector3d(config.loading.body_force.x(),
                                               config.loading.body_force.y(), config.loading.body_couple));
  return loads;
}

}  // namespace polargrain::fem
