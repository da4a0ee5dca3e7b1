// Database: the moduli of an RVE by identification definition (identification_definition.hpp).
// Several done perturbation jobs of one RVE and boundary (another delta, curvature map,
// couple-stress form or prestrain) are never chosen between silently: a query that matches
// more than one is an error listing them. Jobs of an older job_key_version (stale: computed
// by code whose result has changed since, e.g. first-order periodic jobs) are listed but
// not chosen while a current one matches; only when none does is a stale one used (an old
// database read as it is), with a warning naming it.
#include <fmt/format.h>

#include <algorithm>
#include <limits>

#include "core/log.hpp"
#include "database/database_impl.hpp"

namespace polargrain::database {

/// The moduli columns of a row, from column `c` on (lambda ... cubic, the catalog's order).
ModuliRecord detail::moduli_from_row(const SqliteStatement& q, int c, const std::string& boundary) {
  ModuliRecord m;
  m.boundary = boundary;
  // gamma, N, l, l_over_R may be NULL (unset where the identification leaves them: N of the periodic boundary).
  const auto real_or_nan = [&](int k) { return q.is_null(k) ? std::numeric_limits<double>::quiet_NaN() : q.real(k); };
  m.isotropic = {q.real(c), q.real(c + 1), q.real(c + 2), real_or_nan(c + 3)};
  m.engineering = {q.real(c + 4), q.real(c + 5), real_or_nan(c + 7), real_or_nan(c + 8)};
  m.G = q.real(c + 6);
  m.l_over_R = real_or_nan(c + 9);
  m.fit_residual = q.real(c + 10);
  m.D = matrix6_from_json(nlohmann::json::parse(q.text(c + 11)));
  if (!q.is_null(c + 12)) m.condensed_tangent = matrix6_from_json(nlohmann::json::parse(q.text(c + 12)));
  m.cubic = nlohmann::json::parse(q.text(c + 13));
  return m;
}

using namespace detail;
namespace {

std::string key_version_text(int version) {
  return version > 0 ? fmt::format("key version {}", version) : std::string("key version not recorded");
}

/// "job 1234567890ab (relaxed, delta 1e-06, second_order, consistent), job ..."
std::string identification_list(const std::vector<const IdentifiedModuli*>& list) {
  std::vector<std::string> items;
  for (const IdentifiedModuli* i : list)
    items.push_back("job " + short_key(i->job_key) + " (" + i->definition.describe() +
                    (i->stale() ? ", stale: " + key_version_text(i->key_version) : "") + ")");
  return fmt::format("{}", fmt::join(items, ", "));
}

}  // namespace

bool IdentifiedModuli::stale() const { return key_version < job_key_version; }

std::vector<IdentifiedModuli> Database::identifications(const std::string& rve_key) const {
  Impl& d = *impl_;
  if (!d.has_rve(rve_key)) d.fail("no RVE " + rve_key);
  auto q = d.catalog->prepare(
      "SELECT m.job_key, j.definition, m.boundary, m.lambda, m.mu, m.kappa, m.gamma, m.E, m.nu, m.G, m.N, m.l, "
      "m.l_over_R, m.fit_residual, m.D, m.condensed_tangent, m.cubic, " +
      d.key_version_column() +
      " FROM moduli m JOIN jobs j ON j.key = m.job_key WHERE m.rve_key = ?1 AND j.status = 'done' ORDER BY m.job_key");
  q.bind(1, rve_key);
  std::vector<IdentifiedModuli> out;
  while (q.step()) {
    IdentifiedModuli i;
    i.job_key = q.text(0);
    const std::string where = "job " + i.job_key;
    try {
      i.definition = IdentificationDefinition::from_job_definition(nlohmann::json::parse(q.text(1)), where);
      // The moduli row's boundary is the one the job was identified with.
      i.definition.boundary = parse_rve_boundary(q.text(2), where + ": moduli.boundary");
    } catch (const Error& e) {
      d.fail(e.what());
    }
    i.moduli = moduli_from_row(q, 3, q.text(2));
    i.key_version = q.is_null(17) ? 0 : static_cast<int>(q.integer(17));
    out.push_back(std::move(i));
  }
  return out;
}

IdentifiedModuli Database::identification(const std::string& rve_key, const IdentificationQuery& query) const {
  const std::vector<IdentifiedModuli> all = identifications(rve_key);
  std::vector<const IdentifiedModuli*> matching, current, every;
  for (const IdentifiedModuli& i : all) {
    every.push_back(&i);
    if (!query.matches(i.definition)) continue;
    matching.push_back(&i);
    if (!i.stale()) current.push_back(&i);
  }
  // The current version's jobs are chosen among; the stale ones only when none is current.
  if (!current.empty()) matching = current;
  if (matching.size() == 1) {
    if (matching.front()->stale())
      log::warn("database {}: RVE {}: the {} identification used, job {}, is stale ({} < {}); rerun its "
                "campaign to recompute it",
                impl_->directory.string(), rve_key, query.describe(), short_key(matching.front()->job_key),
                key_version_text(matching.front()->key_version), job_key_version);
    return *matching.front();
  }
  if (matching.empty()) {
    const std::string named = query.named_fields();
    std::string what = "no " + to_string(query.boundary) + " moduli" + (named.empty() ? "" : " with " + named) +
                       " for RVE " + rve_key;
    if (!every.empty()) what += "; its identifications: " + identification_list(every);
    impl_->fail(what);
  }
  impl_->fail(fmt::format("RVE {}: {} identifications match {}: {}; name the delta, curvature map, couple-stress "
                          "form or prestrain of the one to use",
                          rve_key, matching.size(), query.describe(), identification_list(matching)));
}

bool Database::has_moduli(const std::string& rve_key, const std::string& boundary) const {
  if (!impl_->has_rve(rve_key)) return false;
  const auto all = identifications(rve_key);
  return std::any_of(all.begin(), all.end(),
                     [&](const IdentifiedModuli& i) { return to_string(i.definition.boundary) == boundary; });
}

ModuliRecord Database::moduli(const std::string& rve_key, const std::string& boundary) const {
  if (std::ranges::find(rve_boundary_names, boundary) == rve_boundary_names.end())
    impl_->fail("boundary must be \"relaxed\", \"affine\" or \"periodic\" (got \"" + boundary + "\")");
  return identification(rve_key, {.boundary = parse_rve_boundary(boundary, "boundary")}).moduli;
}

}  // namespace polargrain::database
