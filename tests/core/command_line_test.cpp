// The shared CLI contract: CONFIG, repeated --set, and errors turned into exit status 1.
#include <gtest/gtest.h>

#include <array>

#include "core/command_line.hpp"
#include "core/error.hpp"
#include "core/log.hpp"

namespace polargrain {
namespace {

TEST(CommandLine, ParsesConfigAndRepeatedOverrides) {
  CLI::App app("test");
  ConfigArguments arguments;
  add_config_arguments(app, arguments);
  std::array<const char*, 7> argv{"tool", "hole.json", "--set", "a.b=1", "--set", "c=x", nullptr};
  const int status = guarded_main("tool", app, 6, const_cast<char**>(argv.data()), [] { return 0; });
  EXPECT_EQ(status, 0);
  EXPECT_EQ(arguments.config_path, "hole.json");
  EXPECT_EQ(arguments.overrides, (std::vector<std::string>{"a.b=1", "c=x"}));
}

TEST(CommandLine, ErrorsBecomeExitStatusOne) {
  CLI::App app("test");
  ConfigArguments arguments;
  add_config_arguments(app, arguments);
  std::array<const char*, 3> argv{"tool", "x.json", nullptr};
  testing::internal::CaptureStderr();
  const int status = guarded_main("tool", app, 2, const_cast<char**>(argv.data()),
                                  []() -> int { throw Error("x.json: mesh.levels: must be > 0, got -1"); });
  const std::string printed = testing::internal::GetCapturedStderr();
  EXPECT_EQ(status, 1);
  EXPECT_EQ(printed, "tool: error: x.json: mesh.levels: must be > 0, got -1\n");
}

TEST(CommandLine, MissingConfigIsAParseError) {
  CLI::App app("test");
  ConfigArguments arguments;
  add_config_arguments(app, arguments);
  std::array<const char*, 2> argv{"tool", nullptr};
  testing::internal::CaptureStderr();
  testing::internal::CaptureStdout();
  const int status = guarded_main("tool", app, 1, const_cast<char**>(argv.data()), [] { return 0; });
  testing::internal::GetCapturedStderr();
  testing::internal::GetCapturedStdout();
  EXPECT_NE(status, 0);
}

TEST(Log, UnknownLevelIsAnError) {
  EXPECT_NO_THROW(log::set_level("warn"));
  EXPECT_THROW(log::set_level("loud"), Error);
  log::set_level("info");
}

}  // namespace
}  // namespace polargrain
