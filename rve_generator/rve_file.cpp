#include "rve_generator/rve_file.hpp"

#include <unistd.h>

#include <system_error>
#include <utility>

#include "core/atomic_file.hpp"
#include "core/error.hpp"
#include "core/input_file.hpp"

namespace polargrain::rve_generator {
namespace {

std::string group_of(const std::string& key) { return "/rves/" + key; }

nlohmann::json parse_attribute(const Hdf5File& file, const std::string& group, const std::string& name) {
  const std::string text = file.read_string_attribute(group, name);
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception&) {
    throw Error(file.path().string() + ": " + group + ": attribute " + name + " is not JSON");
  }
}

struct ScalarStatistic {
  const char* name;
  double RveStatistics::*real = nullptr;
  std::int64_t RveStatistics::*count = nullptr;
  const char* unit = "1";
};

constexpr ScalarStatistic scalar_statistics[] = {
    {"n_particles", nullptr, &RveStatistics::n_particles},
    {"n_boundary", nullptr, &RveStatistics::n_boundary},
    {"n_pairs", nullptr, &RveStatistics::n_pairs},
    {"n_contacts", nullptr, &RveStatistics::n_contacts},
    {"n_rattlers", nullptr, &RveStatistics::n_rattlers},
    {"porosity", &RveStatistics::porosity, nullptr},
    {"coordination_number", &RveStatistics::coordination_number, nullptr},
    {"contact_coordination_number", &RveStatistics::contact_coordination_number, nullptr},
    {"mean_radius", &RveStatistics::mean_radius, nullptr, "m"},
    {"d50_radius", &RveStatistics::d50_radius, nullptr, "m"},
    {"min_radius", &RveStatistics::min_radius, nullptr, "m"},
    {"max_radius", &RveStatistics::max_radius, nullptr, "m"},
    {"max_overlap", &RveStatistics::max_overlap, nullptr, "1 (of the mean radius)"},
};

// The unit attribute of each dataset of an RVE group.
constexpr std::pair<const char*, const char*> rve_dataset_units[] = {
    {"positions", "m (X from the centroid; columns x, y)"},
    {"radii", "m"},
    {"boundary", "1 (1 driven, 0 free)"},
    {"pairs", "particle indices (0-based; columns i < j)"},
    {"centroid", "m"},
    {"fabric", "1 (row-major 2 x 2)"},
};

}  // namespace

void write_rve(Hdf5File& file, const Rve& rve) {
  const std::string g = group_of(rve.key);
  const std::size_t n = rve.size();
  file.create_group(g);
  std::vector<double> positions;
  positions.reserve(2 * n);
  for (const auto& p : rve.positions) {
    positions.push_back(p.x());
    positions.push_back(p.y());
  }
  file.write(g + "/positions", std::span<const double>(positions), {n, 2});
  file.write(g + "/radii", std::span<const double>(rve.radii), {n});
  file.write(g + "/boundary", std::span<const std::int64_t>(rve.boundary), {n});
  std::vector<std::int64_t> pairs;
  pairs.reserve(2 * rve.pairs.size());
  for (const auto& [i, j] : rve.pairs) {
    pairs.push_back(i);
    pairs.push_back(j);
  }
  file.write(g + "/pairs", std::span<const std::int64_t>(pairs), {rve.pairs.size(), 2});
  const double centroid[2] = {rve.centroid.x(), rve.centroid.y()};
  file.write(g + "/centroid", std::span<const double>(centroid), {2});
  const auto& f = rve.statistics.fabric;
  const double fabric[4] = {f(0, 0), f(0, 1), f(1, 0), f(1, 1)};
  file.write(g + "/fabric", std::span<const double>(fabric), {2, 2});

  if (!rve.contact_history.empty()) {
    // The consolidated contact history (docs/rve_generator.md §6): pairs, springs, flags.
    const std::size_t m = rve.contact_history.size();
    std::vector<std::int64_t> history_pairs, history_flags;
    std::vector<double> history_springs;
    for (const ContactHistoryEntry& h : rve.contact_history) {
      history_pairs.insert(history_pairs.end(), {h.first, h.second});
      history_springs.insert(history_springs.end(), {h.shear, h.rolling});
      history_flags.push_back(h.flags);
    }
    file.write(g + "/history_pairs", std::span<const std::int64_t>(history_pairs), {m, 2});
    file.write(g + "/history_springs", std::span<const double>(history_springs), {m, 2});
    file.write(g + "/history_flags", std::span<const std::int64_t>(history_flags), {m});
    file.write_attribute(g + "/history_pairs", "unit", std::string("particle indices (0-based; columns i < j)"));
    file.write_attribute(g + "/history_springs", "unit", std::string("m, rad (columns shear u_s, rolling theta_j - theta_i)"));
    file.write_attribute(g + "/history_flags", "unit", std::string("1 (bits: 1 sliding, 2 rolling sliding)"));
    file.write_attribute(g, "initial_pressure", rve.initial_pressure);
  }
  file.write_attribute(g, "format", std::string(rve_file_format));
  file.write_attribute(g, "key", rve.key);
  file.write_attribute(g, "packing_type", rve.packing_type);
  file.write_attribute(g, "volume", rve.volume);
  file.write_attribute(g, "material", rve.material.dump());
  file.write_attribute(g, "generator_config", rve.generator_config.dump());
  file.write_attribute(g, "generation", rve.generation.dump());
  nlohmann::json units = {{"volume", "m^2 (per unit thickness)"}};
  for (const auto& s : scalar_statistics) {
    if (s.real) file.write_attribute(g, s.name, rve.statistics.*(s.real));
    else file.write_attribute(g, s.name, rve.statistics.*(s.count));  // int64: h5py reads an int
    units[s.name] = s.unit;
  }
  // Units of the group's numeric attributes (an attribute cannot carry attributes) and of
  // each dataset.
  file.write_attribute(g, "units", units.dump());
  for (const auto& [dataset, unit] : rve_dataset_units) file.write_attribute(g + "/" + dataset, "unit", std::string(unit));
}

std::vector<std::string> list_rve_keys(const Hdf5File& file) {
  if (!file.exists("/rves")) return {};
  return file.members("/rves");
}

Rve read_rve(const Hdf5File& file, const std::string& key) {
  const std::string g = group_of(key);
  const std::string where = file.path().string() + ": " + g;
  if (!file.exists(g)) throw Error(where + ": no such RVE");
  if (file.read_string_attribute(g, "format") != rve_file_format)
    throw Error(where + ": unknown format (expected " + std::string(rve_file_format) + ")");
  Rve rve;
  rve.key = file.read_string_attribute(g, "key");
  rve.packing_type = file.read_string_attribute(g, "packing_type");
  rve.volume = file.read_number_attribute(g, "volume");
  rve.material = parse_attribute(file, g, "material");
  rve.generator_config = parse_attribute(file, g, "generator_config");
  rve.generation = parse_attribute(file, g, "generation");

  std::vector<std::size_t> dims;
  const auto positions = file.read_doubles(g + "/positions", &dims);
  if (dims.size() != 2 || dims[1] != 2) throw Error(where + "/positions: must be n x 2");
  const std::size_t n = dims[0];
  rve.positions.resize(n);
  for (std::size_t i = 0; i < n; ++i) rve.positions[i] = {positions[2 * i], positions[2 * i + 1]};
  rve.radii = file.read_doubles(g + "/radii");
  rve.boundary = file.read_integers(g + "/boundary");
  if (rve.radii.size() != n || rve.boundary.size() != n)
    throw Error(where + ": radii and boundary must have one entry per particle");
  const auto pairs = file.read_integers(g + "/pairs", &dims);
  if (dims.size() != 2 || dims[1] != 2) throw Error(where + "/pairs: must be m x 2");
  for (std::size_t k = 0; k < dims[0]; ++k) {
    const std::int64_t i = pairs[2 * k], j = pairs[2 * k + 1];
    if (i < 0 || j < 0 || i >= static_cast<std::int64_t>(n) || j >= static_cast<std::int64_t>(n))
      throw Error(where + "/pairs: particle index out of range");
    rve.pairs.emplace_back(i, j);
  }
  if (file.exists(g + "/history_pairs")) {
    const auto history_pairs = file.read_integers(g + "/history_pairs", &dims);
    if (dims.size() != 2 || dims[1] != 2) throw Error(where + "/history_pairs: must be m x 2");
    const std::size_t m = dims[0];
    const auto history_springs = file.read_doubles(g + "/history_springs", &dims);
    if (dims.size() != 2 || dims[0] != m || dims[1] != 2) throw Error(where + "/history_springs: must be m x 2");
    const auto history_flags = file.read_integers(g + "/history_flags");
    if (history_flags.size() != m) throw Error(where + "/history_flags: must have one entry per history pair");
    for (std::size_t k = 0; k < m; ++k) {
      const std::int64_t i = history_pairs[2 * k], j = history_pairs[2 * k + 1];
      if (i < 0 || j <= i || j >= static_cast<std::int64_t>(n))
        throw Error(where + "/history_pairs: particle index out of range");
      rve.contact_history.push_back({.first = i,
                                     .second = j,
                                     .shear = history_springs[2 * k],
                                     .rolling = history_springs[2 * k + 1],
                                     .flags = history_flags[k]});
    }
    rve.initial_pressure = file.read_number_attribute(g, "initial_pressure");
  }
  const auto centroid = file.read_doubles(g + "/centroid");
  const auto fabric = file.read_doubles(g + "/fabric");
  if (centroid.size() != 2 || fabric.size() != 4) throw Error(where + ": bad centroid or fabric");
  rve.centroid = {centroid[0], centroid[1]};
  rve.statistics.fabric << fabric[0], fabric[1], fabric[2], fabric[3];
  // Counts are int64 attributes, doubles in files written before (both read as numbers).
  for (const auto& s : scalar_statistics) {
    const double value = file.read_number_attribute(g, s.name);
    if (s.real) rve.statistics.*(s.real) = value;
    else rve.statistics.*(s.count) = static_cast<std::int64_t>(value);
  }
  if (rve.key != key || rve_content_hash(rve) != key)
    throw Error(where + ": content does not match its key (file edited or corrupt)");
  return rve;
}

std::vector<std::string> list_rve_keys(const std::filesystem::path& path) {
  check_input_file(path, max_rve_file_bytes, "RVE file");
  return list_rve_keys(Hdf5File(path, Hdf5File::Mode::read_only));
}

Rve read_rve(const std::filesystem::path& path, const std::string& key) {
  check_input_file(path, max_rve_file_bytes, "RVE file");
  return read_rve(Hdf5File(path, Hdf5File::Mode::read_only), key);
}

void write_rve_file(const std::filesystem::path& path, std::span<const Rve> rves, const nlohmann::json& run_record) {
  // Through a symbolic link to its target: the link stays a link (core/atomic_file.hpp).
  AtomicFile output(path, /*remove_on_signal=*/true);
  try {
    Hdf5File file(output.temporary(), Hdf5File::Mode::create_truncate);
    file.write_attribute("/", "format", std::string(rve_file_format));
    if (!run_record.is_null()) file.write_attribute("/", "run_record", run_record.dump());
    file.create_group("/rves");
    for (const Rve& rve : rves) write_rve(file, rve);
    file.flush();
  } catch (const Error& e) {
    throw Error(path.string() + ": cannot write RVE file (" + e.what() + ")");
  }
  output.commit();
}

}  // namespace polargrain::rve_generator
