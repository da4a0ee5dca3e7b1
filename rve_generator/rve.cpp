#include "rve_generator/rve.hpp"

#include "core/content_key.hpp"
#include "core/run_record.hpp"
#include "dem/laws/contact_law_registry.hpp"

namespace polargrain::rve_generator {

nlohmann::json defining_data(const Rve& rve) {
  // Everything a DEM run on this RVE depends on; not the generator config (two configs that
  // give the same packing give the same RVE) nor derived statistics. The material enters as
  // the law's own parameters() (every default filled, numbers as parsed doubles), so
  // {"kn": 4e9} and {"kn": 4000000000, "kr": 0} give one key (docs/rve_generator.md §Key).
  nlohmann::json positions = nlohmann::json::array();
  for (const auto& p : rve.positions) positions.push_back({p.x(), p.y()});
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& [i, j] : rve.pairs) pairs.push_back({i, j});
  const nlohmann::json law = dem::make_contact_law(rve.material, "rve material")->parameters();
  nlohmann::json data = {{"key_version", 2},     {"conventions", conventions_version}, {"positions", positions},
                         {"radii", rve.radii},   {"boundary", rve.boundary},           {"pairs", pairs},
                         {"volume", rve.volume}, {"material", numbers_as_doubles(law)}};
  // The initial state of a consolidated packing (its contact springs and sliding flags):
  // the same positions with another history respond differently. Absent for every other
  // RVE, so their keys are unchanged.
  if (!rve.contact_history.empty()) {
    nlohmann::json history = nlohmann::json::array();
    for (const ContactHistoryEntry& h : rve.contact_history)
      history.push_back({h.first, h.second, h.shear, h.rolling, h.flags});
    data["contact_history"] = std::move(history);
    data["initial_pressure"] = rve.initial_pressure;
  }
  return data;
}

std::string rve_content_hash(const Rve& rve) { return content_hash(defining_data(rve)); }

}  // namespace polargrain::rve_generator
