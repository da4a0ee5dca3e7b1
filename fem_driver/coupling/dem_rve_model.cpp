#include "fem_driver/coupling/dem_rve_model.hpp"

#include <omp.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <numeric>
#include <ctime>
#include <optional>
#include <spdlog/fmt/fmt.h>
#include <string_view>
#include <utility>

#include "core/error.hpp"
#include "core/log.hpp"
#include "database/database.hpp"
#include "dem/laws/contact_law_registry.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "dem/solvers/solver_settings.hpp"
#include "fem_driver/coupling/database_model.hpp"
#include "fem_driver/coupling/rve_source.hpp"
#include "rve_generator/rve_file.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::fem_driver {
namespace {

constexpr const char* not_converged = "RVE Newton relaxation did not converge";

/// A point whose Newton stalled, through the adaptive solver on the RveState of its committed
/// history (cuts, then dynamic relaxation of the smallest sub-increment: bounded work).
dem::RveTrial solve_dem_point_adaptively(const dem::RveDefinition& d, const dem::RveHistory& committed,
                                         const GeneralizedStrain& strain, dem::RveHistory& trial,
                                         const dem::AdaptiveOptions& adaptive) {
  dem::RveState state = dem::to_rve_state(d, committed);
  dem::AdaptiveQuasiStaticSolver solver(*d.law, d.options, adaptive);
  dem::RveTrial out;
  out.report = solver.apply(state, strain);
  trial = dem::history_of(d, state);
  trial.strain = state.strain;
  out.stress = dem::homogenize(state, *d.law).boundary_stress;
  out.stress.sigma33() = 0.0;
  return out;
}

template <class T>
std::vector<T> flatten(const std::vector<dem::RveHistory>& h, const std::vector<T> dem::RveHistory::*member) {
  std::vector<T> out;
  for (const auto& x : h) out.insert(out.end(), (x.*member).begin(), (x.*member).end());
  return out;
}

}  // namespace

DemRve make_dem_rve(const rve_generator::Rve& rve, RveBoundary mode, double density) {
  DemRve out;
  out.law = rve_generator::make_rve_contact_law(rve);
  out.state = rve_generator::make_rve_state(rve, mode, *out.law, density);
  return out;
}

DemRveModel::DemRveModel(std::shared_ptr<const dem::RveDefinition> definition, const Matrix7& elastic_tangent,
                         std::size_t gauss_points, int threads)
    : definition_(std::move(definition)), elastic_(elastic_tangent), threads_(threads) {
  if (!definition_) throw Error("dem model: no RVE definition");
  if (threads_ < 0) throw Error("dem model: threads must be >= 0");
  if (threads_ == 0) threads_ = omp_get_max_threads();
  const double top = elastic_.cwiseAbs().maxCoeff();
  asymmetry_ = top > 0.0 ? (elastic_ - elastic_.transpose()).cwiseAbs().maxCoeff() / top : 0.0;
  symmetric_ = asymmetry_ <= 1e-10;
  // The condensed tangent of a symmetric contact stiffness is symmetric up to round-off:
  // use its symmetric part so that CHOLMOD sees an exactly symmetric K^e.
  if (symmetric_) elastic_ = 0.5 * (elastic_ + elastic_.transpose()).eval();
  partition_ = GaussPointPartition::of_world(gauss_points);
  committed_.assign(partition_.local_count(), dem::initial_history(*definition_));
  trial_ = committed_;
  solvers_.resize(static_cast<std::size_t>(threads_));
  point_seconds_.assign(committed_.size(), 0.0);
}

Matrix7 kinematics_projection(RveKinematics kinematics) {
  Matrix7 p = Matrix7::Identity();
  if (kinematics == RveKinematics::second_order) return p;
  p(3, 3) = p(3, 4) = p(4, 3) = p(4, 4) = 0.5;  // gamma12, gamma21 -> their mean
  p(5, 5) = p(6, 6) = 0.0;                      // no curvature
  return p;
}

void DemRveModel::set_kinematics(RveKinematics kinematics) {
  kinematics_ = kinematics;
  const Matrix7 p = kinematics_projection(kinematics);
  elastic_ = (p * elastic_ * p).eval();
}

namespace {

/// The keys of a `dem` material, read and checked without building anything: the RVE by
/// `file` (+ `rve`) or by `database` (+ `rve`, optional `campaign`), its boundary mode,
/// density and the quasi-static solver settings.
struct DemRveSettings {
  std::optional<RveSource> source;  ///< by database
  std::filesystem::path file;       ///< by file
  std::string key;                  ///< the RVE key (by file; by database: source->key)
  std::string boundary;
  RveKinematics kinematics = RveKinematics::second_order;
  double density = 2650.0;
  dem::QuasiStaticOptions options;
  std::optional<dem::AdaptiveOptions> adaptive;  ///< quasi_static.adaptive: opt-in cuts + relaxation
};

DemRveSettings read_dem_rve_settings(const ConfigNode& m, const ModelContext& context) {
  DemRveSettings out;
  if (m.has("database")) {
    if (m.has("file")) m.fail("file", "give the RVE either by `file` or by `database`, not both");
  } else {
    out.file = m.string("file");
    if (out.file.is_relative()) out.file = context.config_dir / out.file;
    if (!std::filesystem::exists(out.file)) m.fail("file", fmt::format("'{}' does not exist", out.file.string()));
  }
  out.boundary = m.choice_or("boundary", "relaxed", rve_boundary_names);
  out.density = m.number_or("density", 2650.0, Positive);
  constexpr std::array<std::string_view, 2> kinematics_names = {"second_order", "first_order"};
  if (m.choice_or("kinematics", "second_order", kinematics_names) == "first_order")
    out.kinematics = RveKinematics::first_order;
  if (auto q = m.optional_child("quasi_static")) {
    out.options = dem::read_quasi_static_options(*q);
    if (auto a = q->optional_child("adaptive")) out.adaptive = dem::read_adaptive_options(*a);
  }
  if (m.has("database")) {
    out.source = read_rve_source(m, context.config_dir);
    out.key = out.source->key;
    return out;
  }
  const std::vector<std::string> keys = rve_generator::list_rve_keys(out.file);
  if (m.has("rve")) {
    out.key = m.string("rve");
    if (std::find(keys.begin(), keys.end(), out.key) == keys.end())
      m.fail("rve", fmt::format("no RVE '{}' in {} ({} RVE(s) there)", out.key, out.file.string(), keys.size()));
  } else {
    if (keys.size() != 1)
      m.fail_here(fmt::format("needs the `rve` key: {} holds {} RVEs", out.file.string(), keys.size()));
    out.key = keys.front();
  }
  return out;
}

/// The database of a source holds its RVE (once its campaign, if any, has run).
void require_stored_rve(const ConfigNode& m, const RveSource& source) {
  if (!database::Database::exists(source.database))
    m.fail("database", fmt::format("'{}' is not an RVE database", source.database.string()));
  const database::Database store(source.database, database::Database::Mode::read_only);
  if (!store.has_rve(source.key))
    m.fail("rve", fmt::format("database {}: no RVE {}", source.database.string(), source.key));
}

}  // namespace

void DemRveModel::validate(const ConfigNode& m, const ModelContext& context) {
  const DemRveSettings settings = read_dem_rve_settings(m, context);
  // A database that its campaign is still to fill is checked when the run starts.
  if (settings.source && !(settings.source->campaign && !has_moduli(*settings.source, settings.boundary)))
    require_stored_rve(m, *settings.source);
}

std::unique_ptr<ConstitutiveModel> DemRveModel::from_config(const ConfigNode& m, const ModelContext& context) {
  const DemRveSettings settings = read_dem_rve_settings(m, context);
  rve_generator::Rve rve;
  // K^e: the identified D of the database when it holds one for this boundary mode (the
  // perturbation tangent, equal to the condensed one in the elastic regime), else the
  // condensed tangent at the reference state (exact while bonds are intact and contacts
  // stick), computed once here.
  std::optional<Matrix7> stored;
  nlohmann::json identification = nlohmann::json::object();
  nlohmann::json source;
  if (settings.source) {
    ensure_moduli(m, *settings.source, settings.boundary, context);
    require_stored_rve(m, *settings.source);
    const database::Database store(settings.source->database, database::Database::Mode::read_only);
    if (const auto identified = find_identification(*settings.source, settings.boundary)) {
      stored = embed_in_plane_tangent(identified->moduli.D);
      identification = {{"job", identified->job_key}, {"identification", identified->definition.describe()}};
    }
    rve = store.read_rve(settings.key);
    source = {{"database", m.json().at("database")}, {"rve", rve.key}};
  } else {
    rve = rve_generator::read_rve(settings.file, settings.key);
    source = {{"file", settings.file.string()}, {"rve", settings.key}};
  }
  DemRve dem_rve = make_dem_rve(rve, parse_rve_boundary(settings.boundary, m.path_of("boundary")), settings.density);
  auto definition = dem::make_rve_definition(dem_rve.state, dem_rve.law, settings.options);
  const Matrix7 elastic = stored ? *stored : dem::to_matrix7(dem::condensed_tangent(dem_rve.state, *dem_rve.law));
  auto model = std::make_unique<DemRveModel>(std::move(definition), elastic, context.gauss_points, context.threads);
  model->set_kinematics(settings.kinematics);
  if (settings.adaptive) model->set_adaptive(*settings.adaptive);
  source["boundary"] = settings.boundary;
  source["kinematics"] = settings.kinematics == RveKinematics::first_order ? "first_order" : "second_order";
  source.update(identification);
  source["elastic_tangent"] = stored ? "identified D of the database" : "dem condensed tangent at the reference state";
  model->set_source(std::move(source));
  return model;
}

namespace {

// One point's answer as a row of the exchange: S (7), converged, iterations[, tangent (49)].
constexpr std::size_t result_row(bool tangents) { return 9 + (tangents ? 49 : 0); }

void pack_result(double* r, const GeneralizedStress& stress, const PointStatus& status, const Matrix7* tangent) {
  Eigen::Map<Vector7>{r} = stress.values;
  r[7] = status.converged ? 1.0 : 0.0;
  r[8] = status.iterations;
  if (tangent) Eigen::Map<Matrix7>{r + 9} = *tangent;
}

void unpack_result(const double* r, GeneralizedStress& stress, PointStatus& status, Matrix7* tangent) {
  stress.values = Eigen::Map<const Vector7>(r);
  const bool converged = r[7] != 0.0;
  status = PointStatus{
      .converged = converged, .iterations = static_cast<int>(r[8]), .reason = converged ? "" : not_converged};
  if (tangent) *tangent = Eigen::Map<const Matrix7>(r + 9);
}

}  // namespace

void DemRveModel::update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
                         std::span<PointStatus> status, std::span<Matrix7> tangents) {
  const std::size_t n = partition_.count;
  if (strains.size() != n || stresses.size() != n || status.size() != n || (!tangents.empty() && tangents.size() != n))
    throw Error(fmt::format("dem model: update called with {} strains, {} stresses, {} statuses, {} tangents for {} "
                            "Gauss points",
                            strains.size(), stresses.size(), status.size(), tangents.size(), n));
  for (const GeneralizedStrain& e : strains)
    if (!e.values.allFinite()) throw Error("dem model: a trial strain is not finite");
  const bool want_tangents = !tangents.empty();
  // Distributed: this rank's results go into rows of `exchanged` and are all-gathered below.
  const bool distributed = partition_.distributed();
  const std::size_t row = result_row(want_tangents);
  std::vector<double> exchanged(distributed ? committed_.size() * row : 0);
  // Longest first, one point at a time: a point's cost changes little from one update to
  // the next (it follows its contact state), so the costly points start early and the
  // cheap ones fill the threads' ends (list scheduling by last cost).
  std::vector<std::size_t> order(committed_.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(),
                   [&](std::size_t a, std::size_t b) { return point_seconds_[a] > point_seconds_[b]; });
  const auto count = static_cast<std::ptrdiff_t>(order.size());
  const std::clock_t cpu_start = std::clock();
  const auto wall_start = std::chrono::steady_clock::now();
  double busy = 0.0;
#pragma omp parallel for schedule(dynamic, 1) num_threads(threads_) reduction(+ : busy)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t k = order[static_cast<std::size_t>(i)], g = partition_.global(k);
    const auto point_start = std::chrono::steady_clock::now();
    solve_point_into(k, g, strains, stresses, status, tangents, distributed ? exchanged.data() + k * row : nullptr);
    const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - point_start).count();
    point_seconds_[k] = seconds;
    busy += seconds;
  }
  step_wall_seconds_ +=
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count() * threads_;
  step_busy_seconds_ += busy;
  ++step_updates_;
  solve_cpu_seconds_ += static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (distributed) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<double> all = gather_points(partition_, exchanged, row, false);
    exchange_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t g = 0; g < n; ++g)
      unpack_result(all.data() + g * row, stresses[g], status[g], want_tangents ? &tangents[g] : nullptr);
  }
  has_trial_ = true;
  trial_is_subset_ = false;
  rve_solves_ += n;
}

void DemRveModel::solve_point_into(std::size_t k, std::size_t g, std::span<const GeneralizedStrain> strains,
                                   std::span<GeneralizedStress> stresses, std::span<PointStatus> status,
                                   std::span<Matrix7> tangents, double* packed) {
  const bool want_tangents = !tangents.empty();
  if (packed == nullptr) {
    solve_point(k, strains[g], stresses[g], status[g], want_tangents ? &tangents[g] : nullptr);
    return;
  }
  GeneralizedStress stress;
  PointStatus point_status;
  Matrix7 tangent;
  solve_point(k, strains[g], stress, point_status, want_tangents ? &tangent : nullptr);
  pack_result(packed, stress, point_status, want_tangents ? &tangent : nullptr);
}

void DemRveModel::solve_point(std::size_t k, const GeneralizedStrain& strain, GeneralizedStress& stress,
                              PointStatus& status, Matrix7* tangent) {
  const dem::RveDefinition& d = *definition_;
  dem::RveSolver& solver = solvers_[static_cast<std::size_t>(omp_get_thread_num())];
  GeneralizedStrain e = strain;
  e.gamma33() = 0.0;  // plane strain: the 2D RVE has no out-of-plane strain
  const bool first_order = kinematics_ == RveKinematics::first_order;
  const Matrix7 p = kinematics_projection(kinematics_);
  if (first_order) e.values = (p * e.values).eval();
  dem::RveTrial t = solver.solve(d, committed_[k], e, trial_[k]);
  if (!t.report.converged && adaptive_) {
    const int newton_iterations = t.report.iterations;
    t = solve_dem_point_adaptively(d, committed_[k], e, trial_[k], *adaptive_);
    t.report.iterations += newton_iterations;
  }
  if (t.report.substeps > 0 || t.report.fallbacks > 0) {
#pragma omp atomic
    rve_substeps_ += static_cast<std::size_t>(t.report.substeps);
#pragma omp atomic
    rve_fallbacks_ += static_cast<std::size_t>(t.report.fallbacks);
  }
  stress = t.stress;
  if (first_order) stress.values = (p * stress.values).eval();
  status = PointStatus{.converged = t.report.converged,
                       .iterations = t.report.iterations,
                       .reason = t.report.converged ? "" : not_converged};
  if (tangent) {
    *tangent = dem::to_matrix7(dem::condensed_tangent(d, trial_[k]));
    if (first_order) *tangent = (p * *tangent * p).eval();
  }
}

void DemRveModel::update_points(std::span<const std::size_t> points, std::span<const GeneralizedStrain> strains,
                                std::span<GeneralizedStress> stresses, std::span<PointStatus> status,
                                std::span<Matrix7> tangents) {
  const std::size_t n = partition_.count;
  if (strains.size() != n || stresses.size() != n || status.size() != n || (!tangents.empty() && tangents.size() != n))
    throw Error(fmt::format("dem model: update_points called with {} strains, {} stresses, {} statuses, {} tangents "
                            "for {} Gauss points",
                            strains.size(), stresses.size(), status.size(), tangents.size(), n));
  for (const std::size_t k : points) {
    if (k >= n) throw Error(fmt::format("dem model: update_points: point {} of {}", k, n));
    if (!strains[k].values.allFinite()) throw Error("dem model: a trial strain is not finite");
  }
  // The listed points are global and the same on every rank; each rank relaxes those it
  // holds (a point's history never moves: the partition of update()), then the answers of
  // all listed points are all-gathered.
  const bool want_tangents = !tangents.empty(), distributed = partition_.distributed();
  std::vector<std::size_t> mine;
  mine.reserve(points.size());
  for (const std::size_t g : points)
    if (partition_.owns(g)) mine.push_back(g);
  const std::size_t row = result_row(want_tangents);
  std::vector<double> exchanged(distributed ? mine.size() * row : 0);
  const auto count = static_cast<std::ptrdiff_t>(mine.size());
  const std::clock_t cpu_start = std::clock();
#pragma omp parallel for schedule(dynamic, 4) num_threads(threads_)
  for (std::ptrdiff_t i = 0; i < count; ++i) {
    const std::size_t g = mine[static_cast<std::size_t>(i)], k = partition_.local_index(g);
    solve_point_into(k, g, strains, stresses, status, tangents,
                     distributed ? exchanged.data() + static_cast<std::size_t>(i) * row : nullptr);
  }
  solve_cpu_seconds_ += static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  if (distributed) {
    const auto start = std::chrono::steady_clock::now();
    const std::vector<double> all = gather_listed_points(partition_, points, exchanged, row);
    exchange_seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t j = 0; j < points.size(); ++j) {
      const std::size_t g = points[j];
      unpack_result(all.data() + j * row, stresses[g], status[g], want_tangents ? &tangents[g] : nullptr);
    }
  }
  trial_points_ = std::move(mine);
  has_trial_ = true;
  trial_is_subset_ = true;
  rve_solves_ += points.size();  // the global count: the same on every rank
}

void DemRveModel::elastic_tangents(std::span<Matrix7> tangents) const {
  for (Matrix7& t : tangents) t = elastic_;
}

void DemRveModel::commit() {
  if (!has_trial_) return;
  if (trial_is_subset_) {
    for (const std::size_t g : trial_points_) {  // this rank's points of the subset
      const std::size_t k = partition_.local_index(g);
      std::swap(committed_[k], trial_[k]);
    }
  } else {
    committed_.swap(trial_);  // commit by move: the old committed buffers become the next trial's
  }
  has_trial_ = false;
  if (step_updates_ > 0) {
    balance_steps_.push_back({{"updates", step_updates_},
                              {"busy_seconds", step_busy_seconds_},
                              {"thread_seconds", step_wall_seconds_},
                              {"idle_fraction", step_wall_seconds_ > 0.0
                                                    ? std::max(0.0, 1.0 - step_busy_seconds_ / step_wall_seconds_)
                                                    : 0.0}});
    step_busy_seconds_ = step_wall_seconds_ = 0.0;
    step_updates_ = 0;
  }
}

void DemRveModel::rollback() { has_trial_ = false; }

void DemRveModel::gather_state() {
  if (!partition_.distributed()) return;
  // One row per point: free dofs, shear, rolling (only when the law has a rolling
  // stiffness), flags (small integers, exact as doubles), strain.
  const std::size_t m = definition_->pair_count(), f = 3 * definition_->free_indices.size();
  const std::size_t m_rolling = definition_->rolling_spring ? m : 0, row = f + 2 * m + m_rolling + 7;
  std::vector<double> local;
  local.reserve(committed_.size() * row);
  for (const auto& h : committed_) {
    local.insert(local.end(), h.free_dofs.begin(), h.free_dofs.end());
    local.insert(local.end(), h.shear.begin(), h.shear.end());
    local.insert(local.end(), h.rolling.begin(), h.rolling.end());
    local.insert(local.end(), h.flags.begin(), h.flags.end());
    local.insert(local.end(), h.strain.values.data(), h.strain.values.data() + 7);
  }
  if (local.size() != committed_.size() * row)
    throw Error("dem model: gather_state: a history does not have the RVE's sizes");
  const std::vector<double> all = gather_points(partition_, local, row, true);
  gathered_.clear();
  if (all.empty()) return;  // not rank 0
  gathered_.assign(partition_.count, dem::initial_history(*definition_));
  for (std::size_t g = 0; g < partition_.count; ++g) {
    const auto* r = all.data() + g * row;
    dem::RveHistory& h = gathered_[g];
    h.free_dofs.assign(r, r + f);
    h.shear.assign(r + f, r + f + m);
    h.rolling.assign(r + f + m, r + f + m + m_rolling);
    const double* flags = r + f + m + m_rolling;
    for (std::size_t c = 0; c < m; ++c) h.flags[c] = static_cast<std::uint8_t>(flags[c]);
    for (int c = 0; c < 7; ++c) h.strain.values[c] = flags[m + static_cast<std::size_t>(c)];
  }
}

void DemRveModel::write_state(Hdf5File& file, const std::string& group) const {
  if (partition_.distributed() && gathered_.size() != partition_.count)
    throw Error("dem model: write_state on a distributed model needs gather_state() first, on rank 0");
  const std::vector<dem::RveHistory>& states = partition_.distributed() ? gathered_ : committed_;
  const std::size_t n = states.size(), m = definition_->pair_count(), f = 3 * definition_->free_indices.size();
  file.create_group(group);
  file.write_attribute(group, "model", name());
  file.write_attribute(group, "gauss_points", static_cast<double>(n));
  // The run's count so far, so that a restarted run reports the same live_rve_calls.
  file.write_attribute(group, "rve_solves", static_cast<double>(rve_solves_));
  file.write_attribute(group, "rve_substeps", static_cast<double>(rve_substeps_));
  file.write_attribute(group, "rve_fallbacks", static_cast<double>(rve_fallbacks_));
  if (source_.contains("rve")) file.write_attribute(group, "rve", source_["rve"].get<std::string>());
  file.write(group + "/free_dofs", flatten(states, &dem::RveHistory::free_dofs), {n, f});
  file.write(group + "/shear", flatten(states, &dem::RveHistory::shear), {n, m});
  // Rolling springs only when the law has a rolling stiffness (else n x 0).
  file.write(group + "/rolling", flatten(states, &dem::RveHistory::rolling), {n, definition_->rolling_spring ? m : 0});
  std::vector<std::int64_t> flags;
  flags.reserve(n * m);
  for (const auto& h : states) flags.insert(flags.end(), h.flags.begin(), h.flags.end());
  file.write(group + "/flags", flags, {n, m});
  std::vector<double> strain;
  strain.reserve(n * 7);
  for (const auto& h : states) strain.insert(strain.end(), h.strain.values.data(), h.strain.values.data() + 7);
  file.write(group + "/strain", strain, {n, 7});
}

void DemRveModel::read_state(const Hdf5File& file, const std::string& group) {
  const std::string where = file.path().string() + ": " + group;
  if (!file.exists(group) || file.read_string_attribute(group, "model") != name())
    throw Error(where + ": no dem state");
  if (file.has_attribute(group, "rve_solves"))
    rve_solves_ = static_cast<std::size_t>(file.read_number_attribute(group, "rve_solves"));
  if (file.has_attribute(group, "rve_substeps")) {
    rve_substeps_ = static_cast<std::size_t>(file.read_number_attribute(group, "rve_substeps"));
    rve_fallbacks_ = static_cast<std::size_t>(file.read_number_attribute(group, "rve_fallbacks"));
  }
  const std::size_t n = partition_.count, m = definition_->pair_count(), f = 3 * definition_->free_indices.size();
  if (source_.contains("rve") && file.has_attribute(group, "rve") &&
      file.read_string_attribute(group, "rve") != source_["rve"].get<std::string>())
    throw Error(where + ": state of RVE '" + file.read_string_attribute(group, "rve") + "', the model runs '" +
                source_["rve"].get<std::string>() + "'");
  const auto read = [&](const char* name, std::size_t columns) {
    std::vector<std::size_t> dims;
    auto data = file.read_doubles(group + "/" + name, &dims);
    if (dims != std::vector<std::size_t>{n, columns})
      throw Error(fmt::format("{}/{}: expected {} x {} values", where, name, n, columns));
    return data;
  };
  const std::size_t m_rolling = definition_->rolling_spring ? m : 0;
  const auto free_dofs = read("free_dofs", f), shear = read("shear", m), rolling = read("rolling", m_rolling),
             strain = read("strain", 7);
  std::vector<std::size_t> dims;
  const auto flags = file.read_integers(group + "/flags", &dims);
  if (dims != std::vector<std::size_t>{n, m})
    throw Error(fmt::format("{}/flags: expected {} x {} values", where, n, m));
  for (std::size_t k = 0; k < committed_.size(); ++k) {
    const std::size_t i = partition_.global(k);  // this rank's points only
    dem::RveHistory& h = committed_[k];
    h.free_dofs.assign(free_dofs.begin() + static_cast<std::ptrdiff_t>(i * f),
                       free_dofs.begin() + static_cast<std::ptrdiff_t>((i + 1) * f));
    h.shear.assign(shear.begin() + static_cast<std::ptrdiff_t>(i * m),
                   shear.begin() + static_cast<std::ptrdiff_t>((i + 1) * m));
    h.rolling.assign(rolling.begin() + static_cast<std::ptrdiff_t>(i * m_rolling),
                     rolling.begin() + static_cast<std::ptrdiff_t>((i + 1) * m_rolling));
    for (std::size_t c = 0; c < m; ++c) h.flags[c] = static_cast<std::uint8_t>(flags[i * m + c]);
    for (int c = 0; c < 7; ++c) h.strain.values[c] = strain[i * 7 + static_cast<std::size_t>(c)];
  }
  has_trial_ = false;
}

nlohmann::json DemRveModel::describe() const {
  nlohmann::json out = source_;
  out["model"] = name();
  out["n_particles"] = definition_->size();
  out["n_free_particles"] = definition_->free_indices.size();
  out["n_pairs"] = definition_->pair_count();
  out["contact_law"] = definition_->law->parameters();
  out["history_bytes_per_point"] = committed_.empty() ? dem::initial_history(*definition_).bytes()
                                                      : committed_[0].bytes();
  out["bytes_per_point"] = bytes_per_point();
  out["definition_bytes"] = definition_->bytes();
  out["elastic_tangent_asymmetry"] = asymmetry_;
  if (adaptive_) out["adaptive"] = dem::to_json(*adaptive_);
  // This rank's (rank 0's in summary.json) process CPU seconds in the RVE relaxations
  // (all threads) and wall seconds in the all-gathers: where the model update goes.
  out["timing"] = {{"rve_solve_cpu_seconds", solve_cpu_seconds_}, {"exchange_seconds", exchange_seconds_}};
  out["rve_substeps"] = rve_substeps_;
  out["rve_fallbacks"] = rve_fallbacks_;
  // Per committed step: the threads' busy seconds in the RVE solves of update() against
  // threads x wall seconds of those loops; idle = 1 - busy / (threads x wall). This rank's
  // threads only: the points are not moved between ranks.
  double busy = 0.0, thread_seconds = 0.0;
  for (const auto& step : balance_steps_) {
    busy += step["busy_seconds"].get<double>();
    thread_seconds += step["thread_seconds"].get<double>();
  }
  out["load_balance"] = {{"schedule", "longest first by last update's cost, dynamic, one point per grab"},
                         {"threads", threads_},
                         {"rank_rebalance", false},
                         {"idle_fraction", thread_seconds > 0.0 ? std::max(0.0, 1.0 - busy / thread_seconds) : 0.0},
                         {"steps", balance_steps_}};
  if (partition_.distributed())
    out["distributed"] = {{"ranks", partition_.ranks},
                          {"points_on_rank_0", partition_.local_count(0)},
                          {"exchange_seconds_rank_0", exchange_seconds_}};
  nlohmann::json D = nlohmann::json::array();
  for (int i = 0; i < 7; ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < 7; ++j) row.push_back(elastic_(i, j));
    D.push_back(row);
  }
  out["elastic_tangent_7x7"] = D;
  return out;
}

std::size_t DemRveModel::bytes_per_point() const {
  const dem::RveHistory h = dem::initial_history(*definition_);
  return 2 * h.bytes();  // committed + trial
}

}  // namespace polargrain::fem_driver
