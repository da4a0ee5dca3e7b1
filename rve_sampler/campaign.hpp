#pragma once
// A campaign config (docs/rve_sampler.md §Campaign) resolved into RVEs x jobs with keys.
//
//   ConfigDocument doc = load_config("configs/campaigns/identify_cubic_5x5.json", overrides);
//   Campaign c = load_campaign(doc);   // runs rve_generator for {"generator": ...} entries
//
// Keys: database (directory), rves (list of {"file": PATH} | {"generator": PATH or object,
// "overrides": {dotted.key: value}}), jobs (list of job entries, each optionally with
// "sweep": {dotted.key: [values]} over its own keys), quasi_static (dem solver options),
// threads, name. A job entry may carry its own "quasi_static" keys (over the campaign's). Relative paths are taken from the campaign file's folder. Every job entry
// applies to every RVE; a job written twice (same key) runs once.
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/config.hpp"
#include "dem/solvers/quasi_static_solver.hpp"
#include "rve_generator/generator.hpp"
#include "rve_generator/rve.hpp"
#include "rve_sampler/job_definition.hpp"

namespace polargrain::rve_sampler {

struct CampaignJob {
  std::size_t rve = 0;  ///< index into Campaign::rves
  JobDefinition definition;
  std::string key;
  dem::QuasiStaticOptions solver;  ///< the campaign's, with the job's own "quasi_static" keys
};

struct Campaign {
  std::string name;  ///< "name" key, else the file's stem
  std::filesystem::path database;
  std::vector<rve_generator::Rve> rves;  ///< distinct keys, in order of first appearance
  std::vector<CampaignJob> jobs;         ///< distinct keys, RVE-major, in the order written
  dem::QuasiStaticOptions solver;
  int threads = 1;
  nlohmann::json config;  ///< the resolved campaign config (recorded in the catalog)
  /// `rve_sampler --vtk DIR`: every path job this run computes writes its RVE after each
  /// increment into DIR/<job key12>/ (run_path_job). Not part of the config or the keys.
  std::filesystem::path vtk_dir;
};

/// One entry of "rves" read and validated: an RVE file's RVEs are read at once (reading is
/// cheap), a generator config only validated (with the entry's overrides), not generated.
struct CampaignRveSource {
  std::vector<rve_generator::Rve> rves;
  std::optional<rve_generator::GeneratorPlan> generator;
};

/// A job entry (or one variant of its sweep) with its solver options.
struct CampaignSpec {
  JobSpec spec;
  dem::QuasiStaticOptions solver;
};

/// A campaign read and validated completely -- every key, every referenced file parsed --
/// before anything is generated: a typo costs no packing.
struct CampaignPlan {
  Campaign campaign;  ///< everything but rves and jobs
  std::vector<CampaignSpec> specs;
  std::vector<CampaignRveSource> sources;
};

CampaignPlan plan_campaign(const ConfigDocument& document);
/// The RVEs of the plan generated, and its jobs keyed.
Campaign build_campaign(CampaignPlan plan);
/// plan_campaign, then build_campaign.
Campaign load_campaign(const ConfigDocument& document);

}  // namespace polargrain::rve_sampler
