#include "rve_sampler/strain_response.hpp"

#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "dem/rve/elastic_tangent.hpp"
#include "dem/rve/homogenization.hpp"
#include "rve_generator/rve_state.hpp"

namespace polargrain::rve_sampler {

// Central-difference step of the fallback tangent (each of the six components, kappa in
// 1/m): small enough not to break bonds, large enough for ~1e-9 relative round-off.
constexpr double committed_tangent_delta = 1e-7;

dem::Matrix6 committed_tangent(const dem::RveState& state, const dem::ContactLaw& law, bool perturbation_only,
                               const dem::QuasiStaticOptions& solver, TangentSource& source) {
  if (!perturbation_only) {
    try {
      source = TangentSource::condensed;
      return dem::condensed_tangent(state, law);
    } catch (const Error&) {
      // Condensation refuses (e.g. a sliding contact): central differences below.
    }
  }
  source = TangentSource::perturbation;
  return dem::perturbation_tangent(state, law, committed_tangent_delta, solver);
}

StrainResponse strain_response(const rve_generator::Rve& rve, RveBoundary boundary, const std::array<double, 6>& strain,
                               const dem::QuasiStaticOptions& solver_options, int increments) {
  if (increments < 1) throw Error(fmt::format("strain_response: increments must be >= 1 (got {})", increments));
  const auto law = rve_generator::make_rve_contact_law(rve);
  dem::RveState state = rve_generator::make_rve_state(rve, boundary, *law);
  dem::QuasiStaticSolver solver(*law, solver_options);
  StrainResponse r;
  for (int i = 0; i < 6; ++i) r.strain.values[dem::in_plane_components[i]] = strain[static_cast<std::size_t>(i)];
  for (int k = 1; k <= increments; ++k) {
    const GeneralizedStrain E(r.strain.values * (static_cast<double>(k) / increments));
    const dem::QuasiStaticReport report = solver.apply(state, E);
    r.iterations += report.iterations;
    r.residual_ratio = report.residual_ratio;
    r.bonds_broken += report.bonds_broken;
    if (!report.converged)
      throw Error(fmt::format("strain_response: increment {}/{}: quasi-static solver did not converge after {} "
                              "iterations (residual ratio {:.3g})",
                              k, increments, report.iterations, report.residual_ratio));
  }
  r.stress = dem::homogenize(state, *law).stress;
  r.tangent = committed_tangent(state, *law, false, solver_options, r.tangent_source);
  return r;
}

}  // namespace polargrain::rve_sampler
