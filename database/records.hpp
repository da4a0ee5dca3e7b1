#pragma once
// The value types stored in and read from an RVE response database (docs/database.md).
// Plain values: Eigen matrices, std::vector, nlohmann::json; no pointers.
//
// Orders (docs/conventions.md):
//  - D (6 x 6) of a perturbation job: rows/columns gamma11 gamma22 gamma12 gamma21 kappa31
//    kappa32, D_ij = dS_i/dE_j [Pa, Pa m, N] (gamma33 = 0 in plane strain is left out).
//  - Path rows E, S (n x 7): the generalized 7-vectors of core/generalized_vectors.hpp,
//    gamma11 gamma22 gamma33 gamma12 gamma21 kappa31 kappa32; the tangent D (n x 7 x 7) in
//    the same order.
#include <Eigen/Core>
#include <cstdint>
#include <map>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/content_key.hpp"
#include "core/generalized_vectors.hpp"
#include "core/micropolar_constants.hpp"

namespace polargrain::database {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
/// n rows of generalized 7-vectors (one row per increment).
using Rows7 = Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>;

inline constexpr const char* job_kind_perturbation = "perturbation";
inline constexpr const char* job_kind_paths = "paths";
inline constexpr const char* job_status_done = "done";
inline constexpr const char* job_status_failed = "failed";

/// The identified moduli of one perturbation job (one RVE, one boundary mode).
struct ModuliRecord {
  std::string boundary;                             ///< "relaxed" | "affine"
  Matrix6 D = Matrix6::Zero();                      ///< measured tangent, order above
  std::optional<Matrix6> condensed_tangent;         ///< dem's condensed tangent, when computed
  EringenConstants isotropic;                       ///< lambda, mu, kappa [Pa], gamma [N] of the isotropic fit
  EngineeringConstants engineering;                 ///< E [Pa], nu, N, l [m] derived from `isotropic`
  double G = 0.0;                                   ///< mu + kappa/2 [Pa]
  double l_over_R = 0.0;                            ///< l / mean grain radius
  double fit_residual = 0.0;                        ///< relative residual of the isotropic fit (anisotropy)
  nlohmann::json cubic = nlohmann::json::object();  ///< cubic-fit constants (names -> values)
  /// Exact equality of every field (core's constants structs have no operator==).
  bool operator==(const ModuliRecord& o) const {
    return boundary == o.boundary && D == o.D && condensed_tangent == o.condensed_tangent &&
           isotropic.lambda == o.isotropic.lambda && isotropic.mu == o.isotropic.mu &&
           isotropic.kappa == o.isotropic.kappa && isotropic.gamma == o.isotropic.gamma &&
           engineering.E == o.engineering.E && engineering.nu == o.engineering.nu && engineering.N == o.engineering.N &&
           engineering.l == o.engineering.l && G == o.G && l_over_R == o.l_over_R && fit_residual == o.fit_residual &&
           cubic == o.cubic;
  }
};

/// The scalar moduli of a record by their catalog column names (lambda, mu, kappa, gamma,
/// E, nu, G, N, l, l_over_R, fit_residual), in that order: what rvedb prints and an
/// ensemble reports, listed once. An unset one (a periodic cell's gamma, N, l) is NaN.
inline std::vector<std::pair<std::string, double>> scalar_moduli(const ModuliRecord& m) {
  return {{"lambda", m.isotropic.lambda},
          {"mu", m.isotropic.mu},
          {"kappa", m.isotropic.kappa},
          {"gamma", m.isotropic.gamma},
          {"E", m.engineering.E},
          {"nu", m.engineering.nu},
          {"G", m.G},
          {"N", m.engineering.N},
          {"l", m.engineering.l},
          {"l_over_R", m.l_over_R},
          {"fit_residual", m.fit_residual}};
}

/// Per-increment data of one path job.
struct PathData {
  Rows7 E;                       ///< n x 7 generalized strain
  Rows7 S;                       ///< n x 7 generalized stress
  std::vector<Matrix7> tangent;  ///< empty, or n consistent tangents dS/dE
  /// Micro-state columns, each of n values: "coordination", "intact_bonds",
  /// "broken_bonds", "sliding_fraction", "unbalanced_ratio", ... (names are free).
  std::map<std::string, std::vector<double>> micro_state;
  std::size_t size() const { return static_cast<std::size_t>(E.rows()); }
};

struct JobTimings {
  std::string started;   ///< UTC ISO 8601, e.g. "2026-12-16T05:01:45Z" (may be empty)
  std::string finished;  ///< UTC ISO 8601 (may be empty)
  double wall_seconds = 0.0;
  bool operator==(const JobTimings&) const = default;
};

/// One finished job as stored by Database::store_job.
struct JobRecord {
  std::string key;      ///< job content hash (the caller's; any non-empty [0-9A-Za-z_.-] name)
  std::string rve_key;  ///< an RVE already stored with Database::store_rve
  std::string kind;     ///< "perturbation" | "paths"
  nlohmann::json definition = nlohmann::json::object();  ///< the job definition (as hashed)
  std::string status = job_status_done;                  ///< "done" | "failed"
  std::string failure_reason;                            ///< non-empty iff status == "failed"
  JobTimings timings;
  std::optional<ModuliRecord> moduli;  ///< perturbation + done: required
  std::optional<PathData> path;        ///< paths + done: required
  /// The job_key_version (core/content_key.hpp) its key was computed with; 0: not recorded
  /// (jobs of a catalog older than schema 5, stored as NULL). Stored per job so that the
  /// lookups prefer the current version's jobs over stale ones of the same RVE.
  int key_version = job_key_version;
};

/// A job's catalog row, without its data.
struct JobSummary {
  std::string key;
  std::string rve_key;
  std::string kind;
  std::string status;
  std::string failure_reason;
  std::string boundary;  ///< perturbation jobs: the moduli's boundary mode; else empty
  nlohmann::json definition;
  JobTimings timings;
  std::int64_t n_rows = 0;   ///< path jobs: increments stored; perturbation: 0
  std::string shard_sha256;  ///< SHA-256 of the job's shard file; empty for failed jobs
  int key_version = 0;       ///< JobRecord::key_version (0: not recorded)
  /// Key version below job_key_version: a rerun of its campaign recomputes it.
  bool stale() const { return key_version < job_key_version; }
};

/// One RVE of the catalog (what `rvedb list` prints).
struct RveSummary {
  std::string key;
  std::string packing_type;
  std::int64_t n_particles = 0;
  double mean_radius = 0.0;  ///< [m]
  double volume = 0.0;       ///< [m^2 per unit thickness]
  double porosity = 0.0;
  std::int64_t jobs = 0;  ///< jobs in the catalog for this RVE (any status)
};

/// One done path job with its increments (Database::path_jobs).
struct PathJobData {
  std::string key;
  nlohmann::json definition;
  PathData path;
};

/// All path-job increments of one RVE, concatenated (for a surrogate over E-space).
struct PathSamples {
  Rows7 E;  ///< N x 7
  Rows7 S;  ///< N x 7
  /// N tangents when every contributing job stored them, else empty.
  std::vector<Matrix7> tangent;
  std::vector<std::size_t> job;       ///< per row: index into job_keys
  std::vector<std::string> job_keys;  ///< the done path jobs, sorted by key
  std::size_t size() const { return static_cast<std::size_t>(E.rows()); }
};

/// One job a campaign ran (reused = false) or found stored (reused = true).
struct CampaignJob {
  std::string job_key;
  bool reused = false;
};

struct CampaignRecord {
  std::int64_t id = 0;
  std::string name;
  nlohmann::json config = nlohmann::json::object();
  std::string started;               ///< UTC ISO 8601
  std::string finished;              ///< empty while running (or when the run was killed)
  nlohmann::json summary = nullptr;  ///< what finish_campaign recorded
};

}  // namespace polargrain::database
