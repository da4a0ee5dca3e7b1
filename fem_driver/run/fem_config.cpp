#include "fem_driver/run/fem_config.hpp"

#include <array>
#include <spdlog/fmt/fmt.h>
#include <string_view>

#include "core/error.hpp"
#include "fem_driver/models/micropolar_elastic_model.hpp"
#include "fem_driver/run/model_registry.hpp"

namespace polargrain::fem_driver {

namespace {

constexpr std::array<std::string_view, 4> generator_names = {"rectangle", "plate_with_hole", "stepped_hole_plate",
                                                              "gmsh"};
constexpr std::array<std::string_view, 3> linear_solver_names = {"auto", "cholmod", "umfpack"};

int positive_int(const ConfigNode& node, std::string_view key, long long fallback) {
  const long long v = node.integer_or(key, fallback, NumberRange{.at_least = 1});
  if (v > 100000000) node.fail(key, "is unreasonably large (" + std::to_string(v) + ")");
  return static_cast<int>(v);
}

MaterialConfig parse_material(const ConfigNode& m) {
  // The model reads and validates its own keys (model_registry.hpp), so that bad input
  // fails before any mesh is made; the run builds it.
  MaterialConfig out;
  const std::filesystem::path folder = std::filesystem::path(m.file()).parent_path();
  const ModelContext context{.gauss_points = 0, .config_dir = folder};
  validate_constitutive_model(m, context);
  out.model = m.string("model");
  out.spec = m.json();
  out.file = m.file();
  out.config_dir = folder;
  if (out.model == "micropolar_elastic") {
    out.eringen = read_micropolar_constants(m, &out.given);
    out.engineering = to_engineering(out.eringen);
  }
  return out;
}

MeshConfig parse_mesh(const ConfigNode& m) {
  MeshConfig out;
  out.generator = m.choice("generator", generator_names);
  out.allow_coarse_hole = m.boolean_or("allow_coarse_hole", out.allow_coarse_hole);
  out.allow_thin_ligament = m.boolean_or("allow_thin_ligament", out.allow_thin_ligament);
  if (out.generator == "rectangle") {
    auto& r = out.rectangle;
    r.width = m.number("width", PositiveLength);
    r.height = m.number("height", PositiveLength);
    r.nx = positive_int(m, "nx", r.nx);
    r.ny = positive_int(m, "ny", r.ny);
    if (m.has("origin")) {
      const auto o = m.numbers("origin", 2, Coordinate);
      r.origin = {o[0], o[1]};
    }
  } else if (out.generator == "plate_with_hole") {
    auto& p = out.plate_with_hole;
    p.half_width = m.number("half_width", PositiveLength);
    p.hole_radius = m.number("hole_radius", PositiveLength);
    if (!(p.hole_radius < p.half_width))
      m.fail("hole_radius", fmt::format("must be < half_width ({:g})", p.half_width));
    p.n_radial = positive_int(m, "n_radial", p.n_radial);
    p.n_circumferential = positive_int(m, "n_circumferential", p.n_circumferential);
    if (p.n_circumferential < 2 || p.n_circumferential % 2 != 0)
      m.fail("n_circumferential", "must be even and >= 2, got " + std::to_string(p.n_circumferential));
    p.radial_growth = m.number_or("radial_growth", p.radial_growth, NumberRange{.at_least = 1.0, .at_most = 10.0});
  } else if (out.generator == "stepped_hole_plate") {
    auto& p = out.stepped_hole_plate;
    p.half_width = m.number("half_width", PositiveLength);
    p.hole_radius = m.number("hole_radius", NonNegative);
    if (!(p.hole_radius < p.half_width))
      m.fail("hole_radius", fmt::format("must be < half_width ({:g})", p.half_width));
    p.grain_radius = m.number("grain_radius", PositiveLength);
    p.subdivisions = positive_int(m, "subdivisions", p.subdivisions);
    p.quarter = m.boolean_or("quarter", p.quarter);
    try {
      (void)stepped_hole_cells(p);
    } catch (const Error& e) {
      m.fail("grain_radius", std::string(e.what()).substr(std::string("stepped_hole_plate mesh: ").size()));
    }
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
  if (root.has("compare"))
    root.fail_here("this config lists modes to compare (key `compare`): run `fem_driver compare " + doc.file() + "`");
  FemConfig c;
  c.material = parse_material(root.child("material"));
  c.mesh = parse_mesh(root.child("mesh"));

  if (auto bcs = root.optional_child("boundary_conditions")) {
    for (const std::string& boundary : bcs->keys()) {
      const ConfigNode b = bcs->child(boundary);
      for (const std::string& key : b.keys()) c.boundary_conditions[boundary][parse_component(b, key)] = b.number(key);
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
    constexpr std::array<std::string_view, 3> domains = {"auto", "one", "two"};
    const std::string d = s->choice_or("cholmod_domains", "auto", domains);
    c.solver.cholmod_domains = d == "one"   ? CholmodDomains::one
                               : d == "two" ? CholmodDomains::two
                                            : CholmodDomains::automatic;
    c.solver.tolerance = s->number_or("tolerance", c.solver.tolerance, Positive);
    c.solver.max_iterations = positive_int(*s, "max_iterations", c.solver.max_iterations);
    c.solver.max_cuts = static_cast<int>(
        s->integer_or("max_cuts", c.solver.max_cuts, NumberRange{.at_least = 0, .at_most = 40}));
    constexpr std::array<std::string_view, 2> accelerations = {"none", "anderson"};
    c.solver.acceleration = s->choice_or("acceleration", "none", accelerations) == "anderson" ? Acceleration::anderson
                                                                                              : Acceleration::none;
    c.solver.anderson_depth = positive_int(*s, "anderson_depth", c.solver.anderson_depth);
    c.threads = static_cast<int>(s->integer_or("threads", c.threads, NumberRange{.at_least = 0, .at_most = 1024}));
  }
  c.solver.steps = c.loading.steps;
  const ConfigNode out = root.child("output");
  c.output.dir = out.string("dir");
  if (c.output.dir.empty()) out.fail("dir", "must not be empty");
  c.output.vtu = out.boolean_or("vtu", c.output.vtu);
  {
    constexpr std::array<std::string_view, 2> encodings = {"binary", "ascii"};
    c.output.vtu_encoding = vtk::parse_encoding(out.choice_or("vtu_encoding", "binary", encodings), "output.vtu_encoding");
  }
  c.output.hdf5 = out.boolean_or("hdf5", c.output.hdf5);
  c.output.mesh_gmsh = out.boolean_or("mesh_gmsh", c.output.mesh_gmsh);
  c.output.checkpoint_every = static_cast<int>(
      out.integer_or("checkpoint_every", c.output.checkpoint_every, NumberRange{.at_least = 0, .at_most = 100000000}));
  if (const auto snapshots = out.optional_child("rve_snapshots"))
    c.output.rve_snapshots = read_rve_snapshot_spec(*snapshots, c.loading.steps);
  c.probes = parse_probe_specs(root);
  c.first_order = c.material.spec.value("kinematics", std::string("second_order")) == "first_order";
  if (auto b = root.optional_child("biaxial")) {
    if (c.mesh.generator != "rectangle")
      b->fail_here("the biaxial test needs the `rectangle` mesh generator, got " + c.mesh.generator);
    if (!c.boundary_conditions.empty() || !c.loading.traction.empty() || !c.loading.couple_traction.empty() ||
        c.loading.body_force.squaredNorm() > 0.0 || c.loading.body_couple != 0.0)
      b->fail_here("the biaxial test makes its own boundary conditions and loads: remove `boundary_conditions` "
                   "and the loads of `loading` (keep `loading.steps`)");
    c.biaxial = parse_biaxial_config(*b, c.material.spec);
    const int elements = c.mesh.rectangle.nx * c.mesh.rectangle.ny;
    for (const int e : c.biaxial->imperfection_elements)
      if (e >= elements)
        b->fail("imperfection", fmt::format("element {} is not in the {} x {} mesh ({} elements)", e,
                                            c.mesh.rectangle.nx, c.mesh.rectangle.ny, elements));
  }
  root.require_all_read();
  return c;
}

std::unique_ptr<ConstitutiveModel> make_model(const FemConfig& config, std::size_t gauss_points,
                                              CampaignRunner run_campaign) {
  const ConfigNode material(&config.material.spec, config.material.file, "material", std::make_shared<ConfigState>());
  return make_constitutive_model(material, ModelContext{.gauss_points = gauss_points,
                                                        .config_dir = config.material.config_dir,
                                                        .threads = config.threads,
                                                        .run_campaign = std::move(run_campaign)});
}

LoadCase make_load_case(const FemConfig& config) {
  LoadCase loads;
  for (const auto& [boundary, components] : config.boundary_conditions)
    for (const auto& [component, value] : components) loads.dirichlet.push_back({boundary, component, constant(value)});
  std::map<std::string, Eigen::Vector3d> boundary_loads;
  auto load_of = [&](const std::string& boundary) -> Eigen::Vector3d& {
    return boundary_loads.try_emplace(boundary, Eigen::Vector3d::Zero()).first->second;
  };
  for (const auto& [boundary, t] : config.loading.traction) load_of(boundary).head<2>() += t;
  for (const auto& [boundary, m] : config.loading.couple_traction) load_of(boundary)[2] += m;
  for (auto& [boundary, T] : boundary_loads) loads.boundary_loads.push_back({boundary, constant(T)});
  if (config.loading.body_force.squaredNorm() > 0.0 || config.loading.body_couple != 0.0)
    loads.body_load = constant(
        Eigen::Vector3d(config.loading.body_force.x(), config.loading.body_force.y(), config.loading.body_couple));
  return loads;
}

}  // namespace polargrain::fem_driver
