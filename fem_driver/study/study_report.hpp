#pragma once
// The outputs of `fem_driver study` (docs/fem/compare_study.md §5), in the study folder:
//   table1.json, table1.md   identified sets per grain radius and boundary mode beside the
//                            paper's Table 1 (core's paper_table1), and how exactly nu, N
//                            and l/R repeat across the radii
//   kc_vs_rl.csv             mode,R,l,r_over_l,nu,N,Kc,Kc_closed_form,iterations,
//                            wall_seconds,boundary,converged,case (one row per case and mode)
//   kc_closed_form.csv       the closed form against r/l for each identified set and Table 1
//   kc_vs_rl.png             tools/plot_kc_vs_rl.py over the two CSV files
//   probes_vs_R.csv, .png    with a dns mode: every DNS probe per case and mode beside the
//                            DNS's value (plot.probes_script, e.g. tools/plot_dns_vs_continuum.py)
//   study.json, report.md    what ran, jobs computed vs reused, timings, every gap in numbers
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "fem_driver/study/study.hpp"

namespace polargrain::fem_driver {

/// The infinite plate's Kc of an identified isotropic set (hole_closed_form.hpp), 3 (Kirsch)
/// when N is 0 or unset (a periodic cell's kappa = 0: the rotation decouples).
double study_kc_closed_form(const EngineeringConstants& e, double hole_radius);

/// Relative spread (max - min) / |mean| of nu, N and l/R over the radii, per boundary mode:
/// {"relaxed": {"nu": ..., "N": ..., "l_over_R": ..., "radii": n}, ...}.
nlohmann::json scaling_spread(const StudyResult& result);

/// table1.json's content.
nlohmann::json table1_json(const StudyResult& result);

/// Writes table1.json, table1.md, kc_vs_rl.csv, kc_closed_form.csv and (with the study's
/// Python) kc_vs_rl.png into `dir` (the study's staging folder).
void write_study_outputs(const StudyResult& result, const std::filesystem::path& dir);

/// Writes study.json and report.md into `dir` (after the timings are complete).
void write_study_report(const StudyResult& result, const std::filesystem::path& dir);

/// True for the names a study owns in its output folder (the files above and `cases/`):
/// what a successful rerun replaces. rves.h5 and a database inside the folder are kept.
bool is_study_output(const std::string& name);

}  // namespace polargrain::fem_driver
