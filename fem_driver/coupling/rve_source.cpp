#include "fem_driver/coupling/rve_source.hpp"

#include <algorithm>

#include "core/error.hpp"
#include "core/log.hpp"
#include "database/database.hpp"
#include "rve_generator/generator.hpp"

namespace polargrain::fem_driver {

namespace {

std::filesystem::path relative_to_config(const std::filesystem::path& p, const std::filesystem::path& folder) {
  return p.is_relative() ? folder / p : p;
}

}  // namespace

RveSource read_rve_source(const ConfigNode& m, const std::filesystem::path& config_dir) {
  RveSource out;
  const std::string database = m.string("database");
  if (database.empty()) m.fail("database", "must not be empty");
  out.database = relative_to_config(database, config_dir);
  // "rve" is a key (string) or {"generator": ...}; the raw value is looked at only when it is
  // there (a schema probe answers has() for a missing key too, docs/config.md §6).
  const nlohmann::json& material = m.json();
  const bool generated = m.has("rve") && material.contains("rve") && material.at("rve").is_object();
  if (generated) {
    const ConfigNode rve = m.child("rve");
    out.generator = relative_to_config(rve.string("generator"), config_dir);
    rve.require_all_read();
    // A lattice is made in milliseconds; a random packing takes longer but is deterministic.
    const auto run = rve_generator::generate_rves(load_config(*out.generator));
    if (run.rves.size() != 1)
      m.fail("rve", out.generator->string() + " makes " + std::to_string(run.rves.size()) +
                        " RVEs (a sweep or scaling); name one RVE by its key instead");
    out.key = run.rves.front().key;
  } else {
    out.key = m.string("rve");
    if (out.key.empty()) m.fail("rve", "must not be empty");
    // A prefix that names one stored RVE (or several: the database's error lists them); a
    // key that matches none is left for the lookup's message, which lists what is stored.
    if (database::Database::exists(out.database)) {
      const database::Database store(out.database, database::Database::Mode::read_only);
      const auto rves = store.list_rves();
      if (std::any_of(rves.begin(), rves.end(), [&](const auto& r) { return r.key.starts_with(out.key); })) {
        try {
          out.key = store.resolve_rve_key(out.key);
        } catch (const Error& error) {
          m.fail("rve", error.what());
        }
      }
    }
  }
  if (m.has("campaign")) out.campaign = relative_to_config(m.string("campaign"), config_dir);
  if (const auto named = m.optional_child("identification")) {
    if (named->has("delta")) out.identification.delta = named->number("delta", Positive);
    if (named->has("curvature_map"))
      out.identification.curvature_map = named->choice("curvature_map", database::curvature_map_names);
    if (named->has("couple_stress_form"))
      out.identification.couple_stress_form = named->choice("couple_stress_form", database::couple_stress_form_names);
    named->require_all_read();
  }
  return out;
}

database::IdentificationQuery RveSource::query(const std::string& boundary) const {
  database::IdentificationQuery out = identification;
  out.boundary = parse_rve_boundary(boundary, "boundary");
  return out;
}

std::optional<database::IdentifiedModuli> find_identification(const RveSource& source, const std::string& boundary) {
  if (!database::Database::exists(source.database)) return std::nullopt;
  const database::Database store(source.database, database::Database::Mode::read_only);
  if (!store.has_rve(source.key)) return std::nullopt;
  const database::IdentificationQuery query = source.query(boundary);
  const auto all = store.identifications(source.key);
  if (std::none_of(all.begin(), all.end(), [&](const auto& id) { return query.matches(id.definition); }))
    return std::nullopt;
  return store.identification(source.key, query);  // several: its one-line error lists them
}

bool has_moduli(const RveSource& source, const std::string& boundary) {
  const auto found = find_identification(source, boundary);
  return found.has_value() && !found->stale();
}

void ensure_moduli(const ConfigNode& m, const RveSource& source, const std::string& boundary,
                   const ModelContext& context) {
  if (!source.campaign || has_moduli(source, boundary)) return;
  if (!context.run_campaign)
    m.fail("campaign", "this program does not run campaigns: fill " + source.database.string() + " with `rve_sampler " +
                           source.campaign->string() + "` first");
  log::info("database {}: no {} moduli of RVE {}; running the campaign {}", source.database.string(), boundary,
            source.key, source.campaign->string());
  try {
    context.run_campaign(*source.campaign, source.database);
  } catch (const Error& error) {
    m.fail("campaign", error.what());
  }
  if (!has_moduli(source, boundary))
    m.fail("campaign", source.campaign->string() + " ran but gave no " + boundary + " moduli for RVE " + source.key +
                           " (does it list this RVE and a perturbation job with that boundary?)");
}

}  // namespace polargrain::fem_driver
