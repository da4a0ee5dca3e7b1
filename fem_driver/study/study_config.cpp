#include "fem_driver/study/study_config.hpp"
#include "fem_driver/coupling/rve_source.hpp"

#include <algorithm>
#include <array>
#include <set>
#include <spdlog/fmt/fmt.h>

#include "core/micropolar_constants.hpp"
#include "core/rve_boundary.hpp"
#include "fem_driver/run/fem_config.hpp"
#include "rve_generator/generator.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/identification.hpp"

namespace polargrain::fem_driver {

namespace {

constexpr std::array<std::string_view, 4> mode_names = {"dem", "database_full", "database_isotropic", "dns"};

std::filesystem::path resolved(const std::filesystem::path& p, const std::filesystem::path& folder) {
  return (p.is_relative() ? folder / p : p).lexically_normal();
}

std::vector<std::string> distinct_choices(const ConfigNode& root, std::string_view key,
                                          std::span<const std::string_view> choices,
                                          std::vector<std::string> fallback) {
  if (!root.has(key)) return fallback;
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const ConfigNode& item : root.array(key)) {
    const std::string value = item.as_string();
    if (std::find(choices.begin(), choices.end(), value) == choices.end()) {
      std::string list;
      for (auto c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
      item.fail_here("'" + value + "' is not one of " + list);
    }
    if (!seen.insert(value).second) item.fail_here("'" + value + "' is listed twice");
    out.push_back(value);
  }
  if (out.empty()) root.fail(key, "must list at least one entry");
  return out;
}

}  // namespace

StudyConfig parse_study_config(const ConfigDocument& doc) {
  const ConfigNode root = doc.root();
  const std::filesystem::path folder = std::filesystem::path(doc.file()).parent_path();
  StudyConfig c;
  c.file = doc.file();
  c.resolved = doc.resolved();
  c.name = root.string_or("name", std::filesystem::path(doc.file()).stem().string());
  const ConfigNode out = root.child("output");
  c.output_dir = out.string("dir");
  if (c.output_dir.empty()) out.fail("dir", "must not be empty");
  c.vtu = out.boolean_or("vtu", c.vtu);
  c.hdf5 = out.boolean_or("hdf5", c.hdf5);
  out.require_all_read();

  c.generator = resolved(root.string("generator"), folder);
  if (!std::filesystem::is_regular_file(c.generator))
    root.fail("generator", "no such rve_generator config " + c.generator.string());
  c.campaign = resolved(root.string("campaign"), folder);
  if (!std::filesystem::is_regular_file(c.campaign))
    root.fail("campaign", "no such rve_sampler campaign " + c.campaign.string());
  c.database = root.has("database") ? resolved(root.string("database"), folder) : c.output_dir / "database";
  if (c.database.empty()) root.fail("database", "must not be empty");
  c.boundaries = distinct_choices(root, "boundaries", rve_boundary_names, c.boundaries);
  c.modes = distinct_choices(root, "modes", mode_names, c.modes);

  c.dns = std::find(c.modes.begin(), c.modes.end(), "dns") != c.modes.end();

  const ConfigNode problem = root.child("problem");
  c.problem = problem.raw_self();
  if (!c.problem.is_object()) root.fail("problem", "must be an object (mesh, boundary_conditions, loading, solver)");
  for (const char* key : {"material", "output", "compare"})
    if (c.problem.contains(key))
      problem.fail(key, "is set by the study (each case's material and output folder); remove it");
  if (const auto meshes = root.optional_child("meshes")) {
    if (c.problem.contains("mesh") && !c.problem["mesh"].is_null()) problem.fail("mesh", "the study's `meshes` replace it; remove one of the two");
    for (const std::string& label : meshes->keys()) c.meshes.push_back({label, meshes->raw(label)});
    if (c.meshes.empty()) root.fail("meshes", "must name at least one mesh");
  } else {
    c.meshes.push_back({"", c.problem.value("mesh", nlohmann::json::object())});
  }
  if (root.has("sections")) {
    std::set<std::string> seen;
    for (const ConfigNode& item : root.array("sections")) {
      StudySection s{.name = item.string("name")};
      if (!seen.insert(s.name).second) item.fail("name", "'" + s.name + "' is listed twice");
      const int given = int(item.has("cells")) + int(item.has("width")) + int(item.has("to_edge"));
      if (given != 1) item.fail_here("give exactly one of cells, width, to_edge");
      if (item.has("cells")) s.cells = static_cast<int>(item.integer("cells", {.at_least = 1, .at_most = 1e6}));
      if (item.has("width")) s.width = item.number("width", Positive);
      if (item.has("to_edge")) {
        s.to_edge = item.boolean("to_edge");
        if (!s.to_edge) item.fail("to_edge", "must be true (or give cells or width)");
      }
      item.require_all_read();
      c.sections.push_back(s);
    }
  }
  for (std::size_t i = 0; i < c.meshes.size(); ++i) {
    StudyMesh& m = c.meshes[i];
    const std::string where = m.label.empty() ? std::string("problem.mesh") : "meshes." + m.label;
    if (!m.mesh.is_object()) root.fail(where, "must be an object");
    const std::string generator = m.mesh.value("generator", std::string("plate_with_hole"));
    if (generator != "plate_with_hole" && generator != "stepped_hole_plate")
      root.fail(where, "the study needs generator \"plate_with_hole\" or \"stepped_hole_plate\" (the hole problem)");
    m.stepped = generator == "stepped_hole_plate";
    if (m.stepped && m.mesh.contains("grain_radius"))
      root.fail(where + ".grain_radius", "is set by the study to each case's grain radius R; remove it");
    // The problem as a fem_driver config with a placeholder material (and, for the stepped
    // mesh, a placeholder R of 25 cells per half width): bad mesh, load or solver keys fail
    // here, before anything is generated or identified.
    nlohmann::json check = c.problem;
    check["mesh"] = m.mesh;
    if (m.stepped) check["mesh"]["grain_radius"] = m.mesh.value("half_width", 0.5) / 50.0;
    const EringenConstants table1 = to_eringen(paper_table1());
    check["material"] = {{"model", "micropolar_elastic"},
                         {"lambda", table1.lambda},
                         {"mu", table1.mu},
                         {"kappa", table1.kappa},
                         {"gamma", table1.gamma}};
    check["output"] = {{"dir", (c.output_dir / "cases").string()}};
    const FemConfig parsed = parse_fem_config(ConfigDocument(doc.file() + " (" + where + ")", check));
    const double hole = m.stepped ? parsed.mesh.stepped_hole_plate.hole_radius : parsed.mesh.plate_with_hole.hole_radius;
    const double half = m.stepped ? parsed.mesh.stepped_hole_plate.half_width : parsed.mesh.plate_with_hole.half_width;
    if (i == 0) {
      c.hole_radius = hole;
      c.half_width = half;
    } else if (hole != c.hole_radius || half != c.half_width) {
      root.fail(where, fmt::format("every mesh has the first one's hole_radius {:g} and half_width {:g} (got {:g}, {:g})",
                                   c.hole_radius, c.half_width, hole, half));
    }
  }

  {
    // The generator and the campaign as the study runs them (the campaign over the study's
    // RVEs, into its database), validated now: a typo, or a campaign without a job a boundary
    // mode needs, fails before rves.h5 or the database exist.
    (void)rve_generator::plan_generation(load_config(c.generator));
    nlohmann::json campaign = load_config(c.campaign).resolved();
    if (campaign.is_object()) {
      campaign["database"] = std::filesystem::absolute(c.database).lexically_normal().string();
      campaign["rves"] = nlohmann::json::array({{{"generator", std::filesystem::absolute(c.generator).string()}}});
    }
    const rve_sampler::CampaignPlan plan = rve_sampler::plan_campaign(ConfigDocument(c.campaign.string(), campaign));
    for (const std::string& boundary : c.boundaries) {
      const bool identified = std::any_of(
          plan.specs.begin(), plan.specs.end(), [&](const rve_sampler::CampaignSpec& s) {
            return s.spec.type == "perturbation" && to_string(s.spec.perturbation.boundary) == boundary;
          });
      if (!identified)
        root.fail("boundaries",
                  fmt::format("'{}' needs a perturbation job with that boundary in {}", boundary, c.campaign.string()));
    }
  }

  if (root.has("table1_readings")) {
    c.table1_readings = resolved(root.string("table1_readings"), folder);
    if (!std::filesystem::is_regular_file(c.table1_readings))
      root.fail("table1_readings", "no such rve_size_study config " + c.table1_readings.string());
    (void)rve_sampler::read_identification_sweep(load_config(c.table1_readings).root());  // its keys, checked now
  }
  if (const auto plot = root.optional_child("plot")) {
    c.python = plot->string_or("python", c.python.string());
    c.plot_script = resolved(plot->string("script"), folder);
    if (plot->has("probes_script")) c.probes_plot_script = resolved(plot->string("probes_script"), folder);
    plot->require_all_read();
  } else {
    root.fail("plot", "required: {\"script\": \"../../tools/plot_kc_vs_rl.py\"} (and optionally \"python\")");
  }
  if (!std::filesystem::is_regular_file(c.plot_script))
    root.fail("plot", "no such plot script " + c.plot_script.string());
  if (!c.probes_plot_script.empty() && !std::filesystem::is_regular_file(c.probes_plot_script))
    root.fail("plot", "no such probes plot script " + c.probes_plot_script.string());
  root.require_all_read();
  return c;
}

}  // namespace polargrain::fem_driver
