#include "dem/rve/rve_definition.hpp"

#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "dem/rve/elastic_tangent.hpp"

namespace polargrain::dem {
namespace {

std::uint8_t pack(const ContactState& s) {
  return static_cast<std::uint8_t>(
      (s.bonded ? pair_flag::bonded : 0) | (s.broken ? pair_flag::broken : 0) | (s.sliding ? pair_flag::sliding : 0) |
      (s.rolling_sliding ? pair_flag::rolling_sliding : 0) | (s.active ? pair_flag::active : 0));
}

ContactState unpack(double reference_distance, double shear, double rolling, std::uint8_t flags) {
  ContactState s;
  s.reference_distance = reference_distance;
  s.shear = shear;
  s.rolling = rolling;
  s.bonded = (flags & pair_flag::bonded) != 0;
  s.broken = (flags & pair_flag::broken) != 0;
  s.sliding = (flags & pair_flag::sliding) != 0;
  s.rolling_sliding = (flags & pair_flag::rolling_sliding) != 0;
  s.active = (flags & pair_flag::active) != 0;
  return s;
}

template <class T>
std::size_t heap(const std::vector<T>& v) {
  return v.capacity() * sizeof(T);
}

std::size_t rolling_count(const RveDefinition& d) { return d.rolling_spring ? d.pair_count() : 0; }

double rolling_of(const RveHistory& h, std::size_t pair) { return h.rolling.empty() ? 0.0 : h.rolling[pair]; }

void check_fits(const RveDefinition& d, const RveHistory& h) {
  if (h.free_dofs.size() != 3 * d.free_indices.size() || h.shear.size() != d.pair_count() ||
      h.rolling.size() != rolling_count(d) || h.flags.size() != d.pair_count())
    throw Error(fmt::format("RVE history: {} free DOFs, {} pairs and {} rolling springs do not fit the definition "
                            "({}, {} and {})",
                            h.free_dofs.size(), h.shear.size(), h.rolling.size(), 3 * d.free_indices.size(),
                            d.pair_count(), rolling_count(d)));
}

}  // namespace

std::size_t RveDefinition::bytes() const {
  return sizeof(*this) + heap(reference_x) + heap(reference_y) + heap(radius) + heap(mass) + heap(driven_indices) +
         heap(free_indices) + heap(first) + heap(second) + heap(reference_distance) + heap(initial_state);
}

std::size_t RveHistory::bytes() const {
  return sizeof(*this) + heap(free_dofs) + heap(shear) + heap(rolling) + heap(flags);
}

std::shared_ptr<const RveDefinition> make_rve_definition(const RveState& reference,
                                                         std::shared_ptr<const ContactLaw> law,
                                                         const QuasiStaticOptions& options) {
  if (!law) throw Error("RVE definition: no contact law");
  if (reference.periodic())
    throw Error("RVE definition: a periodic RVE has no shared definition (periodic boundary: not available here)");
  auto d = std::make_shared<RveDefinition>();
  d->law = std::move(law);
  d->options = options;
  d->reference_x = reference.reference_x;
  d->reference_y = reference.reference_y;
  d->radius.assign(reference.particles.radius.begin(), reference.particles.radius.end());
  d->mass.assign(reference.particles.mass.begin(), reference.particles.mass.end());
  d->centroid = reference.centroid;
  d->volume = reference.volume;
  d->driven_indices = reference.driven_indices;
  d->free_indices = reference.free_indices;
  d->first = reference.contacts.first;
  d->second = reference.contacts.second;
  d->initial_state = reference.contacts.state;
  d->reference_distance.reserve(d->initial_state.size());
  for (const ContactState& s : d->initial_state) d->reference_distance.push_back(s.reference_distance);
  // k_r bounds of an unbonded and a bonded pair of every radius pair present (a law's
  // bound depends on the state and the radii only).
  d->rolling_spring = false;
  for (std::size_t c = 0; c < d->pair_count() && !d->rolling_spring; ++c) {
    const double ra = d->radius[d->first[c]], rb = d->radius[d->second[c]];
    ContactState bonded = d->initial_state[c], free = d->initial_state[c];
    bonded.bonded = 1;
    free.bonded = 0;
    d->rolling_spring = d->law->stiffness_bound(bonded, ra, rb)[2] > 0.0 ||
                        d->law->stiffness_bound(free, ra, rb)[2] > 0.0;
  }
  return d;
}

RveHistory initial_history(const RveDefinition& d) {
  RveHistory h;
  h.free_dofs.assign(3 * d.free_indices.size(), 0.0);
  h.shear.reserve(d.pair_count());
  h.rolling.reserve(rolling_count(d));
  h.flags.reserve(d.pair_count());
  for (const ContactState& s : d.initial_state) {
    h.shear.push_back(s.shear);
    if (d.rolling_spring) h.rolling.push_back(s.rolling);
    h.flags.push_back(pack(s));
  }
  return h;
}

RveHistory history_of(const RveDefinition& d, const RveState& rve) {
  if (rve.size() != d.size() || rve.contacts.size() != d.pair_count())
    throw Error("RVE history: the state does not belong to this definition");
  if (rve.theta_bar != 0.0) throw Error("RVE history: theta_bar must be 0");
  RveHistory h;
  h.strain = rve.strain;
  h.free_dofs.reserve(3 * d.free_indices.size());
  for (std::uint32_t p : d.free_indices) {
    h.free_dofs.push_back(rve.committed_x[p]);
    h.free_dofs.push_back(rve.committed_y[p]);
    h.free_dofs.push_back(rve.committed_rotation[p]);
  }
  for (const ContactState& s : rve.contacts.state) {
    h.shear.push_back(s.shear);
    if (d.rolling_spring) h.rolling.push_back(s.rolling);
    h.flags.push_back(pack(s));
  }
  return h;
}

RveState to_rve_state(const RveDefinition& d, const RveHistory& h) {
  check_fits(d, h);
  RveState rve;
  const std::size_t n = d.size();
  for (std::size_t i = 0; i < n; ++i) {
    // density from the mass: add() takes rho; the mass is restored exactly below.
    rve.particles.add(d.centroid.x() + d.reference_x[i], d.centroid.y() + d.reference_y[i], d.radius[i], 1.0);
    rve.particles.mass[i] = d.mass[i];
  }
  for (std::uint32_t p : d.driven_indices) rve.particles.driven[p] = 1;
  rve.reference_x = d.reference_x;
  rve.reference_y = d.reference_y;
  rve.centroid = d.centroid;
  rve.volume = d.volume;
  rve.driven_indices = d.driven_indices;
  rve.free_indices = d.free_indices;
  rve.contacts.first = d.first;
  rve.contacts.second = d.second;
  rve.contacts.state.resize(d.pair_count());
  for (std::size_t c = 0; c < d.pair_count(); ++c)
    rve.contacts.state[c] = unpack(d.reference_distance[c], h.shear[c], rolling_of(h, c), h.flags[c]);
  rve.displacement_x.assign(n, 0.0);
  rve.displacement_y.assign(n, 0.0);
  rve.strain = GeneralizedStrain{};
  apply_boundary(rve, h.strain);
  for (std::size_t k = 0; k < d.free_indices.size(); ++k) {
    const auto p = d.free_indices[k];
    rve.displacement_x[p] = h.free_dofs[3 * k];
    rve.displacement_y[p] = h.free_dofs[3 * k + 1];
    rve.particles.rotation[p] = h.free_dofs[3 * k + 2];
    rve.particles.x[p] = rve.centroid.x() + rve.reference_x[p] + rve.displacement_x[p];
    rve.particles.y[p] = rve.centroid.y() + rve.reference_y[p] + rve.displacement_y[p];
  }
  rve.committed_x = rve.displacement_x;
  rve.committed_y = rve.displacement_y;
  rve.committed_rotation.assign(rve.particles.rotation.begin(), rve.particles.rotation.end());
  return rve;
}

void RveSolver::load_committed(const RveDefinition& d, const RveHistory& h) {
  check_fits(d, h);
  const std::size_t n = d.size();
  committed_x_.resize(n);
  committed_y_.resize(n);
  committed_rotation_.resize(n);
  const BoundaryMotion motion(h.strain);
  for (std::uint32_t p : d.driven_indices) {
    const Eigen::Vector3d u = motion.at(d.reference_x[p], d.reference_y[p]);
    committed_x_[p] = u.x();
    committed_y_[p] = u.y();
    committed_rotation_[p] = u.z();
  }
  for (std::size_t k = 0; k < d.free_indices.size(); ++k) {
    const auto p = d.free_indices[k];
    committed_x_[p] = h.free_dofs[3 * k];
    committed_y_[p] = h.free_dofs[3 * k + 1];
    committed_rotation_[p] = h.free_dofs[3 * k + 2];
  }
  ContactList& base = workspace_.base;
  base.first = d.first;  // reuses capacity: no allocation in steady state
  base.second = d.second;
  base.state.resize(d.pair_count());
  for (std::size_t c = 0; c < d.pair_count(); ++c)
    base.state[c] = unpack(d.reference_distance[c], h.shear[c], rolling_of(h, c), h.flags[c]);
}

RveTrial RveSolver::solve(const RveDefinition& d, const RveHistory& committed, const GeneralizedStrain& strain,
                          RveHistory& trial) {
  if (strain.gamma33() != 0.0) throw Error("RVE: gamma33 must be 0 in plane strain");
  if (!strain.values.allFinite()) throw Error("RVE: macro strain is not finite");
  load_committed(d, committed);
  QuasiStaticWorkspace& ws = workspace_;
  ws.ux = committed_x_;
  ws.uy = committed_y_;
  ws.rotation = committed_rotation_;
  const BoundaryMotion motion(strain);
  for (std::uint32_t p : d.driven_indices) {
    const Eigen::Vector3d u = motion.at(d.reference_x[p], d.reference_y[p]);
    ws.ux[p] = u.x();
    ws.uy[p] = u.y();
    ws.rotation[p] = u.z();
  }
  const RveProblem problem{.law = *d.law,
                           .reference_x = d.reference_x,
                           .reference_y = d.reference_y,
                           .radius = d.radius,
                           .mass = d.mass,
                           .free_indices = d.free_indices,
                           .committed_x = committed_x_,
                           .committed_y = committed_y_,
                           .committed_rotation = committed_rotation_};
  RveTrial out;
  out.report = relax(problem, d.options, ws);
  const RveEvaluation& e = ws.evaluation;
  trial.strain = strain;
  trial.free_dofs.resize(3 * d.free_indices.size());
  for (std::size_t k = 0; k < d.free_indices.size(); ++k) {
    const auto p = d.free_indices[k];
    trial.free_dofs[3 * k] = ws.ux[p];
    trial.free_dofs[3 * k + 1] = ws.uy[p];
    trial.free_dofs[3 * k + 2] = ws.rotation[p];
  }
  trial.shear.resize(d.pair_count());
  trial.rolling.resize(rolling_count(d));
  trial.flags.resize(d.pair_count());
  for (std::size_t c = 0; c < d.pair_count(); ++c) {
    trial.shear[c] = e.trial[c].shear;
    if (d.rolling_spring) trial.rolling[c] = e.trial[c].rolling;
    trial.flags[c] = pack(e.trial[c]);
  }
  // The boundary form, summed as homogenize() does (same order: same bits).
  Vector6 boundary = Vector6::Zero();
  for (std::uint32_t p : d.driven_indices) {
    const Eigen::Vector3d g(-e.force_x[p], -e.force_y[p], -e.moment[p]);
    boundary += boundary_map(d.reference_x[p], d.reference_y[p]).transpose() * g;
  }
  boundary *= 1.0 / d.volume;
  for (int i = 0; i < 6; ++i) out.stress.values[in_plane_components[i]] = boundary[i];
  return out;
}

Matrix6 condensed_tangent(const RveDefinition& d, const RveHistory& h) {
  return condensed_tangent(to_rve_state(d, h), *d.law);
}

}  // namespace polargrain::dem
