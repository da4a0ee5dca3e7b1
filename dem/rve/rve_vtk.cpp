#include "dem/rve/rve_vtk.hpp"

#include <spdlog/fmt/fmt.h>

#include <Eigen/Core>
#include <filesystem>
#include <numbers>

#include "dem/rve/rve_evaluation.hpp"

namespace polargrain::dem {

RveVtk rve_vtk(const RveState& state, const ContactLaw& law, std::optional<double> time) {
  RveEvaluation e;
  evaluate_rve(law, state, state.displacement_x, state.displacement_y, state.particles.rotation, e);
  const Particles& p = state.particles;
  const std::size_t n = state.real_count(), pairs = state.contacts.size();
  // An image particle's loads and grain-stress share go to its master.
  const auto owner = [&](std::uint32_t i) -> std::size_t { return i < n ? i : state.image_master[i - n]; };

  std::vector<Eigen::Matrix2d> grain_stress(n, Eigen::Matrix2d::Zero());
  std::vector<double> normal(pairs), shear(pairs), rolling(pairs), force, line_points;
  std::vector<std::int64_t> first(pairs), second(pairs), bonded(pairs), broken(pairs), active(pairs), sliding(pairs),
      rolling_sliding(pairs), image(pairs);
  vtk::CellList lines;
  for (std::size_t c = 0; c < pairs; ++c) {
    const auto a = state.contacts.first[c], b = state.contacts.second[c];
    const PairResponse& r = e.pairs[c];
    const ContactState& s = e.trial[c];
    const bool on = s.active != 0;
    const Eigen::Vector2d nrm(r.normal_x, r.normal_y), tan(-r.normal_y, r.normal_x);
    const Eigen::Vector2d f = on ? Eigen::Vector2d(r.q.normal_force * nrm + r.q.shear_force * tan)
                                 : Eigen::Vector2d::Zero();  // on a from b
    first[c] = static_cast<std::int64_t>(owner(a));
    second[c] = static_cast<std::int64_t>(owner(b));
    normal[c] = on ? r.q.normal_force : 0.0;
    shear[c] = on ? r.q.shear_force : 0.0;
    rolling[c] = on ? r.q.rolling_moment : 0.0;
    force.insert(force.end(), {f.x(), f.y(), 0.0});
    bonded[c] = s.bonded;
    broken[c] = s.broken;
    active[c] = on ? 1 : 0;
    sliding[c] = on && s.sliding != 0 ? 1 : 0;
    rolling_sliding[c] = on && s.rolling_sliding != 0 ? 1 : 0;
    image[c] = (a >= n || b >= n) ? 1 : 0;
    line_points.insert(line_points.end(), {p.x[a], p.y[a], 0.0, p.x[b], p.y[b], 0.0});
    lines.connectivity.insert(lines.connectivity.end(),
                              {static_cast<std::int64_t>(2 * c), static_cast<std::int64_t>(2 * c + 1)});
    lines.offsets.push_back(static_cast<std::int64_t>(2 * (c + 1)));
    if (on) {
      // The contact point on the branch, arm_a from a and arm_b from b (contact_state.hpp).
      grain_stress[owner(a)] += f * (r.arm_a * nrm).transpose();
      grain_stress[owner(b)] += (-f) * (-r.arm_b * nrm).transpose();
    }
  }

  std::vector<std::int64_t> pinned(n, 0);
  for (const std::uint32_t i : state.pinned_indices) pinned[i] = 1;
  RveVtk out;
  std::vector<double> xyz, u, theta, velocity, omega, radius, resultant, moment, stress;
  std::vector<std::int64_t> boundary;
  for (std::size_t i = 0; i < n; ++i) {
    xyz.insert(xyz.end(), {p.x[i], p.y[i], 0.0});
    u.insert(u.end(), {state.displacement_x[i], state.displacement_y[i], 0.0});
    theta.push_back(p.rotation[i]);
    velocity.insert(velocity.end(), {p.velocity_x[i], p.velocity_y[i], 0.0});
    omega.push_back(p.angular_velocity[i]);
    radius.push_back(p.radius[i]);
    boundary.push_back(p.driven[i] != 0 ? 1 : 0);
    resultant.insert(resultant.end(), {e.force_x[i], e.force_y[i], 0.0});
    moment.push_back(e.moment[i]);
    const Eigen::Matrix2d g = grain_stress[i] / (std::numbers::pi * p.radius[i] * p.radius[i]);
    stress.insert(stress.end(), {g(0, 0), g(0, 1), 0.0, g(1, 0), g(1, 1), 0.0, 0.0, 0.0, 0.0});
  }
  out.grains.set_points(std::move(xyz));
  out.grains.set_verts(vtk::vertex_cells(n));
  out.grains.add_point_data("radius", 1, std::move(radius));
  out.grains.add_point_data("boundary", 1, std::move(boundary));
  out.grains.add_point_data("pinned", 1, std::move(pinned));
  out.grains.add_point_data("u", 3, std::move(u));
  out.grains.add_point_data("theta", 1, std::move(theta));
  out.grains.add_point_data("velocity", 3, std::move(velocity));
  out.grains.add_point_data("angular_velocity", 1, std::move(omega));
  out.grains.add_point_data("force", 3, std::move(resultant));
  out.grains.add_point_data("moment", 1, std::move(moment));
  out.grains.add_point_data("grain_stress", 9, std::move(stress));

  out.contacts.set_points(std::move(line_points));
  out.contacts.set_lines(std::move(lines));
  out.contacts.add_cell_data("first", 1, std::move(first));
  out.contacts.add_cell_data("second", 1, std::move(second));
  out.contacts.add_cell_data("normal_force", 1, std::move(normal));
  out.contacts.add_cell_data("shear_force", 1, std::move(shear));
  out.contacts.add_cell_data("rolling_moment", 1, std::move(rolling));
  out.contacts.add_cell_data("force", 3, std::move(force));
  out.contacts.add_cell_data("bonded", 1, std::move(bonded));
  out.contacts.add_cell_data("broken", 1, std::move(broken));
  out.contacts.add_cell_data("active", 1, std::move(active));
  out.contacts.add_cell_data("sliding", 1, std::move(sliding));
  out.contacts.add_cell_data("rolling_sliding", 1, std::move(rolling_sliding));
  out.contacts.add_cell_data("image", 1, std::move(image));
  if (time) {
    out.grains.set_time(*time);
    out.contacts.set_time(*time);
  }
  return out;
}

std::pair<std::filesystem::path, std::filesystem::path> write_rve_vtk(const std::filesystem::path& stem,
                                                                      const RveState& state, const ContactLaw& law,
                                                                      vtk::Encoding encoding,
                                                                      std::optional<double> time) {
  const RveVtk v = rve_vtk(state, law, time);
  const std::filesystem::path grains = stem.string() + "_grains.vtp", contacts = stem.string() + "_contacts.vtp";
  v.grains.write(grains, encoding);
  v.contacts.write(contacts, encoding);
  return {grains, contacts};
}

RveVtkSeries::RveVtkSeries(std::filesystem::path dir, std::string prefix, vtk::Encoding encoding)
    : dir_(std::move(dir)), prefix_(std::move(prefix)), encoding_(encoding) {}

std::pair<std::filesystem::path, std::filesystem::path> RveVtkSeries::write(int index, double time,
                                                                            const RveState& state,
                                                                            const ContactLaw& law) {
  std::filesystem::create_directories(dir_);
  const std::string stem = fmt::format("{}{:04d}", prefix_, index);
  auto paths = write_rve_vtk(dir_ / stem, state, law, encoding_, time);
  grain_entries_.emplace_back(time, stem + "_grains.vtp");
  contact_entries_.emplace_back(time, stem + "_contacts.vtp");
  vtk::write_pvd(dir_ / "grains.pvd", grain_entries_);
  vtk::write_pvd(dir_ / "contacts.pvd", contact_entries_);
  return paths;
}

}  // namespace polargrain::dem
