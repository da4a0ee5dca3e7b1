#include "fem_driver/micropolar_elastic_model.hpp"

#include "core/error.hpp"
#include "core/isotropic_law.hpp"

namespace polargrain::fem {

MicropolarElasticModel::MicropolarElasticModel(const EringenConstants& constants,
                                               std::size_t gauss_points)
    : constants_(constants), D_(isotropic_elastic_matrix(constants)), count_(gauss_points) {}

void MicropolarElasticModel::update(std::span<const GeneralizedStrain> strains,
                                    std::span<GeneralizedStress> stresses,
                                    std::span<Matrix7> tangents) {
  if (strains.size() != count_ || stresses.size() != count_ || tangents.size() != count_)
    throw Error("micropolar_elastic: update called with " + std::to_string(strains.size()) +
                " strains for " + std::to_string(count_) + " Gauss points");
  for (std::size_t i = 0; i < count_; ++i) {
    stresses[i].values = D_ * strains[i].values;
    tangents[i] = D_;
  }
}

void MicropolarElasticModel::elastic_tangents(std::span<Matrix7> tangents) const {
  for (Matrix7& t : tangents) t = D_;
}

}  // namespace polargrain::fem
