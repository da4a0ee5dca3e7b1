// Config loading: typed reads, range and type errors naming file and JSON path, unknown
// keys, --set overrides.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <fstream>

#include "core/config.hpp"
#include "core/error.hpp"

namespace polargrain {
namespace {

std::string error_of(const std::function<void()>& body) {
  try {
    body();
  } catch (const Error& e) {
    return e.what();
  }
  return "no error";
}

const char* hole = R"({"material": {"model": "micropolar_elastic", "kappa": -3, "mu": 1.5},
                        "mesh": {"levels": 4, "name": "quarter"},
                        "list": [1, 2, 3]})";

TEST(Config, TypedReadsWithDefaults) {
  const ConfigDocument doc = parse_config(hole, "hole.json");
  const ConfigNode root = doc.root();
  EXPECT_EQ(root.child("material").string("model"), "micropolar_elastic");
  EXPECT_DOUBLE_EQ(root.child("material").number("mu", Positive), 1.5);
  EXPECT_EQ(root.child("mesh").integer("levels"), 4);
  EXPECT_DOUBLE_EQ(root.number_or("tolerance", 1e-8), 1e-8);
  EXPECT_EQ(root.numbers("list", 3), (std::vector<double>{1, 2, 3}));
  EXPECT_FALSE(root.optional_child("solver").has_value());
}

TEST(Config, RangeErrorNamesFileAndPath) {
  const ConfigDocument doc = parse_config(hole, "hole.json");
  EXPECT_EQ(error_of([&] { doc.root().child("material").number("kappa", Positive); }),
            "hole.json: material.kappa: must be > 0, got -3");
}

TEST(Config, TypeMissingAndChoiceErrors) {
  const ConfigDocument doc = parse_config(hole, "hole.json");
  const ConfigNode root = doc.root();
  EXPECT_EQ(error_of([&] { root.child("mesh").number("name"); }),
            "hole.json: mesh.name: must be a number, got a string \"quarter\"");
  EXPECT_EQ(error_of([&] { root.child("mesh").number("half_width"); }),
            "hole.json: mesh.half_width: required key is missing");
  const std::array<std::string_view, 2> models{"dem", "database"};
  EXPECT_EQ(error_of([&] { root.child("material").choice("model", models); }),
            "hole.json: material.model: unknown value \"micropolar_elastic\" (expected one of: "
            "dem, database)");
  EXPECT_EQ(error_of([&] { root.numbers("list", 2); }),
            "hole.json: list: must have 2 entries, got 3");
  EXPECT_EQ(error_of([&] { root.child("mesh").integer("levels", {.at_least = 5}); }),
            "hole.json: mesh.levels: must be >= 5, got 4");
}

TEST(Config, NonFiniteNumbersAreRejected) {
  // JSON has no NaN literal: through --set it arrives as a string, and 1e999 as infinity.
  const std::vector<std::string> nan{"material.mu=nan"};
  EXPECT_EQ(error_of([&] { parse_config(hole, "hole.json", nan).root().child("material").number("mu"); }),
            "hole.json: material.mu: must be a number, got a string \"nan\"");
  EXPECT_EQ(error_of([&] { parse_config(R"({"x": 1e999})", "big.json"); }),
            "big.json: invalid JSON: number overflow parsing '1e999'");
}

TEST(Config, UnknownKeysAreErrors) {
  const ConfigDocument doc = parse_config(hole, "hole.json");
  const ConfigNode root = doc.root();
  root.child("material").string("model");
  root.child("material").number("mu");
  root.child("mesh").integer("levels");
  root.child("mesh").string("name");
  root.numbers("list");
  EXPECT_EQ(error_of([&] { root.require_all_read(); }), "hole.json: material.kappa: unknown key");
  root.child("material").number("kappa");
  EXPECT_NO_THROW(root.require_all_read());
}

TEST(Config, RawValuesCountAsRead) {
  const ConfigDocument doc = parse_config(R"({"law": {"name": "x", "k": 1}})", "a.json");
  EXPECT_EQ(doc.root().raw("law")["k"], 1);
  EXPECT_NO_THROW(doc.root().require_all_read());
}

TEST(Config, OverridesAreAppliedBeforeValidation) {
  const std::vector<std::string> overrides{
      "material.kappa=6.783e8", "mesh.name=fine", "solver.tolerance=1e-10",
      R"(material={"model":"micropolar_elastic","E":5.57e9})", "list.1=20"};
  const ConfigDocument doc = parse_config(hole, "hole.json", overrides);
  const ConfigNode root = doc.root();
  EXPECT_EQ(root.child("mesh").string("name"), "fine");  // not JSON: taken as a string
  EXPECT_DOUBLE_EQ(root.child("solver").number("tolerance"), 1e-10);  // created
  // An object value replaces the key whole: kappa is gone.
  EXPECT_FALSE(root.child("material").has("kappa"));
  EXPECT_DOUBLE_EQ(root.child("material").number("E"), 5.57e9);
  EXPECT_EQ(root.numbers("list"), (std::vector<double>{1, 20, 3}));
  EXPECT_EQ(doc.resolved()["solver"]["tolerance"], 1e-10);
}

TEST(Config, BadOverridesAndFiles) {
  const std::vector<std::string> no_equals{"material.kappa"};
  EXPECT_EQ(error_of([&] { parse_config(hole, "hole.json", no_equals); }),
            "hole.json: --set material.kappa: expected KEY=VALUE");
  const std::vector<std::string> into_number{"mesh.levels.x=1"};
  EXPECT_EQ(error_of([&] { parse_config(hole, "hole.json", into_number); }),
            "hole.json: --set mesh.levels.x: cannot set a key inside a number");
  EXPECT_NE(error_of([&] { parse_config("{\"a\": 1,", "broken.json"); }).find("broken.json: invalid JSON"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { load_config("/nonexistent/x.json"); }),
            "/nonexistent/x.json: cannot open configuration file");
}

TEST(Config, LoadsFromFile) {
  const auto path = std::filesystem::temp_directory_path() / "polargrain_config_test.json";
  std::ofstream(path) << hole;
  const ConfigDocument doc = load_config(path);
  EXPECT_EQ(doc.file(), path.string());
  EXPECT_EQ(doc.root().child("mesh").integer("levels"), 4);
  std::filesystem::remove(path);
}

}  // namespace
}  // namespace polargrain
