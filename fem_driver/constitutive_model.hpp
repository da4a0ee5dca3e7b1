#pragma once
// The seam between the element routines and where stresses come from (docs/fem_driver.md §1).
// The FEM holds one material state per Gauss point and asks the model, for all Gauss
// points at once, for the generalized stress S and a 7x7 tangent dS/dE at trial strains.
// `commit` accepts the trial states as the start of the next load step, `rollback` returns
// to the last committed ones. The live-DEM mode (one RVE per Gauss point, run in parallel
// over the span) and the database mode implement this same interface; the element
// routines never know which one they talk to.
#include <span>
#include <string>

#include "core/generalized_vectors.hpp"

namespace polargrain::fem {

class ConstitutiveModel {
 public:
  virtual ~ConstitutiveModel() = default;

  /// The name used in configs and summaries ("micropolar_elastic", ...).
  virtual std::string name() const = 0;
  /// Number of Gauss-point states the model holds.
  virtual std::size_t state_count() const = 0;

  /// Trial update at every Gauss point: strains[i] -> stresses[i], tangents[i] = dS/dE.
  /// All spans have state_count() entries.
  virtual void update(std::span<const GeneralizedStrain> strains,
                      std::span<GeneralizedStress> stresses, std::span<Matrix7> tangents) = 0;
  /// The elastic tangent K^e of eq 28 at every Gauss point (reference state), which the
  /// driver factors once and keeps.
  virtual void elastic_tangents(std::span<Matrix7> tangents) const = 0;
  /// True when every tangent is symmetric (then CHOLMOD can be used).
  virtual bool symmetric_tangent() const = 0;

  virtual void commit() = 0;
  virtual void rollback() = 0;
};

}  // namespace polargrain::fem
