// rvedb end to end (build/bin/rvedb), the failure modes that must leave everything as it
// was, and the worked h5py / sqlite3 example of docs/database.md run against a database
// written here -- the doc's code blocks themselves are extracted and executed.
#include <gtest/gtest.h>
// GCC 12 reports a false -Wrestrict inside libstdc++ for chains of std::string + (GCC bug
// 105329); the command lines below are such chains.
#pragma GCC diagnostic ignored "-Wrestrict"

#include <fmt/format.h>
#include <grp.h>
#include <signal.h>
#include <sys/stat.h>

#include <functional>
#include <set>
#include <vector>

#include "core/error.hpp"
#include "core/hdf5_file.hpp"
#include "rve_generator/rve_file.hpp"
#include "test_support.hpp"

namespace polargrain::database {
namespace {

using namespace testing;
using nlohmann::json;

struct Fixture {
  fs::path dir;
  rve_generator::Rve a, b;
};

Fixture make_database(const std::string& name) {
  Fixture f{scratch(name), cubic_rve(5), cubic_rve(3)};
  Database db(f.dir, Database::Mode::write);
  db.store_rve(f.a);
  db.store_rve(f.b);
  db.store_jobs(
      std::vector<JobRecord>{perturbation_job(1, f.a.key, "relaxed"), perturbation_job(2, f.a.key, "affine")});
  db.store_job(path_job(3, f.a.key, 6));
  JobRecord failed = path_job(4, f.b.key, 2);
  failed.status = job_status_failed;
  failed.failure_reason = "did not converge, increment 2";
  failed.path.reset();
  db.store_job(failed);
  return f;
}

/// One line on stderr, exit status 1.
void expect_one_line_error(const CommandResult& r, const std::string& fragment) {
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  EXPECT_NE(r.err.find(fragment), std::string::npos) << r.err;
}

std::string db_arg(const fs::path& dir) { return "--db '" + dir.string() + "'"; }

TEST(Rvedb, ListShowModuliExportVerify) {
  const auto f = make_database("cli");
  const auto capture = f.dir.parent_path() / "cli_capture";

  auto r = rvedb("list " + db_arg(f.dir) + " --json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto list = json::parse(r.out);
  ASSERT_EQ(list.size(), 2u);
  for (const auto& entry : list) {
    const auto& rve = entry["key"] == f.a.key ? f.a : f.b;
    EXPECT_EQ(entry["n_particles"], rve.size());
    EXPECT_EQ(entry["mean_radius"].get<double>(), rve.statistics.mean_radius);
    EXPECT_EQ(entry["packing_type"], "square_lattice");
  }
  EXPECT_EQ(rvedb("list " + db_arg(f.dir), capture).status, 0);

  r = rvedb("moduli " + db_arg(f.dir) + " --rve " + f.a.key + " --json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  auto moduli = json::parse(r.out);
  const auto relaxed = *perturbation_job(1, f.a.key).moduli;
  EXPECT_EQ(moduli["boundary"], "relaxed");
  EXPECT_EQ(moduli["lambda"].get<double>(), relaxed.isotropic.lambda);
  EXPECT_EQ(moduli["gamma"].get<double>(), relaxed.isotropic.gamma);
  EXPECT_EQ(moduli["N"].get<double>(), 0.362);
  EXPECT_EQ(moduli["l_over_R"].get<double>(), 0.718);
  EXPECT_EQ(moduli["fit_residual"].get<double>(), relaxed.fit_residual);
  for (const char* name : {"mu", "kappa", "E", "nu", "G", "l"}) EXPECT_TRUE(moduli.contains(name)) << name;
  ASSERT_EQ(moduli["D"].size(), 6u);
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) EXPECT_EQ(moduli["D"][i][j].get<double>(), relaxed.D(i, j));
  r = rvedb("moduli " + db_arg(f.dir) + " --rve " + f.a.key + " --boundary affine --json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["D"][2][3].get<double>(), perturbation_job(2, f.a.key).moduli->D(2, 3));
  EXPECT_EQ(rvedb("moduli " + db_arg(f.dir) + " --rve " + f.a.key, capture).status, 0);

  expect_one_line_error(rvedb("moduli " + db_arg(f.dir) + " --rve nope --json", capture),
                        "database " + f.dir.string() + ": no RVE nope");
  expect_one_line_error(rvedb("moduli " + db_arg(f.dir) + " --rve " + f.b.key + " --json", capture),
                        "no relaxed moduli for RVE " + f.b.key);

  r = rvedb("show " + db_arg(f.dir) + " " + f.a.key, capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["job_keys"].size(), 3u);
  // Git-style: the 12 characters the logs print name the RVE.
  r = rvedb("show " + db_arg(f.dir) + " " + f.a.key.substr(0, 12), capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["key"], f.a.key);
  r = rvedb("moduli " + db_arg(f.dir) + " --rve " + f.a.key.substr(0, 6) + " --json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["job_key"], "perturbation-1");
  expect_one_line_error(rvedb("show " + db_arg(f.dir) + " " + f.a.key.substr(0, 5), capture),
                        "database " + f.dir.string() + ": no RVE or job " + f.a.key.substr(0, 5) +
                            " (a key prefix needs at least 6 characters)");
  r = rvedb("show " + db_arg(f.dir) + " path-3", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto path = json::parse(r.out);
  EXPECT_EQ(path["E"].size(), 6u);
  EXPECT_EQ(path["S"][5][6].get<double>(), path_job(3, f.a.key, 6).path->S(5, 6));
  r = rvedb("show " + db_arg(f.dir) + " path-4", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["failure_reason"], "did not converge, increment 2");
  expect_one_line_error(rvedb("show " + db_arg(f.dir) + " missing-key", capture), "no RVE or job missing-key");

  const auto csv = f.dir.parent_path() / "cli_export.csv";
  ASSERT_EQ(rvedb("export " + db_arg(f.dir) + " --format csv --out '" + csv.string() + "'", capture).status, 0);
  const auto csv_text = file_text(csv);
  EXPECT_EQ(std::count(csv_text.begin(), csv_text.end(), '\n'), 5);
  EXPECT_EQ(csv_text.rfind("job_key,rve_key,kind,status,boundary,lambda,", 0), 0u);
  EXPECT_NE(csv_text.find("perturbation-1," + f.a.key + ",perturbation,done,relaxed,"), std::string::npos);
  EXPECT_NE(csv_text.find("\"did not converge, increment 2\""), std::string::npos);
  // One flat record per job (what pandas.read_json reads; tests/python checks that), and
  // the whole catalog nested.
  r = rvedb("export " + db_arg(f.dir) + " --format json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto records = json::parse(r.out);
  ASSERT_EQ(records.size(), 4u);
  for (const auto& record : records) {
    EXPECT_EQ(record.size(), 61u) << record.dump();  // 25 named columns and D's 36 entries
    const bool identified = record["kind"] == "perturbation" && record["status"] == "done";
    EXPECT_EQ(record["D11"].is_number(), identified) << record["job_key"];
    if (record["job_key"] == "perturbation-1") {
      EXPECT_EQ(record["D11"].get<double>(), relaxed.D(0, 0));
      EXPECT_EQ(record["D56"].get<double>(), relaxed.D(4, 5));
      EXPECT_EQ(record["mean_radius"].get<double>(), f.a.statistics.mean_radius);
      EXPECT_EQ(record["boundary"], "relaxed");
    }
  }
  r = rvedb("export " + db_arg(f.dir) + " --format jsonl --rve " + f.a.key.substr(0, 8) + " --boundary relaxed",
            capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
  EXPECT_EQ(json::parse(r.out.substr(0, r.out.find('\n')))["job_key"], "perturbation-1");
  expect_one_line_error(rvedb("export " + db_arg(f.dir) + " --format csv --rve abc", capture),
                        "no RVE abc (a key prefix needs at least 6 characters)");
  expect_one_line_error(rvedb("export " + db_arg(f.dir) + " --format catalog --rve " + f.a.key, capture),
                        "--format catalog takes no filter");
  r = rvedb("export " + db_arg(f.dir) + " --format catalog", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto exported = json::parse(r.out);
  EXPECT_EQ(exported["jobs"].size(), 4u);
  for (const auto& job : exported["jobs"]) {
    if (job["key"] == "perturbation-1") {
      EXPECT_EQ(job["moduli"]["D"][0][0].get<double>(), relaxed.D(0, 0));
    }
    EXPECT_EQ(job.contains("moduli"), job["kind"] == "perturbation" && job["status"] == "done") << job["key"];
  }

  r = rvedb("verify " + db_arg(f.dir), capture);
  EXPECT_EQ(r.status, 0) << r.out << r.err;
  expect_one_line_error(rvedb("list --db '" + (f.dir / "shards").string() + "'", capture), "not a database");
  expect_one_line_error(rvedb("gc --db '" + (f.dir.parent_path() / "nowhere").string() + "'", capture),
                        "not a database");
  EXPECT_FALSE(fs::exists(f.dir.parent_path() / "nowhere"));
}

// CLI11 says "A subcommand is required" for a word that is no subcommand: the word is named.
TEST(Rvedb, AnUnknownSubcommandIsNamedWithTheKnownOnes) {
  const auto capture = scratch("unknown_subcommand");
  expect_one_line_error(rvedb("frobnicate", capture),
                        "rvedb: error: unknown subcommand 'frobnicate' (expected one of: list, show, ");
  expect_one_line_error(rvedb("--bogus", capture), "rvedb: error: unknown option '--bogus' (see --help)");
}

/// Names under `dir` holding ".tmp-" (a temporary left behind).
std::string temporaries_in(const fs::path& dir) {
  std::string names;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().filename().string().find(".tmp-") != std::string::npos) names += e.path().filename().string() + " ";
  return names;
}

// export --out through a temporary beside the file: a failed write (a file size limit of
// 128 KiB, below the export of 400 more jobs, standing for a full disk) keeps the earlier file byte for byte and leaves no
// temporary; a folder as --out is refused in one line; a dead writer's temporary goes.
TEST(Rvedb, ExportKeepsTheEarlierFileOnAFailedWriteAndRefusesAFolder) {
  const auto f = make_database("export_out");
  {
    Database db(f.dir, Database::Mode::write);
    std::vector<JobRecord> more;
    for (int i = 0; i < 400; ++i) more.push_back(path_job(100 + i, f.b.key, 2));
    db.store_jobs(more);
  }
  const auto folder = f.dir.parent_path() / "export_out_files";
  fs::create_directories(folder);
  const auto capture = f.dir.parent_path() / "export_out_capture";
  const auto out = folder / "export.json";
  std::ofstream(out) << R"({"earlier": true})";
  const std::string earlier = file_text(out);

  std::string limited = "bash -c 'ulimit -f 128; exec ";
  limited += rvedb_executable.string();
  limited += " export " + db_arg(f.dir) + " --format json --out " + out.string() + "'";
  const auto full_disk = run_command(limited, capture);
  expect_one_line_error(full_disk, out.string() + ": cannot write (File too large)");
  EXPECT_EQ(file_text(out), earlier);
  EXPECT_EQ(temporaries_in(folder), "");

  const auto refused = rvedb("export " + db_arg(f.dir) + " --format csv --out '" + folder.string() + "'", capture);
  expect_one_line_error(refused, "it is a folder");
  EXPECT_EQ(temporaries_in(folder.parent_path()), "");
  EXPECT_EQ(std::distance(fs::directory_iterator(folder), fs::directory_iterator()), 1);

  const auto stale = folder / "export.json.tmp-999999999";
  std::ofstream(stale) << "half";
  ASSERT_EQ(rvedb("export " + db_arg(f.dir) + " --format json --out '" + out.string() + "'", capture).status, 0);
  EXPECT_EQ(json::parse(file_text(out)).size(), 404u);
  EXPECT_GT(fs::file_size(out), 128u * 1024u);  // so the limited export above had to fail
  EXPECT_FALSE(fs::exists(stale));
}

TEST(Rvedb, AmbiguousPrefixesAndIdentificationsAreOneLineErrors) {
  const auto dir = scratch("ambiguous");
  const auto capture = dir.parent_path() / "ambiguous_capture";
  auto rve = cubic_rve(3);
  {
    Database db(dir, Database::Mode::write);
    for (const char* key : {"a47aeb2ca6c022dc", "a47aeb99ffff0000"}) {
      rve.key = key;
      db.store_rve(rve);
    }
    // Two relaxed identifications of one RVE, delta 1e-6 and 2e-6.
    for (int i = 0; i < 2; ++i) {
      JobRecord job = perturbation_job(i, "a47aeb2ca6c022dc");
      job.key = std::to_string(i + 1) + "d00000000001111";
      db.store_job(job);
    }
  }
  expect_one_line_error(
      rvedb("show " + db_arg(dir) + " a47aeb", capture),
      "database " + dir.string() + ": RVE or job key prefix a47aeb is ambiguous: RVE a47aeb2ca6c0, RVE a47aeb99ffff");
  expect_one_line_error(rvedb("moduli " + db_arg(dir) + " --rve a47aeb", capture),
                        "RVE key prefix a47aeb is ambiguous: a47aeb2ca6c0, a47aeb99ffff");
  expect_one_line_error(rvedb("show " + db_arg(dir) + " ffffff", capture),
                        "database " + dir.string() + ": no RVE or job ffffff");
  const auto ambiguous = rvedb("moduli " + db_arg(dir) + " --rve a47aeb2ca6c0", capture);
  expect_one_line_error(ambiguous,
                        "2 identifications match relaxed: job 1d0000000000 (relaxed, delta 1e-06, second_order, "
                        "consistent), job 2d0000000000 (relaxed, delta 2e-06, second_order, consistent)");
  auto r = rvedb("moduli " + db_arg(dir) + " --rve a47aeb2ca6c0 --delta 2e-6 --json", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  const auto moduli = json::parse(r.out);
  EXPECT_EQ(moduli["job_key"], "2d00000000001111");
  EXPECT_EQ(moduli["identification"]["delta"].get<double>(), 2e-6);
  EXPECT_EQ(moduli["D"][1][2].get<double>(), perturbation_job(1, "x").moduli->D(1, 2));
  r = rvedb("moduli " + db_arg(dir) + " --rve a47aeb2ca6c0 --delta 1e-6 --curvature-map second_order", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("job 1d00000000001111\nidentification relaxed, delta 1e-06, second_order, consistent\n"),
            std::string::npos)
      << r.out;
  r = rvedb("show " + db_arg(dir) + " 2d0000", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(json::parse(r.out)["key"], "2d00000000001111");
}

// merge: databases of campaigns run apart become one by content key. B shares A's RVE a and
// its job perturbation-1, adds perturbation-5 and a done path-4 (failed in A); C gets the
// union, the done path-4, both campaigns with their jobs, verifies, and reads the same
// moduli; a second merge adds nothing; a source that does not verify is refused in one
// line before a target is created.
TEST(Rvedb, MergeCombinesDatabasesByContentKey) {
  const auto a = make_database("merge_a");
  const auto b_dir = scratch("merge_b");
  const auto c_dir = scratch("merge_c");
  const auto capture = a.dir.parent_path() / "merge_capture";
  fs::remove_all(c_dir);
  const auto p5 = perturbation_job(5, a.a.key, "relaxed");
  {
    Database db(a.dir, Database::Mode::write);
    const auto id = db.begin_campaign("on_machine_a", {{"n", 1}});
    db.add_campaign_jobs(id, std::vector<std::string>{"perturbation-1", "perturbation-2"}, false);
    db.finish_campaign(id, {{"jobs", 2}});
    Database other(b_dir, Database::Mode::write);
    other.store_rve(a.a);
    other.store_rve(a.b);
    other.store_jobs(std::vector<JobRecord>{perturbation_job(1, a.a.key, "relaxed"), p5, path_job(4, a.b.key, 2)});
    const auto other_id = other.begin_campaign("on_machine_b", {{"n", 2}});
    other.add_campaign_jobs(other_id, std::vector<std::string>{"perturbation-1"}, true);
    other.add_campaign_jobs(other_id, std::vector<std::string>{"perturbation-5", "path-4"}, false);
    other.finish_campaign(other_id, {{"jobs", 3}});
  }
  const std::string sources = "'" + a.dir.string() + "' '" + b_dir.string() + "' --into '" + c_dir.string() + "'";
  auto r = rvedb("merge " + sources, capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("merge: 2 RVE(s) added, 2 present; 6 job(s) added, 1 present; 2 campaign(s) added, 0 present"),
            std::string::npos)
      << r.out;
  EXPECT_EQ(rvedb("verify " + db_arg(c_dir), capture).status, 0);
  {
    const Database c(c_dir, Database::Mode::read_only);
    const Database source(a.dir, Database::Mode::read_only);
    EXPECT_EQ(c.list_rves().size(), 2u);
    EXPECT_EQ(c.list_jobs().size(), 5u);
    EXPECT_TRUE(c.has_job("path-4"));  // done in B replaces failed in A
    EXPECT_TRUE(c.read_job("path-3").path->S == source.read_job("path-3").path->S);
    EXPECT_TRUE(c.read_job("perturbation-5").moduli.value() == p5.moduli.value());
    EXPECT_TRUE(c.identification(a.a.key, {.boundary = RveBoundary::affine}).moduli ==
                source.identification(a.a.key, {.boundary = RveBoundary::affine}).moduli);
    const auto campaigns = c.list_campaigns();
    ASSERT_EQ(campaigns.size(), 2u);
    EXPECT_EQ(campaigns[0].name, "on_machine_a");
    EXPECT_EQ(campaigns[0].started, source.list_campaigns()[0].started);
    EXPECT_EQ(campaigns[1].summary, json({{"jobs", 3}}));
    EXPECT_EQ(c.campaign_jobs(campaigns[1].id).size(), 3u);
    // The campaign column names the campaign that ran a job.
    const auto rows = c.catalog_rows({.campaign = "on_machine_b"});
    ASSERT_EQ(rows.size(), 3u);
    for (const auto& row : rows)
      EXPECT_EQ(row.campaign, row.job.key == "perturbation-1" ? "on_machine_a" : "on_machine_b") << row.job.key;
  }
  r = rvedb("merge " + sources, capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("0 RVE(s) added, 4 present; 0 job(s) added, 7 present; 0 campaign(s) added, 2 present"),
            std::string::npos)
      << r.out;
  // A source whose shard is altered is refused before anything is created.
  const auto d_dir = scratch("merge_d");
  fs::remove_all(d_dir);
  fs::resize_file(b_dir / "shards" / "rves" / (a.b.key + ".h5"), 100);
  expect_one_line_error(rvedb("merge '" + b_dir.string() + "' --into '" + d_dir.string() + "'", capture),
                        "merge: database " + b_dir.string() + " does not verify (");
  EXPECT_FALSE(fs::exists(d_dir));
  expect_one_line_error(rvedb("merge '" + a.dir.string() + "' --into '" + a.dir.string() + "'", capture),
                        "is the target itself");
}

TEST(Rvedb, TruncatedShardIsAOneLineErrorAndChangesNothing) {
  const auto f = make_database("truncated");
  const auto capture = f.dir.parent_path() / "truncated_capture";
  const auto shard = f.dir / "shards" / "jobs" / "path-3.h5";
  fs::resize_file(shard, fs::file_size(shard) / 2);
  const auto before = snapshot(f.dir);
  expect_one_line_error(rvedb("show " + db_arg(f.dir) + " path-3", capture), "path-3");
  const auto verify = rvedb("verify " + db_arg(f.dir), capture);
  expect_one_line_error(verify, "verify found 1 problem(s)");
  EXPECT_NE(verify.out.find("job path-3: shard shards/jobs/path-3.h5 checksum differs"), std::string::npos)
      << verify.out;
  EXPECT_EQ(rvedb("moduli " + db_arg(f.dir) + " --rve " + f.a.key + " --boundary affine --json", capture).status, 0);
  EXPECT_EQ(snapshot(f.dir), before);
  // gc drops the job whose data is lost, so that a campaign runs it again.
  const auto gc = rvedb("gc " + db_arg(f.dir), capture);
  ASSERT_EQ(gc.status, 0) << gc.err;
  EXPECT_NE(gc.out.find("catalog job path-3 (shard altered or truncated)"), std::string::npos) << gc.out;
  EXPECT_EQ(rvedb("verify " + db_arg(f.dir), capture).status, 0);
  const Database db(f.dir, Database::Mode::read_only);
  EXPECT_FALSE(db.has_job("path-3"));
  EXPECT_TRUE(db.has_job("perturbation-1"));
}

TEST(Rvedb, ForeignIndexNewerSchemaAndLeftovers) {
  const auto f = make_database("foreign");
  const auto capture = f.dir.parent_path() / "foreign_capture";
  // A foreign HDF5 file (an RVE file) in place of responses.h5.
  rve_generator::write_rve_file(f.dir / "responses.h5", std::vector<rve_generator::Rve>{f.b});
  auto before = snapshot(f.dir);
  const auto verify = rvedb("verify " + db_arg(f.dir), capture);
  expect_one_line_error(verify, "verify found 1 problem(s)");
  EXPECT_NE(verify.out.find("not a polargrain.responses/2 index"), std::string::npos) << verify.out;
  EXPECT_EQ(snapshot(f.dir), before);
  ASSERT_EQ(rvedb("gc " + db_arg(f.dir), capture).status, 0);
  EXPECT_EQ(rvedb("verify " + db_arg(f.dir), capture).status, 0);

  // Leftovers of a killed writer: a temporary shard and a shard without a catalog row (an
  // uncommitted batch) are notes; gc removes both.
  std::ofstream(f.dir / "shards" / "jobs" / ".tmp-1-1-x.h5") << "partial";
  auto r = rvedb("verify " + db_arg(f.dir), capture);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("note: shards/jobs/.tmp-1-1-x.h5"), std::string::npos) << r.out;
  fs::copy_file(f.dir / "shards" / "jobs" / "path-3.h5", f.dir / "shards" / "jobs" / "orphan.h5");
  r = rvedb("verify " + db_arg(f.dir), capture);
  EXPECT_EQ(r.status, 0) << r.out;
  EXPECT_NE(r.out.find("note: shards/jobs/orphan.h5: shard of an uncommitted batch"), std::string::npos) << r.out;
  r = rvedb("gc " + db_arg(f.dir), capture);
  EXPECT_NE(r.out.find("removed shards/jobs/orphan.h5"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("removed shards/jobs/.tmp-1-1-x.h5"), std::string::npos) << r.out;
  EXPECT_EQ(rvedb("verify " + db_arg(f.dir), capture).status, 0);

  // gc is a writer: refused while another writer holds the lock.
  {
    Database writer(f.dir, Database::Mode::write);
    expect_one_line_error(rvedb("gc " + db_arg(f.dir), capture), "another writer (pid ");
  }

  // A catalog of a newer schema version.
  ASSERT_EQ(std::system(("sqlite3 '" + (f.dir / "catalog.sqlite").string() +
                         "' \"INSERT INTO schema_version VALUES (6, 'x', 'now')\"")
                            .c_str()),
            0);
  before = snapshot(f.dir);
  for (const char* command : {"list", "verify", "gc", "export --format json"})
    expect_one_line_error(rvedb(std::string(command) + " " + db_arg(f.dir), capture),
                          "schema version 6, newer than this build's 5");
  EXPECT_EQ(snapshot(f.dir), before);
}

// ---- a database this process cannot write: another user's, a read-only mount ------------

/// Runs `body` in a child that has dropped root to the user and group 65534 ('nobody'), so
/// that file permissions bind it; returns what it returns ("" = fine) or why the child failed.
std::string as_nobody(const std::function<std::string()>& body) {
  int channel[2];
  if (::pipe(channel) != 0) return "pipe failed";
  const pid_t child = ::fork();
  if (child == 0) {
    ::close(channel[0]);
    std::string result;
    if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) {
      result = "cannot drop privileges";
    } else {
      try {
        result = body();
      } catch (const std::exception& e) {
        result = std::string("threw: ") + e.what();
      }
    }
    [[maybe_unused]] const auto written = ::write(channel[1], result.data(), result.size());
    ::_exit(0);
  }
  ::close(channel[1]);
  std::string result;
  char buffer[512];
  for (ssize_t n; (n = ::read(channel[0], buffer, sizeof buffer)) > 0;)
    result.append(buffer, static_cast<std::size_t>(n));
  ::close(channel[0]);
  int status = 0;
  ::waitpid(child, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) result += " (child did not exit cleanly)";
  return result;
}

void set_modes(const fs::path& dir, fs::perms directories, fs::perms files) {
  fs::permissions(dir, directories);
  for (const auto& entry : fs::recursive_directory_iterator(dir))
    fs::permissions(entry.path(), entry.is_directory() ? directories : files);
}

/// What a reader checks as 'nobody': the Database class and every read-only rvedb command
/// work, and writers are refused in one line.
std::string read_as_nobody(const Fixture& f, const fs::path& capture, const std::vector<std::string>& extra_jobs) {
  const Database db(f.dir, Database::Mode::read_only);
  if (db.list_rves().size() != 2) return "list_rves";
  if (db.read_rve(f.a.key).size() != f.a.size()) return "read_rve";
  if (db.moduli(f.a.key, "relaxed").D != perturbation_job(1, f.a.key).moduli->D) return "moduli";
  if (db.path_samples(f.a.key).size() != 6) return "path_samples";
  for (const auto& key : extra_jobs)
    if (!db.has_job(key)) return "has_job " + key;
  const auto report = db.verify();
  if (!report.ok()) return "verify: " + report.problems.front();
  const std::vector<std::string> commands{
      "list", "show path-3", "verify", "export --format csv", "export --format json", "moduli --rve " + f.a.key};
  for (const std::string& command : commands) {
    const auto r = rvedb(command + " " + db_arg(f.dir), capture);
    if (r.status != 0) return "rvedb " + command + ": " + r.err;
  }
  const auto gc = rvedb("gc " + db_arg(f.dir), capture);
  if (gc.status != 1 || std::count(gc.err.begin(), gc.err.end(), '\n') != 1 ||
      gc.err.find("is not writable") == std::string::npos)
    return "rvedb gc was not refused in one line: " + gc.err;
  try {
    Database writer(f.dir, Database::Mode::write);
    return "a writer opened";
  } catch (const Error& e) {
    const std::string message = e.what();
    if (message.find("not writable") == std::string::npos || message.find('\n') != std::string::npos)
      return "writer refusal: " + message;
  }
  return "";
}

// Root writes (0755 directories, 0644 files); 'nobody' reads a cleanly closed catalog (no
// -wal/-shm), then the same with the directories made read-only (0555), then what a killed
// writer leaves (-wal and -shm of root's). Nothing is created: no .lock, no SQLite files.
TEST(Rvedb, AnotherUsersDatabaseReadsReadOnlyAndRefusesWriters) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to drop to another user";
  const auto f = make_database("readonly");
  const auto capture = f.dir.parent_path() / "readonly_capture";
  fs::create_directories(capture);
  fs::permissions(capture, fs::perms::all);
  fs::remove(f.dir / ".lock");
  set_modes(f.dir, fs::perms(0755), fs::perms(0644));
  ASSERT_FALSE(fs::exists(f.dir / "catalog.sqlite-wal"));
  const auto before = snapshot(f.dir);
  const auto listing = [&] {
    std::set<std::string> names;
    for (const auto& entry : fs::recursive_directory_iterator(f.dir)) names.insert(entry.path().string());
    return names;
  };
  const auto files = listing();
  EXPECT_EQ(as_nobody([&] { return read_as_nobody(f, capture, {}); }), "");
  EXPECT_EQ(listing(), files);

  set_modes(f.dir, fs::perms(0555), fs::perms(0444));
  EXPECT_EQ(as_nobody([&] { return read_as_nobody(f, capture, {}); }), "");
  EXPECT_EQ(listing(), files);
  EXPECT_EQ(snapshot(f.dir), before);

  // A writer (root) killed after a commit: its -wal holds the commit, its -shm the index.
  set_modes(f.dir, fs::perms(0755), fs::perms(0644));
  const pid_t writer = ::fork();
  if (writer == 0) {
    Database db(f.dir, Database::Mode::write);
    db.store_job(perturbation_job(9, f.b.key, "affine"));
    ::kill(::getpid(), SIGKILL);
  }
  int status = 0;
  ::waitpid(writer, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_TRUE(fs::exists(f.dir / "catalog.sqlite-wal"));
  set_modes(f.dir, fs::perms(0755), fs::perms(0644));
  EXPECT_EQ(as_nobody([&] { return read_as_nobody(f, capture, {"perturbation-9"}); }), "");
}

// A reader opens every file read-only and takes no lock: reading a database (as root, in a
// writable directory) adds no file but SQLite's own -wal/-shm.
TEST(Rvedb, ReadingCreatesNoLockFile) {
  const auto f = make_database("nolock");
  const auto capture = f.dir.parent_path() / "nolock_capture";
  fs::remove(f.dir / ".lock");
  const auto before = snapshot(f.dir);
  for (const std::string& command :
       std::vector<std::string>{"list", "show path-3", "verify", "moduli --rve " + f.a.key})
    EXPECT_EQ(rvedb(command + " " + db_arg(f.dir), capture).status, 0) << command;
  {
    const Database db(f.dir, Database::Mode::read_only);
    EXPECT_TRUE(db.verify().ok());
  }
  EXPECT_FALSE(fs::exists(f.dir / ".lock"));
  EXPECT_EQ(snapshot(f.dir), before);
}

// ---- lost shards: verify --repair ------------------------------------------------------

TEST(Rvedb, VerifyRepairDropsWhatLostItsShard) {
  const auto f = make_database("repair");
  const auto capture = f.dir.parent_path() / "repair_capture";
  fs::remove(f.dir / "shards" / "jobs" / "path-3.h5");
  fs::remove(f.dir / "shards" / "rves" / (f.b.key + ".h5"));
  const auto verify = rvedb("verify " + db_arg(f.dir), capture);
  expect_one_line_error(verify, "verify found 2 problem(s)");
  const auto repair = rvedb("verify --repair " + db_arg(f.dir), capture);
  ASSERT_EQ(repair.status, 0) << repair.out << repair.err;
  EXPECT_NE(repair.out.find("removed catalog job path-3 (shard missing)"), std::string::npos) << repair.out;
  EXPECT_NE(repair.out.find("removed catalog RVE " + f.b.key + " (shard missing) and its 1 job(s)"), std::string::npos)
      << repair.out;
  EXPECT_NE(repair.out.find("verify: ok (1 RVE(s), 2 job(s))"), std::string::npos) << repair.out;
  const Database db(f.dir, Database::Mode::read_only);
  EXPECT_FALSE(db.has_job("path-3"));
  EXPECT_FALSE(db.has_rve(f.b.key));
  EXPECT_TRUE(db.has_job("perturbation-1"));
  EXPECT_TRUE(db.verify().notes.empty());
}

// ---- what a killed writer leaves reads as clean ------------------------------------------

// The steps a campaign's writer takes, killed (SIGKILL) after its second commit: the first
// commit rebuilt responses.h5, the second is not linked yet (rebuilt at most every 2 s), and a
// third batch's shard was renamed into place but never committed.
TEST(Rvedb, WhatAKilledWriterLeavesVerifiesCleanAndTheNextWriterTidies) {
  const auto f = make_database("killed");
  const auto capture = f.dir.parent_path() / "killed_capture";
  const pid_t writer = ::fork();
  if (writer == 0) {
    Database db(f.dir, Database::Mode::write);
    db.store_jobs(std::vector<JobRecord>{perturbation_job(10, f.a.key), perturbation_job(11, f.a.key, "affine")});
    db.store_jobs(std::vector<JobRecord>{path_job(12, f.a.key, 4)});
    fs::copy_file(f.dir / "shards" / "jobs" / "path-12.h5", f.dir / "shards" / "jobs" / "path-13.h5");
    ::kill(::getpid(), SIGKILL);
  }
  int status = 0;
  ::waitpid(writer, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const auto verify = rvedb("verify " + db_arg(f.dir), capture);
  EXPECT_EQ(verify.status, 0) << verify.out << verify.err;
  EXPECT_NE(verify.out.find("note: responses.h5 was built at catalog generation"), std::string::npos) << verify.out;
  EXPECT_NE(verify.out.find("note: shards/jobs/path-13.h5: shard of an uncommitted batch"), std::string::npos)
      << verify.out;
  EXPECT_EQ(verify.out.find("problem:"), std::string::npos) << verify.out;
  EXPECT_TRUE(Database(f.dir, Database::Mode::read_only).has_job("path-12"));
  { Database next(f.dir, Database::Mode::write); }
  const auto report = Database(f.dir, Database::Mode::read_only).verify();
  EXPECT_TRUE(report.ok());
  EXPECT_TRUE(report.notes.empty()) << report.notes.front();
  EXPECT_FALSE(fs::exists(f.dir / "shards" / "jobs" / "path-13.h5"));
}

/// The fenced blocks of docs/database.md that follow "<!-- tested: NAME -->".
std::string doc_block(const std::string& name) {
  const auto doc = file_text(fs::path(POLARGRAIN_SOURCE_DIR) / "docs" / "database.md");
  const auto marker = doc.find("<!-- tested: " + name + " -->");
  if (marker == std::string::npos) return {};
  const auto open = doc.find("```", marker);
  const auto start = doc.find('\n', open) + 1;
  const auto close = doc.find("\n```", start);
  return doc.substr(start, close - start + 1);
}

TEST(Rvedb, DocumentedH5pyAndSqliteExamplesRun) {
  const auto f = make_database("doc_example");
  const auto capture = f.dir.parent_path() / "doc_capture";
  const auto python = doc_block("python");
  ASSERT_FALSE(python.empty()) << "docs/database.md lacks the python example";
  const auto script = f.dir.parent_path() / "doc_example.py";
  std::ofstream(script) << python;
  // From another working directory: the index's links resolve against its own folder.
  auto r = run_command("cd / && /usr/bin/python3 '" + script.string() + "' '" + f.dir.string() + "'", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("rve " + f.a.key + " 25 0.05"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("moduli perturbation-1 boundary relaxed N 0.362 l_over_R 0.718"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("D[0][0] " + fmt::format("{}", perturbation_job(1, f.a.key).moduli->D(0, 0))), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("path path-3 rows 6 S[5][6] " + fmt::format("{}", path_job(3, f.a.key, 6).path->S(5, 6))),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("micro_state broken_bonds,coordination,intact_bonds,sliding_fraction,unbalanced_ratio"),
            std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("failed path-4 did not converge, increment 2"), std::string::npos) << r.out;

  const auto shell = doc_block("sqlite3");
  ASSERT_FALSE(shell.empty()) << "docs/database.md lacks the sqlite3 example";
  r = run_command("DB='" + f.dir.string() + "'; (" + shell + ")", capture);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("perturbation-1,perturbation,relaxed,0.362,0.718"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("perturbation-2,perturbation,affine,0.362,0.718"), std::string::npos) << r.out;
}

}  // namespace
}  // namespace polargrain::database
