#pragma once
// `fem_driver study CONFIG` (docs/fem/compare_study.md §5): the paper's Table 1 and Fig. 6 from
// one config, by library calls only:
//   1. generate the RVEs of `generator` (rve_generator; one per grain radius, e.g. the
//      scaled 5 x 5 cubic arrays) into <output.dir>/rves.h5 (kept when it already holds
//      exactly these content keys);
//   2. identify them with the jobs of `campaign` (rve_sampler's campaign runner) into
//      `database` (jobs already stored are reused, so a rerun computes none);
//   3. for every RVE, boundary mode and mesh, solve the hole problem in each mode (fem_driver
//      compare: live DEM, database full D, database isotropic fit, the grain-by-grain DNS of
//      the same specimen at the RVE's R) into <output.dir>/cases/<R..._boundary[_mesh]>/;
//   4. write table1.json / table1.md, kc_vs_rl.csv, kc_closed_form.csv, kc_vs_rl.png (via
//      tools/plot_kc_vs_rl.py), with a dns mode probes_vs_R.csv / .png, study.json and
//      report.md (fem_driver/study/study_report.hpp; ensembles of realizations with their
//      moduli's mean and 95 % confidence interval).
// One progress line per stage and per case (spdlog, info level).
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "database/records.hpp"
#include "fem_driver/study/study_config.hpp"
#include "fem_driver/study/table1_readings.hpp"

namespace polargrain::fem_driver {

/// The identified moduli of one RVE under one boundary mode.
struct IdentifiedSet {
  std::string rve_key;
  double grain_radius = 0.0;  ///< mean grain radius R [m]
  long long n_particles = 0;
  database::ModuliRecord moduli;
};

/// One hole-problem solve: one RVE, one boundary mode, one constitutive mode.
struct KcRow {
  std::string mode;      ///< dem | database_full | database_isotropic | dns
  std::string boundary;  ///< relaxed | affine | periodic
  std::string case_label;
  std::string hole{};  ///< the mesh's label in `meshes` (empty for problem.mesh)
  double grain_radius = 0.0;    ///< R [m]
  double l = 0.0;               ///< identified isotropic l [m]
  double r_over_l = 0.0;        ///< hole radius / l
  double nu = 0.0, N = 0.0;     ///< identified isotropic nu, N
  double Kc = 0.0;              ///< NaN when not converged
  double Kc_closed_form = 0.0;  ///< infinite plate, the identified isotropic set
  int iterations = 0;
  double wall_seconds = 0.0;
  bool converged = false;
  /// Every scalar probe of the solve by column (compare's probe_values; Kc among them when
  /// the problem's probe named Kc has a value).
  nlohmann::json probe_values = nlohmann::json::object();
};

/// One case: an RVE and a boundary mode, every constitutive mode (a `fem_driver compare` run).
struct StudyCase {
  std::string label;  ///< folder name under cases/, e.g. "R0.05_relaxed" ("R0.01_periodic_stepped" with meshes)
  std::string rve_key;
  std::string boundary;
  std::string hole;       ///< the mesh's label in `meshes` (empty for problem.mesh)
  double hole_top = 0.0;  ///< where the study's sections start [m] (StudySection)
  double grain_radius = 0.0;
  bool converged = false;
  std::string failure;    ///< why not, when not
  nlohmann::json report;  ///< the comparison's report.json (null when it did not run)
  double wall_seconds = 0.0;
};

struct StudyTimings {
  double generation = 0.0, identification = 0.0, lookup_fem = 0.0, live_fem = 0.0, dns = 0.0, outputs = 0.0,
         total = 0.0;
};

struct StudyResult {
  StudyConfig config;
  std::vector<IdentifiedSet> identified;  ///< RVE-major (generator order), relaxed before affine
  std::vector<Table1Reading> readings;    ///< of the RVE of the paper's grain radius (table1_readings)
  std::vector<StudyCase> cases;           ///< RVE-major, in the order of config.boundaries, then meshes
  std::vector<KcRow> rows;                ///< case-major, in the order of config.modes
  /// Per ensemble of the study's RVEs with two realizations or more (a generator sweeping
  /// packing.seed, as a campaign's `realizations` does) and boundary: {"ensemble", "boundary",
  /// "realizations", "moduli": [{"name", "count", "mean", "standard_deviation", "half_width_95"}]}
  /// (database/ensemble_moduli.hpp: the isotropic fit's and the cubic constants).
  nlohmann::json ensembles = nlohmann::json::array();
  long long rves = 0;
  bool rve_file_reused = false;
  long long jobs_total = 0, jobs_run = 0, jobs_reused = 0;
  StudyTimings timings;
  bool converged() const;
  /// study.json's content.
  nlohmann::json to_json() const;
};

/// Runs the study and writes its outputs. Throws polargrain::Error on bad input (before
/// anything runs: config, problem, Python with matplotlib), on a failed identification job,
/// and -- after writing every output -- when a case did not converge.
StudyResult run_study(const ConfigDocument& doc);

}  // namespace polargrain::fem_driver
