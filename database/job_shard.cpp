#include "database/job_shard.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <map>

#include "core/error.hpp"
#include "core/hdf5_file.hpp"
#include "database/database.hpp"

namespace polargrain::database {
namespace {

constexpr const char* columns7 = "gamma11,gamma22,gamma33,gamma12,gamma21,kappa31,kappa32";
constexpr const char* strain_units7 = "-,-,-,-,-,1/m,1/m";
constexpr const char* stress_units7 = "Pa,Pa,Pa,Pa,Pa,N/m,N/m";
constexpr const char* columns6 = "gamma11,gamma22,gamma12,gamma21,kappa31,kappa32";
constexpr const char* perturbation_table = "/perturbation";
constexpr const char* paths_table = "/paths";
// The unit of each column of /perturbation/moduli (moduli_scalars' order): lambda, mu, kappa,
// E, G in Pa; gamma in N (a 2D couple modulus, per unit thickness); l in m; nu, N, l/R and
// the fit residual dimensionless.
constexpr const char* moduli_units = "Pa,Pa,Pa,N,Pa,-,-,m,Pa,-,-";

struct ModuliScalar {
  const char* name;
  double ModuliRecord::*member = nullptr;
  double EringenConstants::*eringen = nullptr;
  double EngineeringConstants::*engineering = nullptr;
};

// The columns of /perturbation/moduli, in this order (its "columns" attribute).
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

std::string moduli_columns() {
  std::string names;
  for (const auto& s : moduli_scalars) {
    if (!names.empty()) names += ',';
    names += s.name;
  }
  return names;
}

double& scalar(ModuliRecord& m, const ModuliScalar& s) {
  if (s.member) return m.*(s.member);
  if (s.eringen) return m.isotropic.*(s.eringen);
  return m.engineering.*(s.engineering);
}

void append_matrix(std::vector<double>& out, const auto& matrix) {
  for (Eigen::Index i = 0; i < matrix.rows(); ++i)
    for (Eigen::Index j = 0; j < matrix.cols(); ++j) out.push_back(matrix(i, j));
}

}  // namespace

// Named, not anonymous: JobShardReader::Tables (declared in the header) holds it.
namespace job_shard_detail {
/// The columns shared by both tables: who the job is and when it ran.
struct JobColumns {
  std::vector<std::string> key, rve_key, definition, started, finished;
  std::vector<double> wall_seconds;
  void add(const JobRecord& job) {
    key.push_back(job.key);
    rve_key.push_back(job.rve_key);
    definition.push_back(job.definition.dump());
    started.push_back(job.timings.started);
    finished.push_back(job.timings.finished);
    wall_seconds.push_back(job.timings.wall_seconds);
  }
  void write(Hdf5File& file, const std::string& table) const {
    file.write_strings(table + "/key", key);
    file.write_strings(table + "/rve_key", rve_key);
    file.write_strings(table + "/definition", definition);
    file.write_strings(table + "/started", started);
    file.write_strings(table + "/finished", finished);
    file.write(table + "/wall_seconds", wall_seconds, {wall_seconds.size()});
    file.write_attribute(table + "/wall_seconds", "unit", std::string("s"));
    for (const char* name : {"/started", "/finished"})
      file.write_attribute(table + name, "unit", std::string("UTC time, ISO 8601"));
  }
  void read(const Hdf5File& file, const std::string& table) {
    key = file.read_strings(table + "/key");
    rve_key = file.read_strings(table + "/rve_key");
    definition = file.read_strings(table + "/definition");
    started = file.read_strings(table + "/started");
    finished = file.read_strings(table + "/finished");
    wall_seconds = file.read_doubles(table + "/wall_seconds");
    const auto n = key.size();
    if (rve_key.size() != n || definition.size() != n || started.size() != n || finished.size() != n ||
        wall_seconds.size() != n)
      throw Error(file.path().string() + ": " + table + ": columns differ in length");
  }
};
}  // namespace job_shard_detail

namespace {
using job_shard_detail::JobColumns;

void write_perturbation_table(Hdf5File& file, std::span<const JobRecord* const> jobs) {
  const std::string t = perturbation_table;
  const auto n = jobs.size();
  JobColumns columns;
  std::vector<std::string> boundary, cubic;
  std::vector<double> D, condensed, moduli;
  std::vector<std::int64_t> has_condensed;
  D.reserve(n * 36);
  condensed.reserve(n * 36);
  moduli.reserve(n * moduli_scalars.size());
  for (const JobRecord* job : jobs) {
    const ModuliRecord& m = *job->moduli;
    columns.add(*job);
    boundary.push_back(m.boundary);
    cubic.push_back(m.cubic.dump());
    append_matrix(D, m.D);
    if (m.condensed_tangent) {
      append_matrix(condensed, *m.condensed_tangent);
    } else {
      condensed.insert(condensed.end(), 36, std::numeric_limits<double>::quiet_NaN());
    }
    has_condensed.push_back(m.condensed_tangent ? 1 : 0);
    ModuliRecord copy = m;
    for (const auto& s : moduli_scalars) moduli.push_back(scalar(copy, s));
  }
  file.create_group(t);
  columns.write(file, t);
  file.write_strings(t + "/boundary", boundary);
  file.write(t + "/D", D, {n, 6, 6});
  file.write_attribute(t + "/D", "columns", columns6);
  file.write_attribute(t + "/D", "units", "Pa for gamma-gamma, Pa m for gamma-kappa, N for kappa-kappa");
  file.write(t + "/condensed_tangent", condensed, {n, 6, 6});
  file.write(t + "/has_condensed_tangent", has_condensed, {n});
  file.write(t + "/moduli", moduli, {n, moduli_scalars.size()});
  file.write_attribute(t + "/moduli", "columns", moduli_columns());
  file.write_attribute(t + "/moduli", "units", moduli_units);
  file.write_attribute(t + "/condensed_tangent", "columns", columns6);
  file.write_attribute(t + "/condensed_tangent", "units", "Pa for gamma-gamma, Pa m for gamma-kappa, N for kappa-kappa");
  file.write_strings(t + "/cubic", cubic);
}

void write_paths_table(Hdf5File& file, std::span<const JobRecord* const> jobs) {
  const std::string t = paths_table;
  const auto m = jobs.size();
  JobColumns columns;
  std::vector<std::int64_t> first_row, n_rows, has_tangent;
  std::vector<std::string> micro_names;
  std::map<std::string, std::vector<double>> micro;  // the union of the jobs' columns
  std::size_t total = 0;
  bool any_tangent = false;
  for (const JobRecord* job : jobs) {
    total += job->path->size();
    any_tangent = any_tangent || !job->path->tangent.empty();
    for (const auto& [name, values] : job->path->micro_state) micro.try_emplace(name);
  }
  constexpr double absent = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> E, S, D;
  E.reserve(total * 7);
  S.reserve(total * 7);
  if (any_tangent) D.reserve(total * 49);
  std::size_t row = 0;
  for (const JobRecord* job : jobs) {
    const PathData& p = *job->path;
    const auto n = p.size();
    columns.add(*job);
    first_row.push_back(static_cast<std::int64_t>(row));
    n_rows.push_back(static_cast<std::int64_t>(n));
    has_tangent.push_back(p.tangent.empty() ? 0 : 1);
    E.insert(E.end(), p.E.data(), p.E.data() + n * 7);  // Rows7 is row-major
    S.insert(S.end(), p.S.data(), p.S.data() + n * 7);
    if (any_tangent) {
      if (p.tangent.empty()) D.insert(D.end(), n * 49, absent);
      for (const Matrix7& tangent : p.tangent) append_matrix(D, tangent);
    }
    std::string names;
    for (auto& [name, values] : micro) {
      const auto own = p.micro_state.find(name);
      if (own == p.micro_state.end()) {
        values.insert(values.end(), n, absent);
      } else {
        values.insert(values.end(), own->second.begin(), own->second.end());
        if (!names.empty()) names += ',';
        names += name;
      }
    }
    micro_names.push_back(names);
    row += n;
  }
  file.create_group(t);
  columns.write(file, t);
  file.write(t + "/first_row", first_row, {m});
  file.write(t + "/n_rows", n_rows, {m});
  file.write(t + "/has_tangent", has_tangent, {m});
  file.write_strings(t + "/micro_state_names", micro_names);
  file.write(t + "/E", E, {total, 7});
  file.write_attribute(t + "/E", "columns", columns7);
  file.write_attribute(t + "/E", "units", strain_units7);
  file.write(t + "/S", S, {total, 7});
  file.write_attribute(t + "/S", "columns", columns7);
  file.write_attribute(t + "/S", "units", stress_units7);
  if (any_tangent) {
    file.write(t + "/D", D, {total, 7, 7});
    file.write_attribute(t + "/D", "columns", columns7);
    file.write_attribute(t + "/D", "units", "Pa for gamma-gamma, Pa m for gamma-kappa, N for kappa-kappa");
  }
  file.create_group(t + "/micro_state");
  for (const auto& [name, values] : micro) file.write(t + "/micro_state/" + name, values, {total});
}

std::vector<std::string> split_names(const std::string& joined) {
  std::vector<std::string> names;
  std::size_t start = 0;
  while (start < joined.size()) {
    const auto comma = std::min(joined.find(',', start), joined.size());
    names.push_back(joined.substr(start, comma - start));
    start = comma + 1;
  }
  return names;
}

}  // namespace

std::vector<std::int64_t> write_job_shard(const std::filesystem::path& path, std::span<const JobRecord* const> jobs) {
  std::vector<const JobRecord*> perturbation, paths;
  std::vector<std::int64_t> rows;
  for (const JobRecord* job : jobs) {
    auto& table = job->kind == job_kind_perturbation ? perturbation : paths;
    rows.push_back(static_cast<std::int64_t>(table.size()));
    table.push_back(job);
  }
  Hdf5File file(path, Hdf5File::Mode::create_truncate);
  file.write_attribute("/", "format", job_shard_format);
  // Counts as int64 (h5py reads ints); shards of earlier versions hold them as float64 and
  // nothing here reads them back.
  file.write_attribute("/", "schema_version", static_cast<std::int64_t>(schema_version));
  file.write_attribute("/", "conventions", conventions_version);
  file.write_attribute("/", "n_jobs", static_cast<std::int64_t>(jobs.size()));
  if (!perturbation.empty()) write_perturbation_table(file, perturbation);
  if (!paths.empty()) write_paths_table(file, paths);
  file.close();
  return rows;
}

struct JobShardReader::Tables {
  std::filesystem::path path;
  bool has_perturbation = false, has_paths = false;
  // /perturbation
  job_shard_detail::JobColumns perturbation;
  std::vector<std::string> boundary, cubic;
  std::vector<double> D, condensed, moduli;
  std::vector<std::int64_t> has_condensed;
  // /paths
  job_shard_detail::JobColumns paths;
  std::vector<std::int64_t> first_row, n_rows, has_tangent;
  std::vector<std::string> micro_names;
  std::vector<double> E, S, tangent;
  std::map<std::string, std::vector<double>> micro;
  std::size_t total_rows = 0;

  [[noreturn]] void fail(const std::string& what) const { throw Error(path.string() + ": " + what); }

  void read_perturbation(const Hdf5File& file) {
    const std::string t = perturbation_table;
    perturbation.read(file, t);
    const auto n = perturbation.key.size();
    boundary = file.read_strings(t + "/boundary");
    cubic = file.read_strings(t + "/cubic");
    std::vector<std::size_t> dims;
    D = file.read_doubles(t + "/D", &dims);
    if (dims != std::vector<std::size_t>{n, 6, 6}) fail(t + "/D: expected n x 6 x 6");
    condensed = file.read_doubles(t + "/condensed_tangent", &dims);
    if (dims != std::vector<std::size_t>{n, 6, 6}) fail(t + "/condensed_tangent: expected n x 6 x 6");
    has_condensed = file.read_integers(t + "/has_condensed_tangent");
    moduli = file.read_doubles(t + "/moduli", &dims);
    if (dims != std::vector<std::size_t>{n, moduli_scalars.size()}) fail(t + "/moduli: expected n x 11");
    if (file.read_string_attribute(t + "/moduli", "columns") != moduli_columns())
      fail(t + "/moduli: unexpected columns");
    if (boundary.size() != n || cubic.size() != n || has_condensed.size() != n) fail(t + ": columns differ in length");
  }

  void read_paths(const Hdf5File& file) {
    const std::string t = paths_table;
    paths.read(file, t);
    const auto m = paths.key.size();
    first_row = file.read_integers(t + "/first_row");
    n_rows = file.read_integers(t + "/n_rows");
    has_tangent = file.read_integers(t + "/has_tangent");
    micro_names = file.read_strings(t + "/micro_state_names");
    if (first_row.size() != m || n_rows.size() != m || has_tangent.size() != m || micro_names.size() != m)
      fail(t + ": columns differ in length");
    std::vector<std::size_t> dims;
    E = file.read_doubles(t + "/E", &dims);
    if (dims.size() != 2 || dims[1] != 7) fail(t + "/E: expected an n x 7 dataset");
    total_rows = dims[0];
    S = file.read_doubles(t + "/S", &dims);
    if (dims != std::vector<std::size_t>{total_rows, 7}) fail(t + "/S: expected the rows of E x 7");
    if (file.exists(t + "/D")) {
      tangent = file.read_doubles(t + "/D", &dims);
      if (dims != std::vector<std::size_t>{total_rows, 7, 7}) fail(t + "/D: expected the rows of E x 7 x 7");
    }
    for (const auto& name : file.members(t + "/micro_state")) {
      auto values = file.read_doubles(t + "/micro_state/" + name);
      if (values.size() != total_rows) fail(t + "/micro_state/" + name + ": expected one value per row of E");
      micro.emplace(name, std::move(values));
    }
    for (std::size_t j = 0; j < m; ++j)
      if (first_row[j] < 0 || n_rows[j] < 0 || static_cast<std::size_t>(first_row[j] + n_rows[j]) > total_rows ||
          (has_tangent[j] != 0 && tangent.empty()))
        fail(t + ": rows of job " + paths.key[j] + " out of range");
  }
};

JobShardReader::JobShardReader(const std::filesystem::path& path) : tables_(std::make_unique<Tables>()) {
  Tables& t = *tables_;
  t.path = path;
  const Hdf5File file(path, Hdf5File::Mode::read_only);
  if (!file.has_attribute("/", "format") || file.read_string_attribute("/", "format") != job_shard_format)
    t.fail(std::string("not a ") + job_shard_format + " shard");
  t.has_perturbation = file.exists(perturbation_table);
  t.has_paths = file.exists(paths_table);
  if (t.has_perturbation) t.read_perturbation(file);
  if (t.has_paths) t.read_paths(file);
}

JobShardReader::~JobShardReader() = default;
JobShardReader::JobShardReader(JobShardReader&&) noexcept = default;
JobShardReader& JobShardReader::operator=(JobShardReader&&) noexcept = default;

void JobShardReader::read(JobRecord& job, std::int64_t row) const {
  const Tables& t = *tables_;
  const bool perturbation = job.kind == job_kind_perturbation;
  const job_shard_detail::JobColumns& columns = perturbation ? t.perturbation : t.paths;
  const std::string table = perturbation ? perturbation_table : paths_table;
  const auto where = table + " row " + std::to_string(row);
  if (!(perturbation ? t.has_perturbation : t.has_paths) || row < 0 ||
      static_cast<std::size_t>(row) >= columns.key.size())
    t.fail(where + ": missing (not this job's shard)");
  const auto r = static_cast<std::size_t>(row);
  if (columns.key[r] != job.key || columns.rve_key[r] != job.rve_key)
    t.fail(where + ": key or rve_key differ from the catalog's job " + job.key);

  if (perturbation) {
    ModuliRecord m;
    m.boundary = t.boundary[r];
    m.D = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(t.D.data() + 36 * r);
    if (t.has_condensed[r] != 0)
      m.condensed_tangent = Eigen::Map<const Eigen::Matrix<double, 6, 6, Eigen::RowMajor>>(t.condensed.data() + 36 * r);
    for (std::size_t k = 0; k < moduli_scalars.size(); ++k)
      scalar(m, moduli_scalars[k]) = t.moduli[r * moduli_scalars.size() + k];
    m.cubic = nlohmann::json::parse(t.cubic[r]);
    job.moduli = std::move(m);
    return;
  }
  PathData p;
  const auto first = static_cast<std::size_t>(t.first_row[r]);
  const auto n = static_cast<std::size_t>(t.n_rows[r]);
  p.E.resize(static_cast<Eigen::Index>(n), 7);
  p.S.resize(static_cast<Eigen::Index>(n), 7);
  std::copy_n(t.E.data() + 7 * first, 7 * n, p.E.data());
  std::copy_n(t.S.data() + 7 * first, 7 * n, p.S.data());
  if (t.has_tangent[r] != 0) {
    p.tangent.resize(n);
    for (std::size_t k = 0; k < n; ++k)
      p.tangent[k] = Eigen::Map<const Eigen::Matrix<double, 7, 7, Eigen::RowMajor>>(t.tangent.data() +
                                                                                    49 * (first + k));
  }
  for (const auto& name : split_names(t.micro_names[r])) {
    const auto column = t.micro.find(name);
    if (column == t.micro.end()) t.fail(where + ": no micro_state column " + name);
    p.micro_state.emplace(name, std::vector<double>(column->second.begin() + static_cast<std::ptrdiff_t>(first),
                                                    column->second.begin() + static_cast<std::ptrdiff_t>(first + n)));
  }
  job.path = std::move(p);
}

}  // namespace polargrain::database
