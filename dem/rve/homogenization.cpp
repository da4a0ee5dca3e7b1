#include "dem/rve/homogenization.hpp"

#include <cmath>

#include "core/error.hpp"
#include "dem/rve/rve_evaluation.hpp"

namespace polargrain::dem {

CoupleStressForm parse_couple_stress_form(const std::string& text, const std::string& where) {
  std::string known;
  for (const CoupleStressFormName& entry : couple_stress_forms) {
    if (entry.name == text) return entry.form;
    known += (known.empty() ? "" : ", ") + std::string(entry.name);
  }
  throw Error(where + ": couple_stress_form: unknown value \"" + text + "\" (expected one of: " + known + ")");
}

std::string to_string(CoupleStressForm form) {
  for (const CoupleStressFormName& entry : couple_stress_forms)
    if (entry.form == form) return std::string(entry.name);
  throw Error("couple stress form: not in the table");
}

namespace {
double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }
}  // namespace

ContactSums contact_sums(std::span<const double> reference_x, std::span<const double> reference_y,
                         std::span<const std::uint32_t> first, std::span<const std::uint32_t> second,
                         const RveEvaluation& e) {
  ContactSums out;
  for (std::size_t c = 0; c < first.size(); ++c) {
    if (!e.trial[c].active) continue;
    const PairResponse& p = e.pairs[c];
    const auto a = first[c], b = second[c];
    const Eigen::Vector2d xa(reference_x[a], reference_y[a]);
    const Eigen::Vector2d xb(reference_x[b], reference_y[b]);
    const Eigen::Vector2d n(p.normal_x, p.normal_y), t(-p.normal_y, p.normal_x);
    const Eigen::Vector2d f = p.q.normal_force * n + p.q.shear_force * t;  // on a from b
    const Eigen::Vector2d l = xb - xa;
    out.sigma += f * l.transpose();
    // (x_c - X_a) x f = arm_a T,  (x_c - X_b) x f = -arm_b T
    out.couple_eq9 += -p.arm_b * p.q.shear_force * xb - p.arm_a * p.q.shear_force * xa + p.q.rolling_moment * l;
    out.couple_extra += 0.5 * (cross(xb, f) * xb - cross(xa, f) * xa);
  }
  return out;
}

RveResponse homogenize(const RveState& rve, const ContactLaw& law, CoupleStressForm form) {
  RveEvaluation e;
  evaluate_rve(law, rve, rve.displacement_x, rve.displacement_y, rve.particles.rotation, e);
  RveResponse out;
  const double inv_v = 1.0 / rve.volume;

  // Contact sums (reference positions from the centroid).
  for (std::size_t c = 0; c < rve.contacts.size(); ++c) {
    // Flags of the committed state: re-evaluating a contact at the Coulomb limit with a zero
    // increment sticks, so the trial flags would hide the sliding of the last increment.
    const ContactState& s = rve.contacts.state[c];
    if (s.bonded) ++out.bonds_intact;
    if (s.broken) ++out.bonds_broken;
    if (!e.trial[c].active) continue;
    ++out.active_contacts;
    if (s.sliding) ++out.sliding_contacts;
    const PairResponse& p = e.pairs[c];
    const Eigen::Vector2d n(p.normal_x, p.normal_y);
    out.fabric += n * n.transpose();
  }
  const ContactSums sums = contact_sums(rve.reference_x, rve.reference_y, rve.contacts.first, rve.contacts.second, e);
  Eigen::Matrix2d sigma = sums.sigma;
  const Eigen::Vector2d mu_eq9 = sums.couple_eq9, mu_extra = sums.couple_extra;
  if (out.active_contacts > 0) out.fabric /= static_cast<double>(out.active_contacts);
  sigma *= inv_v;
  out.couple_stress_eq9 = mu_eq9 * inv_v;
  out.couple_stress_consistent = (mu_eq9 + mu_extra) * inv_v;
  const Eigen::Vector2d mu = form == CoupleStressForm::consistent ? out.couple_stress_consistent
                                                                  : out.couple_stress_eq9;
  auto& st = out.stress;
  st.sigma11() = sigma(0, 0);
  st.sigma12() = sigma(0, 1);
  st.sigma21() = sigma(1, 0);
  st.sigma22() = sigma(1, 1);
  st.sigma33() = 0.0;
  st.couple_stress31() = mu.x();
  st.couple_stress32() = mu.y();

  // Boundary forms from the reactions g_p = -(contact loads) on the driven particles.
  Vector6 boundary = Vector6::Zero();
  for (std::uint32_t p : rve.driven_indices) {
    const Eigen::Vector3d g(-e.force_x[p], -e.force_y[p], -e.moment[p]);
    out.reaction_x.push_back(g.x());
    out.reaction_y.push_back(g.y());
    out.reaction_moment.push_back(g.z());
    boundary += boundary_map(rve.reference_x[p], rve.reference_y[p]).transpose() * g;
  }
  boundary *= inv_v;
  for (int i = 0; i < 6; ++i) out.boundary_stress.values[in_plane_components[i]] = boundary[i];
  // Periodic: no particle is driven; the work conjugate of (H, kappa) under the macro field
  // plus a periodic fluctuation is the consistent contact sum with the images at their
  // shifted X (docs/dem.md §18.4): sigma = (1/A) sum_c f (x) l, mu = eq 9 + the 1/2 X x f part.
  if (rve.periodic()) {
    out.boundary_stress = out.stress;
    out.boundary_stress.couple_stress31() = out.couple_stress_consistent.x();
    out.boundary_stress.couple_stress32() = out.couple_stress_consistent.y();
  }

  double resultant = 0.0;
  for (std::uint32_t p : rve.free_indices) resultant += std::hypot(e.force_x[p], e.force_y[p]);
  const double mean_resultant = rve.free_indices.empty() ? 0.0
                                                         : resultant / static_cast<double>(rve.free_indices.size());
  out.unbalanced_ratio = e.mean_contact_force() > 0.0 ? mean_resultant / e.mean_contact_force() : 0.0;
  out.coordination_number = 2.0 * static_cast<double>(out.active_contacts) / static_cast<double>(rve.real_count());
  const auto& pp = rve.particles;
  for (std::size_t i = 0; i < rve.size(); ++i)
    out.kinetic_energy += 0.5 *
                          (pp.mass[i] * (pp.velocity_x[i] * pp.velocity_x[i] + pp.velocity_y[i] * pp.velocity_y[i]) +
                           pp.inertia[i] * pp.angular_velocity[i] * pp.angular_velocity[i]);
  return out;
}

}  // namespace polargrain::dem
