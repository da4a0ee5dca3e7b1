// The schema and the defaults dump taken from a reader (core/config_schema.hpp), and the
// run log capture (core/log_capture.hpp).
#include <gtest/gtest.h>

#include <array>
#include <string_view>
#include <vector>

#include "core/config_schema.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/log_capture.hpp"

namespace polargrain {
namespace {

// A reader of the shape the tools have: a required number, a choice with a key per branch,
// an optional section with defaults, an array of objects, a cross-key check in one section.
void read_example(const ConfigDocument& document) {
  const ConfigNode root = document.root();
  root.number("size", Positive);
  root.integer_or("count", 3, NumberRange{.at_least = 1, .at_most = 10});
  constexpr std::array<std::string_view, 2> kinds = {"disc", "square"};
  const ConfigNode shape = root.child("shape");
  if (shape.choice("kind", kinds) == "disc") shape.number("radius", PositiveLength);
  else shape.numbers("sides", 2, Positive);
  if (const auto options = root.optional_child("options")) {
    options->boolean_or("verbose", false);
    options->string_or("name", "run");
  }
  for (const ConfigNode& item : root.array("items")) item.number("weight", UnitInterval);
  const ConfigNode window = root.child("window");
  const double low = window.number("low");
  const double high = window.number("high");
  if (!(low < high)) window.fail("high", "must be > low");
  window.number_or("margin", 0.5, NonNegative);
  root.require_all_read();
}

TEST(ConfigSchema, TypesRangesDefaultsAndChoicesComeFromTheReader) {
  const nlohmann::json s = config_schema(read_example, "example");
  EXPECT_EQ(s["$schema"], "https://json-schema.org/draft/2020-12/schema");
  EXPECT_EQ(s["title"], "example");
  const nlohmann::json& p = s["properties"];
  EXPECT_EQ(p["size"]["type"], "number");
  EXPECT_EQ(p["size"]["exclusiveMinimum"], 0.0);
  EXPECT_EQ(p["count"]["type"], "integer");
  EXPECT_EQ(p["count"]["minimum"], 1.0);
  EXPECT_EQ(p["count"]["maximum"], 10.0);
  EXPECT_EQ(p["count"]["default"], 3);
  EXPECT_EQ(p["shape"]["properties"]["kind"]["enum"], nlohmann::json({"disc", "square"}));
  // Both branches of the choice were explored: each branch's key is there, neither required.
  EXPECT_EQ(p["shape"]["properties"]["radius"]["maximum"], 1e50);
  EXPECT_EQ(p["shape"]["properties"]["sides"]["minItems"], 2);
  EXPECT_EQ(p["shape"]["required"], nlohmann::json({"kind"}));
  EXPECT_EQ(p["shape"]["additionalProperties"], false);
  // The optional section was explored, its defaults recorded.
  EXPECT_EQ(p["options"]["properties"]["verbose"]["default"], false);
  EXPECT_EQ(p["options"]["properties"]["name"]["default"], "run");
  EXPECT_EQ(p["items"]["items"]["properties"]["weight"]["maximum"], 1.0);
  EXPECT_EQ(s["required"], nlohmann::json({"size", "shape", "items", "window"}));
  EXPECT_EQ(s["additionalProperties"], false);
  // The window's check stops some probe runs; one placeholder order satisfies it, so its
  // last key is found; the object is left open (a stopped run may have missed keys).
  EXPECT_TRUE(p["window"]["properties"].contains("margin"));
  EXPECT_FALSE(p["window"].contains("additionalProperties"));
  EXPECT_NE(p["size"]["description"].get<std::string>().find("> 0"), std::string::npos);
}

// A section the reader takes whole (raw_self: checked by another reader) allows any keys;
// a key it also reads one by one keeps its schema, and the sections beside it stay closed.
TEST(ConfigSchema, ASectionReadWholeIsLeftOpen) {
  const auto reader = [](const ConfigDocument& document) {
    const ConfigNode root = document.root();
    const ConfigNode problem = root.child("problem");
    (void)problem.raw_self();
    problem.number_or("scale", 1.0, Positive);
    root.child("output").string("dir");
    root.require_all_read();
  };
  const nlohmann::json s = config_schema(reader, "whole");
  const nlohmann::json& problem = s["properties"]["problem"];
  EXPECT_EQ(problem["type"], "object");
  EXPECT_FALSE(problem.contains("additionalProperties")) << problem;
  EXPECT_EQ(problem["properties"]["scale"]["exclusiveMinimum"], 0.0);
  EXPECT_EQ(s["properties"]["output"]["additionalProperties"], false);
  EXPECT_EQ(s["additionalProperties"], false);
}

TEST(ConfigSchema, DumpFillsTheDefaultsOfPresentSectionsOnly) {
  const auto with = parse_config(
      R"({"size": 1, "shape": {"kind": "disc", "radius": 0.1}, "options": {"verbose": true},
          "items": [{"weight": 0.5}], "window": {"low": 0, "high": 1}})",
      "with.json");
  const nlohmann::json dumped = config_with_defaults(with, read_example);
  EXPECT_EQ(dumped["count"], 3);
  EXPECT_EQ(dumped["options"]["verbose"], true);  // given: kept
  EXPECT_EQ(dumped["options"]["name"], "run");    // default: filled in
  EXPECT_EQ(dumped["window"]["margin"], 0.5);
  const auto without = parse_config(
      R"({"size": 1, "shape": {"kind": "disc", "radius": 0.1}, "items": [], "window": {"low": 0, "high": 1}})",
      "without.json");
  EXPECT_FALSE(config_with_defaults(without, read_example).contains("options"));
  // The dump reads back to itself.
  const auto again = parse_config(dumped.dump(), "again.json");
  EXPECT_EQ(config_with_defaults(again, read_example), dumped);
}

TEST(ConfigSchema, NoRecorderMeansTheReaderIsUnchanged) {
  EXPECT_EQ(ConfigRecorder::active(), nullptr);
  EXPECT_THROW(read_example(parse_config("{}", "empty.json")), Error);
}

TEST(LogCapture, KeepsInfoLinesWhateverTheLevelAndRestoresIt) {
  log::set_level("warn");
  std::vector<spdlog::level::level_enum> before;
  for (const auto& sink : spdlog::default_logger()->sinks()) before.push_back(sink->level());
  {
    const log::LogCapture capture;
    log::info("capture test: info line {}", 1);
    log::debug("capture test: debug line");
    const std::string text = capture.text();
    EXPECT_NE(text.find("[info] capture test: info line 1"), std::string::npos) << text;
    EXPECT_EQ(text.find("debug line"), std::string::npos) << text;
  }
  EXPECT_EQ(spdlog::get_level(), spdlog::level::warn);
  std::vector<spdlog::level::level_enum> after;
  for (const auto& sink : spdlog::default_logger()->sinks()) after.push_back(sink->level());
  EXPECT_EQ(after, before);
  log::set_level("info");
}

}  // namespace
}  // namespace polargrain
