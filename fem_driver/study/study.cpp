#include "fem_driver/study/study.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <set>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "core/rve_boundary.hpp"
#include "database/database.hpp"
#include "database/ensemble_moduli.hpp"
#include "fem_driver/compare/compare.hpp"
#include "fem_driver/io/output_staging.hpp"
#include "fem_driver/mesh/mesh_generators.hpp"
#include "fem_driver/problems/hole_closed_form.hpp"
#include "fem_driver/study/campaign_filler.hpp"
#include "fem_driver/study/python_script.hpp"
#include "fem_driver/study/study_report.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem_driver {

namespace {

using Clock = std::chrono::steady_clock;

double seconds_from(Clock::time_point start) { return std::chrono::duration<double>(Clock::now() - start).count(); }

// The study prints one line per stage and case; the tools it calls log their own steps at
// info level. While they run, the level is raised to warn (their warnings still show)
// unless the user asked for debug output.
class QuietInnerLog {
 public:
  QuietInnerLog() : saved_(spdlog::get_level()) {
    if (saved_ == spdlog::level::info) spdlog::set_level(spdlog::level::warn);
  }
  ~QuietInnerLog() { spdlog::set_level(saved_); }
  QuietInnerLog(const QuietInnerLog&) = delete;
  QuietInnerLog& operator=(const QuietInnerLog&) = delete;

 private:
  spdlog::level::level_enum saved_;
};

std::filesystem::path absolute_path(const std::filesystem::path& p) {
  return std::filesystem::absolute(p).lexically_normal();
}

struct Generated {
  std::vector<rve_generator::Rve> rves;
  bool reused = false;
};

// Stage 1: the RVEs, in memory (a lattice takes milliseconds), and their file, rewritten
// only when it does not hold exactly these content keys.
Generated generate(const StudyConfig& c, const std::filesystem::path& file) {
  Generated g;
  {
    QuietInnerLog quiet;
    g.rves = rve_generator::generate_rves(load_config(c.generator)).rves;
  }
  std::vector<std::string> keys;
  for (const rve_generator::Rve& r : g.rves) keys.push_back(r.key);
  std::sort(keys.begin(), keys.end());
  if (std::adjacent_find(keys.begin(), keys.end()) != keys.end())
    throw Error(c.generator.string() + ": makes the same RVE twice (same content key)");
  if (std::filesystem::exists(file)) {
    try {
      g.reused = rve_generator::list_rve_keys(file) == keys;
    } catch (const Error&) {
      g.reused = false;  // unreadable: written again below
    }
  }
  if (!g.reused) rve_generator::write_rve_file(file, g.rves, run_record(load_config(c.generator).resolved()));
  return g;
}

// Stage 2: the campaign's jobs over the study's RVE file, into the study's database.
rve_sampler::CampaignSummary identify(const StudyConfig& c, const std::filesystem::path& rve_file) {
  nlohmann::json json = load_config(c.campaign).resolved();
  json["database"] = absolute_path(c.database).string();
  json["rves"] = nlohmann::json::array();
  json["rves"].push_back({{"file", absolute_path(rve_file).string()}});
  json["name"] = c.name + " (" + json.value("name", c.campaign.stem().string()) + ")";
  const rve_sampler::Campaign campaign = rve_sampler::load_campaign(ConfigDocument(c.campaign.string(), json));
  rve_sampler::RunOptions options;
  options.threads = campaign.threads;
  options.progress = false;
  QuietInnerLog quiet;
  return rve_sampler::run_campaign(campaign, options);
}

std::string case_label(double grain_radius, const std::string& boundary, const std::string& hole) {
  return fmt::format("R{:g}_{}{}", grain_radius, boundary, hole.empty() ? "" : "_" + hole);
}

// Where the study's sections start at grain radius R: the stepped outline's top face (the
// DNS's hole top), or on the circular hole the first cell face at or above r (so that the
// DNS, which rounds to cell faces, measures the same segment).
double section_start(const StudyConfig& c, const StudyMesh& mesh, double R) {
  if (mesh.stepped)
    return stepped_hole_cells({.half_width = c.half_width, .hole_radius = c.hole_radius, .grain_radius = R}).hole_top;
  return 2.0 * R * std::ceil(c.hole_radius / (2.0 * R) - 1e-9);
}

// The problem's probes and the study's sections on x = 0 from `top`.
nlohmann::json case_probes(const StudyConfig& c, double R, double top) {
  nlohmann::json probes = c.problem.value("probes", nlohmann::json::array());
  for (const StudySection& s : c.sections) {
    const double to = s.to_edge ? c.half_width : top + (s.cells > 0 ? 2.0 * R * s.cells : s.width);
    if (!(to <= c.half_width * (1.0 + 1e-12)))
      throw Error(fmt::format("{}: sections: '{}' at R = {:g} ends at y = {:g}, beyond the plate's edge {:g}", c.file,
                              s.name, R, to, c.half_width));
    probes.push_back({{"type", "section_stress"},
                      {"name", s.name},
                      {"from", {0.0, top}},
                      {"to", {0.0, std::min(to, c.half_width)}},
                      {"traction_boundary", "right"}});
  }
  return probes;
}

// Stage 3, one case: `fem_driver compare` over the study's modes for one RVE, boundary and
// mesh; the dns mode is compare's (fem_driver/compare/dns_mode.hpp) at the RVE's R with the
// generator's lattice and law (scaled to R as the generator scales it).
StudyCase run_case(const StudyConfig& c, const IdentifiedSet& set, const StudyMesh& mesh,
                   const std::filesystem::path& dir) {
  StudyCase out;
  out.rve_key = set.rve_key;
  out.boundary = set.moduli.boundary;
  out.grain_radius = set.grain_radius;
  out.hole = mesh.label;
  out.label = case_label(set.grain_radius, out.boundary, mesh.label);
  out.hole_top = section_start(c, mesh, set.grain_radius);
  nlohmann::json config = c.problem;
  config["mesh"] = mesh.mesh;
  if (mesh.stepped) config["mesh"]["grain_radius"] = set.grain_radius;
  if (!c.sections.empty()) config["probes"] = case_probes(c, set.grain_radius, out.hole_top);
  config["output"] = {{"dir", (dir / out.label).string()}, {"vtu", c.vtu}, {"hdf5", c.hdf5}};
  nlohmann::json modes = nlohmann::json::array();
  for (const std::string& mode : c.modes)
    modes.push_back(mode != "dns" ? nlohmann::json(mode)
                                  : nlohmann::json{{"label", "dns"},
                                                   {"dns",
                                                    {{"radius", set.grain_radius},
                                                     {"rve_generator", absolute_path(c.generator).string()}}}});
  config["compare"] = {
      {"rve", {{"database", absolute_path(c.database).string()}, {"rve", set.rve_key}, {"boundary", out.boundary}}},
      {"modes", modes},
      {"reference", c.modes.front()}};
  const std::filesystem::path report = dir / out.label / "report.json";
  std::filesystem::remove(report);  // so that a report after an error is this run's
  const auto start = Clock::now();
  try {
    QuietInnerLog quiet;
    out.report = run_comparison(ConfigDocument(c.file + " (case " + out.label + ")", config),
                                &fill_database_from_campaign);
    out.converged = out.report.value("converged", false);
  } catch (const Error& e) {
    // A mode that did not converge: run_comparison wrote the report first. Anything else
    // (bad input, I/O) is not a result and propagates.
    if (!std::filesystem::exists(report)) throw;
    out.report = nlohmann::json::parse(std::ifstream(report));
    out.converged = false;
    out.failure = e.what();
  }
  out.wall_seconds = seconds_from(start);
  return out;
}

double number_or_nan(const nlohmann::json& j) {
  return j.is_number() ? j.get<double>() : std::numeric_limits<double>::quiet_NaN();
}

// Stages 3 and 4 into the staging folder `dir`.
void run_cases_and_write_outputs(StudyResult& result, const std::vector<rve_generator::Rve>& rves,
                                 const std::filesystem::path& dir) {
  const StudyConfig& c = result.config;
  const std::filesystem::path cases = dir / "cases";
  std::filesystem::create_directories(cases);
  const std::size_t n_cases = rves.size() * c.boundaries.size() * c.meshes.size();
  for (const rve_generator::Rve& r : rves)
    for (const std::string& boundary : c.boundaries)
      for (const StudyMesh& mesh : c.meshes) {
        const auto set = std::find_if(result.identified.begin(), result.identified.end(),
                                      [&](const IdentifiedSet& s) { return s.rve_key == r.key && s.moduli.boundary == boundary; });
        StudyCase sc = run_case(c, *set, mesh, cases);
        const EngineeringConstants& e = set->moduli.engineering;
        const double closed = study_kc_closed_form(e, c.hole_radius);
        std::string line;
        for (const std::string& mode : c.modes) {
          const nlohmann::json m = sc.report["modes"].value(mode, nlohmann::json::object());
          KcRow row{.mode = mode,
                    .boundary = boundary,
                    .case_label = sc.label,
                    .hole = mesh.label,
                    .grain_radius = set->grain_radius,
                    .l = e.l,
                    .r_over_l = c.hole_radius / e.l,
                    .nu = e.nu,
                    .N = e.N,
                    .Kc = number_or_nan(m.value("Kc", nlohmann::json())),
                    .Kc_closed_form = closed,
                    .iterations = m.value("iterations", 0),
                    .wall_seconds = m.value("wall_seconds", 0.0),
                    .converged = m.value("converged", false),
                    .probe_values = m.value("probe_values", nlohmann::json::object())};
          (mode == "dem" ? result.timings.live_fem : mode == "dns" ? result.timings.dns : result.timings.lookup_fem) +=
              row.wall_seconds;
          line += fmt::format(", {} {:.4f} ({} it, {:.2f} s)", mode, row.Kc, row.iterations, row.wall_seconds);
          result.rows.push_back(std::move(row));
        }
        log::info("study: case {}/{} {}: r/l {:.3g}, closed form {:.4f}{}{}", result.cases.size() + 1, n_cases, sc.label,
                  c.hole_radius / e.l, closed, line, sc.converged ? "" : " -- NOT CONVERGED");
        result.cases.push_back(std::move(sc));
      }

  // 4. Tables, CSV, plot (the report follows once the timings are complete).
  const auto stage = Clock::now();
  write_study_outputs(result, dir);
  result.timings.outputs = seconds_from(stage);
}

// Stage 1, timed and logged: the RVEs of the generator config and their file `rve_file`.
Generated run_generation_stage(StudyResult& result, const std::filesystem::path& rve_file) {
  const StudyConfig& c = result.config;
  const auto stage = Clock::now();
  Generated generated = generate(c, rve_file);
  result.rves = static_cast<long long>(generated.rves.size());
  result.rve_file_reused = generated.reused;
  result.timings.generation = seconds_from(stage);
  log::info("study: generate: {} RVE(s) from {} ({} {}) in {:.2f} s", result.rves, c.generator.string(),
            rve_file.string(), generated.reused ? "reused: same content keys" : "written", result.timings.generation);
  return generated;
}

// Stage 2, timed and logged: the campaign over `rve_file`; a failed job is an error.
void run_identification_stage(StudyResult& result, const std::filesystem::path& rve_file) {
  const StudyConfig& c = result.config;
  const auto stage = Clock::now();
  const rve_sampler::CampaignSummary summary = identify(c, rve_file);
  result.jobs_total = summary.jobs_total;
  result.jobs_run = summary.jobs_run;
  result.jobs_reused = summary.jobs_reused;
  result.timings.identification = seconds_from(stage);
  log::info("study: identify: {} job(s): {} computed, {} reused from the database, {} failed, in {:.2f} s",
            summary.jobs_total, summary.jobs_run, summary.jobs_reused, summary.jobs_failed,
            result.timings.identification);
  if (summary.jobs_failed > 0)
    throw Error(fmt::format("study: {} identification job(s) of {} failed (database {}; rvedb list shows them)",
                            summary.jobs_failed, c.campaign.string(), c.database.string()));
}

// The identified moduli of every RVE and boundary mode in the database; a boundary mode the
// study solves (`boundaries`) must be there, the others are taken when they are.
void read_identified_moduli(StudyResult& result, const std::vector<rve_generator::Rve>& rves,
                            const std::string& config_file) {
  const StudyConfig& c = result.config;
  const database::Database store(c.database, database::Database::Mode::read_only);
  for (const rve_generator::Rve& r : rves)
    for (const std::string_view boundary : rve_boundary_names) {
      const bool needed = std::find(c.boundaries.begin(), c.boundaries.end(), boundary) != c.boundaries.end();
      try {
        result.identified.push_back(
            {r.key, r.statistics.mean_radius, r.statistics.n_particles, store.moduli(r.key, std::string(boundary))});
      } catch (const Error&) {
        if (needed)
          throw Error(fmt::format("{}: boundaries: '{}' needs a perturbation job with that boundary in {}", config_file,
                                  boundary, c.campaign.string()));
      }
    }
}

// The ensembles among the study's RVEs (two realizations or more) and their moduli as a
// sample per boundary: mean, standard deviation, 95 % confidence interval of the mean.
void read_ensemble_moduli(StudyResult& result, const std::vector<rve_generator::Rve>& rves) {
  const StudyConfig& c = result.config;
  const database::Database store(c.database, database::Database::Mode::read_only);
  std::set<std::string> keys;
  for (const rve_generator::Rve& r : rves) keys.insert(r.key);
  for (const database::Ensemble& ensemble : database::list_ensembles(store)) {
    const auto in_study = std::count_if(ensemble.rve_keys.begin(), ensemble.rve_keys.end(),
                                        [&](const std::string& k) { return keys.contains(k); });
    if (in_study < 2) continue;
    for (const std::string& boundary : c.boundaries) {
      const database::EnsembleModuli e = database::ensemble_moduli(
          store, ensemble, {.boundary = parse_rve_boundary(boundary, c.file + ": boundaries")});
      nlohmann::json moduli = nlohmann::json::array();
      for (const database::ModulusStatistics& m : e.moduli)
        if (m.name.rfind('D', 0) != 0)  // the D entries are in rvedb moduli --ensemble
          moduli.push_back({{"name", m.name},
                            {"count", m.statistics.count},
                            {"mean", m.statistics.mean},
                            {"standard_deviation", m.statistics.standard_deviation},
                            {"half_width_95", m.statistics.half_width_95}});
      result.ensembles.push_back({{"ensemble", ensemble.key},
                                  {"boundary", boundary},
                                  {"realizations", e.identified.size()},
                                  {"missing", e.missing.size()},
                                  {"moduli", std::move(moduli)}});
    }
  }
}

// Table 1's readings (table1_readings config) on the RVE of Fig. 6's grain radius, when the
// study makes one; their time counts as identification.
void read_table1_stage(StudyResult& result, const std::vector<rve_generator::Rve>& rves) {
  const StudyConfig& c = result.config;
  const auto stage = Clock::now();
  const auto paper = std::find_if(rves.begin(), rves.end(), [](const rve_generator::Rve& r) {
    return std::abs(r.statistics.mean_radius / paper_fig6_grain_radius - 1.0) < 1e-9;
  });
  if (paper != rves.end()) {
    QuietInnerLog quiet;
    result.readings = identify_table1_readings(*paper, c.table1_readings);
  }
  const double seconds = seconds_from(stage);
  result.timings.identification += seconds;
  log::info("study: Table 1 readings: {} identification(s) of the R = {} m RVE ({}) in {:.2f} s",
            result.readings.size(), paper_fig6_grain_radius, c.table1_readings.string(), seconds);
}

// Stages 3 and 4: the hole problem per RVE and boundary mode and the outputs, written into
// a staging folder that replaces the previous study's outputs only when every case
// converged and every output is written, so a failed or killed study never leaves new
// cases beside an older report (the failed one goes to <output.dir>/failed/).
void run_cases_in_staging(StudyResult& result, const std::vector<rve_generator::Rve>& rves, Clock::time_point start) {
  const StudyConfig& c = result.config;
  const std::filesystem::path out = c.output_dir;
  OutputStaging staging(out, run_record(c.resolved), {.claim = "study.json", .owns = is_study_output});
  try {
    run_cases_and_write_outputs(result, rves, staging.dir());
  } catch (const std::exception& e) {
    staging.fail(e.what());
    throw;
  }
  result.timings.total = seconds_from(start);
  if (!result.converged()) {
    const auto failed = std::find_if(result.cases.begin(), result.cases.end(),
                                     [](const StudyCase& s) { return !s.converged; });
    const std::string reason = "study: case " + failed->label + " did not converge (" + failed->failure + ")";
    write_study_report(result, staging.dir());
    const std::filesystem::path kept = staging.fail(reason);
    throw Error(reason + "; report written to " + (kept / "report.md").string() + ", the previous outputs in " +
                out.string() + " are untouched");
  }
  write_study_report(result, staging.dir());
  staging.commit();
}

}  // namespace

bool StudyResult::converged() const {
  return !cases.empty() && std::all_of(cases.begin(), cases.end(), [](const StudyCase& c) { return c.converged; });
}

StudyResult run_study(const ConfigDocument& doc) {
  const auto start = Clock::now();
  StudyResult result;
  result.config = parse_study_config(doc);
  const StudyConfig& c = result.config;
  // The plot is one of the outputs: a missing interpreter or matplotlib fails now, not
  // after the solves.
  require_python_module(c.python, "matplotlib", doc.file() + ": plot.python");
  const std::filesystem::path out = c.output_dir;
  std::filesystem::create_directories(out);
  log::info("study {}: output {}, database {}", c.name, out.string(), c.database.string());

  const std::filesystem::path rve_file = out / "rves.h5";
  const Generated generated = run_generation_stage(result, rve_file);
  run_identification_stage(result, rve_file);
  read_identified_moduli(result, generated.rves, doc.file());
  read_ensemble_moduli(result, generated.rves);
  if (!c.table1_readings.empty()) read_table1_stage(result, generated.rves);
  run_cases_in_staging(result, generated.rves, start);
  log::info("study: outputs in {:.2f} s; total {:.1f} s (generation {:.2f}, identification {:.2f}, lookup FEM {:.2f}, "
            "live FEM {:.2f}, DNS {:.2f})",
            result.timings.outputs, result.timings.total, result.timings.generation, result.timings.identification,
            result.timings.lookup_fem, result.timings.live_fem, result.timings.dns);
  return result;
}

}  // namespace polargrain::fem_driver

namespace polargrain::fem_driver {

nlohmann::json StudyResult::to_json() const {
  nlohmann::json j;
  j["name"] = config.name;
  j["config"] = config.file;
  j["database"] = config.database.string();
  j["converged"] = converged();
  j["rves"] = rves;
  j["rve_file"] = "rves.h5";
  j["rve_file_reused"] = rve_file_reused;
  j["jobs_total"] = jobs_total;
  j["jobs_run"] = jobs_run;
  j["jobs_reused"] = jobs_reused;
  j["hole_radius"] = config.hole_radius;
  j["timings"] = {{"generation_seconds", timings.generation}, {"identification_seconds", timings.identification},
                  {"lookup_fem_seconds", timings.lookup_fem}, {"live_fem_seconds", timings.live_fem},
                  {"dns_seconds", timings.dns},
                  {"outputs_seconds", timings.outputs},       {"wall_seconds", timings.total}};
  j["cases"] = nlohmann::json::array();
  for (const StudyCase& c : cases) {
    nlohmann::json probes = nlohmann::json::object();  // every mode's scalar probes
    for (const KcRow& row : rows)
      if (row.case_label == c.label) probes[row.mode] = row.probe_values;
    j["cases"].push_back({{"label", c.label},
                          {"rve", c.rve_key},
                          {"boundary", c.boundary},
                          {"hole", c.hole},
                          {"sections_from", c.hole_top},
                          {"R", c.grain_radius},
                          {"converged", c.converged},
                          {"failure", c.failure},
                          {"report", "cases/" + c.label + "/report.json"},
                          {"probes", std::move(probes)},
                          {"wall_seconds", c.wall_seconds}});
  }
  j["outputs"] = {{"table1", "table1.json"}, {"table1_md", "table1.md"},
                  {"csv", "kc_vs_rl.csv"},   {"closed_form_curve", "kc_closed_form.csv"},
                  {"plot", "kc_vs_rl.png"},  {"report", "report.md"}};
  if (config.dns) {
    j["outputs"]["probes_csv"] = "probes_vs_R.csv";
    if (!config.probes_plot_script.empty()) j["outputs"]["probes_plot"] = "probes_vs_R.png";
  }
  j["ensembles"] = ensembles;
  j["run_record"] = run_record(config.resolved);
  return j;
}

}  // namespace polargrain::fem_driver
