#include "fem_driver/run/confined_specimen_model.hpp"

#include <spdlog/fmt/fmt.h>

#include <algorithm>
#include <chrono>
#include <Eigen/LU>
#include <cmath>

#include "core/error.hpp"
#include "core/log.hpp"

namespace polargrain::fem_driver {

GeneralizedStrain isotropic_strain(double eps0) {
  GeneralizedStrain e;
  e.values.setZero();
  e.values[0] = eps0;
  e.values[1] = eps0;
  return e;
}

namespace {


/// The inner stress of a fresh one-point model at the strain e (a trial from its reference state).
GeneralizedStress one_point_stress(ConstitutiveModel& model, const GeneralizedStrain& e, const char* label) {
  GeneralizedStress s;
  PointStatus status;
  model.update(std::span<const GeneralizedStrain>(&e, 1), std::span<GeneralizedStress>(&s, 1),
               std::span<PointStatus>(&status, 1));
  model.rollback();
  if (!status.converged)
    throw Error(fmt::format("biaxial: consolidation of the {} points: the model fails at the strain ({:g}, {:g}, "
                            "{:g}) ({})",
                            label, e.values[0], e.values[1], e.values[3], status.reason));
  return s;
}

/// (gamma11, gamma22, gamma_s) -> the strain with gamma12 = gamma21 = gamma_s.
GeneralizedStrain symmetric_strain(const Eigen::Vector3d& x) {
  GeneralizedStrain e;
  e.values.setZero();
  e.values[0] = x[0];
  e.values[1] = x[1];
  e.values[3] = e.values[4] = x[2];
  return e;
}

/// (sigma11 + p, sigma22 + p, (sigma12 + sigma21) / 2): zero at the consolidated state.
Eigen::Vector3d consolidation_residual(const GeneralizedStress& s, double p) {
  return {s.values[0] + p, s.values[1] + p, 0.5 * (s.values[3] + s.values[4])};
}

}  // namespace

ConfinedSpecimenModel::ConfinedSpecimenModel(std::size_t gauss_points, double confinement, ConfinedPart base,
                                             std::vector<std::size_t> weak_points, std::optional<ConfinedPart> weak)
    : count_(gauss_points), confinement_(confinement) {
  if (!(confinement >= 0.0) || !std::isfinite(confinement))
    throw Error(fmt::format("biaxial: confinement must be >= 0, got {:g}", confinement));
  std::sort(weak_points.begin(), weak_points.end());
  weak_points.erase(std::unique(weak_points.begin(), weak_points.end()), weak_points.end());
  if (!weak_points.empty() && weak_points.back() >= gauss_points)
    throw Error(fmt::format("biaxial: imperfection point {} of {} Gauss points", weak_points.back(), gauss_points));
  if (!weak_points.empty() && !weak) throw Error("biaxial: imperfection points without their material");
  std::vector<char> is_weak(gauss_points, 0);
  for (const std::size_t g : weak_points) is_weak[g] = 1;
  const auto init = [](Part& part, const ConfinedPart& spec) {
    part.make = spec.make;
    part.prestrain_given = spec.prestrain.has_value();
    part.prestrain = isotropic_strain(spec.prestrain.value_or(0.0));
    part.model = part.make(part.points.size());
    const std::size_t n = part.points.size();
    part.strains.resize(n);
    part.stresses.resize(n);
    part.status.resize(n);
    part.consolidated.values.setZero();
  };
  for (std::size_t g = 0; g < gauss_points; ++g)
    if (!is_weak[g]) base_.points.push_back(g);
  init(base_, base);
  if (!weak_points.empty()) {
    weak_.emplace();
    weak_->points = std::move(weak_points);
    init(*weak_, *weak);
  }
}

GeneralizedStress ConfinedSpecimenModel::confinement_stress() const {
  GeneralizedStress s;
  s.values.setZero();
  s.values[0] = -confinement_;
  s.values[1] = -confinement_;
  return s;
}

void ConfinedSpecimenModel::consolidate_part(Part& part, const char* label) {
  if (!part.prestrain_given && confinement_ > 0.0) {
    // Chord iterations x <- x - J^-1 r(x) with J the in-plane block of K^e on
    // (gamma11, gamma22, gamma_s) -> r, from the stress the RVE holds at zero strain.
    auto probe = part.make(1);
    Matrix7 k;
    probe->elastic_tangents(std::span<Matrix7>(&k, 1));
    Eigen::Matrix3d j;
    j << k(0, 0), k(0, 1), k(0, 3) + k(0, 4), k(1, 0), k(1, 1), k(1, 3) + k(1, 4), 0.5 * (k(3, 0) + k(4, 0)),
        0.5 * (k(3, 1) + k(4, 1)), 0.5 * (k(3, 3) + k(3, 4) + k(4, 3) + k(4, 4));
    const Eigen::FullPivLU<Eigen::Matrix3d> lu(j);
    if (!lu.isInvertible())
      throw Error(fmt::format("biaxial: the {} points' K^e has no in-plane stiffness to consolidate with", label));
    Eigen::Vector3d x = Eigen::Vector3d::Zero();
    Eigen::Vector3d r = consolidation_residual(one_point_stress(*probe, symmetric_strain(x), label), confinement_);
    int iterations = 0;
    while (r.cwiseAbs().maxCoeff() > 1e-9 * confinement_) {
      if (++iterations > 200 || !r.allFinite())
        throw Error(fmt::format("biaxial: consolidation of the {} points: no strain gives the stress -{:g} I Pa "
                                "(residual ({:g}, {:g}, {:g}) Pa at the strain ({:g}, {:g}, {:g}))",
                                label, confinement_, r[0], r[1], r[2], x[0], x[1], x[2]));
      x -= lu.solve(r);
      r = consolidation_residual(one_point_stress(*probe, symmetric_strain(x), label), confinement_);
    }
    part.prestrain = symmetric_strain(x);
  }
  const std::size_t n = part.points.size();
  if (part.prestrain.values.isZero(0.0) || n == 0) {
    // Only measure the stress at E0 (one point: every point of the part is alike).
    auto probe = part.make(1);
    part.consolidated = one_point_stress(*probe, part.prestrain, label);
    return;
  }
  std::fill(part.strains.begin(), part.strains.end(), part.prestrain);
  part.model->update(part.strains, part.stresses, part.status);
  const std::size_t failed = first_failure(part.status);
  if (failed < n)
    throw Error(fmt::format("biaxial: consolidation of the {} points: point {} fails at the consolidation strain ({})",
                            label, part.points[failed], part.status[failed].reason));
  part.model->commit();
  part.consolidated = part.stresses.front();
}

void ConfinedSpecimenModel::consolidate() {
  const auto start = std::chrono::steady_clock::now();
  consolidate_part(base_, "ordinary");
  if (weak_) consolidate_part(*weak_, "imperfection");
  consolidated_ = true;
  consolidation_seconds_ = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double imbalance = (base_.consolidated.values - confinement_stress().values).head<2>().cwiseAbs().maxCoeff();
  log::info("biaxial: consolidated at E0 = ({:.6g}, {:.6g}, {:.6g}): sigma11 = {:.6g}, sigma22 = {:.6g} Pa "
            "(confinement {:g} Pa)",
            base_.prestrain.values[0], base_.prestrain.values[1], base_.prestrain.values[3],
            base_.consolidated.values[0], base_.consolidated.values[1], confinement_);
  if (confinement_ > 0.0 && imbalance > 0.05 * confinement_)
    log::warn("biaxial: the consolidated stress differs from the confinement by {:.3g} Pa (> 5 %): the first step "
              "also loads the specimen to the confinement",
              imbalance);
}

void ConfinedSpecimenModel::update_part(Part& part, std::span<const GeneralizedStrain> strains,
                                        std::span<GeneralizedStress> stresses, std::span<PointStatus> status,
                                        std::span<Matrix7> tangents) {
  const std::size_t n = part.points.size();
  if (n == 0) return;
  const Vector7 shift = part.prestrain.values;
  for (std::size_t i = 0; i < n; ++i) part.strains[i].values = strains[part.points[i]].values + shift;
  if (!tangents.empty()) part.tangents.resize(n);
  part.model->update(part.strains, part.stresses, part.status,
                     tangents.empty() ? std::span<Matrix7>{} : std::span<Matrix7>(part.tangents));
  const Vector7 reference = confinement_stress().values;
  for (std::size_t i = 0; i < n; ++i) {
    const std::size_t g = part.points[i];
    stresses[g].values = part.stresses[i].values - reference;
    status[g] = part.status[i];
    if (!tangents.empty()) tangents[g] = part.tangents[i];
  }
}

void ConfinedSpecimenModel::update(std::span<const GeneralizedStrain> strains, std::span<GeneralizedStress> stresses,
                                   std::span<PointStatus> status, std::span<Matrix7> tangents) {
  if (strains.size() != count_ || stresses.size() != count_ || status.size() != count_ ||
      (!tangents.empty() && tangents.size() != count_))
    throw Error(fmt::format("biaxial model: update called with {} strains for {} Gauss points", strains.size(), count_));
  each_part([&](Part& p) { update_part(p, strains, stresses, status, tangents); });
}

void ConfinedSpecimenModel::elastic_tangents(std::span<Matrix7> tangents) const {
  each_part([&](const Part& p) {
    std::vector<Matrix7> t(p.points.size());
    p.model->elastic_tangents(t);
    for (std::size_t i = 0; i < t.size(); ++i) tangents[p.points[i]] = t[i];
  });
}

bool ConfinedSpecimenModel::symmetric_tangent() const {
  return base_.model->symmetric_tangent() && (!weak_ || weak_->model->symmetric_tangent());
}

void ConfinedSpecimenModel::commit() {
  each_part([](Part& p) { p.model->commit(); });
}
void ConfinedSpecimenModel::rollback() {
  each_part([](Part& p) { p.model->rollback(); });
}
bool ConfinedSpecimenModel::restartable() const {
  return base_.model->restartable() && (!weak_ || weak_->model->restartable());
}
void ConfinedSpecimenModel::gather_state() {
  each_part([](Part& p) { p.model->gather_state(); });
}
std::size_t ConfinedSpecimenModel::live_rve_calls() const {
  std::size_t n = 0;
  each_part([&](const Part& p) { n += p.model->live_rve_calls(); });
  return n;
}
std::size_t ConfinedSpecimenModel::bytes_per_point() const {
  std::size_t n = base_.model->bytes_per_point();
  if (weak_) n = std::max(n, weak_->model->bytes_per_point());
  return n;
}

void ConfinedSpecimenModel::write_state(Hdf5File& file, const std::string& group) const {
  file.create_group(group);
  file.write_attribute(group, "confined_specimen_points", static_cast<std::int64_t>(count_));
  base_.model->write_state(file, group + "/base");
  if (weak_) weak_->model->write_state(file, group + "/weak");
}

void ConfinedSpecimenModel::read_state(const Hdf5File& file, const std::string& group) {
  if (!file.has_attribute(group, "confined_specimen_points") ||
      static_cast<std::size_t>(file.read_number_attribute(group, "confined_specimen_points")) != count_)
    throw Error(file.path().string() + ": " + group + ": no biaxial specimen state of this size");
  if (weak_.has_value() != file.exists(group + "/weak"))
    throw Error(file.path().string() + ": " + group + ": the imperfection does not match");
  base_.model->read_state(file, group + "/base");
  if (weak_) weak_->model->read_state(file, group + "/weak");
}

nlohmann::json ConfinedSpecimenModel::describe() const {
  nlohmann::json out = base_.model->describe();
  const auto part_json = [](const Part& p) {
    return nlohmann::json{{"points", p.points.size()},
                          {"prestrain", {p.prestrain.values[0], p.prestrain.values[1], p.prestrain.values[3]}},
                          {"prestrain_given", p.prestrain_given},
                          {"consolidated_sigma11", p.consolidated.values[0]},
                          {"consolidated_sigma22", p.consolidated.values[1]},
                          {"consolidated_sigma12", p.consolidated.values[3]}};
  };
  nlohmann::json specimen = {{"confinement", confinement_}, {"consolidated", consolidated_},
                             {"consolidation_seconds", consolidation_seconds_},
                             {"ordinary", part_json(base_)}};
  if (weak_) {
    specimen["imperfection"] = part_json(*weak_);
    specimen["imperfection"]["material"] = weak_->model->describe();
    specimen["imperfection"]["gauss_points"] = weak_->points;
  }
  out["specimen"] = specimen;
  return out;
}

}  // namespace polargrain::fem_driver
