#include "fem_driver/coupling/rve_snapshots.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <array>
#include <string_view>

#include "core/error.hpp"
#include "dem/rve/rve_definition.hpp"
#include "fem_driver/coupling/dem_rve_model.hpp"
#include "fem_driver/coupling/gauss_point_partition.hpp"
#include "fem_driver/element/quad4.hpp"

namespace polargrain::fem_driver {

namespace snapshot_detail {

// One history as a row of doubles (the all-gather's unit): free DOFs, shear, rolling
// (only with rolling springs), flags (small integers, exact as doubles), strain.
std::size_t row_size(const dem::RveDefinition& d) {
  const std::size_t m = d.pair_count();
  return 3 * d.free_indices.size() + 2 * m + (d.rolling_spring ? m : 0) + 7;
}

void pack(const dem::RveHistory& h, std::vector<double>& out) {
  out.insert(out.end(), h.free_dofs.begin(), h.free_dofs.end());
  out.insert(out.end(), h.shear.begin(), h.shear.end());
  out.insert(out.end(), h.rolling.begin(), h.rolling.end());
  out.insert(out.end(), h.flags.begin(), h.flags.end());
  out.insert(out.end(), h.strain.values.data(), h.strain.values.data() + 7);
}

dem::RveHistory unpack(const dem::RveDefinition& d, const double* r) {
  dem::RveHistory h = dem::initial_history(d);
  const std::size_t m = d.pair_count(), f = 3 * d.free_indices.size(), m_rolling = d.rolling_spring ? m : 0;
  h.free_dofs.assign(r, r + f);
  h.shear.assign(r + f, r + f + m);
  h.rolling.assign(r + f + m, r + f + m + m_rolling);
  const double* flags = r + f + m + m_rolling;
  for (std::size_t c = 0; c < m; ++c) h.flags[c] = static_cast<std::uint8_t>(flags[c]);
  for (int c = 0; c < 7; ++c) h.strain.values[c] = flags[m + static_cast<std::size_t>(c)];
  return h;
}

}  // namespace snapshot_detail

bool RveSnapshotSpec::due(int step) const {
  if (!steps.empty()) return std::binary_search(steps.begin(), steps.end(), step);
  return step % every == 0;
}

RveSnapshotSpec read_rve_snapshot_spec(const ConfigNode& node, int load_steps) {
  RveSnapshotSpec s;
  s.where = node.file() + ": output.rve_snapshots";
  if (node.has("elements")) {
    const nlohmann::json& list = node.raw("elements");
    if (!list.is_array()) node.fail("elements", "must be an array of element indices");
    for (const nlohmann::json& v : list) {
      if (!v.is_number_integer() || v < 0) node.fail("elements", "each entry is an element index (an integer >= 0)");
      s.elements.push_back(v.get<std::size_t>());
    }
  }
  if (node.has("gauss_points")) {
    const nlohmann::json& list = node.raw("gauss_points");
    if (!list.is_array()) node.fail("gauss_points", "must be an array of [element, Gauss point]");
    for (const nlohmann::json& v : list) {
      if (!v.is_array() || v.size() != 2 || !v[0].is_number_integer() || !v[1].is_number_integer() || v[0] < 0 ||
          v[1] < 0)
        node.fail("gauss_points", "each entry is [element, Gauss point] (two integers >= 0)");
      const auto g = v[1].get<std::size_t>();
      if (g >= static_cast<std::size_t>(gauss_points_per_element))
        node.fail("gauss_points", fmt::format("Gauss point {} of element {}: an element has Gauss points 0..{}", g,
                                              v[0].get<std::size_t>(), gauss_points_per_element - 1));
      s.gauss_points.emplace_back(v[0].get<std::size_t>(), g);
    }
  }
  if (!s.enabled()) node.fail_here("names no point: give `elements` and/or `gauss_points`");
  if (node.has("steps") && node.has("every")) node.fail("every", "give either `steps` or `every`, not both");
  if (node.has("steps")) {
    for (const double v : node.numbers("steps", std::nullopt, NumberRange{.at_least = 1})) {
      if (v != static_cast<double>(static_cast<long long>(v)) || v > load_steps)
        node.fail("steps", fmt::format("step {:g}: the load steps are 1..{} (loading.steps)", v, load_steps));
      s.steps.push_back(static_cast<int>(v));
    }
    if (s.steps.empty()) node.fail("steps", "is empty");
    std::sort(s.steps.begin(), s.steps.end());
    s.steps.erase(std::unique(s.steps.begin(), s.steps.end()), s.steps.end());
  }
  s.every = static_cast<int>(node.integer_or("every", 1, NumberRange{.at_least = 1}));
  if (s.every > load_steps)
    node.fail("every", fmt::format("{} is beyond the {} load step(s) (loading.steps): nothing would be written",
                                   s.every, load_steps));
  constexpr std::array<std::string_view, 2> encodings = {"binary", "ascii"};
  s.encoding = vtk::parse_encoding(node.choice_or("encoding", "binary", encodings), node.path_of("encoding"));
  return s;
}

RveSnapshots::RveSnapshots(const RveSnapshotSpec& spec, const ConstitutiveModel& model, std::size_t element_count,
                           const std::filesystem::path& dir)
    : spec_(spec),
      model_([&]() -> const DemRveModel& {
        const auto* live = dynamic_cast<const DemRveModel*>(&model);
        if (live == nullptr)
          throw Error(fmt::format("{}: material.model = {} has no live RVE at its Gauss points (only \"dem\" has)",
                                  spec.where, model.name()));
        return *live;
      }()),
      writer_(!dir.empty()) {
  const auto add = [&](std::size_t element, std::size_t gauss) {
    if (element >= element_count)
      throw Error(fmt::format("{}: element {} is not in the mesh (elements 0..{})", spec_.where, element,
                              element_count - 1));
    const std::size_t g = element * gauss_points_per_element + gauss;
    if (std::find(points_.begin(), points_.end(), g) != points_.end()) return;
    points_.push_back(g);
    names_.push_back(fmt::format("e{}_g{}", element, gauss));
    series_.emplace_back(dir / "rve_snapshots" / names_.back(), "step_", spec_.encoding);
  };
  for (const std::size_t e : spec_.elements)
    for (std::size_t q = 0; q < static_cast<std::size_t>(gauss_points_per_element); ++q) add(e, q);
  for (const auto& [e, q] : spec_.gauss_points) add(e, q);
}

void RveSnapshots::write(int step, double load_factor) {
  if (!spec_.due(step)) return;
  const dem::RveDefinition& d = model_.definition();
  const GaussPointPartition& partition = model_.partition();
  const std::size_t row = snapshot_detail::row_size(d);
  std::vector<double> rows;  // the chosen points of this rank (all of them on one rank), in list order
  for (const std::size_t g : points_)
    if (partition.owns(g)) snapshot_detail::pack(model_.committed(partition.local_index(g)), rows);
  if (rows.size() != row * static_cast<std::size_t>(std::count_if(points_.begin(), points_.end(), [&](std::size_t g) {
                       return partition.owns(g);
                     })))
    throw Error(spec_.where + ": a Gauss point's history does not have the RVE's sizes");
  if (partition.distributed()) rows = gather_listed_points(partition, points_, rows, row);
  if (!writer_) return;
  for (std::size_t i = 0; i < points_.size(); ++i) {
    const dem::RveState state = dem::to_rve_state(d, snapshot_detail::unpack(d, rows.data() + i * row));
    series_[i].write(step, load_factor, state, *d.law);
  }
  written_.push_back(step);
}

nlohmann::json RveSnapshots::files() const {
  nlohmann::json points = nlohmann::json::array();
  for (const std::string& name : names_) points.push_back("rve_snapshots/" + name);
  return {{"points", points}, {"steps", written_}};
}

}  // namespace polargrain::fem_driver
