#pragma once
// Linear isotropic micropolar elasticity S = D E with D from core (docs/conventions.md §2).
// Stateless apart from its size, so commit/rollback have nothing to do.
#include "core/micropolar_constants.hpp"
#include "fem_driver/constitutive_model.hpp"

namespace polargrain::fem {

class MicropolarElasticModel final : public ConstitutiveModel {
 public:
  MicropolarElasticModel(const EringenConstants& constants, std::size_t gauss_points);

  std::string name() const override { return "micropolar_elastic"; }
  std::size_t state_count() const override { return count_; }
  void update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
              std::span<Matrix7> tangents) override;
  void elastic_tangents(std::span<Matrix7> tangents) const override;
  bool symmetric_tangent() const override { return true; }
  void commit() override {}
  void rollback() override {}

  const EringenConstants& constants() const { return constants_; }
  const Matrix7& D() const { return D_; }

 private:
  EringenConstants constants_;
  Matrix7 D_;
  std::size_t count_;
};

}  // namespace polargrain::fem
