// rve_generator CONFIG.json [--set KEY=VALUE]... [--vtk DIR] : writes the RVE file named by
// "output" and, with --vtk, each RVE's grains and contacts for ParaView/OVITO
// (DIR/<key12>_grains.vtp, DIR/<key12>_contacts.vtp; rve_generator/rve_vtk.hpp).
#include <CLI/CLI.hpp>

#include <filesystem>

#include "core/command_line.hpp"
#include "core/config.hpp"
#include "core/config_tooling.hpp"
#include "core/log.hpp"
#include "core/run_record.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve_file.hpp"
#include "rve_generator/rve_vtk.hpp"

namespace {

// Where the --schema probe starts (core/config_schema.hpp): a valid contact law, which the
// generator validates as a whole, so the probe gets past it to the packing.
const char* const schema_seed = R"({
  "output": "rves.h5",
  "packing": {"type": "square_lattice", "radius": 0.05, "count": [5, 5]},
  "material": {"law": "cohesive_bond", "interaction_radius_factor": 1.5, "kn": 4.0e9, "ks": 4.0e8,
               "tensile_strength": 1.0e9, "shear_cohesion": 1.0e9, "friction": 0.5}
})";

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Generates disc-packing RVEs (lattices, random polydisperse) into an HDF5 file"};
  polargrain::ConfigArguments arguments;
  polargrain::add_config_arguments(app, arguments);
  std::string vtk_dir;
  app.add_option("--vtk", vtk_dir,
                 "also write each RVE's grains and contacts as VTK PolyData (DIR/<key12>_grains.vtp, "
                 "DIR/<key12>_contacts.vtp) for ParaView and OVITO");
  polargrain::add_config_tooling(
      app, arguments, [](const polargrain::ConfigDocument& d) { polargrain::rve_generator::plan_generation(d); },
      "rve_generator configuration", "rve_generator", nlohmann::json::parse(schema_seed));
  return polargrain::guarded_main("rve_generator", app, argc, argv, [&] {
    polargrain::log::set_level(arguments.log_level);
    const auto document = polargrain::load_config(arguments.config_path, arguments.overrides);
    // Everything is generated and validated before the file is touched.
    const auto run = polargrain::rve_generator::generate_rves(document);
    polargrain::rve_generator::write_rve_file(run.output, run.rves, polargrain::run_record(document.resolved()));
    polargrain::log::info("wrote {} RVE(s) to {}", run.rves.size(), run.output.string());
    if (!vtk_dir.empty()) {
      std::filesystem::create_directories(vtk_dir);
      for (const auto& rve : run.rves) {
        // The generated packing as the DEM takes it: driven outer layer, nothing applied yet.
        const auto [grains, contacts] =
            polargrain::rve_generator::write_rve_vtk(std::filesystem::path(vtk_dir) / rve.key.substr(0, 12), rve);
        polargrain::log::info("wrote {} and {}", grains.string(), contacts.string());
      }
    }
    return 0;
  });
}
