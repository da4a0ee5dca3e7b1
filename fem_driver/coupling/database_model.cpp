#include "fem_driver/coupling/database_model.hpp"
#include "fem_driver/models/linear_model.hpp"

#include <spdlog/fmt/fmt.h>

#include <array>
#include <cmath>
#include <string_view>

#include "core/error.hpp"
#include "core/isotropic_law.hpp"
#include "core/micropolar_constants.hpp"
#include "database/database.hpp"
#include "fem_driver/coupling/rve_source.hpp"

namespace polargrain::fem_driver {

Matrix7 embed_in_plane_tangent(const InPlaneMatrix& D) {
  Matrix7 out = Matrix7::Zero();
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) out(in_plane_components[i], in_plane_components[j]) = D(i, j);
  return out;
}

InPlaneMatrix in_plane_block(const Matrix7& D) {
  InPlaneMatrix out;
  for (int i = 0; i < 6; ++i)
    for (int j = 0; j < 6; ++j) out(i, j) = D(in_plane_components[i], in_plane_components[j]);
  return out;
}

double tangent_asymmetry(const Matrix7& D) {
  double worst = 0.0;
  for (int i = 0; i < 7; ++i)
    for (int j = i + 1; j < 7; ++j) {
      const double difference = std::abs(D(i, j) - D(j, i));
      if (difference == 0.0) continue;
      const double scale = std::sqrt(std::abs(D(i, i) * D(j, j)));
      // A non-zero coupling to a row without diagonal (gamma33 of a full lookup has none)
      // cannot be judged relative to it: it is asymmetric outright.
      worst = std::max(worst, scale > 0.0 ? difference / scale : INFINITY);
    }
  return worst;
}

DatabaseModel::DatabaseModel(const Matrix7& D, std::size_t gauss_points, nlohmann::json description,
                             std::string_view lookup, std::optional<double> length)
    : name_("database_" + std::string(lookup)), length_(length), D_(D), count_(gauss_points),
      symmetric_(tangent_asymmetry(D) <= symmetric_tolerance), description_(std::move(description)) {
  if (!D_.allFinite()) throw Error("database: the tangent D has non-finite entries");
  description_["tangent_asymmetry"] = tangent_asymmetry(D_);
  description_["symmetric_tangent"] = symmetric_;
}

namespace {

nlohmann::json matrix_json(const auto& m) {
  nlohmann::json rows = nlohmann::json::array();
  for (int i = 0; i < m.rows(); ++i) {
    nlohmann::json row = nlohmann::json::array();
    for (int j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(row);
  }
  return rows;
}

// The identification of (rve, boundary) the material names, with errors that name the
// config key, the key asked for and the database (and what it holds, so the fix is obvious).
database::IdentifiedModuli read_identification(const ConfigNode& m, const RveSource& source,
                                               const std::string& boundary) {
  const std::filesystem::path& directory = source.database;
  const std::string& rve = source.key;
  const std::string db = "database " + directory.string();
  if (!database::Database::exists(directory))
    m.fail("database", "no RVE database at " + directory.string() +
                           " (fill it with rve_sampler, e.g. `rve_sampler configs/campaigns/identify_cubic_5x5.json`)");
  const database::Database store(directory, database::Database::Mode::read_only);
  if (!store.has_rve(rve)) {
    const auto rves = store.list_rves();
    std::string held;
    for (const auto& r : rves) held += (held.empty() ? "" : ", ") + r.key;
    m.fail("rve", "no RVE '" + rve + "' in " + db +
                      (rves.empty() ? std::string(" (the database is empty)") : " (it holds: " + held + ")"));
  }
  const database::IdentificationQuery query = source.query(boundary);
  if (!store.has_moduli(rve, boundary))
    m.fail("boundary", "no " + boundary + " moduli for RVE '" + rve + "' in " + db +
                           " (run a perturbation job with \"boundary\": \"" + boundary + "\")");
  try {
    return store.identification(rve, query);
  } catch (const Error& e) {
    // Several match (name the one with material.identification), or none of the named one:
    // the database lists the RVE's identifications, and a campaign job of that definition
    // would make the one asked for.
    if (query.named_fields().empty()) m.fail("boundary", e.what());
    m.fail("identification", std::string(e.what()) + " (a campaign's perturbation job of " + query.describe() +
                                 " for this RVE makes it)");
  }
}

}  // namespace

namespace database_model_detail {

// The isotropic law of a periodic cell's fit with kappa = 0: Eringen's conditions without
// kappa > 0 (the skew strain then carries no stress: positive semi-definite).
Matrix7 decoupled_isotropic_matrix(const EringenConstants& e) {
  if (!(e.mu > 0.0) || !(e.gamma > 0.0) || !(3.0 * e.lambda + 2.0 * e.mu > 0.0) || !std::isfinite(e.lambda))
    throw Error(fmt::format("periodic isotropic fit needs mu > 0, gamma > 0, 3 lambda + 2 mu > 0 (got lambda {:g}, "
                            "mu {:g}, gamma {:g})",
                            e.lambda, e.mu, e.gamma));
  namespace k = component;
  Matrix7 D = Matrix7::Zero();
  for (int a : {k::gamma11, k::gamma22, k::gamma33}) {
    for (int b : {k::gamma11, k::gamma22, k::gamma33}) D(a, b) = e.lambda;
    D(a, a) += 2.0 * e.mu;
  }
  for (int a : {k::gamma12, k::gamma21})
    for (int b : {k::gamma12, k::gamma21}) D(a, b) = e.mu;
  D(k::kappa31, k::kappa31) = e.gamma;
  D(k::kappa32, k::kappa32) = e.gamma;
  return D;
}

}  // namespace database_model_detail

std::unique_ptr<ConstitutiveModel> DatabaseModel::full_from_config(const ConfigNode& m, const ModelContext& context) {
  return from_config(m, context, "full");
}

std::unique_ptr<ConstitutiveModel> DatabaseModel::isotropic_from_config(const ConfigNode& m,
                                                                        const ModelContext& context) {
  return from_config(m, context, "isotropic");
}

std::unique_ptr<ConstitutiveModel> DatabaseModel::from_config(const ConfigNode& m, const ModelContext& context,
                                                              std::string_view lookup) {
  const RveSource source = read_rve_source(m, context.config_dir);
  const std::filesystem::path& directory = source.database;
  const std::string& rve = source.key;
  const std::string boundary = m.choice_or("boundary", "relaxed", rve_boundary_names);
  if (source.campaign && !has_moduli(source, boundary)) {
    // Validating a config (no Gauss points) must not start a campaign: the keys are read,
    // the moduli come when the run starts.
    if (context.gauss_points == 0)
      return std::make_unique<DatabaseModel>(Matrix7::Zero(), 0, nlohmann::json{{"model", "database"}}, lookup);
    ensure_moduli(m, source, boundary, context);
  }

  const database::IdentifiedModuli identified = read_identification(m, source, boundary);
  const database::ModuliRecord& moduli = identified.moduli;
  nlohmann::json description = {
      {"model", "database"},
      {"database", directory.string()},
      {"rve_generator", source.generator ? nlohmann::json(source.generator->string()) : nlohmann::json()},
      {"rve", rve},
      {"boundary", boundary},
      {"job", identified.job_key},
      {"identification", identified.definition.describe()},
      {"lookup", std::string(lookup)},
      {"D_in_plane", matrix_json(moduli.D)},
      {"fit_residual", moduli.fit_residual},
      {"l_over_R", moduli.l_over_R}};
  // The fitted set is reported for both lookups (the full one's closed-form reference).
  const EringenConstants& e = moduli.isotropic;
  const EngineeringConstants g = to_engineering(e);
  description.update({{"lambda", e.lambda},
                      {"mu", e.mu},
                      {"kappa", e.kappa},
                      {"gamma", e.gamma},
                      {"E", g.E},
                      {"nu", g.nu},
                      {"G", shear_modulus(e)},
                      {"N", g.N},
                      {"l", g.l}});
  // A periodic cell's kappa is 0 by its kinematics (docs/dem.md §18.7; the fit leaves
  // round-off): its rotation decouples from the displacement, the couple-stress block gamma
  // remains, and the FEM system is definite as long as the problem fixes theta3 somewhere
  // (the symmetry planes do; without, the solver's factorization fails on the free rotation).
  const bool periodic = boundary == to_string(RveBoundary::periodic);
  if (periodic) description.update({{"kappa", 0.0}, {"N", 0.0}, {"G", e.mu}, {"l", std::sqrt(e.gamma / (4.0 * e.mu))},
                                    {"note", "periodic cell: kappa = 0, theta3 decouples from u; fix theta3 on "
                                             "a boundary"}});
  const double length = periodic ? std::sqrt(e.gamma / (4.0 * e.mu)) : g.l;
  Matrix7 D;
  if (lookup == "full") {
    if (!moduli.D.allFinite()) m.fail("rve", "the stored D of RVE '" + rve + "' has non-finite entries");
    D = embed_in_plane_tangent(moduli.D);
  } else {
    try {
      D = periodic ? database_model_detail::decoupled_isotropic_matrix(e) : isotropic_elastic_matrix(e);
    } catch (const Error& error) {
      m.fail("lookup", "the isotropic fit of RVE '" + rve + "' is not usable: " + error.what());
    }
  }
  return std::make_unique<DatabaseModel>(D, context.gauss_points, std::move(description), lookup, length);
}

void DatabaseModel::update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
                           std::span<PointStatus> status, std::span<Matrix7> tangents) {
  linear_model::update(name(), D_, count_, strains, stresses, status, tangents);
}

void DatabaseModel::elastic_tangents(std::span<Matrix7> tangents) const {
  for (Matrix7& t : tangents) t = D_;
}

void DatabaseModel::write_state(Hdf5File& file, const std::string& group) const {
  linear_model::write_state(file, group, name(), count_);
}

void DatabaseModel::read_state(const Hdf5File& file, const std::string& group) {
  // Checkpoints written before the lookups had their own names say "database".
  linear_model::read_state(file, group, name(), count_, "database");
}

}  // namespace polargrain::fem_driver
