#include "database/job_shard.hpp"

#include <array>

#include "core/error.hpp"
#include "core/hdf5_file.hpp"
#include "database/database.hpp"

namespace polargrain::database {
namespace {

constexpr const char* columns7 = "gamma11,gamma22,gamma33,gamma12,gamma21,kappa31,kappa32";
constexpr const char* strain_units7 = "-,-,-,-,-,1/m,1/m";
constexpr const char* stress_units7 = "Pa,Pa,Pa,Pa,Pa,N/m,N/m";
constexpr const char* columns6 = "gamma11,gamma22,gamma12,gamma21,kappa31,kappa32";

struct ModuliScalar {
  const char* name;
  double ModuliRecord::* member = nullptr;
  double EringenConstants::* eringen = nullptr;
  double EngineeringConstants::* engineering = nullptr;
};

constexpr std::array<ModuliScalar, 11> moduli_scalars{{
    {"lambda", nullptr, &EringenConstants::lambda, nullptr},
    {"mu", nullptr, &EringenConstants::mu, nullptr},
    {"kappa", nullptr, &EringenConstants::kappa, nullptr},
    {"gamma", nullptr, &EringenConstants::gamma, nullptr},
    {"E", nullptr, nullptr, &EngineeringConstants::E},
    {"nu", nullptr, nullptr, &EngineeringConstants::nu},
    {"N", nullptr, nullptr, &EngineeringConstants::N},
    {"l", nullptr, nullptr, &EngineeringConstants::l},
    {"G", &ModuliRecord::G, nullptr, nullptr},
    {"l_over_R", &ModuliRecord::l_over_R, nullptr, nullptr},
    {"fit_residual", &ModuliRecord::fit_residual, nullptr, nullptr},
}};

double& scalar(ModuliRecord& m, const ModuliScalar& s) {
  if (s.member) return m.*(s.member);
  if (s.eringen) return m.isotropic.*(s.eringen);
  return m.engineering.*(s.engineering);
}

void write_matrix6(Hdf5File& file, const std::string& name, const Matrix6& matrix) {
  const Eigen::Matrix<double, 6, 6, Eigen::RowMajor> row_major = matrix;
  file.write(name, std::span<const double>(row_major.data(), 36), {6, 6});
  file.write_attribute(name, "columns", columns6);
}

Matrix6 read_matrix6(const Hdf5File& file, const std::string& name) {
  std::vector<std::size_t> dims;
  const auto values = file.read_doubles(name, &dims);
  if (dims != std::vector<std::size_t>{6, 6})
    throw Error(file.path().string() + ": " + name + ": expected a 6 x 6 dataset");
  return Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(values.data());
}

Rows7 read_rows7(const Hdf5File& file, const std::string& name) {
  std::vector<std::size_t> dims;
  const auto values = file.read_doubles(name, &dims);
  if (dims.size() != 2 || dims[1] != 7)
    throw Error(file.path().string() + ": " + name + ": expected an n x 7 dataset");
  Rows7 rows(static_cast<Eigen::Index>(dims[0]), 7);
  std::copy(values.begin(), values.end(), rows.data());
  return rows;
}

void write_job_group(Hdf5File& file, const JobRecord& job) {
  const std::string group = "/jobs/" + job.key;
  file.create_group(group);
  file.write_attribute(group, "format", job_shard_format);
  file.write_attribute(group, "conventions", conventions_version);
  file.write_attribute(group, "schema_version", static_cast<double>(schema_version));
  file.write_attribute(group, "key", job.key);
  file.write_attribute(group, "rve_key", job.rve_key);
  file.write_attribute(group, "kind", job.kind);
  file.write_attribute(group, "status", job.status);
  file.write_attribute(group, "definition", job.definition.dump());
  file.write_attribute(group, "started", job.timings.started);
  file.write_attribute(group, "finished", job.timings.finished);
  file.write_attribute(group, "wall_seconds", job.timings.wall_seconds);

  if (job.moduli) {
    const ModuliRecord& m = *job.moduli;
    write_matrix6(file, group + "/D", m.D);
    file.write_attribute(group + "/D", "units", "Pa for gamma-gamma, Pa m for gamma-kappa, N for kappa-kappa");
    if (m.condensed_tangent) write_matrix6(file, group + "/condensed_tangent", *m.condensed_tangent);
    const std::string moduli = group + "/moduli";
    file.create_group(moduli);
    file.write_attribute(moduli, "boundary", m.boundary);
    ModuliRecord copy = m;
    for (const auto& s : moduli_scalars)
      file.write_attribute(moduli, s.name, scalar(copy, s));
    file.write_attribute(moduli, "cubic", m.cubic.dump());
  }
  if (job.path) {
    const PathData& p = *job.path;
    const auto n = p.size();
    file.write(group + "/E", std::span<const double>(p.E.data(), n * 7), {n, 7});
    file.write_attribute(group + "/E", "columns", columns7);
    file.write_attribute(group + "/E", "units", strain_units7);
    file.write(group + "/S", std::span<const double>(p.S.data(), n * 7), {n, 7});
    file.write_attribute(group + "/S", "columns", columns7);
    file.write_attribute(group + "/S", "units", stress_units7);
    if (!p.tangent.empty()) {
      std::vector<double> flat;
      flat.reserve(n * 49);
      for (const Matrix7& t : p.tangent)
        for (int i = 0; i < 7; ++i)
          for (int j = 0; j < 7; ++j) flat.push_back(t(i, j));
      file.write(group + "/D", flat, {n, 7, 7});
      file.write_attribute(group + "/D", "columns", columns7);
    }
    file.create_group(group + "/micro_state");
    for (const auto& [name, values] : p.micro_state)
      file.write(group + "/micro_state/" + name, values, {values.size()});
  }
}

}  // namespace

void write_job_shard(const std::filesystem::path& path, std::span<const JobRecord* const> jobs) {
  Hdf5File file(path, Hdf5File::Mode::create_truncate);
  file.write_attribute("/", "format", job_shard_format);
  for (const JobRecord* job : jobs) write_job_group(file, *job);
  file.flush();
}

void read_job_shard(const std::filesystem::path& path, JobRecord& job) {
  const Hdf5File file(path, Hdf5File::Mode::read_only);
  const std::string group = "/jobs/" + job.key;
  const auto where = path.string() + ": " + group;
  if (!file.exists(group)) throw Error(where + ": missing (not this job's shard)");
  if (file.read_string_attribute(group, "format") != job_shard_format)
    throw Error(where + ": not a " + std::string(job_shard_format) + " shard");
  if (file.read_string_attribute(group, "key") != job.key ||
      file.read_string_attribute(group, "kind") != job.kind ||
      file.read_string_attribute(group, "rve_key") != job.rve_key)
    throw Error(where + ": key, kind or rve_key differ from the catalog");

  if (job.kind == job_kind_perturbation) {
    ModuliRecord m;
    m.D = read_matrix6(file, group + "/D");
    if (file.exists(group + "/condensed_tangent"))
      m.condensed_tangent = read_matrix6(file, group + "/condensed_tangent");
    const std::string moduli = group + "/moduli";
    m.boundary = file.read_string_attribute(moduli, "boundary");
    for (const auto& s : moduli_scalars)
      scalar(m, s) = file.read_number_attribute(moduli, s.name);
    m.cubic = nlohmann::json::parse(file.read_string_attribute(moduli, "cubic"));
    job.moduli = std::move(m);
  } else {
    PathData p;
    p.E = read_rows7(file, group + "/E");
    p.S = read_rows7(file, group + "/S");
    if (p.S.rows() != p.E.rows()) throw Error(where + ": E and S differ in rows");
    const auto n = static_cast<std::size_t>(p.E.rows());
    if (file.exists(group + "/D")) {
      std::vector<std::size_t> dims;
      const auto flat = file.read_doubles(group + "/D", &dims);
      if (dims != std::vector<std::size_t>{n, 7, 7}) throw Error(where + "/D: expected n x 7 x 7");
      p.tangent.resize(n);
      for (std::size_t k = 0; k < n; ++k)
        for (int i = 0; i < 7; ++i)
          for (int j = 0; j < 7; ++j) p.tangent[k](i, j) = flat[k * 49 + static_cast<std::size_t>(i * 7 + j)];
    }
    for (const auto& name : file.members(group + "/micro_state")) {
      auto values = file.read_doubles(group + "/micro_state/" + name);
      if (values.size() != n) throw Error(where + "/micro_state/" + name + ": expected n values");
      p.micro_state.emplace(name, std::move(values));
    }
    job.path = std::move(p);
  }
}

}  // namespace polargrain::database
