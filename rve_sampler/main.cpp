// rve_sampler CAMPAIGN.json [--set KEY=VALUE]... [--threads N] [--no-progress] [--vtk DIR]:
// runs the campaign's jobs into its database and writes <database>/summary.json
// (docs/rve_sampler.md); --vtk DIR also writes the path jobs' RVEs for ParaView. Under
// `mpirun -n P` the jobs are spread over the ranks.
#include <CLI/CLI.hpp>

#include <filesystem>
#include <string>

#include "core/command_line.hpp"
#include "core/config.hpp"
#include "core/config_tooling.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "rve_sampler/campaign.hpp"
#include "rve_sampler/campaign_runner.hpp"
#include "rve_sampler/mpi_queue.hpp"

int main(int argc, char** argv) {
  CLI::App app{"Runs RVE identification and loading-path campaigns into an RVE response database"};
  polargrain::ConfigArguments arguments;
  polargrain::add_config_arguments(app, arguments);
  polargrain::add_config_tooling(
      app, arguments, [](const polargrain::ConfigDocument& d) { polargrain::rve_sampler::plan_campaign(d); },
      "rve_sampler campaign configuration", "rve_sampler");
  int threads = 0;
  bool no_progress = false;
  app.add_option("--threads", threads, "compute threads per rank (default: the campaign's \"threads\", else 1)")
      ->check(CLI::Range(1, 1024));
  app.add_flag("--no-progress", no_progress, "no progress lines");
  std::string vtk_dir;
  app.add_option("--vtk", vtk_dir,
                 "also write the RVE of every path job this run computes, at the reference and after each "
                 "increment, as VTK PolyData (DIR/<job key12>/step_NNNN_{grains,contacts}.vtp + grains.pvd, "
                 "contacts.pvd) for ParaView and OVITO");
  bool retry_failed = false;
  app.add_flag("--retry-failed", retry_failed, "run jobs stored as failed again (default: reuse them)");
  try {
    polargrain::MpiSession mpi(&argc, &argv);
    const int status = polargrain::guarded_main("rve_sampler", app, argc, argv, [&] {
      const auto context = mpi.context();
      // One rank reports; the others only warn.
      polargrain::log::set_level(context.rank == 0 ? arguments.log_level : std::string("warn"));
      const auto document = polargrain::load_config(arguments.config_path, arguments.overrides);
      auto campaign = polargrain::rve_sampler::load_campaign(document);
      campaign.vtk_dir = vtk_dir;
      if (!vtk_dir.empty()) {
        std::error_code ec;
        std::filesystem::create_directories(vtk_dir, ec);
        if (ec || !std::filesystem::is_directory(vtk_dir))
          throw polargrain::Error("--vtk " + vtk_dir + ": cannot create the folder" +
                                  (ec ? " (" + ec.message() + ")" : std::string(" (a file is in its place)")));
      }
      polargrain::rve_sampler::RunOptions options;
      options.threads = threads > 0 ? threads : campaign.threads;
      options.progress = !no_progress && context.rank == 0;
      options.retry_failed = retry_failed;
      const auto summary = polargrain::rve_sampler::run_campaign(campaign, options);
      if (context.rank == 0) {
        polargrain::log::info("{} jobs: {} run, {} reused, {} failed in {:.3f} s; summary in {}", summary.jobs_total,
                              summary.jobs_run, summary.jobs_reused, summary.jobs_failed, summary.wall_seconds,
                              (campaign.database / "summary.json").string());
        if (summary.jobs_failed > 0)
          polargrain::log::warn("{} job(s) failed (recorded with their reasons; --retry-failed runs them again)",
                                summary.jobs_failed);
      }
      return 0;
    });
    // An error on one rank would leave the others waiting for it.
    if (status != 0 && mpi.context().size > 1) mpi.abort(status);
    return status;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rve_sampler: error: %s\n", e.what());
    return 1;
  }
}
