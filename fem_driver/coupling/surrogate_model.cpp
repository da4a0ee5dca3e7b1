#include "fem_driver/coupling/surrogate_model.hpp"

#include <omp.h>
#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <array>
#include <string_view>

#include "core/error.hpp"
#include "fem_driver/coupling/database_model.hpp"
#include "fem_driver/coupling/rve_source.hpp"

namespace polargrain::fem_driver {

std::vector<SurrogateSample> load_path_samples(const database::Database& store, const std::string& rve,
                                               const std::string& boundary, const Matrix7* fallback) {
  std::vector<SurrogateSample> out;
  for (const database::PathJobData& job : store.path_jobs(rve, boundary)) {
    const database::PathData& p = job.path;
    const bool tangents = p.tangent.size() == p.size();
    if (!tangents && fallback == nullptr)
      throw Error(fmt::format("database {}: path job {} has no tangents and there are no {} moduli to use instead",
                              store.directory().string(), job.key, boundary));
    for (std::size_t i = 0; i < p.size(); ++i) {
      const auto r = static_cast<Eigen::Index>(i);
      SurrogateSample s;
      s.E = p.E.row(r).transpose();
      s.S = p.S.row(r).transpose();
      s.D = tangents ? p.tangent[i] : *fallback;
      out.push_back(s);
    }
  }
  return out;
}

namespace {}  // namespace

SurrogateSetup read_surrogate_setup(const ConfigNode& m, const ModelContext& context) {
  const RveSource source = read_rve_source(m, context.config_dir);
  if (source.campaign)
    m.fail("campaign", "is not used by the surrogate and hybrid lookups: fill the database with "
                       "`rve_sampler CAMPAIGN` (path jobs) first");
  const std::string boundary = m.choice_or("boundary", "relaxed", rve_boundary_names);
  const auto neighbours = m.integer_or("neighbours", 8,
                                       NumberRange{.at_least = 1.0, .at_most = static_cast<double>(max_neighbours)});
  const double power = m.number_or("weight_power", 2.0, Positive);
  if (!database::Database::exists(source.database))
    m.fail("database", "no RVE database at " + source.database.string() +
                           " (fill it with rve_sampler path jobs, e.g. configs/campaigns/paths_random_400.json)");
  const database::Database store(source.database, database::Database::Mode::read_only);
  if (!store.has_rve(source.key))
    m.fail("rve", fmt::format("database {}: no RVE {}", source.database.string(), source.key));
  const database::RveSummary rve = store.rve_summary(source.key);
  const double length = m.number_or("length_scale", rve.mean_radius, Positive);

  std::optional<Matrix7> moduli;
  const auto identified = find_identification(source, boundary);
  if (identified) moduli = embed_in_plane_tangent(identified->moduli.D);
  std::vector<SurrogateSample> samples = load_path_samples(store, source.key, boundary, moduli ? &*moduli : nullptr);
  if (samples.empty())
    m.fail("rve", fmt::format("database {}: RVE {} has no {} path samples (run a path job, e.g. "
                              "configs/campaigns/paths_random_400.json)",
                              source.database.string(), source.key, boundary));
  const std::size_t n_samples = samples.size();
  PathSurrogate surrogate(
      std::move(samples),
      SurrogateOptions{.neighbours = static_cast<std::size_t>(neighbours), .power = power, .length_scale = length});
  const Matrix7 elastic = moduli ? *moduli : surrogate.query(Vector7::Zero()).tangent;
  nlohmann::json description = {
      {"model", "database"},
      {"database", source.database.string()},
      {"rve", source.key},
      {"boundary", boundary},
      {"neighbours", neighbours},
      {"weight_power", power},
      {"length_scale", length},
      {"samples", n_samples},
      {"elastic_tangent", moduli ? "identified D of the database" : "surrogate tangent at E = 0"}};
  if (identified)
    description.update({{"job", identified->job_key}, {"identification", identified->definition.describe()}});
  return SurrogateSetup{source.database, source.key, boundary, std::move(surrogate), elastic, std::move(description)};
}

SurrogateModel::SurrogateModel(std::shared_ptr<const PathSurrogate> surrogate, const Matrix7& elastic,
                               std::size_t gauss_points, nlohmann::json description, int threads)
    : surrogate_(std::move(surrogate)), elastic_(elastic),
      symmetric_(tangent_asymmetry(elastic) <= symmetric_tolerance),
      threads_(threads > 0 ? threads : omp_get_max_threads()), committed_distance_(gauss_points, 0.0),
      trial_distance_(gauss_points, 0.0), description_(std::move(description)) {
  if (!surrogate_) throw Error("surrogate model: no surrogate");
  if (!elastic_.allFinite()) throw Error("surrogate model: K^e has non-finite entries");
}

std::unique_ptr<ConstitutiveModel> SurrogateModel::from_config(const ConfigNode& m, const ModelContext& context) {
  SurrogateSetup setup = read_surrogate_setup(m, context);
  setup.description["lookup"] = "surrogate";
  return std::make_unique<SurrogateModel>(std::make_shared<const PathSurrogate>(std::move(setup.surrogate)),
                                          setup.elastic, context.gauss_points, std::move(setup.description),
                                          context.threads);
}

void SurrogateModel::update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
                            std::span<PointStatus> status, std::span<Matrix7> tangents) {
  const std::size_t n = state_count();
  if (strains.size() != n || stresses.size() != n || status.size() != n || (!tangents.empty() && tangents.size() != n))
    throw Error(fmt::format("surrogate model: update called with {} strains, {} stresses, {} statuses, {} tangents "
                            "for {} Gauss points",
                            strains.size(), stresses.size(), status.size(), tangents.size(), n));
  for (const GeneralizedStrain& e : strains)
    if (!e.values.allFinite()) throw Error("surrogate model: a trial strain is not finite");
  const auto count = static_cast<std::ptrdiff_t>(n);
#pragma omp parallel for schedule(static) num_threads(threads_)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const auto k = static_cast<std::size_t>(i);
    Vector7 e = strains[k].values;
    e[component::gamma33] = 0.0;  // plane strain, as the samples
    const SurrogateAnswer a = surrogate_->query(e);
    stresses[k].values = a.S;
    status[k] = PointStatus{};
    trial_distance_[k] = a.distance;
    if (!tangents.empty()) tangents[k] = a.tangent;
  }
}

void SurrogateModel::elastic_tangents(std::span<Matrix7> tangents) const {
  for (Matrix7& t : tangents) t = elastic_;
}

void SurrogateModel::commit() {
  committed_distance_ = trial_distance_;
  for (const double d : committed_distance_) max_distance_ = std::max(max_distance_, d);
}

void SurrogateModel::write_state(Hdf5File& file, const std::string& group) const {
  file.create_group(group);
  file.write_attribute(group, "model", name());
  file.write_attribute(group, "gauss_points", static_cast<double>(state_count()));
  file.write_attribute(group, "max_distance_to_data", max_distance_);
  file.write(group + "/distance_to_data", committed_distance_, {committed_distance_.size()});
}

void SurrogateModel::read_state(const Hdf5File& file, const std::string& group) {
  const std::string where = file.path().string() + ": " + group;
  if (!file.exists(group) || file.read_string_attribute(group, "model") != name())
    throw Error(where + ": no surrogate lookup state");
  std::vector<std::size_t> dims;
  auto d = file.read_doubles(group + "/distance_to_data", &dims);
  if (dims != std::vector<std::size_t>{state_count()})
    throw Error(fmt::format("{}/distance_to_data: expected {} values", where, state_count()));
  committed_distance_ = d;
  trial_distance_ = d;
  max_distance_ = file.read_number_attribute(group, "max_distance_to_data");
}

nlohmann::json SurrogateModel::describe() const {
  nlohmann::json out = description_;
  out["samples"] = surrogate_->size();
  out["symmetric_tangent"] = symmetric_;
  return out;
}

}  // namespace polargrain::fem_driver
