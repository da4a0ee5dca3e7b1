#pragma once
// The material of a confined specimen (the biaxial test, docs/fem/biaxial.md §2): a model
// over the specimen's Gauss points, one inner model for the ordinary points and optionally
// a second one for the imperfection's points, each measured from its consolidated state
// under the confining pressure p.
//
// The confinement is a constant load while the solver scales every load with the step's
// load factor, so the FEM solves for the stress measured from the confinement state
// sigma_c = -p I (sigma11 = sigma22 = -p): it sees S_fem = S - sigma_c, and the lateral
// edges carry no traction in S_fem. This is exact, not an approximation: sigma_c is
// uniform, so its internal force is that of the traction sigma_c n on the boundary, which
// on the lateral edges is the confinement itself and on the top and bottom edges acts on
// the prescribed u2 dofs only (smooth platens: no shear). Hence "S_fem = 0 at zero strain"
// is "the consolidated state is in equilibrium with the confinement".
//
// The inner model sees the strain E + E0: E0 is the consolidation strain. A given number
// eps0 is isotropic (gamma11 = gamma22 = eps0; 0 for an RVE consolidated by its generator,
// whose stress at zero strain is the consolidated one); "auto" finds the symmetric strain
// (gamma11, gamma22, gamma12 = gamma21) at which the inner model's stress is -p I
// (sigma11 = sigma22 = -p, symmetric shear 0), by chord iterations with K^e on one point,
// applied to every point and committed before the first step (consolidate()): a
// strain-controlled consolidation, which also makes an anisotropic packing hold -p I.
#include <functional>
#include <memory>
#include <optional>
#include <vector>

#include "fem_driver/models/constitutive_model.hpp"

namespace polargrain::fem_driver {

/// Makes the inner model for `points` Gauss points.
using InnerModelFactory = std::function<std::unique_ptr<ConstitutiveModel>(std::size_t points)>;

struct ConfinedPart {
  InnerModelFactory make;
  std::optional<double> prestrain;  ///< eps0; std::nullopt: found by consolidate()
};

class ConfinedSpecimenModel final : public ConstitutiveModel {
 public:
  /// `weak_points`: the global points (sorted, unique, < gauss_points) that take `weak`;
  /// the others take `base`. `confinement` p [Pa] >= 0 (compression positive).
  ConfinedSpecimenModel(std::size_t gauss_points, double confinement, ConfinedPart base,
                        std::vector<std::size_t> weak_points = {}, std::optional<ConfinedPart> weak = {});

  /// Finds the parts' eps0 where not given and commits every point at E0 (one inner update
  /// of all points; none when every eps0 is 0). Throws naming the part when a point fails.
  void consolidate();

  std::string name() const override { return base_.model->name(); }
  std::size_t state_count() const override { return count_; }
  void update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
              std::span<PointStatus> status, std::span<Matrix7> tangents = {}) override;
  void elastic_tangents(std::span<Matrix7> tangents) const override;
  bool symmetric_tangent() const override;
  void commit() override;
  void rollback() override;
  void write_state(Hdf5File& file, const std::string& group) const override;
  void read_state(const Hdf5File& file, const std::string& group) override;
  bool restartable() const override;
  void gather_state() override;
  std::size_t live_rve_calls() const override;
  nlohmann::json describe() const override;
  std::optional<double> material_length() const override { return base_.model->material_length(); }
  std::size_t bytes_per_point() const override;

  double confinement() const { return confinement_; }
  /// sigma_c as a stress vector (sigma11 = sigma22 = -p).
  GeneralizedStress confinement_stress() const;
  /// The consolidation strain E0 of the ordinary points (after consolidate()).
  const GeneralizedStrain& base_prestrain() const { return base_.prestrain; }

 private:
  struct Part {
    std::unique_ptr<ConstitutiveModel> model;
    InnerModelFactory make;
    std::vector<std::size_t> points;  ///< global points of this part
    GeneralizedStrain prestrain;  ///< E0
    bool prestrain_given = false;
    GeneralizedStress consolidated;  ///< the inner stress at E0 (point 0 of the part)
    // work arrays of the part's size
    std::vector<GeneralizedStrain> strains;
    std::vector<GeneralizedStress> stresses;
    std::vector<PointStatus> status;
    std::vector<Matrix7> tangents;
  };
  std::size_t count_;
  double confinement_;
  Part base_;
  std::optional<Part> weak_;
  bool consolidated_ = false;
  double consolidation_seconds_ = 0.0;

  void update_part(Part& part, std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
                   std::span<PointStatus> status, std::span<Matrix7> tangents);
  void consolidate_part(Part& part, const char* label);
  template <class F>
  void each_part(F&& f) {
    f(base_);
    if (weak_) f(*weak_);
  }
  template <class F>
  void each_part(F&& f) const {
    f(base_);
    if (weak_) f(*weak_);
  }
};

/// The strain E0 of an isotropic consolidation strain eps0 (gamma11 = gamma22 = eps0).
GeneralizedStrain isotropic_strain(double eps0);

}  // namespace polargrain::fem_driver
