// Random packings: reproducible from the seed, different across seeds, on the target
// porosity or pressure, equilibrated, without overlaps above the tolerance, and refusing
// targets out of reach. Checks recompute everything from the stored geometry.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "core/config.hpp"
#include "core/error.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/grain_size_distribution.hpp"

namespace polargrain::rve_generator {
namespace {

std::string random_config(const std::string& packing_extra, const std::string& target = R"("porosity": 0.18)") {
  return R"({"packing": {"type": "random", "seed": 7, "n_grains": 150,
             "radii": {"distribution": "uniform", "min_radius": 0.03, "max_radius": 0.06},
             "target": {)" +
         target + "}" + packing_extra + R"(},
             "material": {"law": "linear_frictional", "kn": 1e8, "ks": 5e7, "friction": 0.5}})";
}

Rve generate_one(const std::string& text, std::span<const std::string> overrides = {}) {
  const ConfigDocument doc = parse_config(text, "test.json", overrides);
  auto rves = generate_variant(doc.root());
  EXPECT_EQ(rves.size(), 1u);
  return rves.front();
}

/// Largest (Ra + Rb - d) over all pairs, by brute force, over the mean radius.
double brute_force_max_overlap(const Rve& rve) {
  double worst = 0.0;
  for (std::size_t i = 0; i < rve.size(); ++i)
    for (std::size_t j = i + 1; j < rve.size(); ++j)
      worst = std::max(worst, rve.radii[i] + rve.radii[j] - (rve.positions[i] - rve.positions[j]).norm());
  return worst / rve.statistics.mean_radius;
}

TEST(RandomPacking, SameSeedIsBitIdenticalAndSeedsDiffer) {
  const Rve a = generate_one(random_config(""));
  const Rve b = generate_one(random_config(""));
  EXPECT_TRUE(a == b);
  EXPECT_EQ(a.key, b.key);
  const std::string other_seed[] = {"packing.seed=9"};
  const Rve c = generate_one(random_config(""), other_seed);
  EXPECT_NE(a.key, c.key);
  EXPECT_NE(a.radii, c.radii);
}

TEST(RandomPacking, PorosityTargetIsMetWithoutOverlapAndInEquilibrium) {
  const Rve rve = generate_one(random_config(""));
  ASSERT_EQ(rve.size(), 150u);
  double solid = 0.0;
  for (double r : rve.radii) solid += std::numbers::pi * r * r;
  // Porosity from V and the radii, independently of the statistics code.
  EXPECT_NEAR(1.0 - solid / rve.volume, 0.18, 1e-12);
  EXPECT_NEAR(rve.statistics.porosity, 0.18, 1e-12);
  // Overlap tolerance (compaction.overlap_tolerance, default 0.02 mean radii).
  const double overlap = brute_force_max_overlap(rve);
  EXPECT_LE(overlap, 0.02);
  EXPECT_GT(overlap, 0.0);  // jammed: the grains do touch
  EXPECT_LT(rve.generation.at("unbalanced_ratio").get<double>(), 1e-4);
  EXPECT_GT(rve.generation.at("pressure").get<double>(), 0.0);
  // The radii stay inside the distribution; the centroid is the origin.
  for (double r : rve.radii) {
    EXPECT_GE(r, 0.03);
    EXPECT_LE(r, 0.06);
  }
  EXPECT_LT(rve.centroid.norm(), 1e-12);
  // An outer layer is driven, the inside is free.
  EXPECT_GT(rve.statistics.n_boundary, 20);
  EXPECT_LT(rve.statistics.n_boundary, 100);
}

TEST(RandomPacking, PorosityWindowFromFrictionalToFrictionlessJamming) {
  // The servo protocol reaches both ends of the window of the uniform 0.03-0.06 m
  // distribution at compaction friction 0.5: a loose packing (the friction hardly lowered)
  // and a dense one (close to frictionless jamming), each on target, load-bearing, in
  // equilibrium and within the overlap tolerance.
  std::vector<double> lowest_friction;
  for (const double target : {0.21, 0.16}) {
    const std::string overrides[] = {"packing.target.porosity=" + std::to_string(target)};
    const Rve rve = generate_one(random_config(""), overrides);
    SCOPED_TRACE(target);
    EXPECT_NEAR(rve.statistics.porosity, target, 1e-12);
    EXPECT_LE(brute_force_max_overlap(rve), 0.02);
    EXPECT_LT(rve.generation.at("unbalanced_ratio").get<double>(), 1e-4);
    EXPECT_GE(rve.generation.at("loaded_fraction").get<double>(), 0.75);
    const auto& compaction = rve.generation.at("compaction");
    // (lowest_friction <= the initial 0.5 holds by construction: not a check.) The loose
    // target is held by friction (measured 0.226), the dense one is reached by sliding into
    // it, at a friction well below the loose one's.
    lowest_friction.push_back(compaction.at("lowest_friction").get<double>());
    if (target < 0.2) {
      EXPECT_LT(lowest_friction.back(), 0.25);  // slid into it
      EXPECT_LT(lowest_friction.back(), 0.5 * lowest_friction.front());
    } else {
      EXPECT_GT(lowest_friction.back(), 0.1);
    }
  }
}

TEST(RandomPacking, DrivenLayerIsTheOutside) {
  const Rve rve = generate_one(random_config(""));
  // The cell edge lies beyond the outermost centres; a free particle must be deeper
  // inside than the layer (R_i + 1 mean radius) from every extreme of the centres.
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const auto& p : rve.positions) {
    x0 = std::min(x0, p.x());
    x1 = std::max(x1, p.x());
    y0 = std::min(y0, p.y());
    y1 = std::max(y1, p.y());
  }
  for (std::size_t i = 0; i < rve.size(); ++i) {
    const auto& p = rve.positions[i];
    const double inside = std::min({p.x() - x0, x1 - p.x(), p.y() - y0, y1 - p.y()});
    if (rve.boundary[i] == 0) {
      EXPECT_GT(inside, rve.statistics.mean_radius) << i;
    }
    if (inside < 1e-12) {
      EXPECT_EQ(rve.boundary[i], 1) << i;  // the extreme particles are driven
    }
  }
}

TEST(RandomPacking, ConfiningPressureIsReached) {
  const double p = 1e5;
  const Rve rve = generate_one(random_config("", R"("confining_pressure": 1e5)"));
  EXPECT_NEAR(rve.generation.at("pressure").get<double>(), p, 0.011 * p);
  // Independent check: Love's formula on the stored, periodic geometry (frictionless:
  // normal forces kn * overlap only), with the cell from the generation record.
  const double lx = rve.generation.at("cell")[0], ly = rve.generation.at("cell")[1];
  double trace = 0.0;
  for (std::size_t i = 0; i < rve.size(); ++i)
    for (std::size_t j = i + 1; j < rve.size(); ++j) {
      Eigen::Vector2d d = rve.positions[j] - rve.positions[i];
      d.x() -= lx * std::round(d.x() / lx);
      d.y() -= ly * std::round(d.y() / ly);
      const double overlap = rve.radii[i] + rve.radii[j] - d.norm();
      if (overlap > 0.0) trace += 1e8 * overlap * d.norm();
    }
  EXPECT_NEAR(trace / (2.0 * lx * ly), p, 0.011 * p);
  EXPECT_NEAR(rve.volume, lx * ly, 1e-12 * rve.volume);
}

TEST(RandomPacking, SizedCellHasThatSize) {
  const std::string text = R"({"packing": {"type": "random", "seed": 3, "size": [0.9, 0.6],
      "radii": {"distribution": "lognormal", "median_radius": 0.04, "sigma": 0.2},
      "target": {"porosity": 0.18}},
      "material": {"law": "linear_frictional", "kn": 1e8, "ks": 5e7, "friction": 0.5}})";
  const Rve rve = generate_one(text);
  EXPECT_NEAR(rve.volume, 0.54, 1e-14);
  EXPECT_NEAR(rve.statistics.porosity, 0.18, 1e-12);
}

TEST(RandomPacking, TargetsOutOfReachAreRefused) {
  for (const char* porosity : {"packing.target.porosity=0.08", "packing.target.porosity=0.4"}) {
    const std::string overrides[] = {porosity};
    try {
      generate_one(random_config(""), overrides);
      ADD_FAILURE() << porosity << " accepted";
    } catch (const Error& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find("test.json: packing.target.porosity"), std::string::npos) << message;
      EXPECT_NE(message.find("out of reach"), std::string::npos) << message;
    }
  }
}

// Consolidation holds a frictional law's equilibrium: a cohesive material is refused before
// anything is generated, naming the key, and so is a consolidation without its pressure.
TEST(RandomPacking, ConsolidationRefusesACohesiveMaterialAndAMissingPressure) {
  const std::string cohesive = R"({"packing": {"type": "random", "seed": 7, "n_grains": 150,
             "radii": {"distribution": "uniform", "min_radius": 0.03, "max_radius": 0.06},
             "consolidation": {"pressure": 1e5}},
             "material": {"law": "cohesive_bond", "kn": 1e8, "ks": 1e7, "tensile_strength": 1e6,
                          "shear_cohesion": 1e6, "friction": 0.5}})";
  const auto message_of = [](const std::string& text) {
    try {
      generate_one(text);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  const std::string refused = message_of(cohesive);
  EXPECT_NE(refused.find("test.json: packing.consolidation.pressure: needs a non-cohesive material"), std::string::npos)
      << refused;
  const std::string missing = message_of(random_config(R"(, "consolidation": {"tolerance": 0.01})"));
  EXPECT_NE(missing.find("packing.consolidation.pressure"), std::string::npos) << missing;
}

TEST(GrainSizeDistribution, SamplesMatchTheirDistribution) {
  const auto read = [](const std::string& text) {
    const ConfigDocument doc = parse_config(text, "d.json");
    return read_grain_size_distribution(doc.root());
  };
  const auto uniform = read(R"({"distribution": "uniform", "min_radius": 1, "max_radius": 3})");
  const auto lognormal = read(R"({"distribution": "lognormal", "median_radius": 1, "sigma": 0.3})");
  const auto sieve = read(R"({"distribution": "sieve", "radii": [1, 2, 4], "passing": [0, 0.5, 1]})");
  for (const auto* d : {&uniform, &lognormal, &sieve}) {
    RandomStream random(11);
    const int n = 200000;
    double sum = 0.0;
    for (int i = 0; i < n; ++i) sum += draw_radius(*d, random);
    EXPECT_NEAR(sum / n, mean_radius_of(*d), 0.005 * mean_radius_of(*d));
  }
  // The sieve curve is a mass (area) fraction: half of the solid area below R = 2.
  RandomStream random(5);
  double below = 0.0, total = 0.0;
  for (int i = 0; i < 200000; ++i) {
    const double r = draw_radius(sieve, random);
    total += r * r;
    if (r < 2.0) below += r * r;
  }
  EXPECT_NEAR(below / total, 0.5, 0.01);
  // Closed forms: uniform (a + b)/2; sieve by hand: density c_k / R^2 with c_1 = 0.5, c_2 = 0.25.
  EXPECT_DOUBLE_EQ(mean_radius_of(uniform), 2.0);
  EXPECT_NEAR(mean_radius_of(sieve), (0.5 * std::log(2.0) + 0.25 * std::log(2.0)) / (0.5 * 0.5 + 0.25 * 0.25), 1e-12);
}

}  // namespace
}  // namespace polargrain::rve_generator
