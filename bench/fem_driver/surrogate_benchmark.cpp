// Query time of the path surrogate (fem_driver/path_surrogate.hpp) per Gauss point: k
// nearest neighbours in the 6-d scaled strain space + the tangent-corrected Shepard sum,
// against the number of stored samples (the goal: < 5 us per point).
#include <benchmark/benchmark.h>

#include <random>

#include "fem_driver/path_surrogate.hpp"

namespace {

using namespace polargrain;
using namespace polargrain::fem;

constexpr double R = 0.05;  // [m] length scale (a grain radius)

Vector7 random_strain(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1e-3, 1e-3);
  Vector7 e;
  e << u(rng), u(rng), 0.0, u(rng), u(rng), u(rng) / R, u(rng) / R;
  return e;
}

void surrogate_query(benchmark::State& state) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SurrogateSample> samples(static_cast<std::size_t>(state.range(0)));
  for (auto& s : samples) {
    s.E = random_strain(rng);
    for (int c = 0; c < 7; ++c) s.S[c] = 1e6 * u(rng);
    s.D = Matrix7::Random() * 1e9;
  }
  const PathSurrogate surrogate(std::move(samples), SurrogateOptions{.neighbours = static_cast<std::size_t>(state.range(1)),
                                                                     .power = 2.0, .length_scale = R});
  std::vector<Vector7> queries(1024);
  for (auto& q : queries) q = random_strain(rng);
  std::size_t i = 0;
  for (auto _ : state) {
    const SurrogateAnswer a = surrogate.query(queries[i++ & 1023]);
    benchmark::DoNotOptimize(a);
  }
  state.SetItemsProcessed(state.iterations());
}
// samples (480 = the 48 x 10 of configs/campaigns/paths_random_400.json), k
BENCHMARK(surrogate_query)->Args({480, 8})->Args({4800, 8})->Args({48000, 8})->Args({4800, 1})->Args({4800, 16});

}  // namespace

BENCHMARK_MAIN();
