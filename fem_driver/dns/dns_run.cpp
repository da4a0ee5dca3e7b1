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

}  // namespace

DnsRunResult run_dns(const ConfigDocument& document, DnsExtent extent) {
  const ConfigNode root = document.root();
  const SpecimenInput input = read_specimen(document, root.child("specimen"));
  const SpecimenSpec& spec = input.spec;
  const double traction = root.number("traction");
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
  root.require_all_read();
  if (extent == DnsExtent::read_config) return {};

  const auto start = std::chrono::steady_clock::now();
  const GrainSpecimen specimen = input.random ? make_random_specimen(spec, *input.random) : make_lattice_specimen(spec);
  const double build_seconds = seconds_since(start);
  log::info("dns: {} grains, {} bonds (built in {:.3g} s)", specimen.size(), specimen.bonds.size(), build_seconds);
  const LinearDnsSolution d = solve_linear_dns(specimen, traction);
  nlohmann::json sections = nlohmann::json::array();
  const double top = hole_top_face(specimen);
  for (double w : widths) {
    // The lattice's sections are whole cells; a packing's as given.
    const double cells = std::round(w / (2.0 * spec.radius));
    if ((!specimen.random && cells < 1.0) || top + w > spec.half_width + 1e-12)
      root.fail("section_widths", "a width must hold at least one cell (2R) and fit above the hole");
    const double width = specimen.random ? w : 2.0 * spec.radius * cells;
    const double stress = section_stress(specimen, d, top, top + width);
    sections.push_back({{"width", width}, {"from", top}, {"stress", stress}, {"Kc", stress / traction}});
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
        {"value", stress}, {"Kc", stress / traction},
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
                      {"Kc", value / traction}, {"grains", windows[k]["grains"]}, {"area", windows[k]["area"]}};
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
      {"traction", traction},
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
  std::filesystem::create_directories(dir);
  grains_vtu(specimen, d).write(dir / "grains.vtu", vtk::Encoding::binary);
  write_json_file(dir / "summary.json", result.summary);
  return result;
}

}  // namespace polargrain::fem_driver
