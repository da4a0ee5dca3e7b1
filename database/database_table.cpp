// Database::catalog_rows: the catalog as one table (catalog_table.hpp) -- jobs joined with
// their moduli, their RVE and the campaign that ran them, filtered in the query.
#include <algorithm>
#include <cmath>

#include "database/database_impl.hpp"

namespace polargrain::database {
using namespace detail;

std::vector<CatalogRow> Database::catalog_rows(const CatalogFilter& filter) const {
  Impl& d = *impl_;
  if (filter.boundary && std::ranges::find(rve_boundary_names, *filter.boundary) == rve_boundary_names.end())
    d.fail("boundary must be \"relaxed\", \"affine\" or \"periodic\" (got \"" + *filter.boundary + "\")");
  // Columns 0-14 are job_columns; then the RVE (15-17), the campaign (18) and the moduli
  // from 19 on in moduli_from_row's order. The campaign that ran a job sorts before those
  // that reused it (reused = 0 first), then by id.
  auto q = d.catalog->prepare(
      "SELECT j.key, j.rve_key, j.kind, j.status, j.failure_reason, j.definition, j.started, j.finished, "
      "j.wall_seconds, j.n_rows, j.shard_sha256, m.boundary, j.shard, j.shard_row, " +
      d.key_version_column() +
      ", r.mean_radius, r.n_particles, r.packing_type, "
      "(SELECT c.name FROM campaign_jobs cj JOIN campaigns c ON c.id = cj.campaign_id WHERE cj.job_key = j.key "
      " ORDER BY cj.reused, c.id LIMIT 1), "
      "m.lambda, m.mu, m.kappa, m.gamma, m.E, m.nu, m.G, m.N, m.l, m.l_over_R, m.fit_residual, m.D, "
      "m.condensed_tangent, m.cubic "
      "FROM jobs j JOIN rves r ON r.key = j.rve_key LEFT JOIN moduli m ON m.job_key = j.key "
      "WHERE (?1 IS NULL OR j.rve_key = ?1) "
      "AND (?2 IS NULL OR EXISTS (SELECT 1 FROM campaign_jobs cj JOIN campaigns c ON c.id = cj.campaign_id "
      "                           WHERE cj.job_key = j.key AND c.name = ?2)) "
      "AND (?3 IS NULL OR abs(r.mean_radius - ?3) <= ?4 * abs(?3)) "
      "AND (?5 = 0 OR (m.job_key IS NOT NULL AND j.status = 'done')) "
      "ORDER BY j.key");
  if (filter.rve_key) q.bind(1, *filter.rve_key);
  else q.bind_null(1);
  if (filter.campaign) q.bind(2, *filter.campaign);
  else q.bind_null(2);
  if (filter.mean_radius) q.bind(3, *filter.mean_radius);
  else q.bind_null(3);
  q.bind(4, filter.radius_tolerance);
  q.bind(5, static_cast<std::int64_t>(filter.identifications_only ? 1 : 0));
  std::vector<CatalogRow> rows;
  while (q.step()) {
    CatalogRow row;
    row.job = d.job_summary_row(q);
    if (row.job.boundary.empty() && row.job.definition.is_object()) {
      const auto found = row.job.definition.find("boundary");
      if (found != row.job.definition.end() && found->is_string()) row.job.boundary = found->get<std::string>();
    }
    if (filter.boundary && row.job.boundary != *filter.boundary) continue;
    row.mean_radius = q.real(15);
    row.n_particles = q.integer(16);
    row.packing_type = q.text(17);
    if (!q.is_null(18)) row.campaign = q.text(18);
    if (!q.is_null(19) && row.job.status == job_status_done) {
      const std::string where = "job " + row.job.key;
      try {
        IdentificationDefinition definition = IdentificationDefinition::from_job_definition(row.job.definition, where);
        definition.boundary = parse_rve_boundary(row.job.boundary, where + ": moduli.boundary");
        row.definition = definition;
      } catch (const Error& e) {
        d.fail(e.what());
      }
      row.moduli = moduli_from_row(q, 19, row.job.boundary);
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace polargrain::database
