#pragma once
// The catalog's SQL schema, version 3 (documented column by column in docs/database.md §2).
// A change of tables or columns bumps database::schema_version. Version 2 = version 1 plus
// jobs.shard_row (a job is one row of its shard's table) and generation (bumped by every
// transaction that changes what responses.h5 links). Version 3 = version 2 with the moduli
// table taking boundary 'periodic' and NULL gamma, N, l and l_over_R (unset: the periodic
// boundary's first-order moduli); a writer upgrades a version 2 catalog by rebuilding that
// table (catalog_upgrade_v2_to_v3), readers read version 2 as it is. Version 4 = version 3
// with D numerically beside its JSON text: the moduli columns D11 ... D66 (1-based, the
// 6-vector order), so that SQL and pandas read D without json.loads; a writer upgrades a
// version 3 catalog by adding them (catalog_upgrade_v3_to_v4) and filling them from D, a
// version 2 one by the rebuild of version 3 with them; readers read versions 2 and 3 as
// they are (the catalog's own readers read D from its JSON). Version 5 = version 4 with
// jobs.key_version (the job_key_version a job's key was computed with; NULL for the jobs of
// an older catalog: not recorded), so that lookups prefer the current version's jobs; a
// writer upgrades a version 2, 3 or 4 catalog by adding it (catalog_upgrade_v4_to_v5, after
// the upgrades to 4), readers read versions 2 to 4 as they are (every key version 0: not
// recorded). Internal to database/.
namespace polargrain::database {

inline constexpr const char* catalog_tables_but_moduli = R"sql(
CREATE TABLE schema_version (
  version     INTEGER NOT NULL,
  conventions TEXT    NOT NULL,
  created     TEXT    NOT NULL
);
CREATE TABLE generation (
  value INTEGER NOT NULL
);
CREATE TABLE rves (
  key                 TEXT PRIMARY KEY,
  packing_type        TEXT    NOT NULL,
  n_particles         INTEGER NOT NULL,
  n_boundary          INTEGER NOT NULL,
  n_pairs             INTEGER NOT NULL,
  mean_radius         REAL    NOT NULL,
  volume              REAL    NOT NULL,
  porosity            REAL    NOT NULL,
  coordination_number REAL    NOT NULL,
  material            TEXT    NOT NULL,
  shard               TEXT    NOT NULL,
  shard_sha256        TEXT    NOT NULL,
  stored              TEXT    NOT NULL
);
CREATE TABLE jobs (
  key            TEXT PRIMARY KEY,
  rve_key        TEXT NOT NULL REFERENCES rves(key),
  kind           TEXT NOT NULL CHECK (kind IN ('perturbation', 'paths')),
  status         TEXT NOT NULL CHECK (status IN ('done', 'failed')),
  failure_reason TEXT NOT NULL,
  definition     TEXT NOT NULL,
  started        TEXT NOT NULL,
  finished       TEXT NOT NULL,
  wall_seconds   REAL NOT NULL,
  n_rows         INTEGER NOT NULL,
  shard          TEXT,
  shard_sha256   TEXT,
  stored         TEXT NOT NULL,
  shard_row      INTEGER,
  key_version    INTEGER
);
CREATE INDEX jobs_by_rve ON jobs (rve_key, kind, status);
CREATE TABLE campaigns (
  id       INTEGER PRIMARY KEY AUTOINCREMENT,
  name     TEXT NOT NULL,
  config   TEXT NOT NULL,
  started  TEXT NOT NULL,
  finished TEXT,
  summary  TEXT
);
CREATE TABLE campaign_jobs (
  campaign_id INTEGER NOT NULL REFERENCES campaigns(id),
  job_key     TEXT    NOT NULL,
  reused      INTEGER NOT NULL,
  PRIMARY KEY (campaign_id, job_key)
);
)sql";

/// The moduli table and its index.
inline constexpr const char* catalog_moduli_table = R"sql(
CREATE TABLE moduli (
  job_key           TEXT PRIMARY KEY REFERENCES jobs(key) ON DELETE CASCADE,
  rve_key           TEXT NOT NULL REFERENCES rves(key),
  boundary          TEXT NOT NULL CHECK (boundary IN ('relaxed', 'affine', 'periodic')),
  lambda REAL NOT NULL, mu REAL NOT NULL, kappa REAL NOT NULL, gamma REAL,
  E REAL NOT NULL, nu REAL NOT NULL, G REAL NOT NULL, N REAL, l REAL,
  l_over_R          REAL,
  fit_residual      REAL NOT NULL,
  D                 TEXT NOT NULL,
  condensed_tangent TEXT,
  cubic             TEXT NOT NULL,
  D11 REAL, D12 REAL, D13 REAL, D14 REAL, D15 REAL, D16 REAL,
  D21 REAL, D22 REAL, D23 REAL, D24 REAL, D25 REAL, D26 REAL,
  D31 REAL, D32 REAL, D33 REAL, D34 REAL, D35 REAL, D36 REAL,
  D41 REAL, D42 REAL, D43 REAL, D44 REAL, D45 REAL, D46 REAL,
  D51 REAL, D52 REAL, D53 REAL, D54 REAL, D55 REAL, D56 REAL,
  D61 REAL, D62 REAL, D63 REAL, D64 REAL, D65 REAL, D66 REAL
);
CREATE INDEX moduli_by_rve ON moduli (rve_key, boundary);
)sql";

/// Version 2 to 3 in the writer's transaction: the moduli table rebuilt with the version 3
/// constraints, its rows kept (SQLite cannot alter a CHECK constraint in place).
inline constexpr const char* catalog_upgrade_v2_to_v3 = R"sql(
ALTER TABLE moduli RENAME TO moduli_v2;
DROP INDEX IF EXISTS moduli_by_rve;
)sql";
inline constexpr const char* catalog_upgrade_v2_to_v3_copy = R"sql(
INSERT INTO moduli (job_key, rve_key, boundary, lambda, mu, kappa, gamma, E, nu, G, N, l, l_over_R, fit_residual, D,
                    condensed_tangent, cubic)
  SELECT job_key, rve_key, boundary, lambda, mu, kappa, gamma, E, nu, G, N, l, l_over_R, fit_residual, D,
         condensed_tangent, cubic FROM moduli_v2;
DROP TABLE moduli_v2;
)sql";

/// Version 3 to 4 in the writer's transaction: the D columns added (NULL until
/// Database::Impl::fill_moduli_d_columns fills them from D's JSON).
inline constexpr const char* catalog_upgrade_v3_to_v4 = R"sql(
ALTER TABLE moduli ADD COLUMN D11 REAL;
ALTER TABLE moduli ADD COLUMN D12 REAL;
ALTER TABLE moduli ADD COLUMN D13 REAL;
ALTER TABLE moduli ADD COLUMN D14 REAL;
ALTER TABLE moduli ADD COLUMN D15 REAL;
ALTER TABLE moduli ADD COLUMN D16 REAL;
ALTER TABLE moduli ADD COLUMN D21 REAL;
ALTER TABLE moduli ADD COLUMN D22 REAL;
ALTER TABLE moduli ADD COLUMN D23 REAL;
ALTER TABLE moduli ADD COLUMN D24 REAL;
ALTER TABLE moduli ADD COLUMN D25 REAL;
ALTER TABLE moduli ADD COLUMN D26 REAL;
ALTER TABLE moduli ADD COLUMN D31 REAL;
ALTER TABLE moduli ADD COLUMN D32 REAL;
ALTER TABLE moduli ADD COLUMN D33 REAL;
ALTER TABLE moduli ADD COLUMN D34 REAL;
ALTER TABLE moduli ADD COLUMN D35 REAL;
ALTER TABLE moduli ADD COLUMN D36 REAL;
ALTER TABLE moduli ADD COLUMN D41 REAL;
ALTER TABLE moduli ADD COLUMN D42 REAL;
ALTER TABLE moduli ADD COLUMN D43 REAL;
ALTER TABLE moduli ADD COLUMN D44 REAL;
ALTER TABLE moduli ADD COLUMN D45 REAL;
ALTER TABLE moduli ADD COLUMN D46 REAL;
ALTER TABLE moduli ADD COLUMN D51 REAL;
ALTER TABLE moduli ADD COLUMN D52 REAL;
ALTER TABLE moduli ADD COLUMN D53 REAL;
ALTER TABLE moduli ADD COLUMN D54 REAL;
ALTER TABLE moduli ADD COLUMN D55 REAL;
ALTER TABLE moduli ADD COLUMN D56 REAL;
ALTER TABLE moduli ADD COLUMN D61 REAL;
ALTER TABLE moduli ADD COLUMN D62 REAL;
ALTER TABLE moduli ADD COLUMN D63 REAL;
ALTER TABLE moduli ADD COLUMN D64 REAL;
ALTER TABLE moduli ADD COLUMN D65 REAL;
ALTER TABLE moduli ADD COLUMN D66 REAL;
)sql";

/// Version 4 to 5 in the writer's transaction: the jobs' key version (NULL: not recorded).
inline constexpr const char* catalog_upgrade_v4_to_v5 = R"sql(
ALTER TABLE jobs ADD COLUMN key_version INTEGER;
)sql";
}  // namespace polargrain::database
