#include "fem_driver/io/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <initializer_list>
#include <regex>

#include "core/atomic_file.hpp"
#include "core/content_key.hpp"
#include "core/error.hpp"
#include "core/run_record.hpp"
#include "fem_driver/io/hdf5_fields.hpp"

namespace polargrain::fem_driver {

namespace fs = std::filesystem;

namespace {

constexpr const char* format_name = "polargrain.fem_checkpoint/1";

std::string step_group(int step) {
  char name[32];
  std::snprintf(name, sizeof name, "/steps/%04d", step);
  return name;
}

std::string checkpoint_name(int step) {
  char name[40];
  std::snprintf(name, sizeof name, "checkpoint_%06d.h5", step);
  return name;
}

/// Step number of a complete checkpoint's file name, or -1.
int checkpoint_step(const std::string& name) {
  static const std::regex pattern(R"(checkpoint_([0-9]{6,})\.h5)");
  std::smatch m;
  if (!std::regex_match(name, m, pattern)) return -1;
  return std::stoi(m[1].str());
}

std::vector<Vector7> rows_of_seven(const std::vector<double>& data) {
  std::vector<Vector7> out(data.size() / 7);
  for (std::size_t i = 0; i < out.size(); ++i) out[i] = Eigen::Map<const Vector7>(data.data() + 7 * i);
  return out;
}

nlohmann::json to_json(const StepReport& r) {
  return {{"step", r.step},
          {"load_factor", r.load_factor},
          {"iterations", r.iterations},
          {"increments", r.increments},
          {"cuts", r.cuts},
          {"residual", r.residual},
          {"force_residual", r.force_residual},
          {"moment_residual", r.moment_residual},
          {"max_point_iterations", r.max_point_iterations},
          {"converged", r.converged}};
}

StepReport report_from_json(const nlohmann::json& j) {
  StepReport r;
  r.step = j.at("step").get<int>();
  r.load_factor = j.at("load_factor").get<double>();
  r.iterations = j.at("iterations").get<int>();
  r.increments = j.at("increments").get<int>();
  r.cuts = j.at("cuts").get<int>();
  r.residual = j.at("residual").get<double>();
  r.force_residual = j.at("force_residual").get<double>();
  r.moment_residual = j.at("moment_residual").get<double>();
  r.max_point_iterations = j.at("max_point_iterations").get<int>();
  r.converged = j.at("converged").get<bool>();
  return r;
}

/// The unit attributes of the datasets `names` of `group`, as results.h5 states them
/// (fem_driver/io/results_file.cpp); the checksum leaves attributes of datasets out.
std::vector<std::pair<std::string, std::string>> checkpoint_units(const std::string& group,
                                                                   std::initializer_list<const char*> names) {
  std::vector<std::pair<std::string, std::string>> out;
  for (const std::string name : names) {
    std::string unit = "m, m, rad; columns u1 u2 theta3";
    if (name.ends_with("_strain"))
      unit = "1 (gamma), 1/m (kappa); columns gamma11 gamma22 gamma33 gamma12 gamma21 kappa31 kappa32";
    else if (name.ends_with("_stress"))
      unit = "Pa (sigma), N/m (mu); columns sigma11 sigma22 sigma33 sigma12 sigma21 mu31 mu32";
    out.emplace_back(group + name, unit);
  }
  return out;
}

/// fsync of a file or folder: the rename is durable only once both are on disk.
void check_mesh(const Hdf5File& file, const Mesh& mesh, const std::string& where) {
  std::vector<std::size_t> dims;
  const auto nodes = file.read_doubles("/mesh/nodes", &dims);
  const auto elements = file.read_integers("/mesh/elements");
  bool same = dims == std::vector<std::size_t>{mesh.node_count(), 2} && elements.size() == 4 * mesh.element_count();
  for (std::size_t n = 0; same && n < mesh.node_count(); ++n)
    same = nodes[2 * n] == mesh.nodes[n].x() && nodes[2 * n + 1] == mesh.nodes[n].y();
  for (std::size_t e = 0; same && e < mesh.element_count(); ++e)
    for (int k = 0; k < 4 && same; ++k) same = elements[4 * e + static_cast<std::size_t>(k)] == mesh.elements[e][k];
  if (!same)
    throw Error(where + ": the checkpoint's mesh differs from this run's (" +
                std::to_string(dims.empty() ? 0 : dims[0]) + " nodes there, " + std::to_string(mesh.node_count()) +
                " here; a changed mesh file?)");
}

/// Every dataset below `group` (recursively, in name order), as absolute paths.
void collect_checkpoint_datasets(const Hdf5File& file, const std::string& group, std::vector<std::string>& out) {
  for (const std::string& m : file.members(group)) {
    const std::string path = (group == "/" ? "" : group) + "/" + m;
    bool is_group = true;
    try {
      file.members(path);
    } catch (const Error&) {
      is_group = false;
    }
    if (is_group) collect_checkpoint_datasets(file, path, out);
    else out.push_back(path);
  }
}

/// SHA-256 (hex) of a checkpoint's content: the root attributes (all but the checksum),
/// then per dataset in name order its path, shape and the SHA-256 of its values as doubles
/// (every checkpoint dataset is numeric; int64 flags convert exactly), with the step
/// groups' load factors. Hashing each dataset on its own keeps the memory to one dataset.
/// Throws naming the dataset when a value is not finite: no restored state is NaN or inf.
std::string checkpoint_content_checksum(const Hdf5File& file) {
  const std::string where = file.path().string();
  std::string text;
  for (const char* name : {"format", "program", "version", "config_key", "step_reports"})
    text += fmt::format("{}={}\n", name, file.read_string_attribute("/", name));
  for (const char* name : {"step", "steps", "load_factor", "increment_size"}) {
    const double value = file.read_number_attribute("/", name);
    if (!std::isfinite(value)) throw Error(fmt::format("{}: attribute {} is {}", where, name, value));
    text += fmt::format("{}={:a}\n", name, value);
  }
  std::vector<std::string> datasets;
  collect_checkpoint_datasets(file, "/", datasets);
  for (const std::string& path : datasets) {
    std::vector<std::size_t> dims;
    const std::vector<double> values = file.read_doubles(path, &dims);
    for (std::size_t i = 0; i < values.size(); ++i)
      if (!std::isfinite(values[i]))
        throw Error(
            fmt::format("{}: {} holds {} at index {}: a checkpoint's state must be finite", where, path, values[i], i));
    std::string shape;
    for (const std::size_t d : dims) shape.append(fmt::format(" {}", d));
    const std::string digest = sha256_hex(
        std::string_view(reinterpret_cast<const char*>(values.data()), values.size() * sizeof(double)));
    text.append(fmt::format("{} [{} ] {}\n", path, shape, digest));
  }
  if (file.exists("/steps"))
    for (const std::string& step : file.members("/steps"))
      text += fmt::format("/steps/{} load_factor={:a}\n", step,
                          file.read_number_attribute("/steps/" + step, "load_factor"));
  return sha256_hex(text);
}

/// Refuses a checkpoint whose content is not what its writer hashed (an edited file).
void verify_checkpoint_checksum(const Hdf5File& file) {
  const std::string where = file.path().string();
  if (!file.has_attribute("/", "checksum"))
    throw Error(where + ": the checkpoint has no checksum attribute (written by an older fem_driver?)");
  const std::string stored = file.read_string_attribute("/", "checksum");
  const std::string actual = checkpoint_content_checksum(file);
  if (stored != actual)
    throw Error(fmt::format("{}: the checkpoint's content does not match its checksum (SHA-256 {} stored, {} "
                            "computed): it was changed after it was written",
                            where, stored.substr(0, 12), actual.substr(0, 12)));
}

}  // namespace

std::string restart_key(const nlohmann::json& resolved_config) {
  nlohmann::json physics = resolved_config;
  physics.erase("output");
  if (auto solver = physics.find("solver"); solver != physics.end() && solver->is_object()) {
    solver->erase("threads");
    if (solver->empty()) physics.erase("solver");
  }
  return normalized_content_hash(physics);
}

fs::path checkpoint_folder(const fs::path& output_dir) { return output_dir / "checkpoints"; }

CheckpointWrite write_checkpoint(const fs::path& folder, const Mesh& mesh, const Checkpoint& c,
                                 const ConstitutiveModel& model, const std::string& version) {
  const auto start = std::chrono::steady_clock::now();
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (ec) throw Error(folder.string() + ": cannot create the checkpoint folder (" + ec.message() + ")");
  const std::string name = checkpoint_name(c.solver.step);
  const fs::path final_path = folder / name;
  AtomicFile output(final_path);
  {
    Hdf5File file(output.temporary(), Hdf5File::Mode::create_truncate);
    file.write_attribute("/", "format", format_name);
    file.write_attribute("/", "program", "polargrain fem_driver");
    file.write_attribute("/", "version", version);
    file.write_attribute("/", "config_key", c.config_key);
    // Counts as int64 (h5py reads ints); the reader and the checksum read them as numbers, as
    // they read the float64 counts of earlier checkpoints.
    file.write_attribute("/", "step", static_cast<std::int64_t>(c.solver.step));
    file.write_attribute("/", "steps", static_cast<std::int64_t>(c.steps));
    file.write_attribute("/", "load_factor", c.solver.load_factor);
    file.write_attribute("/", "increment_size", c.solver.increment_size);
    nlohmann::json reports = nlohmann::json::array();
    for (const StepReport& r : c.reports) reports.push_back(to_json(r));
    file.write_attribute("/", "step_reports", reports.dump());
    write_mesh_arrays(file, mesh);
    const auto& d = c.solver.d;
    file.write("/solver/d", std::span<const double>(d.data(), static_cast<std::size_t>(d.size())),
               {static_cast<std::size_t>(d.size()) / 3, 3});
    model.write_state(file, checkpoint_model_group);
    for (const auto& [dataset, unit] : checkpoint_units("/solver", {"/d"})) file.write_attribute(dataset, "unit", unit);
    file.write_attribute("/mesh/nodes", "unit", std::string("m"));
    file.write_attribute("/mesh/elements", "unit", std::string("node indices (0-based, counter-clockwise)"));
    for (const StepFields& f : c.fields) {
      const std::string g = step_group(f.step);
      file.create_group(g);
      write_step_arrays(file, g, f);
      for (const auto& [dataset, unit] :
           checkpoint_units(g, {"/d", "/gauss_strain", "/nodal_strain", "/gauss_stress", "/nodal_stress"}))
        file.write_attribute(dataset, "unit", unit);
      if (!f.gauss_distance_to_data.empty())  // surrogate and hybrid lookups only
        file.write(g + "/gauss_distance_to_data", f.gauss_distance_to_data, {f.gauss_distance_to_data.size()});
      file.write_attribute(g, "load_factor", f.load_factor);
    }
  }
  {
    // The checksum of what is on disk, read back, so that the reader hashes the same bytes.
    Hdf5File file(output.temporary(), Hdf5File::Mode::read_write);
    file.write_attribute("/", "checksum", checkpoint_content_checksum(file));
  }  // closed: HDF5 has written everything it buffers
  output.commit();
  // Only now, with the new one durable, the older ones (and stray temporaries) go.
  for (const auto& entry : fs::directory_iterator(folder)) {
    const std::string other = entry.path().filename().string();
    if (other == name) continue;
    if (checkpoint_step(other) >= 0 ||
        (other.starts_with("checkpoint_") && other.find(".h5.tmp-") != std::string::npos) ||
        (other.starts_with(".checkpoint_") && other.ends_with(".h5.tmp")))
      fs::remove(entry.path(), ec);
  }
  return {final_path, fs::file_size(final_path),
          std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count()};
}

fs::path find_last_checkpoint(const fs::path& dir) {
  fs::path best;
  int best_step = -1;
  for (const fs::path& folder : {dir, checkpoint_folder(dir)}) {
    std::error_code ec;
    if (!fs::is_directory(folder, ec)) continue;
    for (const auto& entry : fs::directory_iterator(folder, ec)) {
      const int step = checkpoint_step(entry.path().filename().string());
      if (step > best_step) {
        best_step = step;
        best = entry.path();
      }
    }
  }
  if (best.empty())
    throw Error("--restart " + dir.string() + ": no checkpoint there (checkpoint_NNNNNN.h5 in it or in " +
                checkpoint_folder(dir).string() + "; set output.checkpoint_every)");
  return best;
}

namespace {

void check_checkpoint_key(const Hdf5File& file, const std::string& config_key, const std::string& config_file) {
  const std::string where = file.path().string();
  if (!file.has_attribute("/", "format") || file.read_string_attribute("/", "format") != format_name)
    throw Error(where + ": not a fem_driver checkpoint (" + format_name + ")");
  const std::string stored = file.read_string_attribute("/", "config_key");
  if (stored != config_key)
    throw Error(fmt::format("{}: the config does not match the checkpoint {} (content key without the output "
                            "keys {} here, {} there): restart with the config that wrote it",
                            config_file, where, config_key.substr(0, 12), stored.substr(0, 12)));
}

}  // namespace

void check_checkpoint_config(const Hdf5File& file, const std::string& config_key, const std::string& config_file) {
  check_checkpoint_key(file, config_key, config_file);
  verify_checkpoint_checksum(file);
}

Checkpoint read_checkpoint(const Hdf5File& file, const std::string& config_key, const std::string& config_file,
                           const Mesh& mesh) {
  const std::string where = file.path().string();
  check_checkpoint_key(file, config_key, config_file);
  Checkpoint c;
  c.config_key = config_key;
  check_mesh(file, mesh, where);
  c.steps = static_cast<int>(file.read_number_attribute("/", "steps"));
  c.solver.step = static_cast<int>(file.read_number_attribute("/", "step"));
  c.solver.load_factor = file.read_number_attribute("/", "load_factor");
  c.solver.increment_size = file.read_number_attribute("/", "increment_size");
  const auto d = file.read_doubles("/solver/d");
  c.solver.d = Eigen::Map<const Eigen::VectorXd>(d.data(), static_cast<Eigen::Index>(d.size()));
  try {
    for (const auto& r : nlohmann::json::parse(file.read_string_attribute("/", "step_reports")))
      c.reports.push_back(report_from_json(r));
  } catch (const nlohmann::json::exception& e) {
    throw Error(where + ": step_reports: " + e.what());
  }
  if (static_cast<int>(c.reports.size()) != c.solver.step)
    throw Error(fmt::format("{}: {} step reports for step {}", where, c.reports.size(), c.solver.step));
  for (const StepReport& r : c.reports) {
    const std::string g = step_group(r.step);
    if (!file.exists(g)) throw Error(where + ": " + g + " is missing");
    StepFields f;
    f.step = r.step;
    f.load_factor = file.read_number_attribute(g, "load_factor");
    const auto fd = file.read_doubles(g + "/d");
    f.d = Eigen::Map<const Eigen::VectorXd>(fd.data(), static_cast<Eigen::Index>(fd.size()));
    f.gauss_strain = rows_of_seven(file.read_doubles(g + "/gauss_strain"));
    f.gauss_stress = rows_of_seven(file.read_doubles(g + "/gauss_stress"));
    f.nodal_strain = rows_of_seven(file.read_doubles(g + "/nodal_strain"));
    f.nodal_stress = rows_of_seven(file.read_doubles(g + "/nodal_stress"));
    if (file.exists(g + "/gauss_distance_to_data"))
      f.gauss_distance_to_data = file.read_doubles(g + "/gauss_distance_to_data");
    c.fields.push_back(std::move(f));
  }
  return c;
}

}  // namespace polargrain::fem_driver
