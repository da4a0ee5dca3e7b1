#pragma once
// Homogenized generalized stress and micro statistics of an RVE at its current state.
//
//   RveResponse r = homogenize(rve, *law);                 // couple stress: consistent form
//   r.stress.sigma12(); r.stress.couple_stress31(); r.coordination_number; ...
//
// With f the force ON a FROM b, l = X_b - X_a (reference positions: small strain), m the
// contact moment on a from b and x_c the contact point (all from the centroid):
//   sigma_ij = (1/V) sum_c f_i l_j                                          (eq 8)
//   mu_3j(eq 9, as printed) = (1/V) sum_c [((x_c-X_b) x f) X_bj - ((x_c-X_a) x f) X_aj + m l_j]
//   mu_3j(consistent) = mu_3j(eq 9) + (1/2V) sum_c [(X_b x f) X_bj - (X_a x f) X_aj]
// and the boundary forms, from the reactions (f_p, m_p) on the driven particles:
//   sigma_ij = (1/V) sum_p f_pi X_pj,   mu_3j = (1/V) sum_p (m_p + 1/2 X_p x f_p) X_pj,
// i.e. S = (1/V) sum_p A_p^T (f_p, m_p): the conjugate of the boundary map, so the
// Hill-Mandel condition is exact. At equilibrium the contact sums equal the boundary
// forms (consistent) to round-off; eq 9 equals (1/V) sum_p m_p X_pj only (docs/dem.md).
// sigma33 = 0: the 2D DEM carries no out-of-plane stress (plane strain gamma33 = 0 has
// no work conjugate from the discs).
#include <Eigen/Core>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/generalized_vectors.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/rve/rve_state.hpp"

namespace polargrain::dem {

enum class CoupleStressForm { consistent, paper_eq9 };
struct CoupleStressFormName {
  std::string_view name;
  CoupleStressForm form;
};
/// The forms by name, one line each (parse, to_string and the messages read this table).
inline constexpr CoupleStressFormName couple_stress_forms[] = {
    {"consistent", CoupleStressForm::consistent},
    {"paper_eq9", CoupleStressForm::paper_eq9},
};
/// A name of couple_stress_forms; anything else is a polargrain::Error naming `where`.
CoupleStressForm parse_couple_stress_form(const std::string& text, const std::string& where);
std::string to_string(CoupleStressForm form);

struct RveResponse {
  GeneralizedStress stress;                                     ///< eq 8 + the selected couple stress (contact sums)
  GeneralizedStress boundary_stress;                            ///< boundary forms (reactions)
  Eigen::Vector2d couple_stress_eq9 = Eigen::Vector2d::Zero();  ///< eq 9 as printed
  Eigen::Vector2d couple_stress_consistent = Eigen::Vector2d::Zero();  ///< contact-sum consistent
  /// Reactions on the driven particles (order of rve.driven_indices) [N/m, N/m, N].
  std::vector<double> reaction_x, reaction_y, reaction_moment;
  double coordination_number = 0.0;                  ///< 2 x active pairs / particles
  Eigen::Matrix2d fabric = Eigen::Matrix2d::Zero();  ///< (1/N_c) sum n (x) n over active pairs
  std::size_t active_contacts = 0, bonds_intact = 0, bonds_broken = 0, sliding_contacts = 0;
  double unbalanced_ratio = 0.0;  ///< mean |resultant| on free particles / mean |f_c|
  double kinetic_energy = 0.0;    ///< [J/m]
};

RveResponse homogenize(const RveState& rve, const ContactLaw& law,
                       CoupleStressForm form = CoupleStressForm::consistent);

/// The contact sums of one evaluation (reference positions X, an image's shifted; the
/// active pairs of `e`): sigma = sum_c f (x) l, eq 9's couple sum and the 1/2 X x f part
/// (§8, §18.4), not yet divided by V. homogenize() and the periodic RveSolver use them.
struct ContactSums {
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();
  Eigen::Vector2d couple_eq9 = Eigen::Vector2d::Zero(), couple_extra = Eigen::Vector2d::Zero();
};
ContactSums contact_sums(std::span<const double> reference_x, std::span<const double> reference_y,
                         std::span<const std::uint32_t> first, std::span<const std::uint32_t> second,
                         const RveEvaluation& e);

}  // namespace polargrain::dem
