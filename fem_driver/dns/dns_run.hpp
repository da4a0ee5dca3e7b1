#pragma once
// `fem_driver dns CONFIG` (docs/fem/dns.md §3): the plate with a hole solved grain by grain.
//
//   {"specimen": {"rve_generator": "../rve/cubic_5x5.json",   // its square lattice's law
//                 "radius": 0.01,                             // R (default: the RVE's)
//                 "half_width": 0.5, "hole_radius": 0.05, "quarter": true},
//    "traction": 1e6,                                         // t on the edge x = W [Pa]
//    "section_widths": [0.02, 0.05, 0.1],                     // Kc probes above the hole [m]
//    "windows": [{"point": [0, 0.07], "radius": 0.02, "name": "w", "component": "sigma11"}],
//    "sections": [{"name": "ligament", "x": 0, "from": 0.04, "to": 0.5}],   // named sections
//    "output": {"dir": "output/dns/plate"}}
//
// With load steps the run is nonlinear (docs/fem/dns.md §5, dns/nonlinear_dns.hpp): the
// traction, or "displacement": U [m] of the loaded edge in its place, reached in N steps;
//    "loading": {"steps": 32},
//    "solver": {"tolerance": 1e-9, "max_iterations": 30, "max_cuts": 6, "max_breaks_per_step": 100000},
//    "output": {"dir": ..., "every": 4}    // grains.pvd: grains/step_NNNN.vtu every 4 steps
// summary.json then has the curve ("steps"), "first_break", "peak" and the probes of the last step.
//
// Named sections and windows are also reported under summary.json's "probes" by name, as the
// FEM's section_stress and window_average probes report them ("value", "Kc" = value / t, a
// window's "values" sigma11, sigma22, sigma12, sigma21): a section's x, from and to rounded
// to the nearest cell faces (multiples of 2R; a random packing's as given). `fem_driver
// compare`'s dns mode (fem_driver/compare/dns_mode.hpp) runs this same path.
// The law is the RVE's, scaled to R as rve_generator's "scaling" scales it (kn, ks kept,
// kr by (R / R_rve)^2). Writes summary.json (sizes, apparent modulus, the section probes
// Kc(w) = section stress over [hole top, hole top + w] / t, residual, timings) and
// grains.vtu (every grain's centre, radius, u, theta and grain stress) into output.dir.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "core/config.hpp"

namespace polargrain::fem_driver {

struct DnsRunResult {
  std::filesystem::path output_dir;
  nlohmann::json summary;
};

/// How far run_dns goes: the whole run, or only reading and validating the config (the reader
/// `fem_driver dns --schema` and `--dump-config` probe: every key is read before anything is built).
enum class DnsExtent { run, read_config };

/// With DnsExtent::read_config: returns an empty result after the config is read.
DnsRunResult run_dns(const ConfigDocument& document, DnsExtent extent = DnsExtent::run);

}  // namespace polargrain::fem_driver
