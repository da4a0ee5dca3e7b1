#pragma once
// The isotropic linear micropolar law S = D E in 7-vector form (docs/conventions.md §2).
#include "core/generalized_vectors.hpp"
#include "core/micropolar_constants.hpp"

namespace polargrain {

/// The 7x7 matrix D with S = D E. Includes sigma33 = lambda (gamma11 + gamma22) of plane
/// strain (the gamma33 column multiplies gamma33 = 0 and is kept for completeness).
/// Throws polargrain::Error naming the violated condition when not positive definite.
Matrix7 isotropic_elastic_matrix(const EringenConstants& c);

/// S = D E without forming D.
GeneralizedStress isotropic_stress(const EringenConstants& c, const GeneralizedStrain& e);

}  // namespace polargrain
