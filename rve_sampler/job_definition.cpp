#include "rve_sampler/job_definition.hpp"

#include <array>
#include <cmath>
#include <string_view>

#include "core/content_key.hpp"
#include "core/error.hpp"
#include "database/job_key.hpp"
#include "rve_sampler/path_directions.hpp"

namespace polargrain::rve_sampler {
namespace {

nlohmann::json vector_json(const dem::Vector6& v) {
  nlohmann::json out = nlohmann::json::array();
  for (int i = 0; i < 6; ++i) out.push_back(v[i]);
  return out;
}

dem::Vector6 vector6(const ConfigNode& node, std::string_view key) {
  const auto values = node.numbers(key, 6);
  dem::Vector6 v;
  for (int i = 0; i < 6; ++i) v[i] = values[static_cast<std::size_t>(i)];
  return v;
}

RveBoundary read_boundary(const ConfigNode& node) {
  return parse_rve_boundary(node.choice_or("boundary", "relaxed", rve_boundary_names), node.path_of("boundary"));
}

int read_count(const ConfigNode& node, std::string_view key, long long fallback, long long least) {
  const long long v = node.integer_or(key, fallback, NumberRange{.at_least = static_cast<double>(least)});
  if (v > 1000000) node.fail(key, "is unreasonably large (" + std::to_string(v) + ")");
  return static_cast<int>(v);
}

}  // namespace

std::vector<double> PathJob::load_factors() const {
  std::vector<double> t;
  const double step = 1.0 / increments;
  if (cycles == 0) {
    for (int k = 1; k <= increments; ++k) t.push_back(k * step);
    return t;
  }
  // One cycle: 0 -> 1 -> 0 -> -1 -> 0, increments steps per leg; the factor is computed from
  // the step count (not accumulated) so turning points are exact.
  for (int c = 0; c < cycles; ++c)
    for (int k = 1; k <= 4 * increments; ++k) {
      const int phase = k % (4 * increments);
      double v;
      if (phase <= increments) v = phase * step;
      else if (phase <= 3 * increments) v = (2 * increments - phase) * step;
      else v = (phase - 4 * increments) * step;
      t.push_back(v);
    }
  return t;
}

GeneralizedStrain PathJob::strain_at(double t) const {
  GeneralizedStrain E;
  for (int i = 0; i < 6; ++i) {
    const double scale = i >= 4 ? 1.0 / length : 1.0;
    E.values[dem::in_plane_components[i]] = amplitude * t * direction[i] * scale;
  }
  return E;
}

JobSpec read_job_spec(const ConfigNode& node) {
  static constexpr std::array<std::string_view, 2> types{"perturbation", "paths"};
  JobSpec spec;
  spec.type = node.choice("type", types);
  if (spec.type == "perturbation") {
    PerturbationJob& p = spec.perturbation;
    p.boundary = read_boundary(node);
    p.delta = read_perturbation_delta(node);
    if (node.has("prestrain")) p.prestrain = vector6(node, "prestrain");
    return spec;
  }
  PathJob& path = spec.path;
  path.boundary = read_boundary(node);
  path.amplitude = node.number("amplitude", NumberRange{.greater_than = 0.0, .at_most = 1.0});
  path.increments = read_count(node, "increments", path.increments, 1);
  path.cycles = read_count(node, "cycles", path.cycles, 0);
  static constexpr std::array<std::string_view, 3> methods{"auto", "perturbation", "none"};
  const std::string method = node.choice_or("tangent", "auto", methods);
  path.tangent = method == "auto"           ? TangentMethod::automatic
                 : method == "perturbation" ? TangentMethod::perturbation
                                            : TangentMethod::none;
  if (node.has("length")) {
    path.length = node.number("length", Positive);
    spec.length_given = true;
  }
  if (node.has("directions") == node.has("n_directions"))
    node.fail("directions", "give exactly one of \"directions\" (a list of 6-vectors) or \"n_directions\"");
  if (node.has("n_directions")) {
    spec.directions = halton_directions(read_count(node, "n_directions", 1, 1));
  } else {
    const auto list = node.array("directions");
    if (list.empty()) node.fail("directions", "must list at least one direction");
    for (std::size_t i = 0; i < list.size(); ++i) {
      const nlohmann::json& d = list[i].raw_self();
      const std::string where = node.path_of("directions") + "[" + std::to_string(i) + "]";
      if (!d.is_array() || d.size() != 6)
        throw Error(node.file() + ": " + where +
                    ": must be a 6-vector (gamma11 gamma22 gamma12 gamma21 kappa31 kappa32)");
      dem::Vector6 v;
      for (int k = 0; k < 6; ++k) {
        if (!d[static_cast<std::size_t>(k)].is_number() || !std::isfinite(d[static_cast<std::size_t>(k)].get<double>()))
          throw Error(node.file() + ": " + where + ": entries must be finite numbers");
        v[k] = d[static_cast<std::size_t>(k)].get<double>();
      }
      if (!(v.norm() > 0.0)) throw Error(node.file() + ": " + where + ": must not be the zero vector");
      spec.directions.push_back(v / v.norm());
    }
  }
  return spec;
}

std::vector<JobDefinition> expand(const JobSpec& spec, const rve_generator::Rve& rve) {
  if (spec.type == "perturbation") return {spec.perturbation};
  std::vector<JobDefinition> jobs;
  for (const dem::Vector6& d : spec.directions) {
    PathJob job = spec.path;
    job.direction = d;
    if (!spec.length_given) job.length = rve.statistics.mean_radius;
    if (!(job.length > 0.0)) throw Error("rve " + rve.key + ": mean radius must be > 0 for a path job's kappa scale");
    jobs.push_back(job);
  }
  return jobs;
}

std::string kind_of(const JobDefinition& job) {
  return std::holds_alternative<PerturbationJob>(job) ? "perturbation" : "paths";
}

nlohmann::json normalized_definition(const JobDefinition& job) {
  nlohmann::json j;
  if (const auto* p = std::get_if<PerturbationJob>(&job)) {
    j = {{"type", "perturbation"},
         {"boundary", to_string(p->boundary)},
         {"delta", p->delta},
         {"prestrain", vector_json(p->prestrain)}};
  } else {
    const auto& path = std::get<PathJob>(job);
    j = {{"type", "paths"},
         {"boundary", to_string(path.boundary)},
         {"direction", vector_json(path.direction)},
         {"amplitude", path.amplitude},
         {"length", path.length},
         {"increments", path.increments},
         {"cycles", path.cycles},
         {"tangent", path.tangent == TangentMethod::automatic      ? "auto"
                     : path.tangent == TangentMethod::perturbation ? "perturbation"
                                                                   : "none"}};
  }
  return numbers_as_doubles(j);
}

std::string job_key(const std::string& rve_key, const JobDefinition& job, const dem::QuasiStaticOptions& solver) {
  return database::job_content_key(rve_key, normalized_definition(job), solver);
}

}  // namespace polargrain::rve_sampler
