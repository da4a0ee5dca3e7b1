#include "core/isotropic_law.hpp"

namespace polargrain {

Matrix7 isotropic_elastic_matrix(const EringenConstants& c) {
  require_positive_definite(c, "isotropic micropolar law");
  namespace k = component;
  Matrix7 D = Matrix7::Zero();
  // Normal block: lambda on all (11,22,33) pairs, plus 2 mu + kappa on the diagonal.
  for (int a : {k::gamma11, k::gamma22, k::gamma33})
    for (int b : {k::gamma11, k::gamma22, k::gamma33}) D(a, b) = c.lambda;
  for (int a : {k::gamma11, k::gamma22, k::gamma33}) D(a, a) += 2.0 * c.mu + c.kappa;
  // Shear block: sigma12 = (mu + kappa) gamma12 + mu gamma21, and symmetrically.
  D(k::gamma12, k::gamma12) = c.mu + c.kappa;
  D(k::gamma21, k::gamma21) = c.mu + c.kappa;
  D(k::gamma12, k::gamma21) = c.mu;
  D(k::gamma21, k::gamma12) = c.mu;
  D(k::kappa31, k::kappa31) = c.gamma;
  D(k::kappa32, k::kappa32) = c.gamma;
  return D;
}

GeneralizedStress isotropic_stress(const EringenConstants& c, const GeneralizedStrain& e) {
  return GeneralizedStress(isotropic_elastic_matrix(c) * e.values);
}

}  // namespace polargrain
