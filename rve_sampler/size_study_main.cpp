// rve_size_study CONFIG.json [--set KEY=VALUE]... : the RVE-size study of
// docs/identification.md §5. Identifies n x n square arrays (the material and radius of a
// lattice generator config, count replaced by n) and random packings (a random generator
// config, n_grains replaced), under each boundary mode, and writes one row per RVE and mode
// to "output" (JSON) and a table to stdout.
#include <spdlog/fmt/fmt.h>

#include <CLI/CLI.hpp>
#include <chrono>
#include <filesystem>
#include <string_view>

#include "core/atomic_file.hpp"
#include "core/command_line.hpp"
#include "core/config.hpp"
#include "core/config_tooling.hpp"
#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress_reporter.hpp"
#include "core/run_record.hpp"
#include "core/wall_clock.hpp"
#include "rve_generator/generator.hpp"
#include "rve_sampler/identification.hpp"

namespace {

using namespace polargrain;

struct Variant {
  std::string label;
  rve_generator::Rve rve;
  double generation_seconds = 0.0;
};

/// The generator config at `path` with `key` of its packing replaced, as one RVE.
Variant generate(const std::filesystem::path& path, const std::string& label,
                 const std::function<void(nlohmann::json&)>& edit) {
  nlohmann::json json = load_config(path).resolved();
  edit(json["packing"]);
  json.erase("sweep");
  json.erase("scaling");
  const auto start = std::chrono::steady_clock::now();
  auto run = rve_generator::generate_rves(ConfigDocument(path.string() + " (" + label + ")", json));
  return Variant{label, std::move(run.rves.at(0)), seconds_since(start)};
}

nlohmann::json row(const Variant& v, const rve_sampler::Identification& id, double seconds) {
  const auto& s = v.rve.statistics;
  nlohmann::json r = {{"rve", v.label},
                      {"packing", v.rve.packing_type},
                      {"n_particles", s.n_particles},
                      {"n_boundary", s.n_boundary},
                      {"mean_radius", s.mean_radius},
                      {"width_over_R", std::sqrt(v.rve.volume) / s.mean_radius},
                      {"generation_seconds", v.generation_seconds},
                      {"identification_seconds", seconds}};
  r.update(id.to_json());
  return r;
}

std::string cell(const nlohmann::json& v, const char* format) {
  return v.is_number() ? fmt::format(fmt::runtime(format), v.get<double>()) : std::string("-");
}

void print_table(const nlohmann::json& rows) {
  fmt::print(
      "{:<14} {:>6} {:>8} {:>10} {:>13} {:>8} {:>10} {:>10} {:>10} {:>10} {:>7} {:>7} {:>7} {:>7} {:>9} {:>9} {:>7}\n",
      "rve", "N_p", "mode", "mu_form", "map", "W/R", "lambda", "mu", "kappa", "gamma", "nu", "N", "l/R", "A_cub",
      "res_iso", "res_cub", "t[s]");
  for (const auto& r : rows) {
    if (!r.at("converged").get<bool>()) {
      fmt::print("{:<14} {:>6} {:>8} not converged: {}\n", r.at("rve").get<std::string>(),
                 r.at("n_particles").get<long long>(), r.at("boundary").get<std::string>(),
                 r.at("reason").get<std::string>());
      continue;
    }
    const auto& iso = r.at("isotropic");
    fmt::print("{:<14} {:>6} {:>8} {:>10} {:>13} {:>8.2f} {:>10} {:>10} {:>10} {:>10} {:>7} {:>7} {:>7} {:>7} {:>9} "
               "{:>9} {:>7.2f}\n",
               r.at("rve").get<std::string>(), r.at("n_particles").get<long long>(),
               r.at("boundary").get<std::string>(), r.at("couple_stress_form").get<std::string>(),
               r.at("curvature_map").get<std::string>(), r.at("width_over_R").get<double>(),
               cell(iso.at("lambda"), "{:.4g}"), cell(iso.at("mu"), "{:.4g}"), cell(iso.at("kappa"), "{:.4g}"),
               cell(iso.at("gamma"), "{:.4g}"), cell(iso.at("nu"), "{:.4f}"), cell(iso.at("N"), "{:.4f}"),
               cell(iso.at("l_over_R"), "{:.3f}"), cell(r.at("cubic").at("anisotropy_ratio"), "{:.3f}"),
               cell(iso.at("fit_residual"), "{:.3e}"), cell(r.at("cubic").at("fit_residual"), "{:.3e}"),
               r.at("identification_seconds").get<double>());
  }
}

/// What a size study's config asks for: every key read and validated, nothing generated.
struct SizeStudyPlan {
  std::filesystem::path output;
  rve_sampler::IdentificationSweep sweep;
  std::filesystem::path lattice_config;  ///< empty: no lattices
  std::vector<long long> lattice_sizes;
  std::filesystem::path random_config;  ///< empty: no random packings
  std::vector<long long> random_counts;
};

/// The study's reader (what --schema and --dump-config probe); the generator configs it names
/// are read when their RVEs are generated.
SizeStudyPlan read_size_study(const ConfigDocument& document) {
  const ConfigNode root = document.root();
  const std::filesystem::path base = std::filesystem::path(document.file()).parent_path();
  SizeStudyPlan plan;
  plan.output = root.string("output");
  plan.sweep = rve_sampler::read_identification_sweep(root);
  if (const auto lattice = root.optional_child("lattice")) {
    plan.lattice_config = base / lattice->string("config");
    const std::vector<ConfigNode> sizes = lattice->array("sizes");
    if (sizes.empty()) lattice->fail("sizes", "must name at least one size (an empty list makes no rows)");
    for (const ConfigNode& size : sizes)
      plan.lattice_sizes.push_back(static_cast<long long>(size.as_number(NumberRange{.at_least = 3})));
  }
  if (const auto random = root.optional_child("random")) {
    plan.random_config = base / random->string("config");
    const std::vector<ConfigNode> counts = random->array("n_grains");
    if (counts.empty()) random->fail("n_grains", "must name at least one count (an empty list makes no rows)");
    for (const ConfigNode& count : counts)
      plan.random_counts.push_back(static_cast<long long>(count.as_number(NumberRange{.at_least = 9})));
  }
  root.require_all_read();
  if (plan.lattice_sizes.empty() && plan.random_counts.empty())
    throw Error(document.file() + ": neither lattice nor random is given: the study would have no rows");
  return plan;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"RVE-size study of the identified micropolar moduli (docs/identification.md)"};
  ConfigArguments arguments;
  add_config_arguments(app, arguments);
  // The probe starts from a study of every list (their entries are parsed as names, which a
  // placeholder is not) and both RVE kinds.
  add_config_tooling(
      app, arguments, [](const ConfigDocument& d) { (void)read_size_study(d); }, "rve_size_study configuration",
      "rve_size_study", nlohmann::json::parse(R"({
        "output": "size_study.json", "boundaries": ["relaxed"], "couple_stress_forms": ["consistent"],
        "curvature_maps": ["second_order"], "lattice": {"config": "lattice.json", "sizes": [5]},
        "random": {"config": "random.json", "n_grains": [100]}})"));
  return guarded_main("rve_size_study", app, argc, argv, [&] {
    log::set_level(arguments.log_level);
    const ConfigDocument document = load_config(arguments.config_path, arguments.overrides);
    const SizeStudyPlan plan = read_size_study(document);

    // Everything is generated (and every generator key validated) before the first identification.
    std::vector<Variant> variants;
    ProgressReporter generation("rve_size_study: generation",
                                static_cast<long long>(plan.lattice_sizes.size() + plan.random_counts.size()), "RVEs");
    for (const long long n : plan.lattice_sizes) {
      variants.push_back(generate(plan.lattice_config, fmt::format("lattice_{}x{}", n, n), [n](nlohmann::json& p) {
        p["count"] = {n, n};
      }));
      generation.update(static_cast<long long>(variants.size()));
    }
    for (const long long n : plan.random_counts) {
      variants.push_back(
          generate(plan.random_config, fmt::format("random_{}", n), [n](nlohmann::json& p) { p["n_grains"] = n; }));
      generation.update(static_cast<long long>(variants.size()));
    }

    nlohmann::json rows = nlohmann::json::array();
    const std::vector<rve_sampler::IdentificationOptions> identifications = plan.sweep.variants();
    ProgressReporter identification("rve_size_study: identification",
                                    static_cast<long long>(variants.size() * identifications.size()), "RVE modes");
    for (const Variant& v : variants)
      for (const rve_sampler::IdentificationOptions& o : identifications) {
        const auto start = std::chrono::steady_clock::now();
        const rve_sampler::Identification id = rve_sampler::identify(v.rve, o);
        rows.push_back(row(v, id, seconds_since(start)));
        log::info("{} {}: {}", v.label, to_string(o.boundary), id.converged ? "done" : id.reason);
        identification.update(static_cast<long long>(rows.size()));
      }
    identification.finish();
    print_table(rows);
    nlohmann::json out = {{"rows", rows}, {"options", plan.sweep.base.to_json()}, {"run", run_record(document.resolved())}};
    out["options"].erase("boundary");
    out["options"].erase("couple_stress_form");
    out["options"].erase("curvature_map");
    // Through a temporary beside it: a failed write (a full disk) keeps the earlier output.
    write_file_atomically(plan.output, out.dump(2) + '\n', /*remove_on_signal=*/true);
    log::info("wrote {} rows to {}", rows.size(), plan.output.string());
    return 0;
  });
}
