#include "rve_generator/rve_state.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <spdlog/fmt/fmt.h>
#include <utility>

#include "core/error.hpp"
#include "dem/contact/particles.hpp"
#include "dem/laws/contact_law_registry.hpp"

namespace polargrain::rve_generator {

std::unique_ptr<dem::ContactLaw> make_rve_contact_law(const Rve& rve) {
  return dem::make_contact_law(rve.material, fmt::format("RVE {}: material", rve.key));
}

Eigen::Vector2d periodic_cell(const Rve& rve) {
  if (rve.packing_type == "square_lattice" && rve.size() > 0) {
    // The array's pitch is 2R: the cell is its span plus one pitch each way, and its area is V.
    double min_x = rve.positions[0].x(), max_x = min_x, min_y = rve.positions[0].y(), max_y = min_y;
    for (const Eigen::Vector2d& p : rve.positions) {
      min_x = std::min(min_x, p.x());
      max_x = std::max(max_x, p.x());
      min_y = std::min(min_y, p.y());
      max_y = std::max(max_y, p.y());
    }
    const Eigen::Vector2d cell(max_x - min_x + 2.0 * rve.radii[0], max_y - min_y + 2.0 * rve.radii[0]);
    if (std::abs(cell.x() * cell.y() - rve.volume) <= 1e-9 * rve.volume) return cell;
  }
  if (rve.packing_type == "random" && rve.generation.contains("cell"))
    return {rve.generation["cell"][0].get<double>(), rve.generation["cell"][1].get<double>()};
  throw Error(fmt::format("periodic boundary: RVE {} ({}) has no periodic cell (square lattices and random packings "
                          "have one)",
                          rve.key, rve.packing_type));
}

void apply_contact_history(const Rve& rve, dem::RveState& state) {
  if (rve.contact_history.empty()) return;
  const std::size_t real = state.real_count();
  const auto master = [&](std::uint32_t p) { return p < real ? p : state.image_master[p - real]; };
  std::size_t applied = 0;
  for (std::size_t k = 0; k < state.contacts.size(); ++k) {
    const std::uint32_t a = state.contacts.first[k], b = state.contacts.second[k];
    const std::uint32_t ma = master(a), mb = master(b);
    const std::int64_t i = std::min(ma, mb), j = std::max(ma, mb);
    const auto it = std::lower_bound(rve.contact_history.begin(), rve.contact_history.end(), std::pair{i, j},
                                     [](const ContactHistoryEntry& h, const std::pair<std::int64_t, std::int64_t>& p) {
                                       return std::pair{h.first, h.second} < p;
                                     });
    if (it == rve.contact_history.end() || it->first != i || it->second != j) continue;
    // Only the touching translate of the pair carries the history (in a cut-out RVE the
    // pair across the cell edge is absent: its discs are a cell apart).
    const double dx = state.reference_x[b] - state.reference_x[a], dy = state.reference_y[b] - state.reference_y[a];
    if (std::hypot(dx, dy) >= state.particles.radius[a] + state.particles.radius[b]) continue;
    dem::ContactState& c = state.contacts.state[k];
    c.shear = it->shear;  // u_s is symmetric in the pair order, theta_r = theta_b - theta_a is not
    c.rolling = ma == static_cast<std::uint32_t>(i) ? it->rolling : -it->rolling;
    c.sliding = (it->flags & contact_history_flag::sliding) != 0 ? 1 : 0;
    c.rolling_sliding = (it->flags & contact_history_flag::rolling_sliding) != 0 ? 1 : 0;
    c.active = 1;
    ++applied;
  }
  if (state.periodic() && applied != rve.contact_history.size())
    throw Error(fmt::format("RVE {}: contact history: {} of its {} contacts are pairs of the periodic cell", rve.key,
                            applied, rve.contact_history.size()));
}

dem::RveState make_rve_state(const Rve& rve, RveBoundary boundary, const dem::ContactLaw& law, double density) {
  dem::Particles particles;
  particles.reserve(rve.size());
  for (std::size_t i = 0; i < rve.size(); ++i) {
    particles.add(rve.positions[i].x(), rve.positions[i].y(), rve.radii[i], density);
    particles.driven[i] = static_cast<std::uint8_t>(boundary == RveBoundary::affine || rve.boundary[i] != 0);
  }
  if (boundary == RveBoundary::periodic) {
    const Eigen::Vector2d cell = periodic_cell(rve);
    dem::RveState state = dem::make_periodic_rve_state(particles, cell.x(), cell.y(), law);
    apply_contact_history(rve, state);
    return state;
  }
  dem::RveState state = dem::make_rve_state(particles, rve.volume, law);
  apply_contact_history(rve, state);
  return state;
}

}  // namespace polargrain::rve_generator
