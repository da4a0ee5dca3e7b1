// rve_sampler end to end: the example campaigns run; a rerun runs zero jobs; two campaigns
// that share jobs share their results; a job that does not converge is recorded failed and
// the campaign goes on; bad input is one line and exit status 1. The catalog is read with
// Python's sqlite3 (a reader other than our code) where it matters.
#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <sstream>
#include <vector>

#include "cli_support.hpp"
#include "database/database.hpp"
#include "dem/solvers/quasi_static_solver.hpp"

namespace polargrain::rve_sampler {
namespace {

using namespace testing;

const std::string identify = quoted((campaign_dir / "identify_cubic_5x5.json").string());

std::string python_sql(const fs::path& database, const std::string& query) {
  const fs::path script = database.parent_path() / "query.py";
  write_file(script, "import sqlite3, sys\nc = sqlite3.connect('file:' + sys.argv[1] + '?mode=ro', uri=True)\n"
                     "for row in c.execute(sys.argv[2]): print('|'.join(str(v) for v in row))\n");
  return run_shell(database.parent_path(), "/usr/bin/python3 " + quoted(script.string()) + " " +
                                               quoted((database / "catalog.sqlite").string()) + " " + quoted(query))
      .output;
}

TEST(CampaignCli, IdentifyCubicRunsBothBoundariesAndARerunRunsNothing) {
  const fs::path dir = fresh_directory("identify");
  const fs::path db = dir / "db";
  const Result first = run_sampler(dir, identify + " --set database=" + quoted(db.string()));
  ASSERT_EQ(first.status, 0) << first.errors;
  const auto summary = summary_of(db);
  EXPECT_EQ(summary["jobs_total"], 2);
  EXPECT_EQ(summary["jobs_run"], 2);
  EXPECT_EQ(summary["jobs_reused"], 0);
  EXPECT_EQ(summary["jobs_failed"], 0);
  EXPECT_EQ(summary["kinds"]["perturbation"]["run"], 2);
  EXPECT_GT(summary["wall_seconds"].get<double>(), 0.0);
  EXPECT_EQ(python_sql(db, "select kind, status, count(*) from jobs group by kind, status"), "perturbation|done|2\n");

  // The paper's RVE through the whole pipeline: the affine (no relaxation) N is Table 1's.
  database::Database read(db, database::Database::Mode::read_only);
  const auto rves = read.list_rves();
  ASSERT_EQ(rves.size(), 1u);
  EXPECT_EQ(rves[0].n_particles, 25);
  const auto affine = read.moduli(rves[0].key, "affine");
  EXPECT_NEAR(affine.engineering.N, 0.363, 0.002);
  const auto relaxed = read.moduli(rves[0].key, "relaxed");
  EXPECT_LT(relaxed.engineering.N, affine.engineering.N);

  const Result again = run_sampler(dir, identify + " --set database=" + quoted(db.string()));
  ASSERT_EQ(again.status, 0) << again.errors;
  EXPECT_EQ(summary_of(db)["jobs_run"], 0);
  EXPECT_EQ(summary_of(db)["jobs_reused"], 2);
  EXPECT_EQ(python_sql(db, "select count(*) from jobs"), "2\n");
  EXPECT_EQ(run_rvedb(dir, "verify --db " + quoted(db.string())).status, 0);
  fs::remove_all(dir);
}

// A database of an older build (its jobs under key version 2, job_key_version 3 now): a
// rerun of the campaign recomputes the stale jobs (their keys differ, nothing is reused),
// and the lookups then take the new jobs while the stale ones stay listed, as stale (the
// bug: old first-order periodic results were reused, and a bump alone made the lookups
// ambiguous).
TEST(CampaignCli, ARerunOverAnOldDatabaseRecomputesItsStaleJobs) {
  const fs::path dir = fresh_directory("stale");
  const fs::path fresh = dir / "fresh", old = dir / "old";
  ASSERT_EQ(run_sampler(dir, identify + " --set database=" + quoted(fresh.string())).status, 0);
  std::string rve_key;
  std::vector<std::string> old_keys;
  {  // the old database: the same RVE and jobs, keyed and versioned as version 2 stored them
    const database::Database source(fresh, database::Database::Mode::read_only);
    database::Database target(old, database::Database::Mode::write);
    rve_key = source.list_rves().at(0).key;
    target.store_rve(source.read_rve(rve_key));
    for (const database::JobSummary& summary : source.list_jobs()) {
      database::JobRecord job = source.read_job(summary.key);
      job.key = database::job_content_key(rve_key, job.definition, {}, 2);
      job.key_version = 2;
      target.store_job(job);
      old_keys.push_back(job.key);
    }
  }
  // The relaxed job's version 2 key is the one stored databases hold (JobKey pins).
  EXPECT_NE(std::find(old_keys.begin(), old_keys.end(),
                      "cce4620b06409ea1fd441d5e5e231fa7a39513b1ba91ac8dafa63174e0db1ee5"),
            old_keys.end());
  const Result rerun = run_sampler(dir, identify + " --set database=" + quoted(old.string()));
  ASSERT_EQ(rerun.status, 0) << rerun.errors;
  EXPECT_EQ(summary_of(old)["jobs_run"], 2);
  EXPECT_EQ(summary_of(old)["jobs_reused"], 0);
  const database::Database read(old, database::Database::Mode::read_only);
  EXPECT_EQ(read.list_jobs().size(), 4u);
  for (const char* boundary : {"relaxed", "affine"}) {
    const auto chosen = read.identification(
        rve_key, {.boundary = parse_rve_boundary(boundary, "test")});  // not "2 identifications match"
    EXPECT_EQ(chosen.key_version, job_key_version) << boundary;
    EXPECT_EQ(std::find(old_keys.begin(), old_keys.end(), chosen.job_key), old_keys.end()) << boundary;
  }
  // rvedb names the stale jobs.
  const Result shown = run_rvedb(dir, "show " + rve_key + " --db " + quoted(old.string()));
  ASSERT_EQ(shown.status, 0) << shown.errors;
  const nlohmann::json stale = nlohmann::json::parse(shown.output)["stale_job_keys"];
  ASSERT_EQ(stale.size(), 2u) << shown.output;
  for (const auto& key : stale)
    EXPECT_NE(std::find(old_keys.begin(), old_keys.end(), key.get<std::string>()), old_keys.end());
  fs::remove_all(dir);
}

// The periodic perturbation of the paper's 5x5 array through the pipeline: stored under its
// boundary name, N NULL in the catalog (gamma and l from the second-order cell, docs/dem.md
// §18), the first-order moduli those of the infinite lattice (docs/dem.md §17), `rvedb moduli
// --boundary periodic` shows them.
TEST(CampaignCli, PeriodicPerturbationOfThe5x5ArrayIsStoredAndShown) {
  const fs::path dir = fresh_directory("periodic");
  const fs::path db = dir / "db";
  const std::string config = quoted((campaign_dir / "identify_cubic_5x5_periodic.json").string());
  const Result run = run_sampler(dir, config + " --set database=" + quoted(db.string()));
  ASSERT_EQ(run.status, 0) << run.errors;
  EXPECT_EQ(summary_of(db)["jobs_run"], 3);
  EXPECT_EQ(summary_of(db)["jobs_failed"], 0);
  EXPECT_EQ(python_sql(db, "select boundary, gamma > 0, N, l > 0, l_over_R > 0 from moduli where boundary = 'periodic'"),
            "periodic|1|None|1|1\n");
  database::Database read(db, database::Database::Mode::read_only);
  const auto rves = read.list_rves();
  ASSERT_EQ(rves.size(), 1u);
  const auto periodic = read.moduli(rves[0].key, "periodic");
  const double kn = 4e9, ks = 4e8;
  EXPECT_NEAR(periodic.D(0, 0), 2 * kn + ks / std::sqrt(2.0), 1e-8 * kn);
  EXPECT_NEAR(periodic.D(0, 1), kn - ks / std::sqrt(2.0), 1e-8 * kn);
  EXPECT_NEAR(periodic.D(2, 2), kn + ks / 2, 1e-8 * kn);
  EXPECT_GT(periodic.isotropic.gamma, 0.0);
  EXPECT_TRUE(std::isnan(periodic.engineering.N));
  const auto relaxed = read.moduli(rves[0].key, "relaxed");
  EXPECT_LT(relaxed.D(0, 0), periodic.D(0, 0));
  const Result shown = run_rvedb(
      dir, "moduli --db " + quoted(db.string()) + " --rve " + rves[0].key.substr(0, 12) + " --boundary periodic");
  ASSERT_EQ(shown.status, 0) << shown.errors;
  EXPECT_NE(shown.output.find("boundary periodic"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("\nN unset"), std::string::npos) << shown.output;
  EXPECT_EQ(run_rvedb(dir, "verify --db " + quoted(db.string())).status, 0);
  fs::remove_all(dir);
}

TEST(CampaignCli, TwoCampaignsSharingJobsShareResults) {
  const fs::path dir = fresh_directory("share");
  const fs::path db = dir / "db";
  const std::string rve = R"({"generator": {"packing": {"type": "square_lattice", "radius": 0.05, "count": [4, 4]},
      "material": {"law": "cohesive_bond", "kn": 4e9, "ks": 4e8, "tensile_strength": 1e9, "shear_cohesion": 1e9, "friction": 0.5}}})";
  write_file(dir / "a.json", R"({"database": "db", "rves": [)" + rve + R"(],
      "jobs": [{"type": "perturbation", "sweep": {"delta": [1e-6, 2e-6, 4e-6]}}]})");
  // The same RVE spelled with integers and a default written out, the same jobs spelled
  // differently (one of them), plus one new job.
  write_file(
      dir / "b.json",
      R"({"database": "db", "rves": [{"generator": {"packing": {"type": "square_lattice", "radius": 0.05, "count": [4, 4]},
      "material": {"friction": 0.5, "law": "cohesive_bond", "kn": 4000000000, "ks": 400000000, "kr": 0,
                   "tensile_strength": 1000000000, "shear_cohesion": 1000000000}}}],
      "jobs": [{"type": "perturbation", "delta": 0.000002, "boundary": "relaxed", "prestrain": [0, 0, 0, 0, 0, 0]},
               {"type": "perturbation", "boundary": "affine"}]})");
  ASSERT_EQ(run_sampler(dir, "a.json").status, 0);
  EXPECT_EQ(summary_of(db)["jobs_run"], 3);
  const Result b = run_sampler(dir, "b.json");
  ASSERT_EQ(b.status, 0) << b.errors;
  EXPECT_EQ(summary_of(db)["jobs_total"], 2);
  EXPECT_EQ(summary_of(db)["jobs_reused"], 1);
  EXPECT_EQ(summary_of(db)["jobs_run"], 1);
  EXPECT_EQ(python_sql(db, "select count(*) from rves"), "1\n");
  EXPECT_EQ(python_sql(db, "select count(*) from jobs"), "4\n");
  EXPECT_EQ(python_sql(db, "select count(*) from campaigns"), "2\n");
  fs::remove_all(dir);
}

// --vtk DIR: the two path jobs write their RVE series, the perturbation job none, a rerun
// (both reused) none; a folder that cannot be made is refused in one line.
TEST(CampaignCli, VtkWritesThePathJobsRunAndNothingForReusedOnes) {
  const fs::path dir = fresh_directory("vtk");
  write_file(dir / "c.json", R"({"database": "db",
      "rves": [{"generator": {"packing": {"type": "square_lattice", "radius": 0.05, "count": [4, 4]},
        "material": {"law": "cohesive_bond", "kn": 4e9, "ks": 4e8, "tensile_strength": 1e9,
                     "shear_cohesion": 1e9, "friction": 0.5}}}],
      "jobs": [{"type": "paths", "directions": [[1, 0, 0, 0, 0, 0], [0, 0, 1, 0, 0, 0]], "amplitude": 1e-4,
                "increments": 2},
               {"type": "perturbation"}]})");
  const Result r = run_sampler(dir, "c.json --vtk pictures");
  ASSERT_EQ(r.status, 0) << r.errors;
  std::vector<fs::path> series;
  for (const auto& entry : fs::directory_iterator(dir / "pictures")) series.push_back(entry.path());
  ASSERT_EQ(series.size(), 2u);
  for (const fs::path& s : series) {
    EXPECT_EQ(s.filename().string().size(), 12u) << s;
    for (const char* name : {"step_0000_grains.vtp", "step_0002_contacts.vtp", "grains.pvd", "contacts.pvd"})
      EXPECT_TRUE(fs::exists(s / name)) << s / name;
    EXPECT_FALSE(fs::exists(s / "step_0003_grains.vtp"));
    const std::string pvd = slurp(s / "grains.pvd");
    EXPECT_NE(pvd.find(R"(timestep="2" group="" part="0" file="step_0002_grains.vtp")"), std::string::npos) << pvd;
  }
  const Result again = run_sampler(dir, "c.json --vtk pictures_again");
  ASSERT_EQ(again.status, 0) << again.errors;
  EXPECT_TRUE(fs::is_empty(dir / "pictures_again"));  // reused jobs are not run
  write_file(dir / "a_file", "x");
  const Result refused = run_sampler(dir, "c.json --vtk a_file");
  EXPECT_EQ(refused.status, 1);
  EXPECT_NE(refused.errors.find("--vtk a_file: cannot create the folder"), std::string::npos) << refused.errors;
  fs::remove_all(dir);
}

TEST(CampaignCli, AJobThatDoesNotConvergeIsRecordedFailedAndTheCampaignGoesOn) {
  const fs::path dir = fresh_directory("failed");
  // A tolerance below round-off cannot be met: the path job's solve does not converge.
  write_file(dir / "c.json", R"({"database": "db",
      "rves": [{"generator": {"packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
        "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4e9, "ks": 4e8,
                     "tensile_strength": 1e5, "shear_cohesion": 1e5, "friction": 0.5}}}],
      "jobs": [{"type": "paths", "directions": [[1, 0, 0, 0, 0, 0]], "amplitude": 1e-3, "increments": 2,
                "quasi_static": {"tolerance": 1e-30, "max_iterations": 3}},
               {"type": "perturbation"}]})");
  const Result r = run_sampler(dir, "c.json");
  EXPECT_EQ(r.status, 0) << r.errors;  // job failures are data, not a campaign error
  const auto summary = summary_of(dir / "db");
  EXPECT_EQ(summary["jobs_run"], 2);
  EXPECT_EQ(summary["jobs_failed"], 1);
  EXPECT_EQ(summary["kinds"]["paths"]["failed"], 1);
  const std::string rows = python_sql(dir / "db", "select kind, status, failure_reason from jobs order by kind");
  EXPECT_NE(rows.find("paths|failed|increment 1/2"), std::string::npos) << rows;
  EXPECT_NE(rows.find("did not converge"), std::string::npos) << rows;
  EXPECT_NE(rows.find("perturbation|done|"), std::string::npos) << rows;
  EXPECT_EQ(run_rvedb(dir, "verify --db db").status, 0);
  // A rerun reuses the stored failure (same key, same inputs); --retry-failed runs it again.
  ASSERT_EQ(run_sampler(dir, "c.json").status, 0);
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], 0);
  ASSERT_EQ(run_sampler(dir, "c.json --retry-failed").status, 0);
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], 1);
  EXPECT_EQ(summary_of(dir / "db")["jobs_failed"], 1);
  EXPECT_EQ(python_sql(dir / "db", "select count(*) from jobs"), "2\n");
  fs::remove_all(dir);
}

TEST(CampaignCli, PathsRandom400ConfigRunsReduced) {
  const fs::path dir = fresh_directory("paths400");
  const Result r = run_sampler(
      dir,
      quoted((campaign_dir / "paths_random_400.json").string()) + " --set database=" + quoted((dir / "db").string()) +
          " --set jobs.0.n_directions=2 --set jobs.0.increments=4 --set jobs.0.cycles=0 --set jobs.0.amplitude=2e-4");
  ASSERT_EQ(r.status, 0) << r.errors;
  const auto summary = summary_of(dir / "db");
  EXPECT_EQ(summary["jobs_total"], 2);
  EXPECT_EQ(summary["jobs_run"], 2);
  EXPECT_EQ(summary["threads"], 2);
  // 4 increments per path; E, S and the tangent per row, read by h5py.
  // Through the index: /jobs names each job's shard and row in the shard's paths table.
  write_file(dir / "rows.py", "import h5py, sys\nf = h5py.File(sys.argv[1], 'r')\nj = f['jobs']\n"
                              "for shard, row in zip(j['shard'], j['row']):\n  p = f[shard.decode()]['paths']\n"
                              "  n = int(p['n_rows'][row])\n  print(n, p['S'].shape[1], (n,) + p['D'].shape[1:])\n");
  const Result rows = run_shell(dir, "/usr/bin/python3 rows.py db/responses.h5");
  EXPECT_EQ(rows.output, "4 7 (4, 7, 7)\n4 7 (4, 7, 7)\n") << rows.errors;
  fs::remove_all(dir);
}

// An ensemble: "realizations": 4 makes four random packings (seeds 11..14) of one config;
// rvedb's statistics over them are checked by numpy/scipy on the values the catalog holds,
// and a rerun reuses every realization.
TEST(CampaignCli, EnsembleOfRealizationsHasStatisticsNumpyAgreesWith) {
  const fs::path dir = fresh_directory("ensemble");
  write_file(dir / "c.json", R"({"name": "ensemble", "database": "db", "threads": 2,
    "rves": [{"realizations": 4, "generator": {"packing": {"type": "random", "seed": 11, "n_grains": 40,
      "radii": {"distribution": "lognormal", "median_radius": 0.05, "sigma": 0.2},
      "target": {"porosity": 0.2}, "compaction": {"friction": 0.5}},
      "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.05, "kn": 4e9, "ks": 4e8,
                   "tensile_strength": 1e9, "shear_cohesion": 1e9, "friction": 0.5}}}],
    "jobs": [{"type": "perturbation", "boundary": "relaxed"}]})");
  const Result first = run_sampler(dir, "c.json");
  ASSERT_EQ(first.status, 0) << first.errors;
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], 4);
  const Result ensemble = run_rvedb(dir, "moduli --db db --ensemble --json");
  ASSERT_EQ(ensemble.status, 0) << ensemble.errors;
  write_file(dir / "ensemble.json", ensemble.output);
  const Result check = run_shell(
      dir, "/usr/bin/python3 " + quoted((source_dir / "tests/rve_sampler/check_ensemble_statistics.py").string()) +
               " db ensemble.json relaxed 4");
  EXPECT_EQ(check.status, 0) << check.output << check.errors;
  const nlohmann::json parsed = nlohmann::json::parse(ensemble.output);
  EXPECT_EQ(parsed[0]["seeds"], nlohmann::json::parse("[11, 12, 13, 14]"));
  // The plot and the representativeness table read that JSON (tools/, Debian's python3).
  const std::string tools = (source_dir / "tools").string();
  const Result plot = run_shell(dir, "/usr/bin/python3 " + quoted(tools + "/plot_ensemble.py") +
                                         " --ensembles relaxed=ensemble.json --moduli E nu --out e.png");
  EXPECT_EQ(plot.status, 0) << plot.errors;
  EXPECT_GT(fs::file_size(dir / "e.png"), 1000u);
  const Result report = run_shell(dir, "/usr/bin/python3 " + quoted(tools + "/representativeness_report.py") +
                                           " --ensembles relaxed=ensemble.json --moduli E --out r.md && cat r.md");
  EXPECT_EQ(report.status, 0) << report.errors;
  EXPECT_NE(report.output.find("| E | 40 | "), std::string::npos) << report.output;
  // The ensemble of one realization's key is the same ensemble; the text table names it.
  const std::string one_rve = parsed[0]["rves"][2].get<std::string>().substr(0, 12);
  const Result text = run_rvedb(dir, "moduli --db db --ensemble --rve " + one_rve);
  ASSERT_EQ(text.status, 0) << text.errors;
  EXPECT_NE(text.output.find("4 realization(s), 4 with relaxed moduli"), std::string::npos) << text.output;
  // Rerun: every realization and job reused, nothing generated anew under another key.
  const Result again = run_sampler(dir, "c.json");
  ASSERT_EQ(again.status, 0) << again.errors;
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], 0);
  EXPECT_EQ(summary_of(dir / "db")["jobs_reused"], 4);
  // No affine identification: a one-line error naming what is missing.
  const Result none = run_rvedb(dir, "moduli --db db --ensemble --boundary affine");
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.errors.find("no ensemble has affine moduli"), std::string::npos) << none.errors;
  // A lattice has no seed: realizations are refused in one line naming the key.
  write_file(dir / "lattice.json", R"({"database": "db2", "rves": [{"realizations": 2, "generator":
    {"packing": {"type": "square_lattice", "radius": 0.05, "count": [3, 3]},
     "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.05, "kn": 4e9, "ks": 4e8,
                  "tensile_strength": 1e9, "shear_cohesion": 1e9, "friction": 0.5}}}],
    "jobs": [{"type": "perturbation"}]})");
  const Result lattice = run_sampler(dir, "lattice.json");
  EXPECT_EQ(lattice.status, 1);
  EXPECT_NE(lattice.errors.find("realizations"), std::string::npos) << lattice.errors;
  EXPECT_NE(lattice.errors.find("needs a random packing"), std::string::npos) << lattice.errors;
  EXPECT_FALSE(fs::exists(dir / "db2"));
  fs::remove_all(dir);
}

// A small campaign of path and perturbation jobs on one 5 x 5 RVE (each path job stores
// rows x (7 + 7 + 49) doubles, the tangent included).
std::string small_campaign(int n_directions, int increments) {
  return R"({"name": "small", "database": "db", "threads": 2,
    "rves": [{"generator": {"packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
      "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4e9, "ks": 4e8,
                   "tensile_strength": 1e9, "shear_cohesion": 1e9, "friction": 0.5}}}],
    "quasi_static": {"tolerance": 1e-8, "max_iterations": 60},
    "jobs": [{"type": "paths", "n_directions": )" +
         std::to_string(n_directions) + R"(, "amplitude": 1e-4, "increments": )" + std::to_string(increments) +
         R"(, "cycles": 0},
             {"type": "perturbation", "sweep": {"boundary": ["relaxed", "affine"]}}]})";
}

std::vector<fs::path> files_under(const fs::path& dir, const std::string& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir / folder)) files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

// The writer does not trust a catalog row whose shard is lost: a rerun computes the jobs of
// a deleted or truncated job shard again and stores a deleted RVE shard again; verify is
// clean afterwards without gc.
TEST(CampaignCli, ARerunRecomputesWhatALostShardHeld) {
  const fs::path dir = fresh_directory("lost_shard");
  write_file(dir / "c.json", small_campaign(4, 4));
  ASSERT_EQ(run_sampler(dir, "c.json").status, 0);
  const auto jobs = files_under(dir / "db", "shards/jobs");
  const auto rves = files_under(dir / "db", "shards/rves");
  ASSERT_EQ(rves.size(), 1u);
  ASSERT_FALSE(jobs.empty());
  // The jobs each shard holds, from the catalog.
  std::map<std::string, long long> per_shard;
  std::istringstream rows(python_sql(dir / "db", "select shard, count(*) from jobs group by shard"));
  for (std::string line; std::getline(rows, line);)
    per_shard[line.substr(0, line.find('|'))] = std::stoll(line.substr(line.find('|') + 1));
  const auto relative = [&](const fs::path& p) { return fs::relative(p, dir / "db").string(); };
  long long lost = per_shard[relative(jobs.front())];
  fs::resize_file(jobs.front(), fs::file_size(jobs.front()) / 2);
  if (jobs.size() > 1) {
    lost += per_shard[relative(jobs.back())];
    fs::remove(jobs.back());
  }
  fs::remove(rves.front());
  ASSERT_NE(run_rvedb(dir, "verify --db db").status, 0);

  const Result rerun = run_sampler(dir, "c.json");
  ASSERT_EQ(rerun.status, 0) << rerun.errors;
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], lost);
  EXPECT_EQ(summary_of(dir / "db")["jobs_reused"], 6 - lost);
  const Result verify = run_rvedb(dir, "verify --db db");
  EXPECT_EQ(verify.status, 0) << verify.output << verify.errors;
  EXPECT_EQ(verify.output.find("note:"), std::string::npos) << verify.output;
  EXPECT_TRUE(fs::exists(rves.front()));
  const Result again = run_sampler(dir, "c.json");
  ASSERT_EQ(again.status, 0) << again.errors;
  EXPECT_EQ(summary_of(dir / "db")["jobs_run"], 0);
  fs::remove_all(dir);
}

// A full disk (a file size limit: writes fail with EFBIG) while the campaign stores its path
// jobs: one error line, no HDF5-DIAG dump, no temporary file left, the database verifies.
TEST(CampaignCli, AFullDiskIsOneLineAndLeavesNoTemporaries) {
  const fs::path dir = fresh_directory("full_disk");
  write_file(dir / "c.json", small_campaign(1, 4));
  ASSERT_EQ(run_sampler(dir, "c.json").status, 0);
  // 12 more path jobs of 400 rows, ~200 KB each: every shard exceeds the 200 KB limit.
  write_file(dir / "big.json", small_campaign(12, 400));
  const Result full = run_shell(dir, "bash -c \"trap '' XFSZ; ulimit -f 200; exec " +
                                         quoted((bin_dir / "rve_sampler").string()) +
                                         " big.json --no-progress --log-level warn\"");
  EXPECT_EQ(full.status, 1) << full.errors;
  EXPECT_EQ(std::count(full.errors.begin(), full.errors.end(), '\n'), 1) << full.errors;
  EXPECT_EQ(full.errors.find("HDF5-DIAG"), std::string::npos) << full.errors;
  EXPECT_NE(full.errors.find("File too large"), std::string::npos) << full.errors;
  for (const auto& entry : fs::recursive_directory_iterator(dir / "db"))
    EXPECT_EQ(entry.path().filename().string().find(".tmp"), std::string::npos) << entry.path();
  const Result verify = run_rvedb(dir, "verify --db db");
  EXPECT_EQ(verify.status, 0) << verify.output << verify.errors;
  fs::remove_all(dir);
}

// A campaign into a database it may not write (another user's: root's, read by 'nobody') is
// refused in one line before it computes anything, and changes nothing.
TEST(CampaignCli, ACampaignIntoADatabaseItCannotWriteIsRefusedInOneLine) {
  if (::geteuid() != 0 || std::system("command -v setpriv > /dev/null") != 0)
    GTEST_SKIP() << "needs root and setpriv to run as another user";
  const fs::path dir = fresh_directory("read_only");
  write_file(dir / "c.json", small_campaign(1, 4));
  ASSERT_EQ(run_sampler(dir, "c.json").status, 0);
  fs::remove(dir / "db" / ".lock");
  const auto listing = [&] {
    std::map<std::string, std::uintmax_t> files;
    for (const auto& entry : fs::recursive_directory_iterator(dir / "db"))
      files[entry.path().string()] = entry.is_regular_file() ? entry.file_size() : 0;
    return files;
  };
  const auto before = listing();
  const Result refused = run_shell(dir, "setpriv --reuid=65534 --regid=65534 --clear-groups " +
                                            quoted((bin_dir / "rve_sampler").string()) +
                                            " c.json --no-progress --log-level warn");
  EXPECT_EQ(refused.status, 1) << refused.errors;
  EXPECT_EQ(std::count(refused.errors.begin(), refused.errors.end(), '\n'), 1) << refused.errors;
  EXPECT_NE(refused.errors.find("the directory is not writable (Permission denied)"), std::string::npos)
      << refused.errors;
  EXPECT_EQ(listing(), before);
  const Result read = run_shell(dir, "setpriv --reuid=65534 --regid=65534 --clear-groups " +
                                         quoted((bin_dir / "rvedb").string()) + " verify --db db");
  EXPECT_EQ(read.status, 0) << read.output << read.errors;
  fs::remove_all(dir);
}

TEST(CampaignCli, BadInputIsOneLineAndExitStatusOne) {
  const fs::path dir = fresh_directory("bad");
  const std::map<std::string, std::string> cases{
      {identify + " --set jobs.0.colour=1", "identify_cubic_5x5.json: jobs[0].colour: unknown key"},
      {identify + " --set jobs.0.delta=-1", "identify_cubic_5x5.json: jobs[0].delta: must be > 0, got -1"},
      {identify + R"( --set 'rves=[{"file": "missing.h5"}]')", "identify_cubic_5x5.json: rves[0].file: no such file"},
      {identify + " --set database=", "identify_cubic_5x5.json: database: must name the database directory"},
      {identify + " --set rves.0.generator.packing.count=0",
       "identify_cubic_5x5.json: --set rves.0.generator.packing.count: cannot set a key inside a string"},
  };
  for (const auto& [arguments, message] : cases) {
    const Result r = run_sampler(dir, arguments);
    EXPECT_EQ(r.status, 1) << arguments;
    EXPECT_NE(r.errors.find(message), std::string::npos) << arguments << "\n" << r.errors;
    EXPECT_EQ(std::count(r.errors.begin(), r.errors.end(), '\n'), 1) << r.errors;
  }
  EXPECT_FALSE(fs::exists(dir / "db"));
  fs::remove_all(dir);
}

// A device as CONFIG is refused without a read (it used to grow to 2.5 GB in 3 s).
TEST(CampaignCli, ADeviceAsConfigIsRefusedAtOnce) {
  const fs::path dir = fresh_directory("device");
  for (const std::string device : {"/dev/zero", "/dev/urandom"}) {
    const Result r = run_sampler(dir, device);
    EXPECT_EQ(r.status, 1) << device;
    EXPECT_EQ(r.errors,
              "rve_sampler: error: " + device +
                  ": is a character device, expected a regular file or a pipe holding a configuration file\n");
  }
  fs::remove_all(dir);
}

// The whole campaign is validated before a packing is made: a compaction that cannot
// succeed (max_steps = 1) is never run when the campaign has a typo at its top level.
TEST(CampaignCli, ATypoIsReportedBeforeAnyRveIsGenerated) {
  const fs::path dir = fresh_directory("typo_first");
  const std::string random = quoted((campaign_dir / "paths_random_400.json").string());
  const Result r = run_sampler(dir,
                               random + " --set database=" + quoted((dir / "db").string()) +
                                   " --set 'rves.0.overrides={\"packing.compaction.max_steps\": 1}' --set colour=1");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.errors.find("paths_random_400.json: colour: unknown key"), std::string::npos) << r.errors;
  EXPECT_EQ(std::count(r.errors.begin(), r.errors.end(), '\n'), 1) << r.errors;
  EXPECT_FALSE(fs::exists(dir / "db"));
  fs::remove_all(dir);
}

// A bad value set by a campaign's overrides is the campaign's error, not the generator's.
TEST(CampaignCli, ABadOverrideIsBlamedOnTheCampaignAndItsKey) {
  const fs::path dir = fresh_directory("override");
  const Result r = run_sampler(dir, identify + " --set database=" + quoted((dir / "db").string()) +
                                        " --set rves.0.overrides={\\\"packing.radius\\\":-1}");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.errors.find("rve_sampler: error: " + (campaign_dir / "identify_cubic_5x5.json").string() +
                          ": rves[0].overrides.packing.radius: must be > 0, got -1 (overriding "),
            std::string::npos)
      << r.errors;
  EXPECT_NE(r.errors.find("cubic_5x5.json)"), std::string::npos) << r.errors;
  EXPECT_FALSE(fs::exists(dir / "db"));
  fs::remove_all(dir);
}

// The shipped representativeness campaign, reduced (every entry 100 grains, so the three
// entries are one ensemble: 3 realizations, 9 identifications): it runs, and rvedb reports
// the ensemble of each boundary mode (the periodic one without gamma, N and l).
TEST(CampaignCli, RepresentativenessConfigRunsReduced) {
  const fs::path dir = fresh_directory("representativeness");
  const fs::path config = source_dir / "configs" / "identification" / "representativeness.json";
  std::string reduce = " --set database=" + quoted((dir / "db").string());
  for (int entry = 0; entry < 3; ++entry)
    reduce += " --set rves." + std::to_string(entry) + ".realizations=3 --set 'rves." + std::to_string(entry) +
              ".overrides={\"packing.n_grains\": 100}'";
  const Result r = run_sampler(dir, quoted(config.string()) + reduce);
  ASSERT_EQ(r.status, 0) << r.errors;
  EXPECT_EQ(summary_of(dir / "db")["jobs_total"], 9);
  for (const char* boundary : {"relaxed", "affine", "periodic"}) {
    const Result e = run_rvedb(dir, std::string("moduli --db db --ensemble --json --boundary ") + boundary);
    ASSERT_EQ(e.status, 0) << e.errors;
    const auto ensembles = nlohmann::json::parse(e.output);
    ASSERT_EQ(ensembles.size(), 1u);
    EXPECT_EQ(ensembles[0]["rves"].size(), 3u);
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::rve_sampler
