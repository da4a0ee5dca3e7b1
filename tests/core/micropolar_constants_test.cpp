// Conversions between the Eringen, engineering and Table 1 parameter sets (DESIGN.md §2),
// checked against the paper's Table 1 and by round trips.
#include <gtest/gtest.h>

#include <cmath>

#include "core/error.hpp"
#include "core/micropolar_constants.hpp"

namespace polargrain {
namespace {

double relative(double a, double b) { return std::abs(a - b) / std::abs(b); }

TEST(MicropolarConstants, Table1IndependentEntriesGiveItsDerivedOnes) {
  const Table1Constants printed = paper_table1();
  const EringenConstants c = to_eringen(printed);
  const Table1Constants derived = to_table1(c);
  EXPECT_NEAR(derived.N, 0.362, 0.001);
  EXPECT_NEAR(derived.l, 0.0359, 0.0001);
  EXPECT_LT(relative(derived.G_m, 2.255e9), 0.002);
  EXPECT_NEAR(derived.nu, 0.235, 1e-12);
  // lambda from nu = lambda / (2 lambda + 2 mu + kappa), DESIGN.md §2 quotes 2.000e9.
  EXPECT_LT(relative(c.lambda, 2.000e9), 0.001);
  // Table 1's E_m is a separate fit; 2G(1+nu) is 5.570e9 (DESIGN.md §2).
  EXPECT_LT(relative(derived.E_m, 5.570e9), 0.001);
}

TEST(MicropolarConstants, HandComputedEngineeringSet) {
  // lambda = 1, mu = 2, kappa = 1, gamma = 5:  G = 2.5, nu = 1/(2+4+1) = 1/7,
  // E = 5 (8/7), N = sqrt(1/6), l = sqrt(5/10).
  const EngineeringConstants e = to_engineering({.lambda = 1, .mu = 2, .kappa = 1, .gamma = 5});
  EXPECT_NEAR(e.nu, 1.0 / 7.0, 1e-15);
  EXPECT_NEAR(e.E, 5.0 * 8.0 / 7.0, 1e-14);
  EXPECT_NEAR(e.N, std::sqrt(1.0 / 6.0), 1e-15);
  EXPECT_NEAR(e.l, std::sqrt(0.5), 1e-15);
}

TEST(MicropolarConstants, RoundTripsBothWays) {
  const EringenConstants c{.lambda = 2.0e9, .mu = 1.916e9, .kappa = 6.783e8, .gamma = 1.163e7};
  const EringenConstants back = to_eringen(to_engineering(c));
  EXPECT_LT(relative(back.lambda, c.lambda), 1e-12);
  EXPECT_LT(relative(back.mu, c.mu), 1e-12);
  EXPECT_LT(relative(back.kappa, c.kappa), 1e-12);
  EXPECT_LT(relative(back.gamma, c.gamma), 1e-12);

  const EngineeringConstants e{.E = 5.57e9, .nu = 0.235, .N = 0.362, .l = 0.0359};
  const EngineeringConstants again = to_engineering(to_eringen(e));
  EXPECT_LT(relative(again.E, e.E), 1e-12);
  EXPECT_LT(relative(again.nu, e.nu), 1e-12);
  EXPECT_LT(relative(again.N, e.N), 1e-12);
  EXPECT_LT(relative(again.l, e.l), 1e-12);

  const EringenConstants via_table = to_eringen(to_table1(c));
  EXPECT_LT(relative(via_table.lambda, c.lambda), 1e-12);
  EXPECT_LT(relative(via_table.kappa, c.kappa), 1e-12);
}

TEST(MicropolarConstants, PositiveDefinitenessNamesTheViolatedCondition) {
  EXPECT_EQ(positive_definiteness_violation({.lambda = 1, .mu = 1, .kappa = 1, .gamma = 1}), "");
  EXPECT_NE(positive_definiteness_violation({.lambda = 1, .mu = 1, .kappa = -3, .gamma = 1})
                .find("kappa must be > 0"),
            std::string::npos);
  EXPECT_NE(positive_definiteness_violation({.lambda = 1, .mu = 0, .kappa = 1, .gamma = 1})
                .find("mu must be > 0"),
            std::string::npos);
  EXPECT_NE(positive_definiteness_violation({.lambda = 1, .mu = 1, .kappa = 1, .gamma = 0})
                .find("gamma must be > 0"),
            std::string::npos);
  // 3 lambda + 2 mu + kappa = -3 + 2 + 0.5 < 0
  EXPECT_NE(positive_definiteness_violation({.lambda = -1, .mu = 1, .kappa = 0.5, .gamma = 1})
                .find("3 lambda + 2 mu + kappa"),
            std::string::npos);
  EXPECT_THROW(require_positive_definite({.lambda = 1, .mu = 1, .kappa = -3, .gamma = 1}, "x"),
               Error);
}

}  // namespace
}  // namespace polargrain
