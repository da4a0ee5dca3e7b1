// One RVE call of the consolidated granular_400 cell (configs/rve/granular_400.json):
// a strain increment of 1e-4 axial compression from the consolidated state, quasi-static
// (AdaptiveQuasiStaticSolver), periodic boundary: what one Gauss-point call of the FEM
// costs (issue 27's target: <= 0.8 ms). The parts: the restore of the committed state, one
// evaluation of every pair (forces and pair tangents: the assembly's input), the cell set-up
// (contact detection and image pairs: once per RVE, not per call).
// Results: bench/RESULTS.md "Granular RVE call".
#include <benchmark/benchmark.h>

#include <string>

#include "core/config.hpp"
#include "core/rve_boundary.hpp"
#include "dem/rve/rve_evaluation.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_state.hpp"

namespace {

using namespace polargrain;

const rve_generator::Rve& granular_rve() {
  static const rve_generator::Rve rve = [] {
    const ConfigDocument doc = load_config(std::string(POLARGRAIN_SOURCE_DIR) + "/configs/rve/granular_400.json");
    return rve_generator::generate_rves(doc).rves.front();
  }();
  return rve;
}

GeneralizedStrain axial(double strain) {
  GeneralizedStrain e;
  e.gamma22() = strain;
  return e;
}

/// State k increments of -1e-4 into the compression (0: the consolidated state).
dem::RveState loaded_state(const dem::ContactLaw& law, int k) {
  dem::RveState state = rve_generator::make_rve_state(granular_rve(), RveBoundary::periodic, law);
  dem::AdaptiveQuasiStaticSolver solver(law);
  for (int i = 1; i <= k; ++i) solver.apply(state, axial(-1e-4 * i));
  return state;
}

void BM_GranularRveCall(benchmark::State& st) {
  const auto law = rve_generator::make_rve_contact_law(granular_rve());
  const int k = static_cast<int>(st.range(0));
  const dem::RveState committed = loaded_state(*law, k);
  dem::AdaptiveQuasiStaticSolver solver(*law);
  dem::RveState trial = committed;
  int iterations = 0, substeps = 0, fallbacks = 0;
  for (auto _ : st) {
    trial = committed;  // the FEM's trial starts from the committed history
    const dem::QuasiStaticReport r = solver.apply(trial, axial(-1e-4 * (k + 1)));
    iterations = r.iterations;
    substeps = r.substeps;
    fallbacks = r.fallbacks;
    benchmark::DoNotOptimize(trial.displacement_x.data());
  }
  st.counters["newton_iterations"] = iterations;
  st.counters["substeps"] = substeps;
  st.counters["fallbacks"] = fallbacks;
  st.counters["pairs"] = static_cast<double>(committed.contacts.size());
}
BENCHMARK(BM_GranularRveCall)->Arg(0)->Arg(5)->Unit(benchmark::kMicrosecond);

void BM_GranularStateRestore(benchmark::State& st) {
  const auto law = rve_generator::make_rve_contact_law(granular_rve());
  const dem::RveState committed = loaded_state(*law, 0);
  dem::RveState trial = committed;
  for (auto _ : st) {
    trial = committed;
    benchmark::DoNotOptimize(trial.displacement_x.data());
  }
}
BENCHMARK(BM_GranularStateRestore)->Unit(benchmark::kMicrosecond);

void BM_GranularPairEvaluation(benchmark::State& st) {
  const auto law = rve_generator::make_rve_contact_law(granular_rve());
  dem::RveState state = loaded_state(*law, 0);
  dem::apply_boundary(state, axial(-1e-4));
  dem::RveEvaluation e;
  for (auto _ : st) {
    dem::evaluate_rve(*law, state, state.displacement_x, state.displacement_y,
                      std::span<const double>(state.particles.rotation.data(), state.particles.rotation.size()), e);
    benchmark::DoNotOptimize(e.force_x.data());
  }
}
BENCHMARK(BM_GranularPairEvaluation)->Unit(benchmark::kMicrosecond);

void BM_GranularCellSetUp(benchmark::State& st) {
  const auto law = rve_generator::make_rve_contact_law(granular_rve());
  for (auto _ : st) {
    dem::RveState state = rve_generator::make_rve_state(granular_rve(), RveBoundary::periodic, *law);
    benchmark::DoNotOptimize(state.contacts.first.data());
  }
}
BENCHMARK(BM_GranularCellSetUp)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
