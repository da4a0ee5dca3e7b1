// rvedb SUBCOMMAND --db DIR ...: reads and maintains an RVE response database
// (docs/database.md §5). Exit 0 on success, 1 with one line on stderr on any error.
#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "core/atomic_file.hpp"
#include "core/command_line.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/rve_boundary.hpp"
#include "database/database.hpp"
#include "database/ensemble_moduli.hpp"
#include "database/merge.hpp"

namespace {

using polargrain::Error;
using polargrain::SampleStatistics;
using namespace polargrain::database;
using nlohmann::json;
using nlohmann::ordered_json;

json matrix_json(const auto& m) {
  json rows = json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    json row = json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

json moduli_json(const ModuliRecord& m) {
  json out = {{"D", matrix_json(m.D)}, {"boundary", m.boundary}, {"cubic", m.cubic}};
  for (const auto& [name, value] : scalar_moduli(m)) out[name] = value;
  if (m.condensed_tangent) out["condensed_tangent"] = matrix_json(*m.condensed_tangent);
  return out;
}

json rve_json(const RveSummary& r) {
  return {{"key", r.key},
          {"n_particles", r.n_particles},
          {"mean_radius", r.mean_radius},
          {"packing_type", r.packing_type},
          {"volume", r.volume},
          {"porosity", r.porosity},
          {"jobs", r.jobs}};
}

json job_json(const JobSummary& s) {
  json out = {{"key", s.key},
              {"rve_key", s.rve_key},
              {"kind", s.kind},
              {"status", s.status},
              {"definition", s.definition},
              {"started", s.timings.started},
              {"finished", s.timings.finished},
              {"wall_seconds", s.timings.wall_seconds},
              {"n_rows", s.n_rows}};
  if (!s.failure_reason.empty()) out["failure_reason"] = s.failure_reason;
  if (!s.boundary.empty()) out["boundary"] = s.boundary;
  // The job_key_version its key was computed with (null: not recorded, a catalog older than
  // schema 5); stale: older than this build's, so a rerun of its campaign recomputes it.
  out["key_version"] = s.key_version > 0 ? json(s.key_version) : json(nullptr);
  out["stale"] = s.stale();
  return out;
}

// Writes to FILE through a temporary beside it (core/atomic_file.hpp: an earlier FILE stays
// whole when the write fails, a folder is refused), or to stdout when FILE is empty.
void emit(const std::string& text, const std::string& out_file) {
  if (out_file.empty()) {
    std::cout << text;
    return;
  }
  polargrain::write_file_atomically(out_file, text, /*remove_on_signal=*/true);
}

std::string csv_field(const std::string& text) {
  if (text.find_first_of(",\"\n") == std::string::npos) return text;
  std::string quoted = "\"";
  for (char c : text) quoted += (c == '"') ? std::string("\"\"") : std::string(1, c);
  return quoted + "\"";
}

// The columns of `rvedb export --format csv|json|jsonl`, one row per job (catalog_table.hpp):
// the job, its identification and moduli (null or empty where the job has none), the
// campaign that ran it, its RVE's mean radius R and size, and D's 36 entries D11 ... D66
// (1-based, order gamma11 gamma22 gamma12 gamma21 kappa31 kappa32).
std::vector<std::string> export_columns() {
  std::vector<std::string> columns = {"job_key", "rve_key", "kind", "status", "boundary"};
  for (const auto& [name, value] : scalar_moduli(ModuliRecord{})) columns.push_back(name);
  for (const char* name : {"n_rows", "wall_seconds", "failure_reason", "campaign", "mean_radius", "n_particles",
                           "delta", "curvature_map", "couple_stress_form"})
    columns.emplace_back(name);
  for (int i = 1; i <= 6; ++i)
    for (int j = 1; j <= 6; ++j) columns.push_back(fmt::format("D{}{}", i, j));
  return columns;
}

/// One export record: the values of export_columns(), in that order (null where the job has none).
ordered_json export_record(const CatalogRow& row) {
  const JobSummary& s = row.job;
  ordered_json r = {{"job_key", s.key},
                    {"rve_key", s.rve_key},
                    {"kind", s.kind},
                    {"status", s.status},
                    {"boundary", s.boundary.empty() ? ordered_json(nullptr) : ordered_json(s.boundary)}};
  for (const auto& [name, value] : scalar_moduli(row.moduli.value_or(ModuliRecord{})))
    r[name] = row.moduli ? ordered_json(value) : ordered_json(nullptr);
  r["n_rows"] = s.n_rows;
  r["wall_seconds"] = s.timings.wall_seconds;
  r["failure_reason"] = s.failure_reason.empty() ? ordered_json(nullptr) : ordered_json(s.failure_reason);
  r["campaign"] = row.campaign.empty() ? ordered_json(nullptr) : ordered_json(row.campaign);
  r["mean_radius"] = row.mean_radius;
  r["n_particles"] = row.n_particles;
  r["delta"] = row.definition ? ordered_json(row.definition->delta) : ordered_json(nullptr);
  r["curvature_map"] = row.definition ? ordered_json(row.definition->curvature_map) : ordered_json(nullptr);
  r["couple_stress_form"] = row.definition ? ordered_json(row.definition->couple_stress_form) : ordered_json(nullptr);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j)
      r[fmt::format("D{}{}", i + 1, j + 1)] = row.moduli ? ordered_json(row.moduli->D(i, j)) : ordered_json(nullptr);
  return r;
}

std::string csv_value(const ordered_json& value) {
  if (value.is_null()) return {};
  if (value.is_string()) return csv_field(value.get<std::string>());
  if (value.is_number_float()) return fmt::format("{}", value.get<double>());
  return value.dump();
}

// csv: a header and one line per row; json: an array of flat records (pandas.read_json
// reads it as it is); jsonl: one record per line (pandas.read_json(lines=True)).
std::string export_rows(const std::vector<CatalogRow>& rows, const std::string& format) {
  const std::vector<std::string> columns = export_columns();
  std::ostringstream out;
  if (format == "csv") {
    out << fmt::format("{}\n", fmt::join(columns, ","));
    for (const CatalogRow& row : rows) {
      const ordered_json r = export_record(row);
      for (std::size_t c = 0; c < columns.size(); ++c) out << (c ? "," : "") << csv_value(r[columns[c]]);
      out << '\n';
    }
    return out.str();
  }
  if (format == "jsonl") {
    for (const CatalogRow& row : rows) out << export_record(row).dump() << '\n';
    return out.str();
  }
  ordered_json records = ordered_json::array();
  for (const CatalogRow& row : rows) records.push_back(export_record(row));
  return records.dump(1) + "\n";
}

json export_catalog(const Database& db) {
  json out = {{"schema_version", schema_version},
              {"conventions", conventions_version},
              {"rves", json::array()},
              {"jobs", json::array()},
              {"campaigns", json::array()}};
  for (const auto& r : db.list_rves()) out["rves"].push_back(rve_json(r));
  for (const auto& s : db.list_jobs()) {
    json job = job_json(s);
    if (s.kind == job_kind_perturbation && s.status == job_status_done)
      job["moduli"] = moduli_json(db.read_job(s.key).moduli.value());
    out["jobs"].push_back(std::move(job));
  }
  for (const auto& c : db.list_campaigns())
    out["campaigns"].push_back({{"id", c.id},
                                {"name", c.name},
                                {"config", c.config},
                                {"started", c.started},
                                {"finished", c.finished},
                                {"summary", c.summary}});
  return out;
}

json show(const Database& db, const std::string& key_or_prefix) {
  const ResolvedKey found = db.resolve_key(key_or_prefix);
  const std::string& key = found.key;
  if (found.kind == ResolvedKey::Kind::rve) {
    const auto rve = db.read_rve(key);
    json out = rve_json(db.rve_summary(key));
    const auto& s = rve.statistics;
    out["statistics"] = {{"n_boundary", s.n_boundary},
                         {"n_pairs", s.n_pairs},
                         {"n_contacts", s.n_contacts},
                         {"porosity", s.porosity},
                         {"coordination_number", s.coordination_number},
                         {"d50_radius", s.d50_radius},
                         {"min_radius", s.min_radius},
                         {"max_radius", s.max_radius}};
    out["material"] = rve.material;
    out["job_keys"] = json::array();
    out["stale_job_keys"] = json::array();  // key version older than this build's: a rerun recomputes them
    for (const auto& j : db.list_jobs(key)) {
      out["job_keys"].push_back(j.key);
      if (j.stale()) out["stale_job_keys"].push_back(j.key);
    }
    return out;
  }
  const auto summary = db.find_job(key);
  if (!summary) throw Error("database " + db.directory().string() + ": no RVE or job " + key);
  const auto job = db.read_job(key);
  json out = job_json(*summary);
  if (job.moduli) out["moduli"] = moduli_json(*job.moduli);
  if (job.path) {
    out["E"] = matrix_json(job.path->E);
    out["S"] = matrix_json(job.path->S);
    out["has_tangent"] = !job.path->tangent.empty();
    out["micro_state"] = job.path->micro_state;
  }
  return out;
}

/// The command line of every subcommand (CLI11 writes into these).
struct Arguments {
  std::string directory, key, rve_key, boundary = "relaxed", format, out_file;
  std::string export_boundary, campaign;
  double radius = 0.0;
  CLI::Option* radius_option = nullptr;
  std::vector<std::string> merge_sources;
  std::string merge_target;
  std::string log_level = "warn";
  bool as_json = false, ensemble = false;
  bool repair = false;
  double delta = 0.0;
  std::string curvature_map, couple_stress_form;
  CLI::Option *delta_option = nullptr, *map_option = nullptr, *form_option = nullptr;
};

struct Subcommands {
  CLI::App *list, *show, *moduli, *export_, *verify, *gc, *merge;
};

CLI::App* add_moduli_command(CLI::App& app, Arguments& a) {
  auto* moduli = app.add_subcommand("moduli", "the identified moduli of an RVE, or of ensembles of RVEs");
  moduli->add_option("--db", a.directory, "database directory")->required();
  moduli->add_option("--rve", a.rve_key,
                     "RVE key, or a unique prefix of at least 6 characters (with --ensemble: the ensemble holding it)");
  moduli->add_flag("--ensemble", a.ensemble,
                   "mean, standard deviation and 95 % confidence interval over the realizations of the ensemble");
  moduli->add_option("--boundary", a.boundary, "relaxed, affine or periodic")
      ->check(CLI::IsMember(
          std::vector<std::string>(polargrain::rve_boundary_names.begin(), polargrain::rve_boundary_names.end())))
      ->capture_default_str();
  a.delta_option = moduli->add_option("--delta", a.delta, "only the identification with this delta");
  a.map_option = moduli
                     ->add_option("--curvature-map", a.curvature_map, "only the identification with this curvature map")
                     ->check(CLI::IsMember({"second_order", "rotation_only"}));
  a.form_option = moduli
                      ->add_option("--couple-stress-form", a.couple_stress_form,
                                   "only the identification with this couple-stress form")
                      ->check(CLI::IsMember({"consistent", "paper_eq9"}));
  moduli->add_flag("--json", a.as_json, "JSON object instead of text");
  return moduli;
}

Subcommands add_subcommands(CLI::App& app, Arguments& a) {
  app.add_option("--log-level", a.log_level, "trace, debug, info, warn, error or off")->capture_default_str();
  auto add_db = [&](CLI::App* sub) { sub->add_option("--db", a.directory, "database directory")->required(); };
  Subcommands s{};
  s.list = app.add_subcommand("list", "the RVEs (key, n_particles, mean_radius, packing_type, jobs)");
  add_db(s.list);
  s.list->add_flag("--json", a.as_json, "JSON array instead of a table");
  s.show = app.add_subcommand("show", "one RVE or one job, as JSON");
  add_db(s.show);
  s.show->add_option("key", a.key, "RVE or job key, or a unique prefix of at least 6 characters")->required();
  s.moduli = add_moduli_command(app, a);
  s.export_ = app.add_subcommand(
      "export", "one row per job (moduli, D, campaign, mean radius) as CSV, JSON or JSON lines; or the whole catalog");
  add_db(s.export_);
  s.export_
      ->add_option("--format", a.format,
                   "csv, json (an array of records), jsonl (one record per line) or catalog (RVEs, jobs, campaigns)")
      ->required()
      ->check(CLI::IsMember({"csv", "json", "jsonl", "catalog"}));
  s.export_->add_option("--campaign", a.campaign, "only the jobs a campaign of this name ran or reused");
  s.export_->add_option("--boundary", a.export_boundary, "only the jobs of this boundary mode")
      ->check(CLI::IsMember(
          std::vector<std::string>(polargrain::rve_boundary_names.begin(), polargrain::rve_boundary_names.end())));
  s.export_->add_option("--rve", a.rve_key,
                        "only the jobs of this RVE (a key or a unique prefix of at least 6 characters)");
  a.radius_option = s.export_->add_option(
      "--radius", a.radius,
      "only the jobs of RVEs with this mean radius [m] (to 6 significant digits, as list prints it)");
  s.export_->add_option("--out", a.out_file, "output file (default: standard output)");
  s.verify = app.add_subcommand("verify", "exit 0 only when catalog and HDF5 agree");
  add_db(s.verify);
  s.verify->add_flag("--repair", a.repair, "first repair what gc repairs (takes the writer lock), then verify");
  s.gc = app.add_subcommand(
      "gc", "remove temporary and uncommitted shards, drop jobs whose data is lost, rebuild responses.h5");
  add_db(s.gc);
  s.merge = app.add_subcommand("merge",
                               "add databases (verified first) to one, by content key: rvedb merge A B --into C");
  s.merge->add_option("sources", a.merge_sources, "the databases to add (read only)")->required();
  s.merge->add_option("--into", a.merge_target, "the database they are added to (created when absent)")->required();
  return s;
}

void run_merge(const Arguments& a) {
  std::vector<Database> sources;
  for (const std::string& source : a.merge_sources) {
    if (!Database::exists(source)) throw Error("database " + source + ": not a database (no catalog.sqlite)");
    sources.emplace_back(source, Database::Mode::read_only);
  }
  std::vector<const Database*> pointers;
  for (const Database& source : sources) pointers.push_back(&source);
  // Checked before the target is opened: a refused merge creates no target.
  check_merge_sources(pointers, a.merge_target);
  Database target(a.merge_target, Database::Mode::write);
  const MergeReport r = merge_databases(target, pointers, /*sources_checked=*/true);
  std::cout << fmt::format("merge: {} RVE(s) added, {} present; {} job(s) added, {} present; {} campaign(s) added, "
                           "{} present\n",
                           r.rves_added, r.rves_present, r.jobs_added, r.jobs_present, r.campaigns_added,
                           r.campaigns_present);
}

void run_gc(const std::string& directory) {
  // gc repairs a database; it never creates one.
  if (!Database::exists(directory)) throw Error("database " + directory + ": not a database (no catalog.sqlite)");
  Database db(directory, Database::Mode::write);
  const auto report = db.gc();
  for (const auto& removed : report.removed) std::cout << "removed " << removed << '\n';
  std::cout << fmt::format("gc: removed {} item(s); responses.h5 rebuilt\n", report.removed.size());
}

void print_list(const Database& db, bool as_json) {
  const auto rves = db.list_rves();
  if (as_json) {
    json out = json::array();
    for (const auto& r : rves) out.push_back(rve_json(r));
    std::cout << out.dump(2) << '\n';
    return;
  }
  std::cout << fmt::format("{:<66} {:>11} {:>12} {:<18} {:>5}\n", "key", "n_particles", "mean_radius", "packing_type",
                           "jobs");
  for (const auto& r : rves)
    std::cout << fmt::format("{:<66} {:>11} {:>12.6g} {:<18} {:>5}\n", r.key, r.n_particles, r.mean_radius,
                             r.packing_type, r.jobs);
}

json definition_json(const IdentificationDefinition& d) {
  return {{"boundary", polargrain::to_string(d.boundary)},
          {"delta", d.delta},
          {"curvature_map", d.curvature_map},
          {"couple_stress_form", d.couple_stress_form},
          {"prestrain", d.prestrain}};
}

IdentificationQuery query_of(const Arguments& a) {
  IdentificationQuery query{.boundary = polargrain::parse_rve_boundary(a.boundary, "--boundary")};
  if (a.delta_option->count() > 0) query.delta = a.delta;
  if (a.map_option->count() > 0) query.curvature_map = a.curvature_map;
  if (a.form_option->count() > 0) query.couple_stress_form = a.couple_stress_form;
  return query;
}

json ensemble_json(const Database& db, const EnsembleModuli& e) {
  json moduli = json::object();
  for (const ModulusStatistics& m : e.moduli) {
    const SampleStatistics& s = m.statistics;
    const bool interval = s.count > 1;
    moduli[m.name] = {{"count", s.count},
                      {"mean", s.mean},
                      {"standard_deviation", s.standard_deviation},
                      {"half_width_95", interval ? json(s.half_width_95) : json(nullptr)},
                      {"ci95_low", interval ? json(s.mean - s.half_width_95) : json(nullptr)},
                      {"ci95_high", interval ? json(s.mean + s.half_width_95) : json(nullptr)},
                      {"values", m.values}};
  }
  json jobs = json::array();
  for (const IdentifiedModuli& id : e.identifications) jobs.push_back(id.job_key);
  json seeds = json::array();
  for (const auto& seed : e.ensemble.seeds) seeds.push_back(seed ? json(*seed) : json(nullptr));
  // The size of each realization, for plots of a modulus against the RVE size.
  json n_particles = json::array(), volume = json::array(), mean_radius = json::array();
  for (const std::string& key : e.ensemble.rve_keys) {
    const RveSummary r = db.rve_summary(key);
    n_particles.push_back(r.n_particles);
    volume.push_back(r.volume);
    mean_radius.push_back(r.mean_radius);
  }
  return {{"ensemble", e.ensemble.key},
          {"rves", e.ensemble.rve_keys},
          {"seeds", seeds},
          {"n_particles", n_particles},
          {"volume", volume},
          {"mean_radius", mean_radius},
          {"identified", e.identified},
          {"missing", e.missing},
          {"jobs", jobs},
          {"moduli", moduli}};
}

void print_ensemble_text(const EnsembleModuli& e, const IdentificationQuery& query) {
  std::cout << fmt::format("ensemble {}: {} realization(s), {} with {} moduli\n", e.ensemble.key.substr(0, 12),
                           e.ensemble.rve_keys.size(), e.identified.size(), query.describe());
  std::cout << fmt::format("  {:<16} {:>13} {:>13} {:>13} {:>13} {:>9}\n", "modulus", "mean", "std", "ci95_low",
                           "ci95_high", "hw/|mean|");
  for (const ModulusStatistics& m : e.moduli) {
    const SampleStatistics& s = m.statistics;
    std::cout << fmt::format("  {:<16} {:>13.6g} {:>13.6g} {:>13.6g} {:>13.6g} {:>9.3g}\n", m.name, s.mean,
                             s.standard_deviation, s.mean - s.half_width_95, s.mean + s.half_width_95,
                             s.mean != 0.0 ? s.half_width_95 / std::abs(s.mean) : s.half_width_95);
  }
}

// One ensemble (the one holding --rve) or every ensemble with the queried identification.
void print_ensembles(const Database& db, const Arguments& a) {
  const IdentificationQuery query = query_of(a);
  const std::vector<EnsembleModuli> found = ensembles_with(
      db, query, a.rve_key.empty() ? std::nullopt : std::optional(db.resolve_rve_key(a.rve_key)));
  if (a.as_json) {
    json out = json::array();
    for (const EnsembleModuli& e : found) out.push_back(ensemble_json(db, e));
    std::cout << out.dump(2) << '\n';
    return;
  }
  for (const EnsembleModuli& e : found) print_ensemble_text(e, query);
}

void print_moduli(const Database& db, const Arguments& a) {
  if (a.ensemble) return print_ensembles(db, a);
  if (a.rve_key.empty()) throw Error("moduli: --rve is required (or --ensemble for every ensemble)");
  const IdentificationQuery query = query_of(a);
  const IdentifiedModuli id = db.identification(db.resolve_rve_key(a.rve_key), query);
  const ModuliRecord& m = id.moduli;
  if (a.as_json) {
    json out = moduli_json(m);
    out["job_key"] = id.job_key;
    out["identification"] = definition_json(id.definition);
    std::cout << out.dump(2) << '\n';
    return;
  }
  // gamma, N, l and l/R are unset (NaN) where the identification leaves them (the periodic N).
  const auto value = [](double v, const char* unit) {
    return std::isnan(v) ? std::string("unset") : fmt::format("{:.6g}{}", v, unit);
  };
  std::cout << fmt::format("boundary {}\nlambda {:.6g} Pa\nmu {:.6g} Pa\nkappa {:.6g} Pa\ngamma {}\n"
                           "E {:.6g} Pa\nnu {:.6g}\nG {:.6g} Pa\nN {}\nl {}\nl_over_R {}\nfit_residual {:.3g}\n"
                           "job {}\nidentification {}\n",
                           m.boundary, m.isotropic.lambda, m.isotropic.mu, m.isotropic.kappa,
                           value(m.isotropic.gamma, " N"), m.engineering.E, m.engineering.nu, m.G,
                           value(m.engineering.N, ""), value(m.engineering.l, " m"), value(m.l_over_R, ""),
                           m.fit_residual, id.job_key, id.definition.describe());
}

std::string run_export(const Database& db, const Arguments& a) {
  if (a.format == "catalog") {
    if (!a.campaign.empty() || !a.export_boundary.empty() || !a.rve_key.empty() || a.radius_option->count() > 0)
      throw Error("export: --format catalog takes no filter (--campaign, --boundary, --rve, --radius)");
    return export_catalog(db).dump(2) + "\n";
  }
  CatalogFilter filter;
  if (!a.campaign.empty()) filter.campaign = a.campaign;
  if (!a.export_boundary.empty()) filter.boundary = a.export_boundary;
  if (!a.rve_key.empty()) filter.rve_key = db.resolve_rve_key(a.rve_key);
  if (a.radius_option->count() > 0) filter.mean_radius = a.radius;
  return export_rows(db.catalog_rows(filter), a.format);
}

void run_verify(const Database& db, const std::string& directory) {
  const auto report = db.verify();
  for (const auto& note : report.notes) std::cout << "note: " << note << '\n';
  for (const auto& problem : report.problems) std::cout << "problem: " << problem << '\n';
  if (!report.ok())
    throw Error(fmt::format("database {}: verify found {} problem(s) in {} RVE(s) and {} job(s)", directory,
                            report.problems.size(), report.rves_checked, report.jobs_checked));
  std::cout << fmt::format("verify: ok ({} RVE(s), {} job(s))\n", report.rves_checked, report.jobs_checked);
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Lists, shows, exports, verifies and cleans an RVE response database (docs/database.md)"};
  app.require_subcommand(1);
  Arguments a;
  const Subcommands s = add_subcommands(app, a);
  return polargrain::guarded_main("rvedb", app, argc, argv, [&] {
    polargrain::log::set_level(a.log_level);
    if (*s.gc) {
      run_gc(a.directory);
      return 0;
    }
    if (*s.merge) {
      run_merge(a);
      return 0;
    }
    if (*s.verify && a.repair) run_gc(a.directory);
    const Database db(a.directory, Database::Mode::read_only);
    if (*s.list) print_list(db, a.as_json);
    else if (*s.show) std::cout << show(db, a.key).dump(2) << '\n';
    else if (*s.moduli) print_moduli(db, a);
    else if (*s.export_) emit(run_export(db, a), a.out_file);
    else if (*s.verify) run_verify(db, a.directory);
    return 0;
  });
}
