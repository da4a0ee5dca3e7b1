#include "database/job_key.hpp"

#include "core/content_key.hpp"
#include "dem/solvers/solver_settings.hpp"

namespace polargrain::database {

std::string job_content_key(const std::string& rve_key, const nlohmann::json& definition,
                            const dem::QuasiStaticOptions& solver, int key_version) {
  return normalized_content_hash({{"key_version", key_version},
                                  {"conventions", polargrain::conventions_version},
                                  {"rve", rve_key},
                                  {"job", definition},
                                  {"solver", dem::to_json(solver)}});
}

}  // namespace polargrain::database
