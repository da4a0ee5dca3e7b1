// fem_driver CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL] [--restart DIR] [--stop-after-step N] [--help]
// mpirun -n P fem_driver CONFIG.json ...  (the live model's Gauss points split over P ranks)
// fem_driver compare CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL]
// fem_driver study CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL]
// fem_driver dns CONFIG.json [--set KEY=VALUE]... [--log-level LEVEL]
// Micropolar Q4 finite elements (docs/fem_driver.md; the contract of docs/fem/outputs_restart_mpi.md §2).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <optional>
#include <string>

#include "core/command_line.hpp"
#include "core/config.hpp"
#include "core/config_tooling.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/mpi_session.hpp"
#include "fem_driver/compare/compare.hpp"
#include "fem_driver/dns/dns_run.hpp"
#include "fem_driver/run/fem_config.hpp"
#include "fem_driver/run/fem_run.hpp"
#include "fem_driver/study/campaign_filler.hpp"
#include "fem_driver/study/study.hpp"
#include "fem_driver/study/study_config.hpp"

namespace {

// Where the --schema probe of a run config starts (core/config_schema.hpp): a valid run, so
// that the probe gets past the material (which its model validates as a whole) to the mesh,
// loads, solver and outputs; and a live-DEM material whose RVE is generated from a config.
const char* const run_schema_seeds = R"([
  {"material": {"model": "micropolar_elastic", "lambda": 2.0e9, "mu": 1.9e9, "kappa": 6.8e8, "gamma": 1.2e7},
   "mesh": {"generator": "plate_with_hole", "half_width": 0.5, "hole_radius": 0.05, "n_radial": 4,
            "n_circumferential": 8},
   "boundary_conditions": {"left": {"u1": 0.0}},
   "loading": {"traction": {"right": [1.0e6, 0.0]}, "couple_traction": {"right": 0.0}},
   "output": {"dir": "output"}},
  {"material": {"model": "dem", "rve": {"generator": "rve.json"}},
   "mesh": {"generator": "rectangle", "width": 1.0, "height": 1.0},
   "output": {"dir": "output"}}
])";

// fem_driver compare: a valid comparison of one given mode (the run's keys are read by each
// mode's run config), and a mode named by a string (derived from compare.rve).
const char* const compare_schema_seeds = R"([
  {"compare": {"modes": [{"label": "elastic", "material": {"model": "micropolar_elastic", "lambda": 2.0e9,
                                                            "mu": 1.9e9, "kappa": 6.8e8, "gamma": 1.2e7}}]},
   "mesh": {"generator": "plate_with_hole", "half_width": 0.5, "hole_radius": 0.05, "n_radial": 4,
            "n_circumferential": 8},
   "boundary_conditions": {"left": {"u1": 0.0}},
   "loading": {"traction": {"right": [1.0e6, 0.0]}, "couple_traction": {"right": 0.0}},
   "output": {"dir": "output"}},
  {"compare": {"modes": ["dem"], "rve": {"generator": "rve.json"}}, "output": {"dir": "output"}}
])";

// The files the study's and the DNS's seeds name (written into the probe's folder): their
// readers load them before reading on. Their own keys are their tools' schemas.
const char* const probe_rve_generator = R"({
  "output": "rves.h5",
  "packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
  "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4.0e9, "ks": 4.0e8,
               "tensile_strength": 1.0e9, "shear_cohesion": 1.0e9, "friction": 0.5}
})";
const char* const probe_campaign = R"({
  "name": "probe", "database": "database", "rves": [{"generator": "rve.json"}],
  "jobs": [{"type": "perturbation", "delta": 1e-6, "sweep": {"boundary": ["relaxed", "affine", "periodic"]}}]
})";
const char* const probe_size_study = R"({
  "output": "table1.json", "boundaries": ["relaxed"], "lattice": {"config": "rve.json", "sizes": [5]}
})";

// fem_driver study: valid studies over those files, their problem a valid hole problem: one
// with the problem's own mesh, one with the study's `meshes` (the two exclude each other) and
// the optional plot script of the probes.
const char* const study_schema_seed = R"([{
  "output": {"dir": "output"}, "generator": "rve.json", "campaign": "campaign.json",
  "boundaries": ["relaxed", "affine"], "modes": ["dem", "database_full", "database_isotropic"],
  "problem": {"mesh": {"generator": "plate_with_hole", "half_width": 0.5, "hole_radius": 0.05, "n_radial": 4,
                       "n_circumferential": 8, "allow_coarse_hole": true, "allow_thin_ligament": true},
              "boundary_conditions": {"left": {"u1": 0.0, "theta3": 0.0}, "bottom": {"u2": 0.0, "theta3": 0.0}},
              "loading": {"traction": {"right": [1.0e6, 0.0]}}},
  "table1_readings": "size_study.json",
  "plot": {"script": "plot.py"}
}, {
  "output": {"dir": "output"}, "generator": "rve.json", "campaign": "campaign.json",
  "boundaries": ["periodic"], "modes": ["dns", "database_full"],
  "meshes": {"circular": {"generator": "plate_with_hole", "half_width": 0.5, "hole_radius": 0.05, "n_radial": 4,
                          "n_circumferential": 8, "allow_coarse_hole": true, "allow_thin_ligament": true}},
  "problem": {"boundary_conditions": {"left": {"u1": 0.0, "theta3": 0.0}, "bottom": {"u2": 0.0, "theta3": 0.0}},
              "loading": {"traction": {"right": [1.0e6, 0.0]}}},
  "plot": {"script": "plot.py", "probes_script": "plot.py"}
}])";

// fem_driver dns: a lattice specimen of that generator config, with a window and a section
// whose positions pass the reader's checks between keys; linear under a traction, and under
// load steps with the loaded edge's displacement (traction and displacement exclude each other).
const char* const dns_schema_seed = R"([{
  "specimen": {"rve_generator": "rve.json", "half_width": 0.5, "hole_radius": 0.05},
  "traction": 1.0e6, "section_widths": [0.1],
  "windows": [{"point": [0.0, 0.1], "radius": 0.05}],
  "sections": [{"name": "ligament", "from": 0.05, "to": 0.5}],
  "output": {"dir": "output"}
}, {
  "specimen": {"rve_generator": "rve.json", "half_width": 0.5, "hole_radius": 0.05},
  "displacement": 1.0e-3, "loading": {"steps": 2}, "solver": {"tolerance": 1e-9},
  "section_widths": [0.1],
  "output": {"dir": "output", "every": 1}
}])";

const polargrain::ProbeFiles& study_probe_files() {
  static const polargrain::ProbeFiles files = {{"rve.json", probe_rve_generator},
                                               {"campaign.json", probe_campaign},
                                               {"size_study.json", probe_size_study},
                                               {"plot.py", "# the probe's plot script: never run\n"}};
  return files;
}

// The first word names a subcommand when it cannot be a config path: no such file, no
// folder separator and no extension. Without this check `fem_driver run x.json` would be
// read as CONFIG = "run" plus an extra argument, a confusing message.
bool is_unknown_subcommand(const std::string& word) {
  return word != "compare" && word != "study" && word != "dns" && !word.empty() && word[0] != '-' &&
         word.find('/') == std::string::npos && word.find('.') == std::string::npos && !std::filesystem::exists(word);
}

/// The command line: CONFIG and the options of a run, and the compare and study subcommands
/// with their own CONFIG. The options write into the members, so it stays where it is built.
struct FemDriverCommandLine {
  CLI::App app{"fem_driver: micropolar (Cosserat) Q4 finite elements; writes summary.json, "
               "VTU/PVD and results.h5 into output.dir. `fem_driver compare CONFIG` solves one problem "
               "with several constitutive modes and writes report.json and report.md"};
  polargrain::ConfigArguments arguments;
  polargrain::fem_driver::RunControl control;
  CLI::App* compare = nullptr;
  polargrain::ConfigArguments compare_arguments;
  CLI::App* study = nullptr;
  polargrain::ConfigArguments study_arguments;
  CLI::App* dns = nullptr;
  polargrain::ConfigArguments dns_arguments;

  FemDriverCommandLine() {
    polargrain::add_config_arguments(app, arguments, polargrain::ConfigPresence::optional);
    polargrain::add_config_tooling(
        app, arguments, [](const polargrain::ConfigDocument& d) { polargrain::fem_driver::parse_fem_config(d); },
        "fem_driver run configuration", "fem_driver", nlohmann::json::parse(run_schema_seeds));
    control.run_campaign = &polargrain::fem_driver::fill_database_from_campaign;
    app.add_option("--restart", control.restart,
                   "continue the run of CONFIG from the newest checkpoint in DIR (its output.dir or a checkpoints "
                   "folder); the config must be the one that wrote it (output keys aside)");
    app.add_option("--stop-after-step", control.stop_after_step,
                   "write a checkpoint after step N and stop (continue with --restart)")
        ->check(CLI::Range(1, 100000000));
    compare = app.add_subcommand(
        "compare", "run the modes of CONFIG's `compare` key on one problem; writes <output.dir>/report.json, "
                   "report.md and each mode's outputs in <output.dir>/<label>/");
    polargrain::add_config_arguments(*compare, compare_arguments);
    polargrain::add_config_tooling(
        *compare, compare_arguments,
        [](const polargrain::ConfigDocument& d) {
          for (const auto& mode : polargrain::fem_driver::comparison_modes(d))
            if (!mode.dns) polargrain::fem_driver::parse_fem_config(mode.document);  // a DNS has its own config
        },
        "fem_driver compare configuration", "fem_driver compare", nlohmann::json::parse(compare_schema_seeds));
    study = app.add_subcommand(
        "study", "the paper's Table 1 and Fig. 6 from one config: generate and identify the RVEs, solve the hole "
                 "problem per RVE in every mode; writes table1.md, kc_vs_rl.csv/.png and report.md into output.dir");
    polargrain::add_config_arguments(*study, study_arguments);
    polargrain::add_config_tooling(
        *study, study_arguments,
        [](const polargrain::ConfigDocument& d) { (void)polargrain::fem_driver::parse_study_config(d); },
        "fem_driver study configuration", "fem_driver study", nlohmann::json::parse(study_schema_seed),
        study_probe_files());
    dns = app.add_subcommand("dns", "the plate with a hole grain by grain (docs/fem/dns.md): writes summary.json and "
                                    "grains.vtu into output.dir");
    polargrain::add_config_arguments(*dns, dns_arguments);
    polargrain::add_config_tooling(
        *dns, dns_arguments,
        [](const polargrain::ConfigDocument& d) {
          (void)polargrain::fem_driver::run_dns(d, polargrain::fem_driver::DnsExtent::read_config);
        },
        "fem_driver dns configuration", "fem_driver dns", nlohmann::json::parse(dns_schema_seed),
        {{"rve.json", probe_rve_generator}});
    app.require_subcommand(0, 1);
  }
};

/// `fem_driver compare CONFIG`: runs the comparison and prints each mode's Kc.
int run_compare_command(const polargrain::ConfigArguments& arguments, const polargrain::MpiSession& mpi) {
  if (mpi.context().size > 1) throw polargrain::Error("fem_driver compare runs on one rank (not under mpirun -n > 1)");
  polargrain::log::set_level(arguments.log_level);
  const auto doc = polargrain::load_config(arguments.config_path, arguments.overrides);
  const auto report = polargrain::fem_driver::run_comparison(doc, &polargrain::fem_driver::fill_database_from_campaign);
  std::printf("report: %s/report.json\n", doc.resolved()["output"]["dir"].get<std::string>().c_str());
  for (const auto& label : report["order"]) {
    const auto& kc = report["modes"][label.get<std::string>()]["Kc"];
    if (kc.is_number()) std::printf("%-20s Kc = %.6f\n", label.get<std::string>().c_str(), kc.get<double>());
    const auto& modulus = report["modes"][label.get<std::string>()].value("apparent_modulus", nlohmann::json());
    if (modulus.is_number())  // the DNS: no Kc, its probes in report.md
      std::printf("%-20s DNS, apparent modulus = %.6g Pa\n", label.get<std::string>().c_str(), modulus.get<double>());
  }
  return 0;
}

/// `fem_driver study CONFIG`: runs the study and prints where its report and plot are.
int run_study_command(const polargrain::ConfigArguments& arguments, const polargrain::MpiSession& mpi) {
  if (mpi.context().size > 1) throw polargrain::Error("fem_driver study runs on one rank (not under mpirun -n > 1)");
  polargrain::log::set_level(arguments.log_level);
  const auto result = polargrain::fem_driver::run_study(
      polargrain::load_config(arguments.config_path, arguments.overrides));
  const std::filesystem::path dir = result.config.output_dir;
  std::printf("report: %s\nplot:   %s\n", (dir / "report.md").string().c_str(),
              (dir / "kc_vs_rl.png").string().c_str());
  return 0;
}

/// `fem_driver dns CONFIG`: the direct simulation; prints its apparent modulus and Kc probes.
int run_dns_command(const polargrain::ConfigArguments& arguments, const polargrain::MpiSession& mpi) {
  if (mpi.context().size > 1) throw polargrain::Error("fem_driver dns runs on one rank (not under mpirun -n > 1)");
  polargrain::log::set_level(arguments.log_level);
  const auto result = polargrain::fem_driver::run_dns(
      polargrain::load_config(arguments.config_path, arguments.overrides));
  const auto& summary = result.summary;
  if (summary.contains("steps")) {  // load steps (docs/fem/dns.md §5): the curve's landmarks
    std::printf("%zu grains, %zu steps%s: peak edge stress %.6g Pa at edge u %.6g m (summary: %s/summary.json)\n",
                summary["grains"].get<std::size_t>(), summary["steps"].size(),
                summary["completed"].get<bool>() ? "" : " (stopped early)", summary["peak"]["edge_stress"].get<double>(),
                summary["peak"]["edge_displacement"].get<double>(), result.output_dir.string().c_str());
    if (summary.contains("first_break")) {
      const auto& last_intact = summary["first_break"]["last_intact"];
      std::printf("first break: edge u in (%.6g, %.6g] m\n",
                  last_intact.is_null() ? 0.0 : last_intact["edge_displacement"].get<double>(),
                  summary["first_break"]["step"]["edge_displacement"].get<double>());
    }
    return 0;
  }
  std::printf("%zu grains: apparent modulus %.6g Pa (summary: %s/summary.json)\n",
              result.summary["grains"].get<std::size_t>(), result.summary["apparent_modulus"].get<double>(),
              result.output_dir.string().c_str());
  for (const auto& section : result.summary["sections"])
    std::printf("Kc over %.4g m above the hole = %.6f\n", section["width"].get<double>(), section["Kc"].get<double>());
  return 0;
}

/// `fem_driver CONFIG`: runs the problem on every rank; rank 0 prints Kc, or where a run
/// stopped after a step continues.
int run_fem_command(const polargrain::ConfigArguments& arguments, const polargrain::fem_driver::RunControl& control,
                    const polargrain::MpiSession& mpi) {
  if (arguments.config_path.empty())
    throw polargrain::Error("CONFIG is required (fem_driver CONFIG or fem_driver compare CONFIG; see --help)");
  const int rank = mpi.context().rank;
  // One rank reports; the others only warn.
  polargrain::log::set_level(rank == 0 ? arguments.log_level : std::string("warn"));
  const auto doc = polargrain::load_config(arguments.config_path, arguments.overrides);
  const auto summary = polargrain::fem_driver::run_fem(doc, control);
  if (rank != 0) return 0;
  if (summary.contains("stopped_after_step")) {
    std::printf("stopped after step %d (checkpoint %s); continue with the same arguments and --restart %s\n",
                summary["stopped_after_step"].get<int>(),
                summary["checkpoints"].value("last", std::string("?")).c_str(),
                doc.resolved()["output"]["dir"].get<std::string>().c_str());
    return 0;
  }
  if (summary["Kc"].is_number())
    std::printf("Kc = %.6f  (summary: %s/summary.json)\n", summary["Kc"].get<double>(),
                doc.resolved()["output"]["dir"].get<std::string>().c_str());
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1 && is_unknown_subcommand(argv[1])) {
    std::fprintf(stderr,
                 "fem_driver: error: unknown subcommand '%s' (expected compare, study, dns, or a CONFIG path)\n",
                 argv[1]);
    return 1;
  }
  FemDriverCommandLine cli;

  // Under mpirun every rank runs the driver (fem_driver/coupling/gauss_point_partition.hpp).
  std::optional<polargrain::MpiSession> mpi;
  try {
    mpi.emplace(&argc, &argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fem_driver: error: %s\n", e.what());
    return 1;
  }
  const int status = polargrain::guarded_main("fem_driver", cli.app, argc, argv, [&] {
    if (cli.compare->parsed()) return run_compare_command(cli.compare_arguments, *mpi);
    if (cli.study->parsed()) return run_study_command(cli.study_arguments, *mpi);
    if (cli.dns->parsed()) return run_dns_command(cli.dns_arguments, *mpi);
    return run_fem_command(cli.arguments, cli.control, *mpi);
  });
  // An error on one rank would leave the others waiting for it.
  if (status != 0 && mpi->context().size > 1) mpi->abort(status);
  return status;
}
