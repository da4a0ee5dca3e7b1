#include "dem/solvers/solver_settings.hpp"

#include <cmath>

namespace polargrain::dem {

QuasiStaticOptions read_quasi_static_options(const ConfigNode& node) {
  QuasiStaticOptions o;
  o.tolerance = node.number_or("tolerance", o.tolerance, Positive);
  o.max_iterations = static_cast<int>(node.integer_or("max_iterations", o.max_iterations, NumberRange{.at_least = 1}));
  o.max_line_search = static_cast<int>(node.integer_or("max_line_search", o.max_line_search, NonNegative));
  o.dense_limit = static_cast<std::size_t>(
      node.integer_or("dense_limit", static_cast<long long>(o.dense_limit), NonNegative));
  return o;
}

ExplicitOptions read_explicit_options(const ConfigNode& node) {
  ExplicitOptions o;
  o.local_damping = node.number_or("local_damping", o.local_damping, NumberRange{.at_least = 0.0, .less_than = 1.0});
  o.time_step = node.number_or("time_step", o.time_step, NonNegative);
  o.time_step_safety = node.number_or("time_step_safety", o.time_step_safety,
                                      NumberRange{.greater_than = 0.0, .at_most = 1.0});
  o.density_scaling = node.boolean_or("density_scaling", o.density_scaling);
  o.skin = node.number_or("skin", o.skin, NonNegative);
  o.unbalanced_tolerance = node.number_or("unbalanced_tolerance", o.unbalanced_tolerance, Positive);
  o.max_steps = static_cast<std::size_t>(
      node.integer_or("max_steps", static_cast<long long>(o.max_steps), NumberRange{.at_least = 1}));
  o.check_interval = static_cast<std::size_t>(
      node.integer_or("check_interval", static_cast<long long>(o.check_interval), NumberRange{.at_least = 1}));
  return o;
}

AdaptiveOptions read_adaptive_options(const ConfigNode& node) {
  AdaptiveOptions o;
  const auto cuts = node.integer_or("max_cuts", 3, NumberRange{.at_least = 0, .at_most = 30});
  o.min_fraction = std::ldexp(1.0, -static_cast<int>(cuts));
  o.relaxation.max_steps = static_cast<std::size_t>(
      node.integer_or("relaxation_steps", 20000, NumberRange{.at_least = 1}));
  return o;
}

nlohmann::json to_json(const QuasiStaticOptions& o) {
  return {{"tolerance", o.tolerance},
          {"max_iterations", o.max_iterations},
          {"max_line_search", o.max_line_search},
          {"dense_limit", o.dense_limit}};
}

nlohmann::json to_json(const ExplicitOptions& o) {
  return {{"local_damping", o.local_damping},
          {"time_step", o.time_step},
          {"time_step_safety", o.time_step_safety},
          {"density_scaling", o.density_scaling},
          {"skin", o.skin},
          {"unbalanced_tolerance", o.unbalanced_tolerance},
          {"max_steps", o.max_steps},
          {"check_interval", o.check_interval}};
}

nlohmann::json to_json(const AdaptiveOptions& o) {
  return {{"min_fraction", o.min_fraction}, {"relaxation", to_json(o.relaxation)}, {"polish", o.polish}};
}

}  // namespace polargrain::dem
