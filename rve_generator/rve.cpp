#include "rve_generator/rve.hpp"

#include "core/run_record.hpp"

namespace polargrain::rve {

nlohmann::json defining_data(const Rve& rve) {
  // Everything a DEM run on this RVE depends on; not the generator config (two configs that
  // give the same packing give the same RVE) nor derived statistics.
  nlohmann::json positions = nlohmann::json::array();
  for (const auto& p : rve.positions) positions.push_back({p.x(), p.y()});
  nlohmann::json pairs = nlohmann::json::array();
  for (const auto& [i, j] : rve.pairs) pairs.push_back({i, j});
  return {{"format", "polargrain.rve/1"},
          {"positions", positions},
          {"radii", rve.radii},
          {"boundary", rve.boundary},
          {"pairs", pairs},
          {"volume", rve.volume},
          {"material", rve.material}};
}

std::string rve_content_hash(const Rve& rve) { return content_hash(defining_data(rve)); }

}  // namespace polargrain::rve
