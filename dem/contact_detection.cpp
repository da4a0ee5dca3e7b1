#include "dem/contact_detection.hpp"

#include <spdlog/fmt/fmt.h>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"

namespace polargrain::dem {
namespace {

std::uint64_t key_of(std::uint32_t a, std::uint32_t b) {
  return (static_cast<std::uint64_t>(a) << 32) | b;
}

}  // namespace

bool ContactList::needs_rebuild(std::span<const double> x, std::span<const double> y,
                                std::span<const double> radius, const PeriodicBox* box) const {
  return settings.skin <= 0.0 || rebuild_measure(x, y, radius, box) >= settings.skin;
}

double ContactList::rebuild_measure(std::span<const double> x, std::span<const double> y,
                                    std::span<const double> radius, const PeriodicBox* box) const {
  const std::size_t n = x.size();
  constexpr double never = std::numeric_limits<double>::infinity();
  if (built_x.size() != n) return never;
  if ((box == nullptr) != !built_box.has_value()) return never;
  double box_strain = 0.0;
  if (box != nullptr)
    box_strain = std::max(std::abs(box->length_x() / built_box->length_x() - 1.0),
                          std::abs(box->length_y() / built_box->length_y() - 1.0));
  double max_radius = 0.0, max_growth = 0.0, max_move2 = 0.0;
  // Affine map of the build positions into the current box: x0' = x_low + (x0 - x_low0) s.
  double sx = 1.0, sy = 1.0, ox = 0.0, oy = 0.0;
  if (box != nullptr) {
    sx = box->length_x() / built_box->length_x();
    sy = box->length_y() / built_box->length_y();
    ox = box->x_low - built_box->x_low * sx;
    oy = box->y_low - built_box->y_low * sy;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double dx = x[i] - (ox + built_x[i] * sx), dy = y[i] - (oy + built_y[i] * sy);
    if (box != nullptr) box->minimum_image(dx, dy);
    max_move2 = std::max(max_move2, dx * dx + dy * dy);
    max_growth = std::max(max_growth, radius[i] - built_radius[i]);
    max_radius = std::max(max_radius, radius[i]);
  }
  const double cutoff = 2.0 * settings.range_factor * max_radius + settings.skin;
  return 2.0 * std::sqrt(max_move2) + 2.0 * settings.range_factor * max_growth + box_strain * cutoff;
}

std::size_t ContactList::bonded_count() const {
  return static_cast<std::size_t>(
      std::count_if(state.begin(), state.end(), [](const ContactState& s) { return s.bonded != 0; }));
}
std::size_t ContactList::active_count() const {
  return static_cast<std::size_t>(
      std::count_if(state.begin(), state.end(), [](const ContactState& s) { return s.active != 0; }));
}

void detect_contacts(std::span<const double> x, std::span<const double> y,
                     std::span<const double> radius, const PeriodicBox* box,
                     const DetectionSettings& settings, ContactList& contacts) {
  const std::size_t n = x.size();
  if (y.size() != n || radius.size() != n)
    throw Error("contact detection: x, y and radius sizes differ");
  if (!(settings.range_factor >= 1.0) || !(settings.skin >= 0.0))
    throw Error("contact detection: range_factor must be >= 1 and skin >= 0");
  double max_radius = 0.0;
  double lo_x = 0.0, hi_x = 0.0, lo_y = 0.0, hi_y = 0.0;
  std::vector<double> px(x.begin(), x.end()), py(y.begin(), y.end());
  for (std::size_t i = 0; i < n; ++i) {
    if (!std::isfinite(px[i]) || !std::isfinite(py[i]) || !std::isfinite(radius[i]))
      throw Error("contact detection: particle " + std::to_string(i) + " has a non-finite position or radius");
    if (box != nullptr) box->wrap(px[i], py[i]);
    max_radius = std::max(max_radius, radius[i]);
  }
  const double cutoff = 2.0 * settings.range_factor * max_radius + settings.skin;
  if (box != nullptr) {
    if (box->length_x() < 2.0 * cutoff || box->length_y() < 2.0 * cutoff)
      throw Error(fmt::format("contact detection: periodic box {:g} x {:g} m is smaller than two interaction "
                              "cutoffs ({:g} m)", box->length_x(), box->length_y(), 2.0 * cutoff));
    lo_x = box->x_low; hi_x = box->x_high; lo_y = box->y_low; hi_y = box->y_high;
  } else if (n > 0) {
    lo_x = *std::min_element(px.begin(), px.end());
    hi_x = *std::max_element(px.begin(), px.end());
    lo_y = *std::min_element(py.begin(), py.end());
    hi_y = *std::max_element(py.begin(), py.end());
  }

  // Cell grid with cells >= cutoff: every candidate pair lies in neighbouring cells.
  const auto cells_along = [&](double length) {
    return std::max<long>(1, static_cast<long>(std::floor(length / std::max(cutoff, 1e-300))));
  };
  long ncx = cells_along(hi_x - lo_x), ncy = cells_along(hi_y - lo_y);
  const bool periodic = box != nullptr;
  // A periodic grid needs 3 cells per direction for distinct neighbours; fewer: one cell.
  if (periodic && (ncx < 3 || ncy < 3)) ncx = ncy = 1;
  ncx = std::min<long>(ncx, 1 << 15);
  ncy = std::min<long>(ncy, 1 << 15);
  const double cell_x = ncx > 0 ? std::max(hi_x - lo_x, 1e-300) / static_cast<double>(ncx) : 1.0;
  const double cell_y = ncy > 0 ? std::max(hi_y - lo_y, 1e-300) / static_cast<double>(ncy) : 1.0;
  const auto cell_index = [&](double cx, double cy, long& ix, long& iy) {
    ix = std::clamp(static_cast<long>((cx - lo_x) / cell_x), 0L, ncx - 1);
    iy = std::clamp(static_cast<long>((cy - lo_y) / cell_y), 0L, ncy - 1);
  };
  std::vector<std::uint32_t> start(static_cast<std::size_t>(ncx * ncy) + 1, 0), members(n);
  std::vector<long> cell_of(n);
  for (std::size_t i = 0; i < n; ++i) {
    long ix, iy;
    cell_index(px[i], py[i], ix, iy);
    cell_of[i] = iy * ncx + ix;
    ++start[static_cast<std::size_t>(cell_of[i]) + 1];
  }
  for (std::size_t c = 1; c < start.size(); ++c) start[c] += start[c - 1];
  {
    std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
    for (std::size_t i = 0; i < n; ++i) members[fill[static_cast<std::size_t>(cell_of[i])]++] = static_cast<std::uint32_t>(i);
  }

  std::vector<std::uint64_t> keys;
  keys.reserve(contacts.size() + 4 * n);
  for (std::size_t i = 0; i < n; ++i) {
    const long ix = cell_of[i] % ncx, iy = cell_of[i] / ncx;
    for (long oy = -1; oy <= 1; ++oy) {
      for (long ox = -1; ox <= 1; ++ox) {
        long jx = ix + ox, jy = iy + oy;
        if (periodic) {
          if (ncx == 1 && ox != 0) continue;
          if (ncy == 1 && oy != 0) continue;
          jx = (jx + ncx) % ncx;
          jy = (jy + ncy) % ncy;
        } else if (jx < 0 || jy < 0 || jx >= ncx || jy >= ncy) {
          continue;
        }
        const auto c = static_cast<std::size_t>(jy * ncx + jx);
        for (std::uint32_t m = start[c]; m < start[c + 1]; ++m) {
          const std::uint32_t j = members[m];
          if (j <= i) continue;
          double dx = px[j] - px[i], dy = py[j] - py[i];
          if (periodic) box->minimum_image(dx, dy);
          const double reach = settings.range_factor * (radius[i] + radius[j]) + settings.skin;
          if (dx * dx + dy * dy < reach * reach) keys.push_back(key_of(static_cast<std::uint32_t>(i), j));
        }
      }
    }
  }
  // Bonds persist whatever their length.
  for (std::size_t k = 0; k < contacts.size(); ++k)
    if (contacts.state[k].bonded && contacts.first[k] < n && contacts.second[k] < n)
      keys.push_back(key_of(contacts.first[k], contacts.second[k]));
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());

  // Carry persistent states over (both lists sorted by key).
  ContactList next;
  next.first.resize(keys.size());
  next.second.resize(keys.size());
  next.state.resize(keys.size());
  std::size_t old = 0;
  for (std::size_t k = 0; k < keys.size(); ++k) {
    const auto a = static_cast<std::uint32_t>(keys[k] >> 32), b = static_cast<std::uint32_t>(keys[k] & 0xffffffffu);
    next.first[k] = a;
    next.second[k] = b;
    while (old < contacts.size() && key_of(contacts.first[old], contacts.second[old]) < keys[k]) ++old;
    if (old < contacts.size() && key_of(contacts.first[old], contacts.second[old]) == keys[k]) {
      next.state[k] = contacts.state[old];
    } else {
      double dx = px[b] - px[a], dy = py[b] - py[a];
      if (periodic) box->minimum_image(dx, dy);
      next.state[k].reference_distance = std::sqrt(dx * dx + dy * dy);
    }
  }
  next.built_x.assign(x.begin(), x.end());
  next.built_y.assign(y.begin(), y.end());
  next.built_radius.assign(radius.begin(), radius.end());
  if (box != nullptr) next.built_box = *box;
  next.settings = settings;
  contacts = std::move(next);
}

}  // namespace polargrain::dem
