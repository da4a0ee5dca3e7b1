#include <gtest/gtest.h>

#include "core/run_record.hpp"

namespace polargrain {
namespace {

TEST(RunRecord, Sha256OfKnownVectors) {
  // FIPS 180-2 test vectors.
  EXPECT_EQ(sha256_hex("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(sha256_hex(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST(RunRecord, ContentHashIgnoresKeyOrderButNotValues) {
  const auto a = nlohmann::json::parse(R"({"x": 1, "y": {"b": 2, "a": 3}})");
  const auto b = nlohmann::json::parse(R"({"y": {"a": 3, "b": 2}, "x": 1})");
  const auto c = nlohmann::json::parse(R"({"y": {"a": 3, "b": 2}, "x": 1.0000001})");
  EXPECT_EQ(content_hash(a), content_hash(b));
  EXPECT_NE(content_hash(a), content_hash(c));
}

TEST(RunRecord, RecordsConfigHashVersionAndDependencies) {
  const auto config = nlohmann::json::parse(R"({"mesh": {"levels": 3}})");
  const nlohmann::json record = run_record(config);
  EXPECT_EQ(record["config"], config);
  EXPECT_EQ(record["config_hash"], content_hash(config));
  // The configured git describe (tests/core/command_line_test.cpp checks it is one of this
  // repository's commits), not merely non-empty: the fallback "unknown" is non-empty.
  EXPECT_EQ(record["version"], project_version());
  EXPECT_NE(project_version(), "unknown");
  for (const char* library : {"eigen", "hdf5", "sqlite", "cholmod", "umfpack", "nlohmann_json"})
    EXPECT_TRUE(record["dependencies"].contains(library)) << library;
  EXPECT_EQ(record["dependencies"]["eigen"].get<std::string>().substr(0, 3), "3.4");
}

}  // namespace
}  // namespace polargrain
