#pragma once
// Solver options from and to JSON, for configs and content hashes (docs/design.md §3: a job's
// key covers its solver settings).
//
//   ConfigNode node = root.child("quasi_static");      // e.g. {"tolerance": 1e-10}
//   QuasiStaticOptions q = read_quasi_static_options(node);   // defaults for absent keys
//   nlohmann::json recorded = to_json(q);                      // every field, for hashing
// Keys (defaults in the option structs; docs/dem.md §5-6):
//   quasi_static: tolerance, max_iterations, max_line_search, dense_limit
//   explicit:     local_damping, time_step, time_step_safety, density_scaling, skin,
//                 unbalanced_tolerance, max_steps, check_interval
//   adaptive:     max_cuts (halvings of an increment Newton cannot solve, default 3),
//                 relaxation_steps (dynamic-relaxation steps of a sub-increment of the
//                 smallest size, default 20000): bounded work for a point that cannot converge
// Unknown keys are left for the caller's require_all_read() to report.
#include <nlohmann/json.hpp>

#include "core/config.hpp"
#include "dem/solvers/adaptive_quasi_static_solver.hpp"
#include "dem/solvers/explicit_solver.hpp"
#include "dem/solvers/quasi_static_solver.hpp"

namespace polargrain::dem {

QuasiStaticOptions read_quasi_static_options(const ConfigNode& node);
ExplicitOptions read_explicit_options(const ConfigNode& node);
AdaptiveOptions read_adaptive_options(const ConfigNode& node);
nlohmann::json to_json(const QuasiStaticOptions& options);
nlohmann::json to_json(const ExplicitOptions& options);
nlohmann::json to_json(const AdaptiveOptions& options);

}  // namespace polargrain::dem
