// The DNS reports its stages (specimen, assembly, factorization, solve) as info lines of the
// log, and nothing under --log-level warn (docs/fem/dns.md §3).
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <memory>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <sstream>
#include <unistd.h>

#include "core/config.hpp"
#include "fem_driver/dns/dns_run.hpp"

namespace polargrain::fem_driver {
namespace {

// Runs a quarter plate of a 5 x 5 lattice with the log at `level` into a string; returns the log.
std::string dns_log_at(spdlog::level::level_enum level, const std::filesystem::path& dir) {
  std::ostringstream text;
  const auto previous = spdlog::default_logger();
  auto sink = std::make_shared<spdlog::sinks::ostream_sink_mt>(text);
  sink->set_pattern("[%l] %v");
  auto logger = std::make_shared<spdlog::logger>("dns_progress_test", sink);
  logger->set_level(level);
  spdlog::set_default_logger(logger);
  try {
    (void)run_dns(load_config(dir / "dns.json"));
  } catch (...) {
    spdlog::set_default_logger(previous);
    throw;
  }
  spdlog::set_default_logger(previous);
  return text.str();
}

TEST(DnsProgress, EveryStageIsAnInfoLineAndNoneUnderWarn) {
  const auto dir = std::filesystem::temp_directory_path() / ("polargrain_dns_progress_" + std::to_string(getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / "lattice.json") << R"({"packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
    "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4e9, "ks": 4e8,
                 "tensile_strength": 1e9, "shear_cohesion": 1e9, "friction": 0.5}})";
  std::ofstream(dir / "dns.json") << R"({"specimen": {"rve_generator": "lattice.json", "half_width": 0.5,
    "hole_radius": 0.1}, "traction": 1e6, "output": {"dir": ")" + (dir / "out").string() + R"("}})";
  const std::string info = dns_log_at(spdlog::level::info, dir);
  for (const char* stage : {" bonds (built in", "[info] dns: assembled K of", "[info] dns: factored K in",
                            "[info] dns: solved in"})
    EXPECT_NE(info.find(stage), std::string::npos) << stage << " missing from:\n" << info;
  EXPECT_EQ(dns_log_at(spdlog::level::warn, dir), "");
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace polargrain::fem_driver
