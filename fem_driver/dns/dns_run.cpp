#include "fem_driver/dns/dns_run.hpp"

#include <sys/resource.h>

#include <chrono>
#include <optional>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/vtk_xml_writer.hpp"
#include "core/wall_clock.hpp"
#include "fem_driver/dns/lattice_specimen.hpp"
#include "fem_driver/dns/linear_dns.hpp"
#include "fem_driver/dns/nonlinear_dns.hpp"
#include "fem_driver/dns/random_specimen.hpp"
#include "fem_driver/io/json_file.hpp"
#include "rve_generator/grain_size_distribution.hpp"
#include "rve_generator/material_scaling.hpp"

namespace polargrain::fem_driver {
namespace {

std::filesystem::path relative_to(const ConfigDocument& document, const std::string& path) {
  const std::filesystem::path p(path);
  return p.is_absolute() ? p : std::filesystem::path(document.file()).parent_path() / p;
}

struct SpecimenInput {
  SpecimenSpec spec;
  std::optional<rve_generator::RandomPackingSettings> random;  ///< a random packing's settings
};

// The specimen block: the RVE generator config's square lattice or random packing and its
// law, scaled to R (the lattice's radius, a packing's mean radius).
SpecimenInput read_specimen(const ConfigDocument& document, const ConfigNode& node) {
  const std::string generator = node.string("rve_generator");
  const ConfigDocument rve = load_config(relative_to(document, generator));
  const ConfigNode packing = rve.root().child("packing");
  const std::string type = packing.string("type");
  SpecimenInput input;
  double rve_radius = 0.0;
  if (type == "square_lattice") {
    rve_radius = packing.number("radius", Positive);
  } else if (type == "random") {
    input.random = rve_generator::read_random_packing_settings(packing, rve.resolved().at("material"));
    rve_radius = rve_generator::mean_radius_of(input.random->radii);
  } else {
    node.fail("rve_generator", generator +
                                   ": the specimen is built of a square lattice or a random packing (packing.type "
                                   "\"square_lattice\" or \"random\"), not \"" + type + "\"");
  }
  SpecimenSpec& spec = input.spec;
  spec.radius = node.number_or("radius", rve_radius, Positive);
  spec.half_width = node.number("half_width", Positive);
  spec.hole_radius = node.number_or("hole_radius", 0.0, NonNegative);
  spec.quarter = node.boolean_or("quarter", !input.random);
  if (input.random && spec.quarter)
    node.fail("quarter", "a random packing has no mirror symmetry: the full plate only (false)");
  spec.material = rve_generator::scale_material(rve.resolved().at("material"), spec.radius / rve_radius);
  return input;
}

// Grains as VTK points (one vertex cell each) with their fields (core/vtk_xml_writer).
vtk::Dataset grains_vtu(const GrainSpecimen& s, const LinearDnsSolution& d) {
  vtk::Dataset grains(vtk::Dataset::Kind::unstructured_grid);
  const std::size_t n = s.size();
  std::vector<double> xyz, u, theta, stress;
  for (const auto& x : s.positions) xyz.insert(xyz.end(), {x.x(), x.y(), 0.0});
  for (std::size_t p = 0; p < n; ++p) {
    const auto i = static_cast<Eigen::Index>(3 * p);
    u.insert(u.end(), {d.dofs(i), d.dofs(i + 1), 0.0});
    theta.push_back(d.dofs(i + 2));
    // sigma_xx, sigma_yy, sigma_xy, sigma_yx (the grain stress need not be symmetric).
    const Eigen::Matrix2d& g = d.grain_stress[p];
    stress.insert(stress.end(), {g(0, 0), g(1, 1), g(0, 1), g(1, 0)});
  }
  grains.set_points(std::move(xyz));
  grains.set_cells(vtk::vertex_cells(n), std::vector<std::uint8_t>(n, vtk::vtk_vertex));
  grains.add_point_data("radius", 1, std::vector<double>(s.radii.begin(), s.radii.end()));
  grains.add_point_data("u", 3, std::move(u));
  grains.add_point_data("theta", 1, std::move(theta));
  grains.add_point_data("grain_stress", 4, std::move(stress));
  return grains;
}

// The contact network as VTK lines from a grain's centre to its partner's (or, for a mirror
// bond, to the partner's image beyond the symmetry plane), per bond: the force on grain a
// (x, y, 0) [N/m], its normal part along the branch (tension > 0) and its shear part, the
// grains, the mirror flag and, for a run under load steps, the committed bond state.
vtk::Dataset bonds_vtp(const GrainSpecimen& s, const LinearDnsSolution& d,
                       const std::vector<dem::ContactState>* states = nullptr) {
  const std::size_t m = s.bonds.size();
  std::vector<double> points, force, normal(m), shear(m);
  std::vector<std::int64_t> first(m), second(m), mirror(m), bonded, broken, sliding;
  vtk::CellList lines;
  for (std::size_t c = 0; c < m; ++c) {
    const SpecimenBond& bond = s.bonds[c];
    const Eigen::Vector2d& xa = s.positions[bond.a];
    points.insert(points.end(), {xa.x(), xa.y(), 0.0, bond.b_position.x(), bond.b_position.y(), 0.0});
    lines.connectivity.insert(lines.connectivity.end(),
                              {static_cast<std::int64_t>(2 * c), static_cast<std::int64_t>(2 * c + 1)});
    lines.offsets.push_back(static_cast<std::int64_t>(2 * (c + 1)));
    const Eigen::Vector2d n = (bond.b_position - xa).normalized(), f = -d.bond_load[c].head<2>();
    force.insert(force.end(), {f.x(), f.y(), 0.0});
    normal[c] = f.dot(n);
    shear[c] = f.dot(Eigen::Vector2d(-n.y(), n.x()));
    first[c] = static_cast<std::int64_t>(bond.a);
    second[c] = static_cast<std::int64_t>(bond.b);
    mirror[c] = bond.weight != 1.0;
    if (states != nullptr) {
      bonded.push_back((*states)[c].bonded);
      broken.push_back((*states)[c].broken);
      sliding.push_back((*states)[c].sliding);
    }
  }
  vtk::Dataset out(vtk::Dataset::Kind::poly_data);
  out.set_points(std::move(points));
  out.set_lines(std::move(lines));
  out.add_cell_data("first", 1, std::move(first));
  out.add_cell_data("second", 1, std::move(second));
  out.add_cell_data("force", 3, std::move(force));
  out.add_cell_data("normal_force", 1, std::move(normal));
  out.add_cell_data("shear_force", 1, std::move(shear));
  out.add_cell_data("mirror", 1, std::move(mirror));
  if (states != nullptr) {
    out.add_cell_data("bonded", 1, std::move(bonded));
    out.add_cell_data("broken", 1, std::move(broken));
    out.add_cell_data("sliding", 1, std::move(sliding));
  }
  return out;
}

// The process's peak resident set so far [bytes] (Linux reports ru_maxrss in kB).
double dns_peak_resident_bytes() {
  rusage usage{};
  getrusage(RUSAGE_SELF, &usage);
  return 1024.0 * static_cast<double>(usage.ru_maxrss);
}

// The grain stress's in-plane components by the FEM's names (sigma_ij at (i, j)).
constexpr std::string_view dns_stress_names[] = {"sigma11", "sigma22", "sigma12", "sigma21"};

struct WindowSpec {
  Eigen::Vector2d point;
  double radius;
  std::string name;       ///< empty: not among the named probes
  std::string component;  ///< the probe's value
};

struct DnsSectionSpec {
  std::string name;
  double x, from, to;
};

// A coordinate on the lattice's cell faces (multiples of 2R): the nearest one; a packing's as given.
double dns_cell_face(const GrainSpecimen& s, double v) {
  if (s.random) return v;
  const double cell = 2.0 * s.spec.radius;
  return cell * std::round(v / cell);
}

// The load steps of a nonlinear run (docs/fem/dns.md §5), none for the linear one.
struct DnsLoadingInput {
  DnsControl control = DnsControl::traction;
  double value = 0.0;  ///< t [Pa] or the loaded edge's u_x [m] at the last step
  NonlinearDnsSettings settings;
};

std::optional<DnsLoadingInput> read_dns_loading(const ConfigNode& root) {
  if (!root.has("loading")) {
    if (root.has("displacement"))
      root.fail("displacement", "a displacement-controlled run needs load steps (\"loading\": {\"steps\": N})");
    if (root.has("solver")) root.fail("solver", "the solver settings are for a run with load steps (\"loading\")");
    return std::nullopt;
  }
  DnsLoadingInput input;
  const ConfigNode loading = root.child("loading");
  input.settings.steps = static_cast<int>(loading.integer("steps", Positive));
  if (root.has("displacement") == root.has("traction"))
    root.fail("traction", "give either \"traction\" [Pa] or \"displacement\" [m] (the loaded edge's u_x), not both");
  input.control = root.has("displacement") ? DnsControl::displacement : DnsControl::traction;
  input.value = root.number(input.control == DnsControl::displacement ? "displacement" : "traction");
  if (root.has("solver")) {
    const ConfigNode solver = root.child("solver");
    NonlinearDnsSettings& s = input.settings;
    s.tolerance = solver.number_or("tolerance", s.tolerance, Positive);
    s.max_iterations = static_cast<int>(solver.integer_or("max_iterations", s.max_iterations, Positive));
    s.max_cuts = static_cast<int>(solver.integer_or("max_cuts", s.max_cuts, NonNegative));
    s.max_breaks_per_step = static_cast<std::size_t>(
        solver.integer_or("max_breaks_per_step", static_cast<long long>(s.max_breaks_per_step), Positive));
  }
  return input;
}

// The linear DNS's grain fields at the step, and per grain its broken bonds and sliding contacts.
vtk::Dataset nonlinear_grains_vtu(const GrainSpecimen& s, const NonlinearDnsResult& r) {
  vtk::Dataset grains = grains_vtu(s, r.state);
  grains.add_point_data("broken_bonds", 1, std::vector<double>(r.grain_broken.begin(), r.grain_broken.end()));
  grains.add_point_data("sliding_contacts", 1, std::vector<double>(r.grain_sliding.begin(), r.grain_sliding.end()));
  return grains;
}

nlohmann::json dns_step_json(const DnsStepRecord& step) {
  return {{"step", step.step},
          {"load_factor", step.load_factor},
          {"edge_force", step.edge_force},
          {"edge_stress", step.edge_stress},
          {"edge_displacement", step.edge_displacement},
          {"broken_bonds", step.broken_bonds},
          {"broken_in_step", step.broken_in_step},
          {"sliding_contacts", step.sliding_contacts},
          {"open_contacts", step.open_contacts},
          {"iterations", step.iterations},
          {"rounds", step.rounds},
          {"cuts", step.cuts},
          {"residual", step.residual},
          {"seconds", step.seconds}};
}

// summary.json's nonlinear part: the loading, the curve step by step, the first break
// (bracketed by the last step without one), the peak and where the time went.
void add_nonlinear_summary(nlohmann::json& summary, const DnsLoadingInput& loading, const NonlinearDnsResult& r) {
  const bool displacement = loading.control == DnsControl::displacement;
  summary["loading"] = {{"control", displacement ? "displacement" : "traction"},
                        {displacement ? "displacement" : "traction", loading.value},
                        {"steps", loading.settings.steps},
                        {"tolerance", loading.settings.tolerance},
                        {"max_iterations", loading.settings.max_iterations},
                        {"max_cuts", loading.settings.max_cuts}};
  summary["completed"] = r.completed;
  if (!r.completed) summary["stopped"] = r.stopped;
  nlohmann::json steps = nlohmann::json::array();
  for (const DnsStepRecord& step : r.steps) steps.push_back(dns_step_json(step));
  summary["steps"] = steps;
  for (std::size_t k = 0; k < r.steps.size(); ++k)
    if (r.steps[k].broken_bonds > 0) {
      summary["first_break"] = {{"step", dns_step_json(r.steps[k])},
                                {"last_intact", k > 0 ? dns_step_json(r.steps[k - 1]) : nlohmann::json(nullptr)}};
      break;
    }
  std::size_t peak = 0;
  for (std::size_t k = 0; k < r.steps.size(); ++k)
    if (r.steps[k].edge_stress > r.steps[peak].edge_stress) peak = k;
  summary["peak"] = dns_step_json(r.steps[peak]);
  const double iterations = std::max(r.iterations, 1);
  summary["nonlinear_seconds"] = {{"iterations", r.iterations},
                                  {"factorizations", r.factorizations},
                                  {"unsymmetric_factorizations", r.unsymmetric_factorizations},
                                  {"preconditioned_directions", r.preconditioned_directions},
                                  {"conjugate_gradient_iterations", r.conjugate_gradient_iterations},
                                  {"evaluate", r.evaluate_seconds},
                                  {"assemble", r.assemble_seconds},
                                  {"factor_and_solve", r.factor_seconds},
                                  {"per_iteration", (r.evaluate_seconds + r.assemble_seconds + r.factor_seconds) /
                                                        iterations}};
}

}  // namespace

DnsRunResult run_dns(const ConfigDocument& document, DnsExtent extent) {
  const ConfigNode root = document.root();
  const SpecimenInput input = read_specimen(document, root.child("specimen"));
  const SpecimenSpec& spec = input.spec;
  // Load steps make the run nonlinear (docs/fem/dns.md §5): the traction or the loaded
  // edge's displacement reached in loading.steps steps; without them the linear solve.
  const std::optional<DnsLoadingInput> loading = read_dns_loading(root);
  const double traction = loading ? 0.0 : root.number("traction");
  const std::vector<double> widths = root.has("section_widths") ? root.numbers("section_widths")
                                                                : std::vector<double>{};
  for (double w : widths)
    if (!(w > 0.0)) root.fail("section_widths", "every width must be > 0");
  std::vector<WindowSpec> window_specs;
  if (root.has("windows"))
    for (const ConfigNode& window : root.array("windows")) {
      const std::vector<double> point = window.numbers("point", 2);
      window_specs.push_back({Eigen::Vector2d(point[0], point[1]), window.number("radius", Positive),
                              window.string_or("name", ""),
                              window.choice_or("component", "sigma11", dns_stress_names)});
    }
  std::vector<DnsSectionSpec> section_specs;
  if (root.has("sections"))
    for (const ConfigNode& section : root.array("sections")) {
      DnsSectionSpec s{section.string("name"), section.number_or("x", 0.0), section.number("from"),
                       section.number("to")};
      if (!(s.to > s.from)) section.fail("to", "must be > from");
      section_specs.push_back(std::move(s));
    }
  const std::filesystem::path dir = root.child("output").string("dir");
  const int output_every = loading ? static_cast<int>(root.child("output").integer_or("every", 1, Positive)) : 1;
  root.require_all_read();
  if (extent == DnsExtent::read_config) return {};

  const auto start = std::chrono::steady_clock::now();
  const GrainSpecimen specimen = input.random ? make_random_specimen(spec, *input.random) : make_lattice_specimen(spec);
  const double build_seconds = seconds_since(start);
  log::info("dns: {} grains, {} bonds (built in {:.3g} s)", specimen.size(), specimen.bonds.size(), build_seconds);
  std::optional<NonlinearDnsResult> nonlinear;
  if (loading) {
    std::filesystem::create_directories(dir / "grains");
    std::vector<std::pair<double, std::string>> series;
    const auto write_step = [&](const NonlinearDnsResult& r) {
      const DnsStepRecord& step = r.steps.back();
      log::info("dns: step {} (load factor {:.4g}): edge stress {:.6g} Pa, edge u {:.6g} m, {} bonds broken, {} "
                "sliding, {} iterations, {:.3g} s",
                step.step, step.load_factor, step.edge_stress, step.edge_displacement, step.broken_bonds,
                step.sliding_contacts, step.iterations, step.seconds);
      if (step.step % output_every != 0 && step.step != loading->settings.steps) return;
      const std::string name = fmt::format("grains/step_{:04d}.vtu", step.step);
      nonlinear_grains_vtu(specimen, r).write(dir / name, vtk::Encoding::binary);
      series.emplace_back(step.load_factor, name);
      vtk::write_pvd(dir / "grains.pvd", series);
    };
    nonlinear = solve_nonlinear_dns(specimen, edge_load(specimen, loading->control, loading->value), loading->settings,
                                    write_step);
    if (!nonlinear->completed) log::warn("dns: {}", nonlinear->stopped);
    if (nonlinear->steps.empty()) throw Error("dns: " + nonlinear->stopped + "; no step converged");
  }
  const LinearDnsSolution d = loading ? nonlinear->state : solve_linear_dns(specimen, traction);
  const double probe_traction = loading ? d.traction : traction;
  nlohmann::json sections = nlohmann::json::array();
  const double top = hole_top_face(specimen);
  for (double w : widths) {
    // The lattice's sections are whole cells; a packing's as given.
    const double cells = std::round(w / (2.0 * spec.radius));
    if ((!specimen.random && cells < 1.0) || top + w > spec.half_width + 1e-12)
      root.fail("section_widths", "a width must hold at least one cell (2R) and fit above the hole");
    const double width = specimen.random ? w : 2.0 * spec.radius * cells;
    const double stress = section_stress(specimen, d, top, top + width);
    sections.push_back({{"width", width}, {"from", top}, {"stress", stress}, {"Kc", stress / probe_traction}});
  }
  nlohmann::json windows = nlohmann::json::array();
  for (std::size_t k = 0; k < window_specs.size(); ++k) {
    const WindowSpec& w = window_specs[k];
    WindowAverage a;
    try {
      a = window_stress(specimen, d, w.point, w.radius);
    } catch (const Error& e) {
      root.fail("windows", "[" + std::to_string(k) + "]: " + e.what());
    }
    windows.push_back({{"point", {w.point.x(), w.point.y()}},
                       {"radius", w.radius},
                       {"grains", a.grains},
                       {"area", a.area},
                       {"stress",
                        {{"xx", a.stress(0, 0)}, {"yy", a.stress(1, 1)}, {"xy", a.stress(0, 1)}, {"yx", a.stress(1, 0)}}}});
  }
  nlohmann::json probes = nlohmann::json::object();
  for (const DnsSectionSpec& section : section_specs) {
    const double x = dns_cell_face(specimen, section.x), from = dns_cell_face(specimen, section.from),
                 to = dns_cell_face(specimen, section.to);
    if (!(to > from))
      root.fail("sections", "'" + section.name + "': from and to round to the same cell face (2R = " +
                                std::to_string(2.0 * spec.radius) + ")");
    const double stress = section_stress(specimen, d, from, to, x);
    probes[section.name] = {
        {"value", stress}, {"Kc", stress / probe_traction},
        {"x", x},          {"from", from},
        {"to", to},        {"requested", {{"x", section.x}, {"from", section.from}, {"to", section.to}}}};
  }
  for (std::size_t k = 0; k < window_specs.size(); ++k) {
    const WindowSpec& w = window_specs[k];
    if (w.name.empty()) continue;
    const nlohmann::json& stress = windows[k]["stress"];
    nlohmann::json values = {
        {"sigma11", stress["xx"]}, {"sigma22", stress["yy"]}, {"sigma12", stress["xy"]}, {"sigma21", stress["yx"]}};
    const double value = values[w.component].get<double>();
    probes[w.name] = {{"value", value},         {"component", w.component},       {"values", values},
                      {"Kc", value / probe_traction}, {"grains", windows[k]["grains"]}, {"area", windows[k]["area"]}};
  }
  DnsRunResult result;
  result.output_dir = dir;
  result.summary = {
      {"grains", specimen.size()},
      {"bonds", specimen.bonds.size()},
      {"dofs", 3 * specimen.size()},
      {"free_dofs", d.free_dofs},
      {"specimen",
       {{"radius", spec.radius},
        {"half_width", spec.half_width},
        {"hole_radius", spec.hole_radius},
        {"quarter", spec.quarter},
        {"packing", specimen.random ? "random" : "square_lattice"},
        {"material", spec.material}}},
      {"traction", probe_traction},
      {"apparent_modulus", d.apparent_modulus},
      {"sections", sections},
      {"windows", windows},
      {"probes", probes},
      {"residual", d.residual},
      {"seconds",
       {{"build", build_seconds},
        {"assemble", d.assemble_seconds},
        {"factor_and_solve", d.factor_seconds},
        {"cholmod",
         {{"domains", d.factor_statistics.domains},
          {"ordering", d.factor_statistics.ordering},
          {"analyze", d.factor_statistics.analyze_seconds},
          {"factor", d.factor_statistics.factor_seconds},
          {"partition", d.factor_statistics.partition_seconds},
          {"domain_factor", d.factor_statistics.domain_factor_seconds},
          {"schur", d.factor_statistics.schur_seconds},
          {"separator_dofs", d.factor_statistics.separator_dofs},
          {"factor_nonzeros", d.factor_statistics.factor_nonzeros},
          {"flops", d.factor_statistics.flops}}}}},
      // After the solve: the peak of the run so far, the VTU not yet written.
      {"peak_resident_bytes", dns_peak_resident_bytes()},
      {"peak_resident_bytes_per_grain", dns_peak_resident_bytes() / static_cast<double>(specimen.size())}};
  if (loading) add_nonlinear_summary(result.summary, *loading, *nonlinear);
  std::filesystem::create_directories(dir);
  if (loading) nonlinear_grains_vtu(specimen, *nonlinear).write(dir / "grains.vtu", vtk::Encoding::binary);
  else grains_vtu(specimen, d).write(dir / "grains.vtu", vtk::Encoding::binary);
  bonds_vtp(specimen, d, loading ? &nonlinear->bonds : nullptr).write(dir / "bonds.vtp", vtk::Encoding::binary);
  write_json_file(dir / "summary.json", result.summary);
  return result;
}

}  // namespace polargrain::fem_driver
