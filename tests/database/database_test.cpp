// The C++ API: exact round trips of RVEs and jobs, the moduli and path-sample queries with
// their error messages, replacement without duplicates, campaigns, the writer lock, and the
// refusal of directories and catalogs that are not (this version's) databases.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include <chrono>
#include <thread>

#include "core/error.hpp"
#include "database/database.hpp"
#include "database/sqlite_connection.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "rve_generator/rve_file.hpp"
#include "test_support.hpp"

namespace polargrain::database {
namespace {

using namespace testing;

// Removes this process's scratch directories after the last test (forked writers _exit).
class ScratchCleanup : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(scratch("x").parent_path()); }
};
[[maybe_unused]] ::testing::Environment* const scratch_cleanup = ::testing::AddGlobalTestEnvironment(
    new ScratchCleanup);  // gtest owns it

std::string message_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Database, RoundTripsRveAndJobsExactly) {
  const auto dir = scratch("round_trip");
  const auto rve = cubic_rve(5);
  const auto perturbation = perturbation_job(1, rve.key);
  const auto path = path_job(2, rve.key, 50);
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_rve(rve);  // a no-op
    EXPECT_FALSE(db.has_job(perturbation.key));
    db.store_job(perturbation);
    db.store_job(path);
    EXPECT_TRUE(db.has_job(perturbation.key));
  }
  const Database db(dir, Database::Mode::read_only);
  EXPECT_TRUE(db.read_rve(rve.key) == rve);
  expect_same_job(db.read_job(perturbation.key), perturbation);
  expect_same_job(db.read_job(path.key), path);
  const auto rves = db.list_rves();
  ASSERT_EQ(rves.size(), 1u);
  EXPECT_EQ(rves[0].key, rve.key);
  EXPECT_EQ(rves[0].n_particles, 25);
  EXPECT_DOUBLE_EQ(rves[0].mean_radius, 0.05);
  EXPECT_EQ(rves[0].packing_type, "square_lattice");
  EXPECT_EQ(rves[0].jobs, 2);
  const auto jobs = db.list_jobs(rve.key);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].key, path.key);
  EXPECT_EQ(jobs[0].n_rows, 50);
  EXPECT_EQ(jobs[1].boundary, "relaxed");
  EXPECT_TRUE(db.verify().ok());
}

TEST(Database, ModuliByRveAndBoundaryWithClearErrors) {
  const auto dir = scratch("moduli");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  EXPECT_EQ(message_of([&] { db.moduli(rve.key); }),
            "database " + dir.string() + ": no relaxed moduli for RVE " + rve.key);
  EXPECT_EQ(message_of([&] { db.moduli("nope"); }), "database " + dir.string() + ": no RVE nope");
  const auto relaxed = perturbation_job(1, rve.key, "relaxed");
  const auto affine = perturbation_job(2, rve.key, "affine");
  db.store_jobs(std::vector<JobRecord>{relaxed, affine});
  EXPECT_TRUE(db.moduli(rve.key) == *relaxed.moduli);
  EXPECT_TRUE(db.moduli(rve.key, "affine") == *affine.moduli);
  EXPECT_NE(message_of([&] { db.moduli(rve.key, "mixed"); }).find("boundary must be"), std::string::npos);
  EXPECT_NE(message_of([&] { db.moduli(rve.key, "periodic"); }).find("no periodic moduli"), std::string::npos);
  // A reader sees the writer's committed jobs while the writer is still open (WAL).
  const Database reader(dir, Database::Mode::read_only);
  EXPECT_TRUE(reader.moduli(rve.key, "affine") == *affine.moduli);
}

// A catalog of schema version 2 (its moduli table takes relaxed and affine only, every
// modulus NOT NULL) is read as it is and upgraded by the first writer, its rows kept, so a
// periodic identification can then be stored.
TEST(Database, AVersion2CatalogIsReadAndUpgradedByAWriter) {
  const auto dir = scratch("schema_v2");
  const auto rve = cubic_rve(3);
  const auto relaxed = perturbation_job(1, rve.key, "relaxed");
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_job(relaxed);
  }
  {  // back to version 2, as an older build made it
    SqliteConnection c(dir / "catalog.sqlite", false, "test");
    c.execute(R"sql(BEGIN;
      ALTER TABLE moduli RENAME TO moduli_v3; DROP INDEX moduli_by_rve;
      CREATE TABLE moduli (
        job_key TEXT PRIMARY KEY REFERENCES jobs(key) ON DELETE CASCADE,
        rve_key TEXT NOT NULL REFERENCES rves(key),
        boundary TEXT NOT NULL CHECK (boundary IN ('relaxed', 'affine')),
        lambda REAL NOT NULL, mu REAL NOT NULL, kappa REAL NOT NULL, gamma REAL NOT NULL,
        E REAL NOT NULL, nu REAL NOT NULL, G REAL NOT NULL, N REAL NOT NULL, l REAL NOT NULL,
        l_over_R REAL NOT NULL, fit_residual REAL NOT NULL, D TEXT NOT NULL, condensed_tangent TEXT,
        cubic TEXT NOT NULL);
      CREATE INDEX moduli_by_rve ON moduli (rve_key, boundary);
      INSERT INTO moduli SELECT job_key, rve_key, boundary, lambda, mu, kappa, gamma, E, nu, G, N, l, l_over_R,
        fit_residual, D, condensed_tangent, cubic FROM moduli_v3;
      DROP TABLE moduli_v3;
      ALTER TABLE jobs DROP COLUMN key_version;
      DELETE FROM schema_version; INSERT INTO schema_version VALUES (2, 'polargrain.conventions/1', 'then');
      COMMIT;)sql");
  }
  const auto version = [&] {
    SqliteConnection c(dir / "catalog.sqlite", true, "test");
    auto q = c.prepare("SELECT max(version) FROM schema_version");
    q.step();
    return q.integer(0);
  };
  ASSERT_EQ(version(), 2);
  {
    const Database reader(dir, Database::Mode::read_only);
    EXPECT_TRUE(reader.moduli(rve.key) == *relaxed.moduli);
  }
  EXPECT_EQ(version(), 2);  // a reader changes nothing
  JobRecord periodic = perturbation_job(2, rve.key, "periodic");
  periodic.moduli->isotropic.gamma = periodic.moduli->engineering.N = periodic.moduli->engineering.l =
      periodic.moduli->l_over_R = std::numeric_limits<double>::quiet_NaN();
  {
    Database db(dir, Database::Mode::write);
    db.store_job(periodic);
    EXPECT_TRUE(db.moduli(rve.key) == *relaxed.moduli);
    EXPECT_TRUE(std::isnan(db.moduli(rve.key, "periodic").isotropic.gamma));
    EXPECT_TRUE(db.verify().ok());
  }
  EXPECT_EQ(version(), 5);
  // Straight to version 5: the D columns of the kept row are its D.
  SqliteConnection c(dir / "catalog.sqlite", true, "test");
  auto q = c.prepare("SELECT D11, D12, D56, D66 FROM moduli WHERE job_key = ?1");
  q.bind(1, relaxed.key);
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.real(0), relaxed.moduli->D(0, 0));
  EXPECT_EQ(q.real(1), relaxed.moduli->D(0, 1));
  EXPECT_EQ(q.real(2), relaxed.moduli->D(4, 5));
  EXPECT_EQ(q.real(3), relaxed.moduli->D(5, 5));
}

// A catalog of schema version 3 (D as JSON text only) is read as it is -- identifications,
// the catalog table, verify -- and upgraded by the first writer, which adds D11 ... D66 and
// fills them from every row's D exactly; rows stored afterwards get them too; verify checks
// that the columns are D's entries.
TEST(Database, AVersion3CatalogIsReadAndUpgradedToNumericD) {
  const auto dir = scratch("schema_v3");
  const auto rve = cubic_rve(3);
  const auto relaxed = perturbation_job(1, rve.key, "relaxed");
  const auto affine = perturbation_job(2, rve.key, "affine");
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_jobs(std::vector<JobRecord>{relaxed, affine});
  }
  {  // back to version 3, as the previous build made it
    SqliteConnection c(dir / "catalog.sqlite", false, "test");
    std::string sql = "BEGIN;";
    for (int k = 0; k < 36; ++k) sql += fmt::format(" ALTER TABLE moduli DROP COLUMN D{}{};", k / 6 + 1, k % 6 + 1);
    sql += " ALTER TABLE jobs DROP COLUMN key_version;";
    sql += " DELETE FROM schema_version; INSERT INTO schema_version VALUES (3, 'polargrain.conventions/1', 'then');"
           " COMMIT;";
    c.execute(sql);
  }
  const auto version = [&] {
    SqliteConnection c(dir / "catalog.sqlite", true, "test");
    auto q = c.prepare("SELECT max(version) FROM schema_version");
    q.step();
    return q.integer(0);
  };
  const auto has_d_columns = [&] {
    SqliteConnection c(dir / "catalog.sqlite", true, "test");
    auto q = c.prepare("SELECT count(*) FROM pragma_table_info('moduli') WHERE name LIKE 'D__'");
    q.step();
    return q.integer(0);
  };
  ASSERT_EQ(version(), 3);
  ASSERT_EQ(has_d_columns(), 0);
  {
    const Database reader(dir, Database::Mode::read_only);
    EXPECT_TRUE(reader.moduli(rve.key, "affine") == *affine.moduli);
    const auto rows = reader.catalog_rows({.identifications_only = true});
    ASSERT_EQ(rows.size(), 2u);
    EXPECT_TRUE(rows[0].moduli->D == relaxed.moduli->D);
    EXPECT_TRUE(reader.verify().ok());
  }
  EXPECT_EQ(version(), 3);  // a reader changes nothing
  const auto later = perturbation_job(3, rve.key, "relaxed");
  {
    Database db(dir, Database::Mode::write);
    EXPECT_EQ(version(), 5);
    db.store_job(later);
    EXPECT_TRUE(db.moduli(rve.key, "affine") == *affine.moduli);
    db.write_index();
    EXPECT_TRUE(db.verify().ok());
  }
  EXPECT_EQ(has_d_columns(), 36);
  {
    SqliteConnection c(dir / "catalog.sqlite", true, "test");
    auto q = c.prepare("SELECT job_key, " + std::string("D11, D21, D35, D66") + " FROM moduli ORDER BY job_key");
    for (const JobRecord* job : {&relaxed, &affine, &later}) {
      ASSERT_TRUE(q.step());
      EXPECT_EQ(q.text(0), job->key);
      EXPECT_EQ(q.real(1), job->moduli->D(0, 0));
      EXPECT_EQ(q.real(2), job->moduli->D(1, 0));
      EXPECT_EQ(q.real(3), job->moduli->D(2, 4));
      EXPECT_EQ(q.real(4), job->moduli->D(5, 5));
    }
  }
  {  // a column that is not D's entry is a problem verify names
    SqliteConnection c(dir / "catalog.sqlite", false, "test");
    c.execute("UPDATE moduli SET D35 = D35 + 1 WHERE job_key = '" + affine.key + "'");
  }
  const Database reader(dir, Database::Mode::read_only);
  const auto report = reader.verify();
  ASSERT_EQ(report.problems.size(), 1u);
  EXPECT_NE(report.problems[0].find("moduli row " + affine.key + ": column D35"), std::string::npos)
      << report.problems[0];
}

TEST(Database, PathSamplesConcatenateTheDonePathJobs) {
  const auto dir = scratch("samples");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  const auto a = path_job(1, rve.key, 4);
  const auto b = path_job(2, rve.key, 3);
  db.store_jobs(std::vector<JobRecord>{b, a, perturbation_job(3, rve.key)});
  JobRecord failed = path_job(4, rve.key, 2);
  failed.status = job_status_failed;
  failed.failure_reason = "quasi-static solver did not converge at increment 2";
  failed.path.reset();
  db.store_job(failed);
  const auto samples = db.path_samples(rve.key);
  ASSERT_EQ(samples.size(), 7u);
  ASSERT_EQ(samples.job_keys, (std::vector<std::string>{"path-1", "path-2"}));
  EXPECT_TRUE(samples.E.topRows(4) == a.path->E);
  EXPECT_TRUE(samples.S.bottomRows(3) == b.path->S);
  ASSERT_EQ(samples.tangent.size(), 7u);
  EXPECT_TRUE(samples.tangent[4] == b.path->tangent[0]);
  EXPECT_EQ(samples.job, (std::vector<std::size_t>{0, 0, 0, 0, 1, 1, 1}));
  EXPECT_FALSE(db.has_job(failed.key));
  const auto stored = db.read_job(failed.key);
  EXPECT_EQ(stored.status, "failed");
  EXPECT_EQ(stored.failure_reason, failed.failure_reason);
  EXPECT_FALSE(stored.path.has_value());
  db.write_index();  // while a writer runs, responses.h5 may lag the catalog by 2 s
  EXPECT_TRUE(db.verify().ok());
}

TEST(Database, PathJobsOfOneBoundaryReadEachShardOnce) {
  const auto dir = scratch("path_jobs");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  std::vector<JobRecord> jobs;
  for (int i = 1; i <= 3; ++i) {
    jobs.push_back(path_job(i, rve.key, 2 + i, i != 2));
    jobs.back().definition["boundary"] = i == 3 ? "affine" : "relaxed";
  }
  db.store_jobs(std::vector<JobRecord>{jobs[2], jobs[0]});  // one shard for two jobs
  db.store_job(jobs[1]);
  const auto relaxed = db.path_jobs(rve.key, "relaxed");
  ASSERT_EQ(relaxed.size(), 2u);
  EXPECT_EQ(relaxed[0].key, "path-1");
  EXPECT_EQ(relaxed[1].key, "path-2");
  EXPECT_TRUE(relaxed[0].path.S == jobs[0].path->S);
  EXPECT_TRUE(relaxed[1].path.tangent.empty());
  EXPECT_EQ(relaxed[0].definition, jobs[0].definition);
  EXPECT_EQ(db.path_jobs(rve.key).size(), 3u);
  const auto affine = db.path_samples(rve.key, "affine");
  ASSERT_EQ(affine.job_keys, std::vector<std::string>{"path-3"});
  EXPECT_TRUE(affine.E == jobs[2].path->E);
  EXPECT_TRUE(db.path_samples(rve.key, "relaxed").tangent.empty());  // path-2 has none
  EXPECT_EQ(message_of([&] { db.path_jobs("nope"); }), "database " + dir.string() + ": no RVE nope");
}

TEST(Database, KeysResolveFromUniquePrefixesOfSixCharacters) {
  const auto dir = scratch("prefixes");
  Database db(dir, Database::Mode::write);
  auto rve = cubic_rve(3);
  for (const char* key : {"a47aeb2ca6c022dc", "a47aeb99ffff0000", "c0ffee00rve", "abc"}) {
    rve.key = key;
    db.store_rve(rve);
  }
  for (const char* key : {"c0ffee1234567890", "c0ffee9876543210"}) {
    JobRecord job = perturbation_job(1, "abc");
    job.key = key;
    db.store_job(job);
  }
  const std::string where = "database " + dir.string() + ": ";
  EXPECT_EQ(db.resolve_rve_key("a47aeb2ca6c0"), "a47aeb2ca6c022dc");  // the 12 characters the logs print
  EXPECT_EQ(db.resolve_rve_key("a47aeb2"), "a47aeb2ca6c022dc");
  EXPECT_EQ(db.resolve_rve_key("a47aeb2ca6c022dc"), "a47aeb2ca6c022dc");
  EXPECT_EQ(db.resolve_rve_key("abc"), "abc");  // a whole key may be shorter than a prefix
  EXPECT_EQ(message_of([&] { db.resolve_rve_key("a47aeb"); }),
            where + "RVE key prefix a47aeb is ambiguous: a47aeb2ca6c0, a47aeb99ffff");
  EXPECT_EQ(message_of([&] { db.resolve_rve_key("a47ae"); }),
            where + "no RVE a47ae (a key prefix needs at least 6 characters)");
  EXPECT_EQ(message_of([&] { db.resolve_rve_key("ffffff"); }), where + "no RVE ffffff");
  EXPECT_EQ(message_of([&] { db.resolve_rve_key("a47aeb2ca6c022dcX"); }), where + "no RVE a47aeb2ca6c022dcX");
  EXPECT_EQ(db.resolve_job_key("c0ffee1"), "c0ffee1234567890");
  EXPECT_EQ(message_of([&] { db.resolve_job_key("c0ffee"); }),
            where + "job key prefix c0ffee is ambiguous: c0ffee123456, c0ffee987654");
  EXPECT_EQ(message_of([&] { db.resolve_job_key("a47aeb2ca6c0"); }), where + "no job a47aeb2ca6c0");
  const ResolvedKey job = db.resolve_key("c0ffee98");
  EXPECT_EQ(job.kind, ResolvedKey::Kind::job);
  EXPECT_EQ(job.key, "c0ffee9876543210");
  EXPECT_EQ(db.resolve_key("c0ffee00").kind, ResolvedKey::Kind::rve);
  EXPECT_EQ(message_of([&] { db.resolve_key("c0ffee"); }),
            where + "RVE or job key prefix c0ffee is ambiguous: RVE c0ffee00rve, job c0ffee123456, job c0ffee987654");
}

/// A relaxed perturbation job of `rve_key` with this key and definition (D from `i`).
JobRecord identification_job(int i, const std::string& key, const std::string& rve_key,
                             const nlohmann::json& definition) {
  JobRecord job = perturbation_job(i, rve_key);
  job.key = key;
  job.definition = definition;
  return job;
}

TEST(Database, SeveralIdentificationsOfOneRveAreNeverChosenSilently) {
  const auto dir = scratch("identifications");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  const nlohmann::json zero = {0.0, 0.0, 0.0, 0.0, 0.0, 0.0};
  const JobRecord fine = identification_job(
      1, "1d00000000001111", rve.key,
      {{"type", "perturbation"}, {"boundary", "relaxed"}, {"delta", 1e-6}, {"prestrain", zero}});
  const JobRecord coarse = identification_job(
      2, "2d00000000002222", rve.key,
      {{"type", "perturbation"}, {"boundary", "relaxed"}, {"delta", 2e-6}, {"prestrain", zero}});
  db.store_job(fine);
  db.store_job(coarse);  // finished last: the old lookup took it silently
  const std::string where = "database " + dir.string() + ": ";
  const std::string fine_text = "job 1d0000000000 (relaxed, delta 1e-06, second_order, consistent)";
  const std::string coarse_text = "job 2d0000000000 (relaxed, delta 2e-06, second_order, consistent)";
  EXPECT_EQ(message_of([&] { db.moduli(rve.key); }),
            where + "RVE " + rve.key + ": 2 identifications match relaxed: " + fine_text + ", " + coarse_text +
                "; name the delta, curvature map, couple-stress form or prestrain of the one to use");

  const IdentifiedModuli chosen = db.identification(rve.key, {.boundary = RveBoundary::relaxed, .delta = 2e-6});
  EXPECT_EQ(chosen.job_key, coarse.key);
  EXPECT_TRUE(chosen.moduli.D == coarse.moduli->D);
  EXPECT_TRUE(chosen.moduli == *coarse.moduli);
  EXPECT_EQ(chosen.definition.delta, 2e-6);
  EXPECT_EQ(chosen.definition.curvature_map, "second_order");
  const IdentifiedModuli by_default = db.identification(rve.key,
                                                        IdentificationQuery::exactly(IdentificationDefinition{}));
  EXPECT_EQ(by_default.job_key, fine.key);
  EXPECT_TRUE(by_default.moduli.D == fine.moduli->D);

  EXPECT_EQ(message_of([&] { db.identification(rve.key, {.delta = 3e-6}); }),
            where + "no relaxed moduli with delta 3e-06 for RVE " + rve.key + "; its identifications: " + fine_text +
                ", " + coarse_text);
  EXPECT_EQ(message_of([&] { db.moduli(rve.key, "affine"); }),
            where + "no affine moduli for RVE " + rve.key + "; its identifications: " + fine_text + ", " + coarse_text);

  // Another curvature map at the default delta: the delta alone no longer tells them apart.
  db.store_job(identification_job(
      3, "3d00000000003333", rve.key,
      {{"type", "perturbation"}, {"boundary", "relaxed"}, {"delta", 1e-6}, {"curvature_map", "rotation_only"}}));
  EXPECT_NE(message_of([&] { db.identification(rve.key, {.delta = 1e-6}); })
                .find("2 identifications match relaxed with delta 1e-06: " + fine_text +
                      ", job 3d0000000000 (relaxed, delta 1e-06, rotation_only, consistent)"),
            std::string::npos);
  EXPECT_EQ(db.identification(rve.key, {.delta = 1e-6, .curvature_map = "second_order"}).job_key, fine.key);
  EXPECT_EQ(db.identification(rve.key, {.curvature_map = "rotation_only"}).job_key, "3d00000000003333");
  EXPECT_EQ(db.identifications(rve.key).size(), 3u);
}

TEST(Database, OneIdentificationIsTheBoundaryLookup) {
  const auto dir = scratch("one_identification");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  const JobRecord job = perturbation_job(4, rve.key, "affine");  // delta 5e-6: not the default, still the one
  db.store_job(job);
  EXPECT_TRUE(db.moduli(rve.key, "affine") == *job.moduli);
  const IdentifiedModuli id = db.identification(rve.key, {.boundary = RveBoundary::affine});
  EXPECT_EQ(id.job_key, job.key);
  EXPECT_EQ(id.definition.boundary, RveBoundary::affine);
  EXPECT_EQ(id.definition.delta, job.definition["delta"].get<double>());
  EXPECT_EQ(id.definition.couple_stress_form, "consistent");
}

TEST(JobKey, TheRecipeGivesTheKeysStoredDatabasesHold) {
  // The relaxed job of configs/campaigns/identify_cubic_5x5.json. Key version 2 is the key
  // the sampler stored it under before job_key_version 3 (and before the recipe moved to
  // database/job_key.hpp); version 3 changes every key on purpose: the stale jobs of an old
  // database are recomputed, not reused (core/content_key.hpp).
  const std::string rve = "a47aeb2ca6c022dcb294412edb24a330141600778758969b16c8a3bc1cc14954";
  const nlohmann::json definition = {
      {"type", "perturbation"}, {"boundary", "relaxed"}, {"delta", 1e-6}, {"prestrain", {0, 0, 0, 0, 0, 0}}};
  EXPECT_EQ(job_content_key(rve, definition, {}, 2), "cce4620b06409ea1fd441d5e5e231fa7a39513b1ba91ac8dafa63174e0db1ee5");
  ASSERT_EQ(job_key_version, 3);
  EXPECT_EQ(job_content_key(rve, definition, {}), "a841a02e0300b560c31dee9da7b8bc8f090336057df023f848be89de335beb8f");
}

// The key version is stored per job: of two identifications of one RVE with the same
// definition, one of an older key version (stale) and one of this build's, the lookup takes
// the current one and lists both; with only stale ones it takes the stale one; two current
// ones are still ambiguous.
TEST(Database, LookupsPreferTheCurrentKeyVersionOverStaleJobs) {
  const auto dir = scratch("key_versions");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  JobRecord stale = perturbation_job(1, rve.key, "periodic");
  stale.key_version = 2;
  stale.moduli->isotropic.gamma = stale.moduli->engineering.N = std::numeric_limits<double>::quiet_NaN();
  db.store_job(stale);
  // Only a stale one: used (an old database read as it is).
  EXPECT_EQ(db.identification(rve.key, {.boundary = RveBoundary::periodic}).job_key, stale.key);
  JobRecord current = stale;
  current.key = "perturbation-1-v3";
  current.key_version = job_key_version;
  current.moduli->D(4, 4) = 42.0;  // the second-order cell's curvature row
  db.store_job(current);
  const IdentifiedModuli chosen = db.identification(rve.key, {.boundary = RveBoundary::periodic});
  EXPECT_EQ(chosen.job_key, current.key);
  EXPECT_EQ(chosen.key_version, job_key_version);
  EXPECT_FALSE(chosen.stale());
  EXPECT_EQ(db.moduli(rve.key, "periodic").D(4, 4), 42.0);
  const auto all = db.identifications(rve.key);
  ASSERT_EQ(all.size(), 2u);
  EXPECT_EQ(all[0].job_key, stale.key);
  EXPECT_TRUE(all[0].stale());
  EXPECT_EQ(all[0].key_version, 2);
  const auto jobs = db.list_jobs(rve.key);
  ASSERT_EQ(jobs.size(), 2u);
  EXPECT_EQ(jobs[0].key_version, 2);
  EXPECT_TRUE(jobs[0].stale());
  EXPECT_EQ(jobs[1].key_version, job_key_version);
  EXPECT_FALSE(jobs[1].stale());
  EXPECT_EQ(db.read_job(stale.key).key_version, 2);
  const auto rows = db.catalog_rows({.identifications_only = true});
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].job.key_version, 2);
  EXPECT_EQ(rows[1].job.key_version, job_key_version);
  // Two current ones of the same definition: ambiguous, as before.
  JobRecord twin = current;
  twin.key = "perturbation-1-v3-twin";
  db.store_job(twin);
  const std::string m = message_of([&] { db.identification(rve.key, {.boundary = RveBoundary::periodic}); });
  EXPECT_NE(m.find("2 identifications match periodic"), std::string::npos) << m;
  EXPECT_EQ(m.find("stale"), std::string::npos) << m;  // the stale one is not a candidate
  // A key version this build does not know is refused.
  JobRecord future = perturbation_job(2, rve.key);
  future.key_version = job_key_version + 1;
  EXPECT_NE(message_of([&] { db.store_job(future); }).find("key version 4 is not one this build knows"),
            std::string::npos);
}

// A catalog of schema version 4 (no jobs.key_version) opens read-only as it is -- lookups,
// jobs (key version 0: not recorded, so stale), the catalog table, verify -- and a writer
// upgrades it to version 5, the old jobs' key version NULL; a current job stored afterwards
// is the one the lookup takes.
TEST(Database, AVersion4CatalogIsReadAndUpgradedWithKeyVersions) {
  const auto dir = scratch("schema_v4");
  const auto rve = cubic_rve(3);
  const auto relaxed = perturbation_job(1, rve.key, "relaxed");
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_job(relaxed);
  }
  {  // back to version 4, as the previous build made it
    SqliteConnection c(dir / "catalog.sqlite", false, "test");
    c.execute("BEGIN; ALTER TABLE jobs DROP COLUMN key_version; DELETE FROM schema_version; "
              "INSERT INTO schema_version VALUES (4, 'polargrain.conventions/1', 'then'); COMMIT;");
  }
  const auto version = [&] {
    SqliteConnection c(dir / "catalog.sqlite", true, "test");
    auto q = c.prepare("SELECT max(version) FROM schema_version");
    q.step();
    return q.integer(0);
  };
  ASSERT_EQ(version(), 4);
  {
    const Database reader(dir, Database::Mode::read_only);
    EXPECT_TRUE(reader.moduli(rve.key) == *relaxed.moduli);
    const auto jobs = reader.list_jobs();
    ASSERT_EQ(jobs.size(), 1u);
    EXPECT_EQ(jobs[0].key_version, 0);
    EXPECT_TRUE(jobs[0].stale());
    EXPECT_EQ(reader.read_job(relaxed.key).key_version, 0);
    EXPECT_EQ(reader.catalog_rows({}).size(), 1u);
    EXPECT_TRUE(reader.identifications(rve.key).at(0).stale());
    EXPECT_TRUE(reader.verify().ok());
  }
  EXPECT_EQ(version(), 4);  // a reader changes nothing
  JobRecord current = relaxed;
  current.key = "perturbation-1-v3";
  current.key_version = job_key_version;
  current.moduli->D(0, 0) = 7.0;
  {
    Database db(dir, Database::Mode::write);
    EXPECT_EQ(version(), 5);
    EXPECT_EQ(db.list_jobs().at(0).key_version, 0);  // not recorded
    db.store_job(current);
    EXPECT_EQ(db.identification(rve.key, {.boundary = RveBoundary::relaxed}).job_key, current.key);
    EXPECT_TRUE(db.verify().ok());
  }
  SqliteConnection c(dir / "catalog.sqlite", true, "test");
  auto q = c.prepare("SELECT key, key_version FROM jobs ORDER BY key");
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.text(0), relaxed.key);
  EXPECT_TRUE(q.is_null(1));
  ASSERT_TRUE(q.step());
  EXPECT_EQ(q.integer(1), job_key_version);
}

TEST(Database, StoringAKeyAgainReplacesWithoutDuplicates) {
  const auto dir = scratch("replace");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  JobRecord failed = perturbation_job(1, rve.key);
  failed.status = job_status_failed;
  failed.failure_reason = "diverged";
  failed.moduli.reset();
  db.store_job(failed);
  const auto first = perturbation_job(1, rve.key);
  db.store_job(first);
  JobRecord second = perturbation_job(1, rve.key);
  second.moduli->D(0, 0) = 42.0;
  db.store_job(second);
  db.store_job(failed);  // a failure never replaces a done result
  EXPECT_EQ(db.list_jobs().size(), 1u);
  expect_same_job(db.read_job(first.key), second);
  db.write_index();
  const auto report = db.verify();
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir / "shards" / "jobs"), fs::directory_iterator{}), 1);
}

TEST(Database, RejectsInvalidRecordsNamingKeyAndField) {
  const auto dir = scratch("invalid");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  auto job = perturbation_job(1, rve.key);
  job.rve_key = "unknown";
  EXPECT_NE(message_of([&] { db.store_job(job); }).find("job perturbation-1: no RVE unknown"), std::string::npos);
  job = perturbation_job(1, rve.key);
  job.kind = "pertubation";
  EXPECT_NE(message_of([&] { db.store_job(job); }).find("kind must be"), std::string::npos);
  job = perturbation_job(1, rve.key);
  job.key = "../escape";
  EXPECT_NE(message_of([&] { db.store_job(job); }).find("key must be"), std::string::npos);
  job = path_job(1, rve.key, 3);
  job.path->micro_state["coordination"].pop_back();
  EXPECT_NE(message_of([&] { db.store_job(job); }).find("micro_state.coordination"), std::string::npos);
  job = perturbation_job(1, rve.key);
  job.moduli.reset();
  EXPECT_NE(message_of([&] { db.store_job(job); }).find("needs moduli"), std::string::npos);
  EXPECT_TRUE(db.list_jobs().empty());
}

TEST(Database, CampaignsRecordTheirJobs) {
  const auto dir = scratch("campaigns");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  const auto id = db.begin_campaign("identify_cubic_3x3", {{"database", "db"}});
  db.store_job(perturbation_job(1, rve.key));
  db.add_campaign_job(id, "perturbation-1", false);
  db.add_campaign_jobs(id, std::vector<std::string>{"perturbation-2", "perturbation-3"}, true);
  db.finish_campaign(id, {{"jobs_run", 1}});
  const auto campaigns = db.list_campaigns();
  ASSERT_EQ(campaigns.size(), 1u);
  EXPECT_EQ(campaigns[0].name, "identify_cubic_3x3");
  EXPECT_EQ(campaigns[0].summary, (nlohmann::json{{"jobs_run", 1}}));
  EXPECT_FALSE(campaigns[0].finished.empty());
  EXPECT_NE(message_of([&] { db.finish_campaign(id + 7, {}); }).find("no campaign"), std::string::npos);
  const auto reused = "sqlite3 '" + (dir / "catalog.sqlite").string() +
                      "' 'SELECT group_concat(job_key) FROM campaign_jobs WHERE reused = 1' > '" +
                      (dir.parent_path() / "campaign_jobs.txt").string() + "'";
  ASSERT_EQ(std::system(reused.c_str()), 0);
  EXPECT_EQ(file_text(dir.parent_path() / "campaign_jobs.txt"), "perturbation-2,perturbation-3\n");
}

TEST(Database, OneWriterAtATime) {
  const auto dir = scratch("lock");
  Database writer(dir, Database::Mode::write);
  EXPECT_NE(message_of([&] { Database second(dir, Database::Mode::write); }).find("another writer (pid "),
            std::string::npos);
  const Database reader(dir, Database::Mode::read_only);  // readers are never locked out
  EXPECT_TRUE(reader.list_rves().empty());
  EXPECT_NE(message_of([&] {
              const_cast<Database&>(reader).store_rve(cubic_rve(3));
            }).find("needs the database opened for writing"),
            std::string::npos);
}

TEST(Database, RefusesWhatIsNotADatabase) {
  const auto dir = scratch("not_a_database");
  EXPECT_EQ(message_of([&] { Database db(dir, Database::Mode::read_only); }),
            "database " + dir.string() + ": not a database (no such directory)");
  fs::create_directories(dir);
  std::ofstream(dir / "notes.txt") << "mine\n";
  EXPECT_EQ(message_of([&] { Database db(dir, Database::Mode::read_only); }),
            "database " + dir.string() + ": not a database (no catalog.sqlite)");
  EXPECT_NE(message_of([&] { Database db(dir, Database::Mode::write); }).find("not empty: refusing"),
            std::string::npos);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}), 1);
  // A catalog.sqlite that is not SQLite.
  std::ofstream(dir / "catalog.sqlite") << "not sqlite at all, just text that is long enough to be a header......\n";
  EXPECT_NE(message_of([&] { Database db(dir, Database::Mode::read_only); }).find("catalog.sqlite"), std::string::npos);
}

TEST(Database, RefusesANewerSchema) {
  const auto dir = scratch("newer_schema");
  { Database db(dir, Database::Mode::write); }
  {
    const auto command = "sqlite3 '" + (dir / "catalog.sqlite").string() +
                         "' 'INSERT INTO schema_version VALUES (6, \"x\", \"now\")'";
    ASSERT_EQ(std::system(command.c_str()), 0);
  }
  const auto before = snapshot(dir);
  for (auto mode : {Database::Mode::read_only, Database::Mode::write})
    EXPECT_NE(message_of([&] { Database db(dir, mode); }).find("schema version 6, newer than this build's 5"),
              std::string::npos);
  EXPECT_EQ(snapshot(dir), before);
}

TEST(Database, RefusesASchemaOneCatalogNamingTheVersion) {
  const auto dir = scratch("old_schema");
  { Database db(dir, Database::Mode::write); }
  const auto command = "sqlite3 '" + (dir / "catalog.sqlite").string() + "' 'UPDATE schema_version SET version = 1'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  const auto before = snapshot(dir);
  for (auto mode : {Database::Mode::read_only, Database::Mode::write}) {
    const auto message = message_of([&] { Database db(dir, mode); });
    EXPECT_NE(message.find("catalog.sqlite has schema version 1 (one HDF5 group per job), which this build (version 5"),
              std::string::npos)
        << message;
    EXPECT_EQ(message.find('\n'), std::string::npos);
  }
  EXPECT_EQ(snapshot(dir), before);
}

// A store_jobs batch is one shard file with one table row per job, whatever their kinds and
// optional parts; replacing some of its jobs keeps the file for the others, replacing all
// of them removes it.
TEST(Database, ABatchIsOneShardWithARowPerJob) {
  const auto dir = scratch("batch_tables");
  const auto rve = cubic_rve(3);
  Database db(dir, Database::Mode::write);
  db.store_rve(rve);
  std::vector<JobRecord> batch{perturbation_job(1, rve.key), path_job(2, rve.key, 5), perturbation_job(3, rve.key),
                               path_job(4, rve.key, 3, false), path_job(5, rve.key, 0)};
  batch[2].moduli->condensed_tangent.reset();
  batch[3].path->micro_state.erase("coordination");  // columns may differ between jobs
  batch[3].path->micro_state["own_column"] = {1.5, 2.5, 3.5};
  db.store_jobs(batch);
  const auto shards = [&] {
    return std::distance(fs::directory_iterator(dir / "shards" / "jobs"), fs::directory_iterator{});
  };
  EXPECT_EQ(shards(), 1);
  for (const auto& job : batch) expect_same_job(db.read_job(job.key), job);
  // The catalog names the row of each job in its kind's table.
  const auto rows =
      "sqlite3 '" + (dir / "catalog.sqlite").string() +
      "' 'SELECT group_concat(key || \":\" || shard_row, \" \") FROM (SELECT * FROM jobs ORDER BY key)' > '" +
      (dir.parent_path() / "rows.txt").string() + "'";
  ASSERT_EQ(std::system(rows.c_str()), 0);
  EXPECT_EQ(file_text(dir.parent_path() / "rows.txt"),
            "path-2:0 path-4:1 path-5:2 perturbation-1:0 perturbation-3:1\n");

  JobRecord changed = perturbation_job(1, rve.key);
  changed.moduli->D(1, 1) = -7.0;
  db.store_job(changed);
  EXPECT_EQ(shards(), 2);  // the batch's file still holds the other four jobs
  expect_same_job(db.read_job(changed.key), changed);
  expect_same_job(db.read_job("path-4"), batch[3]);
  db.write_index();
  auto report = db.verify();
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
  std::vector<JobRecord> rest{batch[1], batch[2], batch[3], batch[4]};
  db.store_jobs(rest);
  EXPECT_EQ(shards(), 2);  // no row names the first batch's file any more: deleted
  db.write_index();
  report = db.verify();
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
}

// A writer's open rebuilds responses.h5 only when it does not match the catalog (after a
// kill between a commit and the rebuild); a rerun that stores nothing leaves it as it is.
TEST(Database, WriterOpenRebuildsTheIndexOnlyWhenStale) {
  const auto dir = scratch("index_on_open");
  const auto rve = cubic_rve(3);
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_job(perturbation_job(1, rve.key));
  }
  const auto index = dir / "responses.h5";
  const auto stale = dir.parent_path() / "stale_responses.h5";
  fs::copy_file(index, stale, fs::copy_options::overwrite_existing);
  const auto time_of = [&] { return fs::last_write_time(index); };
  const auto written = time_of();
  std::this_thread::sleep_for(std::chrono::milliseconds(20));
  { Database db(dir, Database::Mode::write); }
  EXPECT_EQ(time_of(), written) << "a current index was rewritten";
  {
    Database db(dir, Database::Mode::write);
    db.store_job(perturbation_job(2, rve.key));
  }
  // As if killed after the commit and before the index was rebuilt.
  fs::copy_file(stale, index, fs::copy_options::overwrite_existing);
  // verify reads it as a writer's last commits not yet linked: a note, not a problem.
  const auto stale_report = Database(dir, Database::Mode::read_only).verify();
  EXPECT_TRUE(stale_report.ok()) << stale_report.problems.front();
  ASSERT_EQ(stale_report.notes.size(), 1u);
  EXPECT_NE(stale_report.notes[0].find("responses.h5 was built at catalog generation"), std::string::npos);
  { Database db(dir, Database::Mode::write); }
  const auto report = Database(dir, Database::Mode::read_only).verify();
  EXPECT_TRUE(report.ok()) << (report.problems.empty() ? "" : report.problems[0]);
  EXPECT_TRUE(report.notes.empty());
}

}  // namespace
}  // namespace polargrain::database

namespace polargrain::database::testing {
namespace {

// A shard describes itself to h5py (counts int, strings UTF-8, units on the timed and
// moduli columns), and a shard of the earlier form (counts float64, no units) still reads to
// the same jobs (tests/database/check_job_shard_types.py makes it from a new one).
TEST(Database, ShardCountsAreIntegersStringsUtf8AndOldShardsStillRead) {
  const auto dir = scratch("shard_types");
  const auto rve = cubic_rve(3);
  const std::vector<JobRecord> batch{perturbation_job(1, rve.key), path_job(2, rve.key, 4)};
  {
    Database db(dir, Database::Mode::write);
    db.store_rve(rve);
    db.store_jobs(batch);
  }
  std::vector<fs::path> shards;
  for (const auto& entry : fs::directory_iterator(dir / "shards" / "jobs")) shards.push_back(entry.path());
  ASSERT_EQ(shards.size(), 1u);
  const std::string script = std::string(POLARGRAIN_SOURCE_DIR) + "/tests/database/check_job_shard_types.py";
  const auto python = [&](const char* mode) {
    return std::system(("/usr/bin/python3 " + script + " " + mode + " '" + shards[0].string() + "'").c_str());
  };
  EXPECT_EQ(python("check"), 0);
  ASSERT_EQ(python("age"), 0);
  EXPECT_NE(python("check"), 0);  // the aged shard is of the old form
  const Database db(dir, Database::Mode::read_only);
  for (const auto& job : batch) expect_same_job(db.read_job(job.key), job);
}

}  // namespace
}  // namespace polargrain::database::testing
