// The path surrogate and the hybrid lookup (fem_driver/coupling/path_surrogate.hpp,
// surrogate_model.hpp, hybrid_model.hpp): Shepard weights against a hand-computed
// two-point case, exactness at a stored sample, reduction to D for linear samples (hand-made
// and from a real sampler run on the 5 x 5 cohesive RVE, against the full lookup), the
// distance in summary.json and the VTU, the hybrid's first and second run, and two
// processes writing back into one database.
#include <gtest/gtest.h>
#include <spdlog/fmt/fmt.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numeric>
#include <random>
#include <thread>

#include "core/error.hpp"
#include "core/isotropic_law.hpp"
#include "database/database.hpp"
#include "database_fixture.hpp"
#include "fem_driver/compare/compare.hpp"
#include "fem_driver/coupling/hybrid_model.hpp"
#include "fem_driver/coupling/path_surrogate.hpp"
#include "fem_driver/coupling/surrogate_model.hpp"
#include "fem_driver/run/fem_run.hpp"
#include "live_support.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"

namespace polargrain::fem_driver {
namespace {

namespace fs = std::filesystem;
namespace k = component;

Vector7 strain(double g11, double g22, double g12, double g21, double k31, double k32) {
  Vector7 e;
  e << g11, g22, 0.0, g12, g21, k31, k32;
  return e;
}

TEST(PathSurrogate, ShepardWeightsOfTwoPointsByHand) {
  // d = (1, 2), p = 2: w ~ (1, 1/4) -> (0.8, 0.2); p = 1: (2/3, 1/3).
  std::array<double, 2> d = {1.0, 2.0}, w{};
  shepard_weights(d, 2.0, w);
  EXPECT_DOUBLE_EQ(w[0], 0.8);
  EXPECT_DOUBLE_EQ(w[1], 0.2);
  shepard_weights(d, 1.0, w);
  EXPECT_DOUBLE_EQ(w[0], 2.0 / 3.0);
  EXPECT_DOUBLE_EQ(w[1], 1.0 / 3.0);
  d = {0.0, 2.0};
  shepard_weights(d, 2.0, w);
  EXPECT_EQ(w[0], 1.0);
  EXPECT_EQ(w[1], 0.0);
}

TEST(PathSurrogate, ModifiedShepardWeightsByHand) {
  // d = (1, 2), R = 4, p = 2: ((4-1)/(4*1))^2 = 9/16, ((4-2)/(4*2))^2 = 1/16 -> (0.9, 0.1).
  std::array<double, 2> d = {1.0, 2.0}, w{};
  modified_shepard_weights(d, 4.0, 2.0, w);
  EXPECT_DOUBLE_EQ(w[0], 0.9);
  EXPECT_DOUBLE_EQ(w[1], 0.1);
  // A sample at R has weight 0: it can enter or leave the k nearest without a jump.
  d = {1.0, 4.0};
  modified_shepard_weights(d, 4.0, 2.0, w);
  EXPECT_EQ(w[1], 0.0);
  EXPECT_EQ(w[0], 1.0);
}

TEST(PathSurrogate, ContinuousWhereTheNeighbourSetChanges) {
  // Samples at gamma11 = 0, 1e-3, 1.5e-3 (a nonlinear law), k = 2: at gamma11 = 0.75e-3 the
  // second and third nearest (samples 0 and 2, both 0.75e-3 away) swap. The modified weights
  // give the entering/leaving sample weight 0 there, so S is continuous.
  const std::array<double, 3> at = {0.0, 1e-3, 1.5e-3};
  std::vector<SurrogateSample> samples(3);
  for (std::size_t i = 0; i < 3; ++i) {
    samples[i].E = strain(at[i], 0, 0, 0, 0, 0);
    samples[i].S = strain(1e12 * at[i] * at[i], 0, 0, 0, 0, 0);
    samples[i].D = Matrix7::Identity() * 1e9 * static_cast<double>(i + 1);
  }
  const PathSurrogate s(samples, SurrogateOptions{.neighbours = 2, .power = 2.0, .length_scale = 0.05});
  const double h = 1e-12;
  const double below = s.query(strain(0.75e-3 - h, 0, 0, 0, 0, 0)).S[k::gamma11];
  const double above = s.query(strain(0.75e-3 + h, 0, 0, 0, 0, 0)).S[k::gamma11];
  // Plain Shepard jumps by ~1e5 Pa here; continuity leaves ~ h x slope ~ 1e-2 Pa.
  EXPECT_NEAR(below, above, 1.0);
  EXPECT_GT(std::abs(below), 1e5);
}

TEST(PathSurrogate, TwoSampleInterpolantByHand) {
  // Samples at gamma11 = 0 and gamma11 = 1e-3 with their own (different) tangents; a query at
  // gamma11 = 0.25e-3, kappa31 = 0.01 / m with L = 0.1 m: scaled distances
  // d1 = |(0.25e-3, L 0.01)| and d2 = |(-0.75e-3, L 0.01)|.
  const double L = 0.1;
  SurrogateSample a, b;
  a.E = strain(0, 0, 0, 0, 0, 0);
  a.S = strain(0, 0, 0, 0, 0, 0);
  a.D = Matrix7::Identity() * 2e9;
  b.E = strain(1e-3, 0, 0, 0, 0, 0);
  b.S = strain(3e6, 1e6, 0, 0, 0, 0);
  b.D = Matrix7::Identity() * 1e9;
  const PathSurrogate s({a, b}, SurrogateOptions{.neighbours = 2, .power = 2.0, .length_scale = L});
  const Vector7 E = strain(0.25e-3, 0, 0, 0, 0.01, 0);
  const double d1 = std::hypot(0.25e-3, L * 0.01), d2 = std::hypot(0.75e-3, L * 0.01);
  const double w1 = (1 / (d1 * d1)) / (1 / (d1 * d1) + 1 / (d2 * d2)), w2 = 1 - w1;
  const Vector7 expected = w1 * (a.S + a.D * (E - a.E)) + w2 * (b.S + b.D * (E - b.E));
  const SurrogateAnswer answer = s.query(E);
  EXPECT_NEAR(answer.distance, d1, 1e-18);
  EXPECT_EQ(answer.used, 2u);
  for (int c = 0; c < 7; ++c) EXPECT_NEAR(answer.S[c], expected[c], 1e-9 * expected.norm()) << c;
  EXPECT_NEAR((answer.tangent - (w1 * a.D + w2 * b.D)).norm(), 0.0, 1e-6);
  // Hand values: w1 = (d2^2)/(d1^2 + d2^2).
  EXPECT_NEAR(w1, d2 * d2 / (d1 * d1 + d2 * d2), 1e-15);
}

std::vector<SurrogateSample> random_samples(const Matrix7* linear, unsigned seed, std::size_t n, double R) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SurrogateSample> out(n);
  for (auto& s : out) {
    s.E = strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R) * 1e-3;
    if (linear) {
      s.S = *linear * s.E;
      s.D = *linear;
    } else {  // a nonlinear law: every sample its own S and D
      for (int c = 0; c < 7; ++c) s.S[c] = 1e6 * u(rng);
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j) s.D(i, j) = 1e9 * u(rng);
    }
  }
  return out;
}

TEST(PathSurrogate, ExactAtAStoredSample) {
  const double R = 0.05;
  const auto samples = random_samples(nullptr, 1, 200, R);
  const PathSurrogate s(samples, SurrogateOptions{.neighbours = 8, .power = 2.0, .length_scale = R});
  for (std::size_t i = 0; i < samples.size(); i += 17) {
    const SurrogateAnswer a = s.query(samples[i].E);
    EXPECT_EQ(a.distance, 0.0);
    EXPECT_EQ(a.S, samples[i].S) << i;
    EXPECT_EQ(a.tangent, samples[i].D) << i;
  }
}

TEST(PathSurrogate, LinearSamplesGiveTheLinearLawEverywhere) {
  const double R = 0.05;
  const Matrix7 D = isotropic_elastic_matrix(EringenConstants{2e9, 1.9e9, 0.7e9, 1.2e7});
  const PathSurrogate s(random_samples(&D, 2, 300, R),
                        SurrogateOptions{.neighbours = 8, .power = 2.0, .length_scale = R});
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-3.0, 3.0);  // also outside the sampled box
  for (int q = 0; q < 50; ++q) {
    const Vector7 E = strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R) * 1e-3;
    const SurrogateAnswer a = s.query(E);
    EXPECT_LT((a.S - D * E).norm(), 1e-12 * (D * E).norm()) << q;
    EXPECT_LT((a.tangent - D).norm(), 1e-12 * D.norm());
    EXPECT_GT(a.distance, 0.0);
  }
}

// ---- the optimised search against a plain brute-force k-NN ---------------------------

/// Everything a query answers, computed plainly from the header's formulas: all N scaled
/// distances, a stable sort, Franke-Nielson weights with R the (k+1)-th distance.
struct Reference {
  std::vector<std::size_t> ids;  ///< the k + 1 nearest, nearest first
  std::vector<double> distances;
  Vector7 S = Vector7::Zero();
  Matrix7 tangent = Matrix7::Zero();
};

Reference brute_force(const std::vector<SurrogateSample>& samples, const Vector7& E, std::size_t k, double p,
                      double L) {
  const auto x = [L](const Vector7& e) {
    return std::array<double, 6>{e[k::gamma11], e[k::gamma22],     e[k::gamma12],
                                 e[k::gamma21], L * e[k::kappa31], L * e[k::kappa32]};
  };
  const auto q = x(E);
  std::vector<double> d(samples.size());
  for (std::size_t i = 0; i < samples.size(); ++i) {
    const auto xi = x(samples[i].E);
    double sum = 0.0;
    for (std::size_t c = 0; c < 6; ++c) sum += (q[c] - xi[c]) * (q[c] - xi[c]);
    d[i] = std::sqrt(sum);
  }
  std::vector<std::size_t> order(samples.size());
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return d[a] < d[b]; });
  Reference r;
  r.ids.assign(order.begin(), order.begin() + static_cast<std::ptrdiff_t>(k + 1));
  for (const std::size_t i : r.ids) r.distances.push_back(d[i]);
  const double R = r.distances[k];
  std::vector<double> w(k);
  double sum = 0.0;
  for (std::size_t i = 0; i < k; ++i) sum += (w[i] = std::pow((R - r.distances[i]) / (R * r.distances[i]), p));
  for (std::size_t i = 0; i < k; ++i) {
    const SurrogateSample& s = samples[r.ids[i]];
    r.S += w[i] / sum * (s.S + s.D * (E - s.E));
    r.tangent += w[i] / sum * s.D;
  }
  return r;
}

/// Samples on n_rays rays of the scaled space (10 increments to 2e-3, what the sampler
/// stores: many samples at similar distances from a query near E = 0), nonlinear S and D.
std::vector<SurrogateSample> ray_samples(unsigned seed, std::size_t n_rays, double R) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::vector<SurrogateSample> out;
  for (std::size_t r = 0; r < n_rays; ++r) {
    Vector7 direction = strain(g(rng), g(rng), g(rng), g(rng), g(rng) / R, g(rng) / R);
    direction /= std::hypot(direction.head<5>().norm(), R * direction.tail<2>().norm());
    for (int j = 1; j <= 10; ++j) {
      SurrogateSample s;
      s.E = direction * (2e-4 * j);
      for (int c = 0; c < 7; ++c) s.S[c] = 1e6 * u(rng);
      for (int i = 0; i < 7; ++i)
        for (int c = 0; c < 7; ++c) s.D(i, c) = 1e9 * u(rng);
      out.push_back(s);
    }
  }
  return out;
}

void expect_matches_brute_force(const PathSurrogate& s, const std::vector<SurrogateSample>& samples,
                                const std::vector<Vector7>& queries) {
  const std::size_t k = s.options().neighbours;
  for (std::size_t q = 0; q < queries.size(); ++q) {
    const Reference r = brute_force(samples, queries[q], k, s.options().power, s.options().length_scale);
    std::array<std::size_t, max_neighbours + 1> ids{};
    std::array<double, max_neighbours + 1> d{};
    ASSERT_EQ(s.nearest(queries[q], k + 1, ids, d), k + 1);
    for (std::size_t i = 0; i <= k; ++i) {
      EXPECT_EQ(ids[i], r.ids[i]) << "query " << q << " neighbour " << i;
      EXPECT_NEAR(d[i], r.distances[i], 1e-14 * r.distances[i]) << "query " << q << " neighbour " << i;
    }
    const SurrogateAnswer a = s.query(queries[q]);
    EXPECT_EQ(a.distance, d[0]);
    EXPECT_LE((a.S - r.S).norm(), 1e-14 * r.S.norm()) << q;
    EXPECT_LE((a.tangent - r.tangent).norm(), 1e-14 * r.tangent.norm()) << q;
  }
}

TEST(PathSurrogate, SearchEqualsBruteForceOnRandomSamples) {
  const double R = 0.05;
  const auto samples = random_samples(nullptr, 11, 3000, R);
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(-1.5, 1.5);  // inside and outside the sampled box
  std::vector<Vector7> queries(300);
  for (auto& E : queries) E = strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R) * 1e-3;
  for (const std::size_t leaf : {1, 10, 64}) {
    const PathSurrogate s(samples,
                          SurrogateOptions{.neighbours = 8, .power = 2.0, .length_scale = R, .leaf_size = leaf});
    expect_matches_brute_force(s, samples, queries);
  }
}

TEST(PathSurrogate, SearchEqualsBruteForceOnRaysAndAfterAdd) {
  // Samples on rays, queries near the samples, between the rays, near E = 0 and beyond the
  // data; the second half of the samples added later (the hybrid's write-back): the ids are
  // positions in the samples as given, whatever order the tree stores them in.
  const double R = 0.05;
  const auto samples = ray_samples(21, 300, R);
  std::mt19937 rng(22);
  std::uniform_real_distribution<double> u(-1.0, 1.0), t(0.0, 3e-3);
  std::uniform_int_distribution<std::size_t> pick(0, samples.size() - 1);
  std::vector<Vector7> queries;
  for (int q = 0; q < 200; ++q) {
    queries.push_back(samples[pick(rng)].E + strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R) * 1e-6);
    Vector7 direction = strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R);
    direction /= std::hypot(direction.head<5>().norm(), R * direction.tail<2>().norm());
    queries.push_back(direction * t(rng));
  }
  const std::vector<SurrogateSample> first(samples.begin(), samples.begin() + 1500),
      second(samples.begin() + 1500, samples.end());
  PathSurrogate s(first, SurrogateOptions{.neighbours = 8, .power = 2.0, .length_scale = R});
  expect_matches_brute_force(s, first, queries);
  s.add(second);
  ASSERT_EQ(s.size(), samples.size());
  expect_matches_brute_force(s, samples, queries);
  // k = 1 and k = 16 too.
  for (const std::size_t k : {1, 16}) {
    const PathSurrogate sk(samples, SurrogateOptions{.neighbours = k, .power = 2.0, .length_scale = R});
    expect_matches_brute_force(sk, samples, std::vector<Vector7>(queries.begin(), queries.begin() + 100));
  }
}

TEST(PathSurrogate, ConcurrentQueriesGiveTheSerialBits) {
  // The model queries from OpenMP threads: a const query shares nothing writable. Four
  // std::threads over the same queries, and SurrogateModel::update on 2 OpenMP threads,
  // against one thread, bit for bit.
  const double R = 0.05;
  const auto samples = ray_samples(31, 400, R);
  auto s = std::make_shared<const PathSurrogate>(samples,
                                                 SurrogateOptions{.neighbours = 8, .power = 2.0, .length_scale = R});
  std::mt19937 rng(32);
  std::uniform_real_distribution<double> u(-2e-3, 2e-3);
  std::vector<GeneralizedStrain> strains(2000);
  for (auto& e : strains) e.values = strain(u(rng), u(rng), u(rng), u(rng), u(rng) / R, u(rng) / R);
  std::vector<SurrogateAnswer> serial(strains.size());
  for (std::size_t i = 0; i < strains.size(); ++i) serial[i] = s->query(strains[i].values);
  std::vector<std::vector<SurrogateAnswer>> parallel(4, std::vector<SurrogateAnswer>(strains.size()));
  std::vector<std::thread> threads;
  for (std::size_t t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (std::size_t i = 0; i < strains.size(); ++i)
        parallel[t][i] = s->query(strains[(i + 500 * t) % strains.size()].values);
    });
  for (auto& th : threads) th.join();
  for (std::size_t t = 0; t < 4; ++t)
    for (std::size_t i = 0; i < strains.size(); ++i) {
      const SurrogateAnswer& want = serial[(i + 500 * t) % strains.size()];
      ASSERT_EQ(parallel[t][i].S, want.S);
      ASSERT_EQ(parallel[t][i].tangent, want.tangent);
      ASSERT_EQ(parallel[t][i].distance, want.distance);
    }
  std::vector<std::vector<GeneralizedStress>> stresses(2, std::vector<GeneralizedStress>(strains.size()));
  std::vector<std::vector<Matrix7>> tangents(2, std::vector<Matrix7>(strains.size()));
  std::vector<PointStatus> status(strains.size());
  for (int threads_used = 1; threads_used <= 2; ++threads_used) {
    SurrogateModel model(s, Matrix7::Identity(), strains.size(), nlohmann::json::object(), threads_used);
    model.update(strains, stresses[threads_used - 1], status, tangents[threads_used - 1]);
  }
  for (std::size_t i = 0; i < strains.size(); ++i) {
    ASSERT_EQ(stresses[0][i].values, stresses[1][i].values);
    ASSERT_EQ(tangents[0][i], tangents[1][i]);
  }
}

TEST(PathSurrogate, BadOptionsAreRefused) {
  const double R = 0.05;
  const auto samples = random_samples(nullptr, 4, 5, R);
  EXPECT_THROW(PathSurrogate(samples, SurrogateOptions{.neighbours = 0, .power = 2, .length_scale = R}), Error);
  EXPECT_THROW(PathSurrogate(samples, SurrogateOptions{.neighbours = 8, .power = 2, .length_scale = 0}), Error);
  EXPECT_THROW(PathSurrogate({}, SurrogateOptions{.neighbours = 8, .power = 2, .length_scale = R}), Error);
}

// ---- with a database -------------------------------------------------------------------

const fs::path source_dir = POLARGRAIN_SOURCE_DIR;
const fs::path binary_dir = POLARGRAIN_BINARY_DIR;

/// A database filled by the sampler (library) on the 5 x 5 cohesive RVE: the relaxed
/// moduli and 12 radial paths of amplitude 1e-5 (linear range), 2 increments each.
fs::path linear_sampler_database() {
  static const fs::path dir = [] {
    const fs::path d = testing::scratch_directory("polargrain_surrogate_db") / "db";
    fs::remove_all(d.parent_path());
    fs::create_directories(d.parent_path());
    testing::run_linear_sampler_campaign(d);
    return d;
  }();
  return dir;
}

nlohmann::json lookup(const std::string& kind, nlohmann::json extra = nlohmann::json::object()) {
  nlohmann::json m = {{"model", "database"},
                      {"database", linear_sampler_database().string()},
                      {"rve", {{"generator", (source_dir / "configs/rve/cubic_5x5.json").string()}}},
                      {"lookup", kind}};
  m.update(extra);
  return m;
}

// The plate with a hole at a small load; the 5 x 5 RVE's cell is 0.5 m, so the plate is
// 10 m (the hole 2 R_cell) -- only the lookups' agreement matters here.
std::string hole_config(const nlohmann::json& material, const fs::path& out, double P, bool vtu = false) {
  const nlohmann::json c = {
      {"material", material},
      {"mesh",
       {{"generator", "plate_with_hole"},
        {"half_width", 10.0},
        {"hole_radius", 1.0},
        {"n_radial", 6},
        {"n_circumferential", 4},
        {"allow_coarse_hole", true}}},
      {"boundary_conditions", {{"left", {{"u1", 0}, {"theta3", 0}}}, {"bottom", {{"u2", 0}, {"theta3", 0}}}}},
      {"loading", {{"traction", {{"right", {P, 0}}}}}},
      {"output", {{"dir", out.string()}, {"vtu", vtu}, {"hdf5", false}}}};
  return c.dump();
}

RunResult run(const nlohmann::json& material, const fs::path& out, double P, bool vtu = false) {
  return run_problem(parse_config(hole_config(material, out, P, vtu), (out.parent_path() / "hole.json").string()));
}

TEST(SurrogateLookup, LinearSamplerDataReproduceTheFullLookup) {
  const fs::path out = testing::scratch_directory("polargrain_surrogate_runs");
  fs::remove_all(out);
  // P: gamma ~ P / E ~ 1e-5, the amplitude of the sampled paths.
  const double P = 5e3;
  const RunResult full = run(lookup("full"), out / "full", P);
  const RunResult surrogate = run(lookup("surrogate"), out / "surrogate", P, true);
  ASSERT_TRUE(full.converged() && surrogate.converged());
  const double Kc_full = full.summary["Kc"], Kc_surrogate = surrogate.summary["Kc"];
  EXPECT_NEAR(Kc_surrogate, Kc_full, 1e-4 * Kc_full);
  double worst = 0.0, scale = 0.0;
  for (std::size_t i = 0; i < full.last.gauss_stress.size(); ++i) {
    worst = std::max(worst, (full.last.gauss_stress[i] - surrogate.last.gauss_stress[i]).norm());
    scale = std::max(scale, full.last.gauss_stress[i].norm());
  }
  EXPECT_LT(worst, 1e-4 * scale);
  // The distance is reported: positive (the FEM strains are not the sampled ones), the
  // maximum in summary.json equals the VTU's largest cell value, 0 for the full lookup.
  const double max_distance = surrogate.summary["max_distance_to_data"];
  EXPECT_GT(max_distance, 0.0);
  EXPECT_LT(max_distance, 1e-4);
  EXPECT_EQ(full.summary["max_distance_to_data"], 0.0);
  EXPECT_EQ(surrogate.summary["live_rve_calls"], 0);
  EXPECT_EQ(surrogate.last.gauss_distance_to_data.size(), surrogate.last.gauss_stress.size());
  const double top = *std::max_element(surrogate.last.gauss_distance_to_data.begin(),
                                       surrogate.last.gauss_distance_to_data.end());
  EXPECT_DOUBLE_EQ(top, max_distance);
  // An independent reader of the VTU (meshio) finds the cell field.
  const fs::path vtu = out / "surrogate" / "step_0001.vtu";
  ASSERT_TRUE(fs::exists(vtu));
  const std::string script = fmt::format(
      "/usr/bin/python3 -c \"import meshio, numpy, sys; m=meshio.read('{}'); "
      "v=numpy.concatenate(m.cell_data['distance_to_data']); "
      "sys.exit(0 if v.shape[1]==4 and v.size=={} and abs(v.max()-{:.17g})<=1e-9*{:.17g} else 1)\"",
      vtu.string(), surrogate.last.gauss_distance_to_data.size(), max_distance, max_distance);
  EXPECT_EQ(std::system(script.c_str()), 0) << script;
  fs::remove_all(out);
}

TEST(SurrogateLookup, ConfigErrorsNameTheKey) {
  const fs::path out = testing::scratch_directory("polargrain_surrogate_errors");
  const auto message = [&](const nlohmann::json& material) {
    try {
      run(material, out / "x", 1e3);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(message(lookup("surrogate", {{"neighbours", 0}})).find("material.neighbours"), std::string::npos);
  EXPECT_NE(message(lookup("surrogate", {{"length_scale", -1}})).find("material.length_scale"), std::string::npos);
  EXPECT_NE(message(lookup("hybrid")).find("material.max_distance"), std::string::npos);
  EXPECT_NE(message(lookup("surrogate", {{"boundary", "affine"}})).find("no affine path samples"), std::string::npos);
  // This database holds relaxed paths only: both lookups say there are no periodic ones, in one line.
  for (const std::string kind : {"surrogate", "hybrid"}) {
    nlohmann::json extra = {{"boundary", "periodic"}};
    if (kind == "hybrid") extra["max_distance"] = 1e-4;
    const std::string m = message(lookup(kind, extra));
    EXPECT_NE(m.find("material.rve: database "), std::string::npos) << kind << ": " << m;
    EXPECT_NE(m.find("has no periodic path samples"), std::string::npos) << kind << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << m;
  }
  fs::remove_all(out);
}

// Periodic path jobs of the sampler (the periodic cell with curvature, docs/dem.md §18): the
// lookup with boundary periodic reads them and the periodic moduli, and a query at a stored
// sample returns that sample; the stored stress is the periodic tangent times the strain.
TEST(SurrogateLookup, PeriodicPathDataReproduceAStoredSample) {
  const fs::path dir = testing::scratch_directory("polargrain_surrogate_periodic");
  fs::remove_all(dir);
  fs::create_directories(dir);
  testing::run_linear_sampler_campaign(dir / "db", "periodic");
  nlohmann::json material = lookup("surrogate", {{"boundary", "periodic"}});
  material["database"] = (dir / "db").string();
  const ConfigNode node(&material, "test.json", "material", std::make_shared<ConfigState>());
  const SurrogateSetup setup = read_surrogate_setup(node, ModelContext{.gauss_points = 1, .config_dir = "."});
  EXPECT_EQ(setup.boundary, "periodic");
  EXPECT_EQ(setup.description["elastic_tangent"], "identified D of the database");
  const database::Database store(dir / "db", database::Database::Mode::read_only);
  const auto jobs = store.path_jobs(setup.rve, "periodic");
  ASSERT_EQ(jobs.size(), 12u);
  std::size_t samples = 0;
  for (const auto& j : jobs) samples += j.path.size();
  EXPECT_EQ(setup.surrogate.size(), samples);
  const Matrix7& D = setup.elastic;
  for (const std::size_t j : {std::size_t{0}, std::size_t{7}}) {
    const database::PathData& p = jobs[j].path;
    const Vector7 E = p.E.row(1).transpose(), S = p.S.row(1).transpose();
    ASSERT_GT(std::abs(E[component::kappa31]) + std::abs(E[component::kappa32]), 0.0);  // curvature along the path
    const SurrogateAnswer a = setup.surrogate.query(E);
    EXPECT_EQ(a.distance, 0.0);
    EXPECT_LT((a.S - S).cwiseAbs().maxCoeff(), 1e-12 * S.cwiseAbs().maxCoeff()) << j;
    // Linear range: the periodic cell's identified D (not the relaxed one) times E.
    EXPECT_LT((D * E - S).cwiseAbs().maxCoeff(), 1e-6 * S.cwiseAbs().maxCoeff()) << j;
  }
  fs::remove_all(dir);
}

std::size_t fem_hybrid_jobs(const fs::path& db) {
  const database::Database store(db, database::Database::Mode::read_only);
  std::size_t n = 0;
  for (const auto& j : store.list_jobs())
    if (j.definition.value("origin", std::string()) == "fem_hybrid") ++n;
  return n;
}

TEST(HybridLookup, SecondRunMakesFewerLiveCallsAndTheDatabaseStaysValid) {
  const fs::path out = testing::scratch_directory("polargrain_hybrid_runs");
  fs::remove_all(out);
  // A private copy of the sampler's database: the write-back grows it.
  const fs::path db = out / "db";
  fs::create_directories(out);
  fs::copy(linear_sampler_database(), db, fs::copy_options::recursive);
  nlohmann::json material = lookup("hybrid", {{"max_distance", 2e-6}});
  material["database"] = db.string();
  // P ~ 10x the sampled amplitude near the hole: some points leave the data.
  const double P = 4e4;
  const RunResult first = run(material, out / "first", P);
  const RunResult second = run(material, out / "second", P);
  const RunResult full = run(lookup("full"), out / "full", P);
  ASSERT_TRUE(first.converged() && second.converged() && full.converged());
  const std::size_t calls_first = first.summary["live_rve_calls"], calls_second = second.summary["live_rve_calls"];
  std::printf("hybrid: live_rve_calls first %zu, second %zu; samples written %zu\n", calls_first, calls_second,
              first.summary["material"]["samples_written"].get<std::size_t>());
  EXPECT_GT(calls_first, 0u);
  EXPECT_LT(calls_second, calls_first);
  EXPECT_EQ(calls_second, 1u);  // the reference relaxation at E = 0 only
  EXPECT_GT(first.summary["material"]["samples_written"].get<std::size_t>(), 0u);
  EXPECT_GT(first.summary["max_distance_to_data"].get<double>(), 2e-6);
  // Every live point answers with the RVE, the others with the (linear) data: the same
  // linear law, so all three runs agree.
  const double Kc = full.summary["Kc"];
  EXPECT_NEAR(first.summary["Kc"].get<double>(), Kc, 1e-4 * Kc);
  EXPECT_NEAR(second.summary["Kc"].get<double>(), Kc, 1e-4 * Kc);
  const database::Database store(db, database::Database::Mode::read_only);
  EXPECT_TRUE(store.verify().ok());
  EXPECT_GT(fem_hybrid_jobs(db), 0u);
  fs::remove_all(out);
}

TEST(HybridLookup, TwoProcessesWritingBackIntoOneDatabase) {
  const fs::path out = testing::scratch_directory("polargrain_hybrid_concurrent");
  fs::remove_all(out);
  const fs::path db = out / "db";
  fs::create_directories(out);
  fs::copy(linear_sampler_database(), db, fs::copy_options::recursive);
  nlohmann::json material = lookup("hybrid", {{"max_distance", 0.0}});  // every point live
  material["database"] = db.string();
  // Two different loads (different rows, so different job keys), three steps each: six
  // write-backs racing for the writer lock.
  std::string command;
  for (int i = 0; i < 2; ++i) {
    nlohmann::json c = nlohmann::json::parse(hole_config(material, out / fmt::format("run{}", i), 1e4 * (i + 1)));
    c["loading"]["steps"] = 3;
    const fs::path file = out / fmt::format("run{}.json", i);
    std::ofstream(file) << c.dump(2);
    command += fmt::format("{} {} --log-level warn > {} 2>&1 & ", (binary_dir / "bin/fem_driver").string(),
                           file.string(), (out / fmt::format("run{}.log", i)).string());
  }
  command = "sh -c '" + command + "wait'";
  ASSERT_EQ(std::system(command.c_str()), 0);
  for (int i = 0; i < 2; ++i) {
    std::ifstream in(out / fmt::format("run{}", i) / "summary.json");
    ASSERT_TRUE(in) << "run " << i << " wrote no summary";
    const auto summary = nlohmann::json::parse(in);
    EXPECT_TRUE(summary["converged"].get<bool>());
    EXPECT_GT(summary["live_rve_calls"].get<std::size_t>(), 0u);
  }
  const database::Database store(db, database::Database::Mode::read_only);
  const auto report = store.verify();
  for (const auto& p : report.problems) ADD_FAILURE() << p;
  EXPECT_EQ(fem_hybrid_jobs(db), 6u);
  // Every write-back reads back whole (and is in the surrogate's sample set).
  const Matrix7 none = Matrix7::Zero();
  const auto samples = load_path_samples(store, store.list_rves().front().key, "relaxed", &none);
  EXPECT_GT(samples.size(), 24u);
  fs::remove_all(out);
}

TEST(HoleDamage, ReducedComparisonOfTheShippedConfigRuns) {
  // configs/fem/hole_damage.json on a coarser mesh at half its load (2 steps): its database
  // from the shipped campaign (weak-bond 5 x 5 RVE, 24 paths to 2e-3), every mode.
  const fs::path out = testing::scratch_directory("polargrain_hole_damage");
  fs::remove_all(out);
  const std::vector<std::string> campaign_set = {"database=" + (out / "db").string()};
  rve_sampler::run_campaign(
      rve_sampler::load_campaign(load_config(source_dir / "configs/campaigns/paths_cubic_5x5_weak.json", campaign_set)),
      rve_sampler::RunOptions{.threads = 1, .progress = false});
  const std::vector<std::string> set = {"compare.rve.database=" + (out / "db").string(),
                                        "output.dir=" + (out / "cmp").string(),
                                        "mesh.n_radial=6",
                                        "mesh.n_circumferential=4",
                                        "loading.traction.right=[2e6,0]",
                                        "loading.steps=2"};
  const nlohmann::json report = run_comparison(load_config(source_dir / "configs/fem/hole_damage.json", set));
  ASSERT_TRUE(report["converged"].get<bool>());
  const auto& modes = report["modes"];
  for (const char* label : {"dem", "database_full", "database_surrogate", "database_hybrid"}) {
    ASSERT_TRUE(modes.contains(label)) << label;
    EXPECT_EQ(modes[label]["iterations_per_step"].size(), 2u) << label;
  }
  // In the elastic range dem and the identified D agree; the surrogate over the (partly
  // damaged) path data stays within a few per cent here.
  const double Kc = modes["dem"]["Kc"];
  EXPECT_NEAR(modes["database_full"]["Kc"].get<double>(), Kc, 1e-6 * Kc);
  EXPECT_NEAR(modes["database_surrogate"]["Kc"].get<double>(), Kc, 0.05 * Kc);
  EXPECT_GT(modes["dem"]["live_rve_calls"].get<std::size_t>(), 0u);
  EXPECT_EQ(modes["database_surrogate"]["live_rve_calls"].get<std::size_t>(), 0u);
  EXPECT_GT(modes["database_hybrid"]["live_rve_calls"].get<std::size_t>(), 0u);
  EXPECT_TRUE(modes["dem"]["fraction_outside_data"].is_null());
  for (const char* label : {"database_surrogate", "database_hybrid"}) {
    const double f = modes[label]["fraction_outside_data"];
    EXPECT_GE(f, 0.0);
    EXPECT_LE(f, 1.0);
    EXPECT_GT(modes[label]["max_distance_to_data"].get<double>(), 0.0);
  }
  fs::remove_all(out);
}

}  // namespace
}  // namespace polargrain::fem_driver
