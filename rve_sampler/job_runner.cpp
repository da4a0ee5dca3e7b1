#include "rve_sampler/job_runner.hpp"

#include <spdlog/fmt/fmt.h>

#include <chrono>
#include <cmath>
#include <iterator>
#include <optional>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "dem/rve/rve_vtk.hpp"
#include "rve_generator/rve_state.hpp"
#include "rve_sampler/strain_response.hpp"

namespace polargrain::rve_sampler {
namespace {

database::JobRecord started_record(const rve_generator::Rve& rve, const JobDefinition& job, const std::string& key) {
  database::JobRecord r;
  r.key = key;
  r.rve_key = rve.key;
  r.kind = kind_of(job);
  r.definition = normalized_definition(job);
  r.timings.started = utc_now();
  return r;
}

void fail(database::JobRecord& r, std::string reason) {
  r.status = database::job_status_failed;
  r.failure_reason = std::move(reason);
  r.moduli.reset();
  r.path.reset();
}

bool all_finite(const database::ModuliRecord& m) {
  const double values[] = {m.isotropic.lambda, m.isotropic.mu,  m.isotropic.kappa,
                           m.isotropic.gamma,  m.engineering.E, m.engineering.nu,
                           m.engineering.N,    m.engineering.l, m.G,
                           m.l_over_R,         m.fit_residual};
  // The periodic boundary leaves gamma, N, l and l/R unset (identification.hpp).
  const bool periodic = m.boundary == to_string(RveBoundary::periodic);
  for (std::size_t i = 0; i < std::size(values); ++i) {
    if (periodic && (i == 3 || i == 6 || i == 7 || i == 9)) continue;
    if (!std::isfinite(values[i])) return false;
  }
  return m.D.allFinite();
}

}  // namespace

database::JobRecord run_path_job(const rve_generator::Rve& rve, const PathJob& job, const std::string& key,
                                 const dem::QuasiStaticOptions& solver_options, const std::filesystem::path& vtk_dir) {
  const auto clock_start = std::chrono::steady_clock::now();
  database::JobRecord record = started_record(rve, job, key);
  const auto law = rve_generator::make_rve_contact_law(rve);
  dem::RveState state = rve_generator::make_rve_state(rve, job.boundary, *law);
  dem::QuasiStaticSolver solver(*law, solver_options);

  const std::vector<double> factors = job.load_factors();
  const auto n = static_cast<Eigen::Index>(factors.size());
  database::PathData data;
  data.E.resize(n, 7);
  data.S.resize(n, 7);
  static constexpr const char* columns[] = {"coordination",      "active_contacts",  "intact_bonds",
                                            "broken_bonds",      "sliding_fraction", "unbalanced_ratio",
                                            "newton_iterations", "residual_ratio",   "tangent_method"};
  for (const char* c : columns) data.micro_state[c].reserve(factors.size());
  // The pictures are not the job's result: a failed write warns and stops them, it does not
  // fail the job (which the database would store as failed).
  std::optional<dem::RveVtkSeries> vtk;
  const auto picture = [&](int index) {
    try {
      vtk->write(index, static_cast<double>(index), state, *law);
    } catch (const std::exception& e) {
      log::warn("job {}: --vtk: {}; no more files for this job", key, e.what());
      vtk.reset();
    }
  };
  if (!vtk_dir.empty()) {
    vtk.emplace(vtk_dir / key.substr(0, 12));
    picture(0);
  }
  for (Eigen::Index k = 0; k < n; ++k) {
    const GeneralizedStrain E = job.strain_at(factors[static_cast<std::size_t>(k)]);
    const dem::QuasiStaticReport report = solver.apply(state, E);
    if (!report.converged) {
      fail(record,
           fmt::format("increment {}/{} (load factor {:.6g}): quasi-static solver did not converge "
                       "after {} iterations (residual ratio {:.3g})",
                       k + 1, n, factors[static_cast<std::size_t>(k)], report.iterations, report.residual_ratio));
      break;
    }
    const dem::RveResponse response = dem::homogenize(state, *law);
    data.E.row(k) = E.values.transpose();
    data.S.row(k) = response.stress.values.transpose();
    double method = 0.0;
    if (job.tangent != TangentMethod::none) {
      TangentSource source = TangentSource::condensed;
      const dem::Matrix6 D = committed_tangent(state, *law, job.tangent == TangentMethod::perturbation, solver_options,
                                               source);
      method = static_cast<double>(source);
      data.tangent.push_back(dem::to_matrix7(D));
    }
    const double active = static_cast<double>(response.active_contacts);
    auto& m = data.micro_state;
    m["coordination"].push_back(response.coordination_number);
    m["active_contacts"].push_back(active);
    m["intact_bonds"].push_back(static_cast<double>(response.bonds_intact));
    m["broken_bonds"].push_back(static_cast<double>(response.bonds_broken));
    m["sliding_fraction"].push_back(active > 0 ? static_cast<double>(response.sliding_contacts) / active : 0.0);
    m["unbalanced_ratio"].push_back(response.unbalanced_ratio);
    m["newton_iterations"].push_back(report.iterations);
    m["residual_ratio"].push_back(report.residual_ratio);
    m["tangent_method"].push_back(method);
    if (vtk) picture(static_cast<int>(k + 1));
  }
  if (record.status == database::job_status_done) record.path = std::move(data);
  record.timings.finished = utc_now();
  record.timings.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return record;
}

database::JobRecord run_perturbation_job(const rve_generator::Rve& rve, const PerturbationJob& job,
                                         const std::string& key, const dem::QuasiStaticOptions& solver) {
  const auto clock_start = std::chrono::steady_clock::now();
  database::JobRecord record = started_record(rve, job, key);
  IdentificationOptions options;
  options.boundary = job.boundary;
  options.delta = job.delta;
  options.solver = solver;
  for (int i = 0; i < 6; ++i) options.prestrain.values[dem::in_plane_components[i]] = job.prestrain[i];
  const Identification id = identify(rve, options);
  if (!id.converged) {
    fail(record, id.reason.empty() ? std::string("identification did not converge") : id.reason);
  } else {
    database::ModuliRecord m;
    m.boundary = to_string(id.boundary);
    m.D = id.D;
    m.condensed_tangent = id.D_condensed;
    m.isotropic = id.isotropic.eringen;
    m.engineering = id.isotropic.engineering;
    m.G = id.isotropic.G;
    m.l_over_R = id.isotropic.l_over_R;
    m.fit_residual = id.isotropic.residual;
    m.cubic = id.cubic.to_json();
    if (all_finite(m)) record.moduli = std::move(m);
    else fail(record, "the isotropic fit is not an admissible law (" + id.isotropic.admissibility + ")");
  }
  record.timings.finished = utc_now();
  record.timings.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - clock_start).count();
  return record;
}

database::JobRecord run_job(const rve_generator::Rve& rve, const JobDefinition& job, const std::string& key,
                            const dem::QuasiStaticOptions& solver, const std::filesystem::path& vtk_dir) {
  // A job that throws (e.g. a perturbation solve of the fallback tangent that does not
  // converge) is a failed job: the campaign goes on.
  try {
    if (const auto* p = std::get_if<PerturbationJob>(&job)) return run_perturbation_job(rve, *p, key, solver);
    return run_path_job(rve, std::get<PathJob>(job), key, solver, vtk_dir);
  } catch (const std::exception& e) {
    database::JobRecord record = started_record(rve, job, key);
    fail(record, e.what());
    record.timings.finished = record.timings.started;
    return record;
  }
}

}  // namespace polargrain::rve_sampler
