#include "fem_driver/study/study_report.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <optional>
#include <set>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/micropolar_constants.hpp"
#include "database/records.hpp"
#include "fem_driver/io/json_file.hpp"
#include "fem_driver/problems/hole_closed_form.hpp"
#include "fem_driver/study/python_script.hpp"

namespace polargrain::fem_driver {

namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();

std::string num(double v, const char* format = "{:.4g}") {
  return std::isfinite(v) ? fmt::format(fmt::runtime(format), v) : std::string("–");
}

std::vector<const IdentifiedSet*> sets_of(const StudyResult& r, const std::string& boundary) {
  std::vector<const IdentifiedSet*> out;
  for (const IdentifiedSet& s : r.identified)
    if (s.moduli.boundary == boundary) out.push_back(&s);
  return out;
}

std::vector<std::string> identified_boundaries(const StudyResult& r) {
  std::vector<std::string> out;
  for (const char* b : {"relaxed", "affine", "periodic"})
    if (!sets_of(r, b).empty()) out.push_back(b);
  return out;
}

double spread(const std::vector<double>& v) {
  if (v.empty()) return nan;
  const auto [lo, hi] = std::minmax_element(v.begin(), v.end());
  double mean = 0.0;
  for (double x : v) mean += x / static_cast<double>(v.size());
  return (*hi - *lo) / std::abs(mean);
}

const KcRow* find_row(const StudyResult& r, const std::string& label, const std::string& mode) {
  for (const KcRow& row : r.rows)
    if (row.case_label == label && row.mode == mode) return &row;
  return nullptr;
}

double kc_of(const StudyResult& r, const std::string& label, const std::string& mode) {
  const KcRow* row = find_row(r, label, mode);
  return row && row->converged ? row->Kc : nan;
}

/// The set identified at the paper's grain radius (0.05 m), if the study has that radius.
const IdentifiedSet* at_paper_radius(const StudyResult& r, const std::string& boundary) {
  for (const IdentifiedSet* s : sets_of(r, boundary))
    if (std::abs(s->grain_radius / paper_fig6_grain_radius - 1.0) < 1e-9) return s;
  return nullptr;
}

nlohmann::json set_json(const IdentifiedSet& s) {
  const database::ModuliRecord& m = s.moduli;
  nlohmann::json D = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int k = 0; k < 6; ++k) row.push_back(m.D(i, k));
    D.push_back(row);
  }
  nlohmann::json out = {{"rve", s.rve_key},     {"R", s.grain_radius}, {"n_particles", s.n_particles},
                        {"boundary", m.boundary}, {"cubic", m.cubic},    {"D", D}};
  for (const auto& [name, value] : database::scalar_moduli(m)) out[name] = value;
  return out;
}

// One parameter of table1.md: its name, the paper's value, and how to read it from a set.
struct Parameter {
  const char* name;
  double paper;
  double (*value)(const IdentifiedSet&);
  const char* format;
};

std::vector<Parameter> table1_parameters() {
  const Table1Constants t = paper_table1();
  return {
      {"E = 2G(1+ν) [Pa] (Table 1 prints E_m = 4.802e9, fitted separately)", 2 * t.G_m * (1 + t.nu),
       [](const IdentifiedSet& s) { return s.moduli.engineering.E; }, "{:.4e}"},
      {"ν", t.nu, [](const IdentifiedSet& s) { return s.moduli.engineering.nu; }, "{:.4f}"},
      {"G = μ + κ/2 [Pa]", t.G_m, [](const IdentifiedSet& s) { return s.moduli.G; }, "{:.4e}"},
      {"μ (μ*) [Pa]", t.mu_star, [](const IdentifiedSet& s) { return s.moduli.isotropic.mu; }, "{:.4e}"},
      {"κ [Pa]", t.kappa, [](const IdentifiedSet& s) { return s.moduli.isotropic.kappa; }, "{:.4e}"},
      {"γ [N]", t.gamma, [](const IdentifiedSet& s) { return s.moduli.isotropic.gamma; }, "{:.4e}"},
      {"N", t.N, [](const IdentifiedSet& s) { return s.moduli.engineering.N; }, "{:.4f}"},
      {"l [m]", t.l, [](const IdentifiedSet& s) { return s.moduli.engineering.l; }, "{:.4e}"},
      {"l/R", t.l / paper_fig6_grain_radius, [](const IdentifiedSet& s) { return s.moduli.l_over_R; }, "{:.4f}"},
      {"isotropic fit residual", nan, [](const IdentifiedSet& s) { return s.moduli.fit_residual; }, "{:.3f}"},
  };
}

void write_table1_md(const StudyResult& r, const std::filesystem::path& path) {
  AtomicOfstream out(path);
  const nlohmann::json spread = scaling_spread(r);
  out << "# Identified micropolar sets beside the paper's Table 1 (" << r.config.name << ")\n\n"
      << "Isotropic fits of the measured D (docs/identification.md §3) of every RVE, from the study's database; "
         "Table 1 as printed (core/micropolar_constants.hpp). The last column compares the RVE of the paper's "
         "grain radius 0.05 m with Table 1. Which measurement Table 1 is (affine first-order block, a "
         "rotation-only curvature read with eq 9) is discussed in docs/identification.md §4.\n";
  for (const std::string& boundary : identified_boundaries(r)) {
    const auto sets = sets_of(r, boundary);
    const IdentifiedSet* paper_radius = at_paper_radius(r, boundary);
    out << "\n## " << boundary << "\n\n| parameter | Table 1 |";
    for (const IdentifiedSet* s : sets) out << " R = " << num(s->grain_radius, "{:g}") << " m |";
    out << " R = 0.05 m vs Table 1 |\n|---|---|";
    for (std::size_t i = 0; i < sets.size(); ++i) out << "---|";
    out << "---|\n";
    for (const Parameter& p : table1_parameters()) {
      out << "| " << p.name << " | " << num(p.paper, p.format) << " |";
      for (const IdentifiedSet* s : sets) out << " " << num(p.value(*s), p.format) << " |";
      const double relative = paper_radius && std::isfinite(p.paper) ? p.value(*paper_radius) / p.paper - 1.0 : nan;
      out << " " << num(100.0 * relative, "{:+.1f} %") << " |\n";
    }
    const auto& s = spread[boundary];
    out << "\nAcross the " << s["radii"].get<int>() << " radii: relative spread (max − min)/mean of ν "
        << num(s["nu"].get<double>(), "{:.1e}") << ", of N " << num(s["N"].get<double>(), "{:.1e}") << ", of l/R "
        << num(s["l_over_R"].get<double>(), "{:.1e}")
        << " (the RVEs are scaled copies: ν and N do not depend on R, l is proportional to R).\n";
  }
  if (!r.readings.empty()) {
    const Table1Constants t = paper_table1();
    out << "\n## Readings of Table 1 (R = 0.05 m)\n\nThe RVE of the paper's grain radius identified under every "
           "boundary mode, couple-stress form and curvature map of `"
        << r.config.table1_readings.string()
        << "` (in memory, not stored in the database; docs/identification.md §4); ratio to Table 1 in brackets.\n\n"
        << "| reading | μ (μ*) [Pa] | κ [Pa] | γ [N] | ν | N | l/R | isotropic fit residual |\n"
        << "|---|---|---|---|---|---|---|---|\n"
        << "| Table 1 | " << num(t.mu_star, "{:.4e}") << " | " << num(t.kappa, "{:.4e}") << " | "
        << num(t.gamma, "{:.4e}") << " | " << num(t.nu, "{:.4f}") << " | " << num(t.N, "{:.4f}") << " | "
        << num(t.l / paper_fig6_grain_radius, "{:.4f}") << " | – |\n";
    for (const Table1Reading& reading : r.readings) {
      if (!reading.converged) {
        out << "| " << reading.label() << " | not converged: " << reading.reason << " | | | | | | |\n";
        continue;
      }
      const auto cell = [](double v, double paper, const char* format) {
        return num(v, format) + " (" + num(v / paper, "{:.3f}") + ")";
      };
      out << "| " << reading.label() << " | " << cell(reading.isotropic.mu, t.mu_star, "{:.4e}") << " | "
          << cell(reading.isotropic.kappa, t.kappa, "{:.4e}") << " | "
          << cell(reading.isotropic.gamma, t.gamma, "{:.4e}") << " | " << cell(reading.engineering.nu, t.nu, "{:.4f}")
          << " | " << cell(reading.engineering.N, t.N, "{:.4f}") << " | "
          << cell(reading.l_over_R, t.l / paper_fig6_grain_radius, "{:.4f}") << " | "
          << num(reading.fit_residual, "{:.3f}") << " |\n";
    }
  }
  out.commit();
}

void write_kc_csv(const StudyResult& r, const std::filesystem::path& path) {
  AtomicOfstream out(path);
  out << "mode,R,l,r_over_l,nu,N,Kc,Kc_closed_form,iterations,wall_seconds,boundary,converged,case\n";
  for (const KcRow& row : r.rows)
    out << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g},{:.17g},{},{:.17g},{},{:.6f},{},{},{}\n", row.mode,
                       row.grain_radius, row.l, row.r_over_l, row.nu, row.N,
                       std::isfinite(row.Kc) ? fmt::format("{:.17g}", row.Kc) : std::string("nan"), row.Kc_closed_form,
                       row.iterations, row.wall_seconds, row.boundary, row.converged ? "true" : "false",
                       row.case_label);
  out.commit();
}

// The closed form as a curve over r/l for the fitted nu and N of each boundary mode (equal
// for every radius up to the spread of table1.md: the first radius's are used) and Table 1's.
void write_closed_form_curve(const StudyResult& r, const std::filesystem::path& path) {
  AtomicOfstream out(path);
  out << "set,nu,N,r_over_l,Kc_closed_form\n";
  std::vector<std::pair<std::string, EngineeringConstants>> sets;
  for (const std::string& b : identified_boundaries(r)) sets.emplace_back(b, sets_of(r, b).front()->moduli.engineering);
  sets.emplace_back("table1", to_engineering(to_eringen(paper_table1())));
  constexpr int points = 241;  // r/l from 1e-2 to 1e4, 40 per decade
  for (const auto& [name, e] : sets)
    for (int i = 0; i < points; ++i) {
      const double r_over_l = std::pow(10.0, -2.0 + 6.0 * i / (points - 1));
      EngineeringConstants scaled = e;
      scaled.l = r.config.hole_radius / r_over_l;
      out << fmt::format("{},{:.17g},{:.17g},{:.17g},{:.17g}\n", name, e.nu, e.N, r_over_l,
                         study_kc_closed_form(scaled, r.config.hole_radius));
    }
  out.commit();
}

std::string link(const std::string& target) { return "[" + target + "](" + target + ")"; }

// Every scalar probe of the problem but Kc (the table above), per case and mode.
void write_probe_table(const StudyResult& r, std::ostream& out) {
  std::set<std::string> columns;
  for (const KcRow& row : r.rows)
    for (const auto& [column, value] : row.probe_values.items())
      if (column != "Kc") columns.insert(column);
  if (columns.empty()) return;
  out << "\n## Probes\n\nThe problem's other probes (summary.json's `probes`; each case's report.md):\n\n"
      << "| case | mode |";
  for (const std::string& column : columns) out << ' ' << column << " |";
  out << "\n|---|---|";
  for (std::size_t i = 0; i < columns.size(); ++i) out << "---|";
  out << '\n';
  for (const KcRow& row : r.rows) {
    out << "| " << row.case_label << " | " << row.mode << " |";
    for (const std::string& column : columns) {
      const nlohmann::json v = row.probe_values.value(column, nlohmann::json());
      out << ' ' << (v.is_number() ? num(v.get<double>(), "{:.6g}") : std::string("–")) << " |";
    }
    out << '\n';
  }
}

// The DNS's probe columns: the study's sections in their order, then the others sorted.
std::vector<std::string> dns_columns(const StudyResult& r) {
  std::set<std::string> all;
  for (const KcRow& row : r.rows)
    if (row.mode == "dns")
      for (const auto& [column, value] : row.probe_values.items())
        if (value.is_number()) all.insert(column);
  std::vector<std::string> out;
  for (const StudySection& s : r.config.sections)
    if (all.erase(s.name)) out.push_back(s.name);
  out.insert(out.end(), all.begin(), all.end());
  return out;
}

std::vector<double> case_radii(const StudyResult& r) {
  std::vector<double> out;
  for (const StudyCase& sc : r.cases)
    if (std::find(out.begin(), out.end(), sc.grain_radius) == out.end()) out.push_back(sc.grain_radius);
  return out;
}

const StudyCase* find_case(const StudyResult& r, double R, const std::string& boundary, const std::string& hole) {
  for (const StudyCase& sc : r.cases)
    if (sc.grain_radius == R && sc.boundary == boundary && sc.hole == hole) return &sc;
  return nullptr;
}

double probe_of(const StudyResult& r, const StudyCase* sc, const std::string& mode, const std::string& column) {
  if (!sc) return nan;
  const KcRow* row = find_row(r, sc->label, mode);
  if (!row || !row->converged) return nan;
  const nlohmann::json v = row->probe_values.value(column, nlohmann::json());
  return v.is_number() ? v.get<double>() : nan;
}

// The DNS of the case (R, hole): every boundary's case runs the same DNS; the first one's.
double dns_probe(const StudyResult& r, double R, const std::string& hole, const std::string& column) {
  for (const std::string& b : r.config.boundaries)
    if (const StudyCase* sc = find_case(r, R, b, hole)) return probe_of(r, sc, "dns", column);
  return nan;
}

// probes_vs_R.csv: one row per case, mode and DNS probe column, beside the DNS's value.
void write_probes_csv(const StudyResult& r, const std::filesystem::path& path) {
  AtomicOfstream out(path);
  out << "hole,R,boundary,mode,l,sections_from,probe,value,dns,relative\n";
  const std::vector<std::string> columns = dns_columns(r);
  for (const StudyCase& sc : r.cases)
    for (const std::string& mode : r.config.modes) {
      const KcRow* row = find_row(r, sc.label, mode);
      for (const std::string& column : columns) {
        const double v = probe_of(r, &sc, mode, column), d = probe_of(r, &sc, "dns", column);
        out << fmt::format("{},{:.17g},{},{},{:.17g},{:.17g},{},{:.17g},{:.17g},{:.17g}\n",
                           sc.hole.empty() ? "plate" : sc.hole, sc.grain_radius, sc.boundary, mode,
                           row ? row->l : nan, sc.hole_top, column, v, d, (v - d) / d);
      }
    }
  out.commit();
}

// Per DNS probe and mesh: R rows, the DNS beside every continuum mode and boundary (value
// and relative difference to the DNS), and the identified l of each boundary.
void write_dns_tables_md(const StudyResult& r, std::ostream& out) {
  const StudyConfig& c = r.config;
  const std::vector<std::string> columns = dns_columns(r);
  const std::vector<double> radii = case_radii(r);
  std::vector<std::string> continua;
  for (const std::string& m : c.modes)
    if (m != "dns") continua.push_back(m);
  out << "\n## The DNS against the continua\n\nThe grain-by-grain plate of the same lattice and law at each R "
         "(compare's dns mode, docs/fem/compare_study.md §1.1) beside every continuum mode and RVE boundary; each "
         "cell is the value and (in brackets) its difference relative to the DNS. The study's sections run on x = 0 "
         "from `from` (the stepped outline's top face, or on the circular hole the first cell face at or above r) "
         "over their cells or width: the DNS measures the same segment. Data: "
      << link("probes_vs_R.csv") << (c.probes_plot_script.empty() ? "" : "; plot: ![probes against R](probes_vs_R.png)")
      << ".\n\nIdentified l [m] (l/R) per boundary: the isotropic fit's, the same for the full lookup "
         "(whose D carries its couple-stress block):\n\n| R [m] |";
  for (const std::string& b : c.boundaries) out << ' ' << b << " |";
  out << "\n|---|";
  for (std::size_t i = 0; i < c.boundaries.size(); ++i) out << "---|";
  out << '\n';
  for (double R : radii) {
    out << "| " << num(R, "{:g}") << " |";
    for (const std::string& b : c.boundaries) {
      const auto s = std::find_if(r.identified.begin(), r.identified.end(), [&](const IdentifiedSet& x) {
        return x.grain_radius == R && x.moduli.boundary == b;
      });
      out << ' '
          << (s == r.identified.end() ? std::string("–")
                                      : num(s->moduli.engineering.l, "{:.4g}") + " (" +
                                            num(s->moduli.engineering.l / R, "{:.3g}") + ")")
          << " |";
    }
    out << '\n';
  }
  for (const std::string& column : columns)
    for (const StudyMesh& mesh : c.meshes) {
      // A window's components (<name>.sigma..) are in probes_vs_R.csv; its value (sigma11) is here.
      if (const auto dot = column.rfind('.'); dot != std::string::npos && column.compare(dot + 1, 5, "sigma") == 0)
        continue;
      out << "\n### " << column << (mesh.label.empty() ? "" : " — " + mesh.label + " hole") << "\n\n| R [m] | from [m] | DNS |";
      for (const std::string& b : c.boundaries)
        for (const std::string& m : continua) out << ' ' << m << " " << b << " |";
      out << "\n|---|---|---|";
      for (std::size_t i = 0; i < c.boundaries.size() * continua.size(); ++i) out << "---|";
      out << '\n';
      for (double R : radii) {
        const double dns = dns_probe(r, R, mesh.label, column);
        const StudyCase* first = find_case(r, R, c.boundaries.front(), mesh.label);
        out << "| " << num(R, "{:g}") << " | " << (first ? num(first->hole_top, "{:g}") : "–") << " | "
            << num(dns, "{:.6g}") << " |";
        for (const std::string& b : c.boundaries)
          for (const std::string& m : continua) {
            const double v = probe_of(r, find_case(r, R, b, mesh.label), m, column);
            out << ' ' << num(v, "{:.6g}") << " (" << num(100.0 * (v - dns) / dns, "{:+.2f}") << " %) |";
          }
        out << '\n';
      }
    }
}

/// The title, the outputs and the stages with their wall times.
void write_stages_md(const StudyResult& r, std::ostream& out) {
  const StudyConfig& c = r.config;
  const StudyTimings& t = r.timings;
  out << "# Study " << c.name << ": the paper's Table 1 and Fig. 6\n\n"
      << "Config `" << c.file << "`; database `" << c.database.string()
      << "`; hole radius r = " << num(c.hole_radius, "{:g}")
      << " m; every case converged: " << (r.converged() ? "yes" : "**no**") << ".\n\n"
      << "Outputs: " << link("table1.md") << " (" << link("table1.json") << "), " << link("kc_vs_rl.csv") << ", "
      << link("kc_closed_form.csv") << ", " << link("study.json")
      << ", and the plot:\n\n![Kc against r/l](kc_vs_rl.png)\n\n";

  const long long live_runs = static_cast<long long>(
      std::count_if(r.rows.begin(), r.rows.end(), [](const KcRow& row) { return row.mode == "dem"; }));
  const long long dns_runs = static_cast<long long>(
      std::count_if(r.rows.begin(), r.rows.end(), [](const KcRow& row) { return row.mode == "dns"; }));
  const long long lookup_runs = static_cast<long long>(r.rows.size()) - live_runs - dns_runs;
  out << "## Stages\n\n| stage | what | wall [s] |\n|---|---|---|\n"
      << "| generation | " << r.rves << " RVE(s) from `" << c.generator.string() << "` into `rves.h5` ("
      << (r.rve_file_reused ? "reused: same content keys" : "written") << ") | " << num(t.generation, "{:.2f}")
      << " |\n"
      << "| identification | " << r.jobs_total << " job(s) of `" << c.campaign.string() << "`: **" << r.jobs_run
      << " computed, " << r.jobs_reused << " reused** from the database | " << num(t.identification, "{:.2f}") << " |\n"
      << "| lookup FEM | " << lookup_runs << " run(s): " << r.cases.size() << " case(s) × the database mode(s) | "
      << num(t.lookup_fem, "{:.2f}") << " |\n"
      << "| live FEM | " << live_runs << " run(s), an RVE at every Gauss point | " << num(t.live_fem, "{:.2f}")
      << " |\n"
      << "| DNS | " << std::count_if(r.rows.begin(), r.rows.end(), [](const KcRow& row) { return row.mode == "dns"; })
      << " run(s), the grain-by-grain plate of each case | " << num(t.dns, "{:.2f}") << " |\n"
      << "| outputs | tables, CSV, plot | " << num(t.outputs, "{:.2f}") << " |\n"
      << "| total | | " << num(t.total, "{:.1f}") << " |\n\n";
}

/// The ensembles' moduli: mean ± the 95 % confidence half-width of the mean per boundary.
void write_ensembles_md(const StudyResult& r, std::ostream& out) {
  if (r.ensembles.empty()) return;
  out << "## Ensembles\n\nThe RVEs of one generator config that differ by their seed only are realizations of "
         "one ensemble (database/ensemble_moduli.hpp, as `rvedb moduli --ensemble`): per modulus the mean over "
         "the realizations, the sample standard deviation and the 95 % confidence interval of the mean "
         "(t(0.975, n − 1) s / √n). Every realization is also a case below.\n";
  for (const nlohmann::json& e : r.ensembles) {
    out << "\n### Ensemble " << e["ensemble"].get<std::string>().substr(0, 12) << ", " << e["boundary"].get<std::string>()
        << " boundary: " << e["realizations"].get<std::size_t>() << " realizations"
        << (e["missing"].get<std::size_t>() > 0 ? fmt::format(" ({} without this identification)",
                                                               e["missing"].get<std::size_t>())
                                                 : std::string())
        << "\n\n| modulus | n | mean ± 95 % CI | standard deviation | CI / mean |\n|---|---|---|---|---|\n";
    for (const nlohmann::json& m : e["moduli"]) {
      const auto number = [](const nlohmann::json& v) { return v.is_number() ? v.get<double>() : nan; };
      const double mean = number(m["mean"]), half = number(m["half_width_95"]);
      out << "| " << m["name"].get<std::string>() << " | " << m["count"].get<std::size_t>() << " | "
          << num(mean, "{:.5g}") << " ± " << num(half, "{:.2g}") << " | " << num(number(m["standard_deviation"]), "{:.3g}")
          << " | " << num(100.0 * std::abs(half / mean), "{:.2f}") << " % |\n";
    }
  }
  out << '\n';
}

/// Per boundary mode, Kc of every mode against r/l beside the closed form, and the gaps.
void write_kc_table_md(const StudyResult& r, std::ostream& out) {
  const StudyConfig& c = r.config;
  const std::string reference = c.modes.front();
  out << "## Kc against r/l\n\nKc = max σ11 / P at the hole (nodal value at the top of the hole, "
         "docs/fem/formulation_mesh_solvers.md §4), on the problem's plate; the closed form is the infinite plate's "
         "for the "
         "identified isotropic set (fem_driver/problems/hole_closed_form.hpp). This plate's half-width is "
      << num(c.half_width / c.hole_radius, "{:.4g}")
      << " r; at 10 r (the paper's 1 m plate) the finite width alone adds +0.05 … +0.09 to an isotropic Kc, at "
         "200 r less than 0.05 % (docs/fem/formulation_mesh_solvers.md §8.3), so `iso − closed` is that plus the mesh "
         "error; "
         "`full − iso` is the cubic anisotropy of the lattice (the isotropic fit misses "
         "its shear asymmetry); `full − dem` is lookup against live (same linear response: round-off and solver "
         "tolerance). σ L2 is the area-weighted relative difference of the in-plane stress against `"
      << reference << "` (compare's norms, each case's report.md).\n";
  for (const std::string& boundary : c.boundaries) {
    out << "\n### " << boundary << " RVE boundary\n\n"
        << "| R [m] | l [m] | r/l | ν | N | closed form | Kc dem | Kc full | Kc iso | iso − closed | full − iso | "
           "full − dem | σ L2 full vs "
        << reference << " | σ L2 iso vs " << reference << " | fields |\n"
        << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const StudyCase& sc : r.cases) {
      if (sc.boundary != boundary) continue;
      const KcRow& any = *find_row(r, sc.label, c.modes.front());
      const double dem = kc_of(r, sc.label, "dem"), full = kc_of(r, sc.label, "database_full"),
                   iso = kc_of(r, sc.label, "database_isotropic");
      const auto sigma_l2 = [&](const char* mode) {
        const nlohmann::json& d = sc.report.value("differences", nlohmann::json::object());
        return d.contains(mode) && d[mode].is_object() ? d[mode]["sigma"]["L2"].get<double>() : nan;
      };
      out << "| " << num(sc.grain_radius, "{:g}") << (sc.hole.empty() ? "" : " " + sc.hole) << " | "
          << num(any.l, "{:.4e}") << " | "
          << num(any.r_over_l, "{:.4g}") << " | " << num(any.nu, "{:.4f}") << " | " << num(any.N, "{:.4f}") << " | "
          << num(any.Kc_closed_form, "{:.4f}") << " | " << num(dem, "{:.4f}") << " | " << num(full, "{:.4f}") << " | "
          << num(iso, "{:.4f}") << " | " << num(iso - any.Kc_closed_form, "{:+.4f}") << " | "
          << num(full - iso, "{:+.4f}") << " | " << num(full - dem, "{:+.1e}") << " | "
          << num(sigma_l2("database_full"), "{:.1e}") << " | " << num(sigma_l2("database_isotropic"), "{:.1e}") << " | "
          << link("cases/" + sc.label + "/report.md");
      for (const std::string& mode : c.modes)
        if (mode != "dns") out << ", [" << mode << "](cases/" << sc.label << "/" << mode << "/solution.pvd)";
      out << (sc.converged ? "" : " **not converged: " + sc.failure + "**") << " |\n";
    }
  }
}

/// Every gap, in numbers (extremes over the radii).
void write_gaps_md(const StudyResult& r, std::ostream& out) {
  const StudyConfig& c = r.config;
  const auto has_mode = [&](const char* m) { return std::find(c.modes.begin(), c.modes.end(), m) != c.modes.end(); };

  out << "\n## Gaps\n\n";
  for (const std::string& boundary : c.boundaries) {
    double max_live = 0.0, min_aniso = INFINITY, max_aniso = -INFINITY, min_excess = INFINITY, max_excess = -INFINITY;
    for (const StudyCase& sc : r.cases) {
      if (sc.boundary != boundary) continue;
      const double dem = kc_of(r, sc.label, "dem"), full = kc_of(r, sc.label, "database_full"),
                   iso = kc_of(r, sc.label, "database_isotropic");
      const double closed = find_row(r, sc.label, c.modes.front())->Kc_closed_form;
      if (std::isfinite(dem) && std::isfinite(full)) max_live = std::max(max_live, std::abs(full - dem));
      if (std::isfinite(full) && std::isfinite(iso)) {
        min_aniso = std::min(min_aniso, full - iso);
        max_aniso = std::max(max_aniso, full - iso);
      }
      if (std::isfinite(iso)) {
        min_excess = std::min(min_excess, iso - closed);
        max_excess = std::max(max_excess, iso - closed);
      }
    }
    out << "- **" << boundary << "**: ";
    if (has_mode("database_isotropic"))
      out << "isotropic lookup − closed form " << num(min_excess, "{:+.4f}") << " … " << num(max_excess, "{:+.4f}")
          << " (finite plate + mesh); ";
    if (has_mode("database_full") && has_mode("database_isotropic"))
      out << "full D − isotropic " << num(min_aniso, "{:+.4f}") << " … " << num(max_aniso, "{:+.4f}")
          << " (anisotropy); ";
    if (has_mode("database_full") && has_mode("dem")) out << "|lookup full − live| ≤ " << num(max_live, "{:.1e}");
    out << ".\n";
  }
}

/// Our Kc and moduli at the paper's grain radius against its Fig. 6 and Table 1.
void write_paper_comparison_md(const StudyResult& r, std::ostream& out) {
  const StudyConfig& c = r.config;
  const Table1Constants paper = paper_table1();
  out << "- **Ours vs the paper** (Kc ≈ " << num(paper_fig6_kc, "{:g}")
      << " at R = 0.05 m, Table 1 l = " << num(paper.l, "{:g}")
      << " m, r/l = " << num(c.hole_radius / paper.l, "{:.3g}") << "): ";
  bool any_paper_radius = false;
  for (const std::string& boundary : c.boundaries) {
    const IdentifiedSet* s = at_paper_radius(r, boundary);
    if (!s) continue;
    any_paper_radius = true;
    const std::string& hole = c.meshes.front().label;
    const std::string label = fmt::format("R{:g}_{}{}", s->grain_radius, boundary, hole.empty() ? "" : "_" + hole);
    for (const std::string& mode : c.modes)
      out << boundary << " " << mode << " " << num(kc_of(r, label, mode), "{:.4f}") << " ("
          << num(kc_of(r, label, mode) - paper_fig6_kc, "{:+.3f}") << "), ";
    out << boundary << " N " << num(s->moduli.engineering.N, "{:.4f}") << " vs " << num(paper.N, "{:g}") << ", l/R "
        << num(s->moduli.l_over_R, "{:.3f}") << " vs " << num(paper.l / paper_fig6_grain_radius, "{:.3f}") << "; ";
  }
  if (!any_paper_radius) out << "(the study has no RVE of grain radius 0.05 m); ";
  out << "Table 1's own closed form at r/l = " << num(c.hole_radius / paper.l, "{:.3g}") << " is "
      << num(hole_kc_closed_form(to_engineering(to_eringen(paper)), c.hole_radius), "{:.4f}")
      << " (infinite plate). The parameter-by-parameter comparison is in " << link("table1.md") << ".\n"
      << "- **Classical limit**: Kc → 3 as r/l grows (the closed form's x = rN/l → ∞); the smallest grains give "
         "the largest r/l.\n";
}

void write_report_md(const StudyResult& r, const std::filesystem::path& path) {
  AtomicOfstream out(path);
  write_stages_md(r, out);
  write_ensembles_md(r, out);
  write_kc_table_md(r, out);
  if (r.config.dns)
    write_dns_tables_md(r, out);
  else
    write_probe_table(r, out);
  write_gaps_md(r, out);
  write_paper_comparison_md(r, out);
  out.commit();
}

}  // namespace

double study_kc_closed_form(const EngineeringConstants& e, double hole_radius) {
  // kappa = 0 (a periodic cell's fit, N = 0 or unset): the rotation decouples and the stress
  // is the classical one, Kirsch's Kc = 3.
  if (!(e.N > 0.0)) return 3.0;
  return hole_kc_closed_form(e, hole_radius);
}

nlohmann::json scaling_spread(const StudyResult& r) {
  nlohmann::json out = nlohmann::json::object();
  for (const std::string& b : identified_boundaries(r)) {
    std::vector<double> nu, N, l_over_R;
    for (const IdentifiedSet* s : sets_of(r, b)) {
      nu.push_back(s->moduli.engineering.nu);
      N.push_back(s->moduli.engineering.N);
      l_over_R.push_back(s->moduli.engineering.l / s->grain_radius);
    }
    out[b] = {{"nu", spread(nu)}, {"N", spread(N)}, {"l_over_R", spread(l_over_R)}, {"radii", nu.size()}};
  }
  return out;
}

nlohmann::json table1_json(const StudyResult& r) {
  const Table1Constants t = paper_table1();
  nlohmann::json j;
  j["paper_table1"] = {{"E_m", t.E_m},
                       {"nu", t.nu},
                       {"G_m", t.G_m},
                       {"mu_star", t.mu_star},
                       {"kappa", t.kappa},
                       {"gamma", t.gamma},
                       {"N", t.N},
                       {"l", t.l},
                       {"R", paper_fig6_grain_radius},
                       {"l_over_R", t.l / paper_fig6_grain_radius}};
  j["identified"] = nlohmann::json::array();
  for (const IdentifiedSet& s : r.identified) j["identified"].push_back(set_json(s));
  j["spread_over_radii"] = scaling_spread(r);
  j["readings"] = nlohmann::json::array();
  for (const Table1Reading& reading : r.readings)
    j["readings"].push_back({{"R", paper_fig6_grain_radius},
                             {"boundary", reading.boundary},
                             {"couple_stress_form", reading.couple_stress_form},
                             {"curvature_map", reading.curvature_map},
                             {"converged", reading.converged},
                             {"reason", reading.reason},
                             {"lambda", reading.isotropic.lambda},
                             {"mu", reading.isotropic.mu},
                             {"kappa", reading.isotropic.kappa},
                             {"gamma", reading.isotropic.gamma},
                             {"nu", reading.engineering.nu},
                             {"N", reading.engineering.N},
                             {"l", reading.engineering.l},
                             {"G", reading.G},
                             {"l_over_R", reading.l_over_R},
                             {"fit_residual", reading.fit_residual}});
  j["D_order"] = "gamma11 gamma22 gamma12 gamma21 kappa31 kappa32";
  return j;
}

void write_study_outputs(const StudyResult& r, const std::filesystem::path& dir) {
  write_json_file(dir / "table1.json", table1_json(r));
  write_table1_md(r, dir / "table1.md");
  write_kc_csv(r, dir / "kc_vs_rl.csv");
  write_closed_form_curve(r, dir / "kc_closed_form.csv");
  if (r.config.dns) {
    write_probes_csv(r, dir / "probes_vs_R.csv");
    if (!r.config.probes_plot_script.empty())
      run_python_script(r.config.python, r.config.probes_plot_script,
                        {"--rows", (dir / "probes_vs_R.csv").string(), "--title", r.config.name, "--out",
                         (dir / "probes_vs_R.png").string()});
  }
  const Table1Constants paper = paper_table1();
  run_python_script(r.config.python, r.config.plot_script,
                    {"--rows", (dir / "kc_vs_rl.csv").string(), "--curves", (dir / "kc_closed_form.csv").string(),
                     "--paper-r-over-l", fmt::format("{:.17g}", r.config.hole_radius / paper.l), "--paper-kc",
                     fmt::format("{:.17g}", paper_fig6_kc), "--title", r.config.name, "--out",
                     (dir / "kc_vs_rl.png").string()});
}

void write_study_report(const StudyResult& r, const std::filesystem::path& dir) {
  write_json_file(dir / "study.json", r.to_json());
  write_report_md(r, dir / "report.md");
}

bool is_study_output(const std::string& name) {
  static const std::set<std::string, std::less<>> names = {"study.json",   "report.md",    "table1.json",
                                                           "table1.md",    "kc_vs_rl.csv", "kc_closed_form.csv",
                                                           "kc_vs_rl.png", "cases",        "probes_vs_R.csv",
                                                           "probes_vs_R.png"};
  return names.contains(name);
}

}  // namespace polargrain::fem_driver
