#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <memory>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sstream>
#include <string>

#include "core/progress_reporter.hpp"

namespace polargrain {
namespace {

TEST(ProgressReporter, PlainLineHasCountRateAndEta) {
  ProgressReporter progress("campaign", 100, "jobs", stderr);
  progress.set_terminal(false);
  // 25 jobs in 10 s: 2.5 jobs/s, 75 left -> 30 s.
  EXPECT_EQ(progress.line(25, 10.0), "campaign: 25/100 jobs (25%) 2.5 jobs/s elapsed 00:10 ETA 00:30");
}

TEST(ProgressReporter, DetailFollowsTheEta) {
  ProgressReporter progress("campaign", 100, "jobs", stderr);
  progress.set_terminal(false);
  progress.set_detail("3 reused, 1 failed");
  EXPECT_EQ(progress.line(25, 10.0),
            "campaign: 25/100 jobs (25%) 2.5 jobs/s elapsed 00:10 ETA 00:30, 3 reused, 1 failed");
}

TEST(ProgressReporter, AnUnknownTotalShowsCountAndRateOnly) {
  ProgressReporter progress("random packing", ProgressReporter::unknown_total, "steps", stderr);
  progress.set_terminal(true);  // no bar without a total
  progress.set_detail("radius scale 0.5");
  EXPECT_EQ(progress.line(3000, 2.0), "random packing: 3000 steps, 1.5e+03 steps/s elapsed 00:02, radius scale 0.5");
}

TEST(ProgressReporter, TerminalLineHasABar) {
  ProgressReporter progress("steps", 10, "steps", stderr);
  progress.set_terminal(true);
  const std::string line = progress.line(5, 1.0);
  EXPECT_NE(line.find("[###############...............]"), std::string::npos) << line;
}

// The default logger replaced by one writing into a string at `level` (the test's stderr).
class ProgressLog : public ::testing::Test {
 protected:
  void use_level(spdlog::level::level_enum level) {
    previous_ = spdlog::default_logger();
    auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(text_);
    sink->set_pattern("[%l] %v");
    auto logger = std::make_shared<spdlog::logger>("progress_test", sink);
    logger->set_level(level);
    spdlog::set_default_logger(logger);
  }
  void TearDown() override {
    if (previous_) spdlog::set_default_logger(previous_);
  }
  int lines() const {
    const std::string t = text_.str();
    return static_cast<int>(std::count(t.begin(), t.end(), '\n'));
  }
  std::ostringstream text_;
  std::shared_ptr<spdlog::logger> previous_;
};

// A clock the test moves by hand: the throttling is checked without waiting.
struct ManualClock {
  std::chrono::steady_clock::time_point now{};
  ProgressReporter::Clock function() {
    return [this] { return now; };
  }
};

TEST_F(ProgressLog, APlainLineAtMostEveryTwoSecondsAndAFinalOne) {
  use_level(spdlog::level::info);
  ManualClock clock;
  ProgressReporter progress("sizes", 40, "RVEs");
  progress.set_terminal(false);
  progress.set_clock(clock.function());
  // 40 updates 0.25 s apart (10 s): a line at 2, 4, 6, 8 and 10 s, none between.
  for (int k = 1; k <= 40; ++k) {
    clock.now += std::chrono::milliseconds(250);
    progress.update(k);
    if (k == 7) {
      EXPECT_EQ(lines(), 0) << text_.str();  // 1.75 s: not yet
    }
    if (k == 8) {
      EXPECT_EQ(lines(), 1) << text_.str();  // 2 s
    }
  }
  EXPECT_EQ(progress.reports(), 5);
  EXPECT_EQ(lines(), 5) << text_.str();
  EXPECT_NE(text_.str().find("[info] sizes: 8/40 RVEs (20%) 4 RVEs/s elapsed 00:02 ETA 00:08"), std::string::npos)
      << text_.str();
  progress.finish();
  EXPECT_EQ(lines(), 6);
  EXPECT_NE(text_.str().find("sizes: 40/40 RVEs (100%)"), std::string::npos) << text_.str();
}

TEST_F(ProgressLog, NothingUnderLogLevelWarn) {
  use_level(spdlog::level::warn);
  ManualClock clock;
  std::FILE* bar = std::tmpfile();
  for (const bool terminal : {false, true}) {
    ProgressReporter progress("sizes", 40, "RVEs", bar);
    progress.set_terminal(terminal);
    progress.set_clock(clock.function());
    for (int k = 1; k <= 40; ++k) {
      clock.now += std::chrono::milliseconds(250);
      progress.update(k);
    }
    progress.finish();
  }
  EXPECT_EQ(text_.str(), "");
  EXPECT_EQ(std::ftell(bar), 0L);  // no bar drawn either
  std::fclose(bar);
}

TEST_F(ProgressLog, ATerminalBarGivesWayToAFinalLogLine) {
  use_level(spdlog::level::info);
  ManualClock clock;
  std::FILE* bar = std::tmpfile();
  ProgressReporter progress("steps", 4, "steps", bar);
  progress.set_terminal(true);
  progress.set_clock(clock.function());
  for (int k = 1; k <= 4; ++k) {
    clock.now += std::chrono::milliseconds(300);
    progress.update(k);
  }
  EXPECT_EQ(progress.reports(), 4);  // a redraw every 200 ms at most
  EXPECT_EQ(lines(), 0);
  progress.finish();
  EXPECT_EQ(lines(), 1);
  EXPECT_NE(text_.str().find("steps: 4/4 steps (100%)"), std::string::npos) << text_.str();
  std::rewind(bar);
  char buffer[512] = {};
  const std::size_t read = std::fread(buffer, 1, sizeof buffer - 1, bar);
  EXPECT_NE(std::string(buffer, read).find("[##############################] 4/4"), std::string::npos);
  std::fclose(bar);
}

}  // namespace
}  // namespace polargrain
