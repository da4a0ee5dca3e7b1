#include "rve_generator/random_packing.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numbers>
#include <numeric>
#include <spdlog/fmt/fmt.h>
#include <tuple>
#include <vector>

#include "core/error.hpp"
#include "core/log.hpp"
#include "core/progress_reporter.hpp"
#include "dem/laws/contact_law_registry.hpp"
#include "dem/solvers/explicit_solver.hpp"
#include "rve_generator/memory_estimate.hpp"

namespace polargrain::rve_generator {

RandomPackingSettings read_random_packing_settings(const ConfigNode& packing, const nlohmann::json& material) {
  RandomPackingSettings s;
  std::string prefix = packing.path_of("");
  if (!prefix.empty() && prefix.back() == '.') prefix.pop_back();
  s.where = packing.file() + ": " + prefix;
  s.seed = static_cast<std::uint64_t>(packing.integer("seed", NonNegative));
  if (packing.has("n_grains") == packing.has("size"))
    packing.fail("n_grains", "give exactly one of \"n_grains\" or \"size\" [Lx, Ly]");
  if (packing.has("n_grains")) {
    s.n_grains = packing.integer("n_grains", NumberRange{.at_least = 4});
    s.aspect_ratio = packing.number_or("aspect_ratio", 1.0, Positive);
  } else {
    const auto size = packing.numbers("size", 2, PositiveLength);
    s.size = std::array<double, 2>{size[0], size[1]};
  }
  s.radii = read_grain_size_distribution(packing.child("radii"));
  if (const auto consolidation = packing.optional_child("consolidation")) {
    ConsolidationSettings c;
    c.pressure = consolidation->number("pressure", Positive);
    c.tolerance = consolidation->number_or("tolerance", c.tolerance, NumberRange{.greater_than = 0.0, .less_than = 1.0});
    c.unbalanced_force = consolidation->number_or("unbalanced_force", c.unbalanced_force, Positive);
    c.max_steps = consolidation->integer_or("max_steps", c.max_steps, NumberRange{.at_least = 1});
    const auto law = material.find("law");
    if (law == material.end() || !law->is_string() || law->get<std::string>() != "linear_frictional")
      consolidation->fail("pressure", "needs a non-cohesive material (law \"linear_frictional\"), got " +
                                          (law == material.end() ? std::string("none") : law->dump()));
    c.material = material;
    s.consolidation = c;
  }
  // A consolidated packing may leave the target out: it is then prepared at the
  // consolidation pressure (frictionless, dense) before the material's law takes over.
  if (s.consolidation && !packing.has("target")) {
    s.confining_pressure = s.consolidation->pressure;
  } else {
    const ConfigNode target = packing.child("target");
    if (target.has("porosity") == target.has("confining_pressure"))
      target.fail("porosity", "give exactly one of \"porosity\" or \"confining_pressure\"");
    if (target.has("porosity"))
      s.porosity = target.number("porosity", NumberRange{.greater_than = 0.0, .less_than = 1.0});
    else s.confining_pressure = target.number("confining_pressure", Positive);
  }
  if (s.size && !s.porosity)
    packing.fail("size", "a cell of given size needs target.porosity (with a confining pressure "
                         "the cell size is an outcome: give n_grains)");
  {
    // Grains of the cell of given size: solid area over the area of a grain of the mean
    // radius (an upper bound: the mean area is at least that of the mean radius).
    const double r = mean_radius_of(s.radii);
    const double grains = s.n_grains ? static_cast<double>(*s.n_grains)
                                     : (1.0 - *s.porosity) * (*s.size)[0] * (*s.size)[1] / (std::numbers::pi * r * r);
    require_memory_for(packing, s.n_grains ? "n_grains" : "size", grains, true);
  }
  s.boundary_layer = packing.number_or("boundary_layer", s.boundary_layer, NonNegative);

  CompactionSettings& c = s.compaction;
  const auto compaction = packing.optional_child("compaction");
  const auto material_kn = material.find("kn");
  const bool has_material_kn = material_kn != material.end() && material_kn->is_number();
  if (compaction && compaction->has("kn")) c.kn = compaction->number("kn", Positive);
  else if (has_material_kn && material_kn->get<double>() > 0.0) c.kn = material_kn->get<double>();
  else packing.fail("compaction", "needs kn (the material has no kn to borrow)");
  // Porosity targets start frictional (and lower the friction as needed); pressure targets
  // are compacted frictionless (dense) unless told otherwise.
  c.friction = s.porosity ? 0.5 : 0.0;
  if (compaction) {
    c.friction = compaction->number_or("friction", c.friction, NonNegative);
    c.density = compaction->number_or("density", c.density, Positive);
    c.local_damping = compaction->number_or("local_damping", c.local_damping,
                                            NumberRange{.at_least = 0.0, .less_than = 1.0});
    c.tolerance = compaction->number_or("tolerance", c.tolerance, Positive);
    c.overlap_tolerance = compaction->number_or("overlap_tolerance", c.overlap_tolerance, Positive);
    c.max_steps = compaction->integer_or("max_steps", c.max_steps, NumberRange{.at_least = 1});
  }
  // Servo pressure of the porosity protocol: mean overlaps of about p/kn mean radii and
  // largest ones of about 10 p/kn, i.e. half the overlap tolerance.
  c.servo_pressure = 0.05 * c.overlap_tolerance * c.kn;
  if (compaction) c.servo_pressure = compaction->number_or("servo_pressure", c.servo_pressure, Positive);
  return s;
}

namespace {

using dem::Assembly;
using dem::ExplicitSolver;
using dem::PeriodicBox;

/// Steps between checks, box updates and radius-growth increments.
constexpr std::size_t chunk_steps = 50;
/// Radius-growth stages from the initial (shrunk) radii to the final ones (the growth rate
/// while the grains form no network).
constexpr int growth_stages = 200;
/// Packing fraction of the shrunk radii at which random placement starts.
constexpr double initial_packing_fraction = 0.35;
/// Fraction of grains with two or more contacts below which a packing is not load-bearing.
constexpr double minimum_loaded_fraction = 0.75;
/// Rolling stiffness of the settling law of the porosity target, x kn mean R^2.
constexpr double settling_rolling_stiffness = 0.5;
/// Relative decrease of the compaction friction per chunk while the servo holds the pressure.
constexpr double friction_rate = 0.01;
/// Largest radius or box strain per chunk under the pressure servo (quasi-static).
constexpr double servo_strain_cap = 2e-4;
/// Initial porosity guess of the confining-pressure mode (the servo corrects it).
constexpr double pressure_mode_initial_porosity = 0.2;

std::vector<double> draw_radii(const RandomPackingSettings& s, RandomStream& random, double& solid) {
  std::vector<double> radii;
  solid = 0.0;
  if (s.n_grains) {
    for (std::int64_t i = 0; i < *s.n_grains; ++i) {
      radii.push_back(draw_radius(s.radii, random));
      solid += std::numbers::pi * radii.back() * radii.back();
    }
    return radii;
  }
  // Shaped by size: grains until the solid area of the target porosity is reached, then
  // all radii scaled by a common factor (within one grain's share) to hit it exactly.
  const double wanted = (1.0 - *s.porosity) * (*s.size)[0] * (*s.size)[1];
  while (solid < wanted) {
    radii.push_back(draw_radius(s.radii, random));
    solid += std::numbers::pi * radii.back() * radii.back();
    if (radii.size() > 50'000'000) throw Error(s.where + ".size: needs more than 5e7 grains");
  }
  const double previous = solid - std::numbers::pi * radii.back() * radii.back();
  if (radii.size() > 1 && wanted - previous < solid - wanted) {  // closer without the last grain
    radii.pop_back();
    solid = previous;
  }
  const double factor = std::sqrt(wanted / solid);
  for (double& r : radii) r *= factor;
  solid = wanted;
  return radii;
}

/// The packing being compacted: the assembly, its compaction law and solver, and the radius
/// scale (current radii = scale x final radii).
struct Compaction {
  explicit Compaction(const RandomPackingSettings& s)
      : settings(s), progress(fmt::format("random packing{}", s.n_grains ? fmt::format(" of {} grains", *s.n_grains) : ""),
                              ProgressReporter::unknown_total, "steps") {
    progress.set_terminal(false);  // packings of an ensemble compact side by side: lines, no bars
  }
  const RandomPackingSettings& settings;
  ProgressReporter progress;  ///< a line every few seconds of a long compaction
  Assembly assembly;
  std::vector<double> final_radii;
  double scale = 1.0;
  double inertia_mass = 0.0;   ///< fictitious mass of the grains lighter than the mean grain
  double inertia_floor = 0.0;  ///< and its rotational inertia (1/2 m R^2 of the mean grain)
  dem::ExplicitOptions options;
  std::unique_ptr<dem::ContactLaw> law;
  std::unique_ptr<ExplicitSolver> solver;
  std::size_t steps = 0;
  double last_unbalanced = 1.0;

  void advance(std::size_t n) {
    if (steps + n > static_cast<std::size_t>(settings.compaction.max_steps))
      throw Error(settings.where + fmt::format(".compaction.max_steps: the packing did not reach equilibrium in {} "
                                               "steps (unbalanced-force ratio {:g}); raise max_steps or the tolerance",
                                               settings.compaction.max_steps, last_unbalanced));
    const auto report = solver->advance(assembly, n);
    steps += report.steps;
    last_unbalanced = report.unbalanced_ratio;
    if (progress.due()) {
      progress.set_detail(fmt::format("radius scale {:.4f}, unbalanced-force ratio {:.3g}", scale, last_unbalanced));
      progress.update(static_cast<long long>(steps));
    }
  }
  double pressure() const { return solver->stress(assembly).pressure; }
  /// The compaction law (ks = kn/2) with this friction and rolling stiffness; contact states
  /// carry over, and so do the solver's work spaces (the friction changes every chunk).
  void set_law(double friction, double kr = 0.0) {
    const double kn = settings.compaction.kn;
    auto next = dem::make_contact_law(
        {{"law", "linear_frictional"}, {"kn", kn}, {"ks", 0.5 * kn}, {"friction", friction}, {"kr", kr}},
        settings.where + ".compaction");
    if (solver) solver->use_law(*next);
    else solver = std::make_unique<ExplicitSolver>(*next, options);
    law = std::move(next);
  }
  /// All radii to `next` x their final value, masses with them.
  void grow_to(double next) {
    scale = next;
    auto& p = assembly.particles;
    const double density = settings.compaction.density;
    for (std::size_t i = 0; i < p.size(); ++i) {
      const double r = scale * final_radii[i];
      p.set_radius(i, r);
      p.mass[i] = std::max(density * std::numbers::pi * r * r, inertia_mass);
      p.inertia[i] = std::max(0.5 * p.mass[i] * r * r, inertia_floor);
    }
  }
};

/// Largest overlap over touching pairs, over the mean radius, and the fraction of particles
/// with at least two touching contacts (the load-bearing part of the packing).
std::pair<double, double> overlap_and_network(const Assembly& a, double mean_radius) {
  const auto& p = a.particles;
  std::vector<int> touching(p.size(), 0);
  double max_overlap = 0.0;
  for (std::size_t k = 0; k < a.contacts.size(); ++k) {
    const auto i = a.contacts.first[k], j = a.contacts.second[k];
    double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    a.box->minimum_image(dx, dy);
    const double overlap = p.radius[i] + p.radius[j] - std::sqrt(dx * dx + dy * dy);
    if (overlap > 0.0) {
      ++touching[i];
      ++touching[j];
      max_overlap = std::max(max_overlap, overlap / mean_radius);
    }
  }
  std::size_t loaded = 0;
  for (int t : touching) loaded += t >= 2 ? 1 : 0;
  return {max_overlap, static_cast<double>(loaded) / static_cast<double>(p.size())};
}

/// Porosity target, in the fixed cell of that porosity: radius growth under a pressure servo
/// with the friction lowered while the servo holds (the radius-expansion / friction-decrease
/// idea). The radii grow fast while the grains form no network, then as the servo that holds
/// the servo pressure p_s; whenever the pressure is near p_s short of the final radii the
/// friction is lowered by 1 % (the grains slide into denser arrangements and the servo grows
/// them on). The packing stays jammed at a finite pressure all the way, so no stage ends in
/// the slow creep of a packing near unjamming, and the steps hardly depend on the size.
/// At the final radii the packing settles at fixed volume under the initial friction plus a
/// rolling spring: wider Coulomb cones and no free rolling keep it jammed, and it comes to
/// rest in a few thousand steps (without the spring free rolling lets it creep, about seven
/// times as many settling steps: bench/RESULTS.md "rve_generator"; keeping the lowered
/// friction unjams it).
/// Frictionless and still short, p_s is raised until the overlaps reach the tolerance: then
/// the porosity is out of reach.
/// Returns the lowest friction reached.
double grow_to_porosity(Compaction& run, const std::string& where, double porosity, double solid_fraction_at_full_size,
                        double mean_radius) {
  const CompactionSettings& c = run.settings.compaction;
  double servo_pressure = c.servo_pressure, friction = c.friction;
  const double free_growth = (1.0 - run.scale) / growth_stages;  // radius strain per chunk
  while (run.scale < 1.0) {
    run.advance(chunk_steps);
    const double p = run.pressure();
    // Radius strain per chunk: the free rate, scaled down as p nears p_s; above p_s,
    // shrinkage from the error against a stiffness of order kn, capped to stay quasi-static.
    const double strain = p < servo_pressure ? free_growth * (1.0 - p / servo_pressure)
                                             : -std::min(servo_strain_cap, 0.5 * (p - servo_pressure) / c.kn);
    run.grow_to(std::min(1.0, run.scale * (1.0 + strain)));
    if (run.scale >= 1.0 || p < 0.8 * servo_pressure) continue;
    if (friction > 0.0) {
      friction = friction > 0.01 ? (1.0 - friction_rate) * friction : 0.0;
      run.set_law(friction);
      continue;
    }
    // Frictionless: raise p_s once the servo has stalled in equilibrium.
    if (run.last_unbalanced >= 10.0 * c.tolerance || std::abs(strain) > 1e-6) continue;
    const double overlap = overlap_and_network(run.assembly, mean_radius).first;
    if (overlap > c.overlap_tolerance)
      throw Error(where +
                  fmt::format(".target.porosity: {:g} is out of reach: frictionless, the grains jam at "
                              "porosity {:g} with overlaps of {:g} mean radii (tolerance {:g}); raise the porosity",
                              porosity, 1.0 - run.scale * run.scale * solid_fraction_at_full_size, overlap,
                              c.overlap_tolerance));
    servo_pressure *= 1.5;
  }
  log::debug("random packing: porosity reached at step {}, friction {:.4g}, servo pressure {:.4g}", run.steps, friction,
             servo_pressure);
  run.set_law(c.friction, settling_rolling_stiffness * c.kn * mean_radius * mean_radius);
  do run.advance(chunk_steps);
  while (run.last_unbalanced >= c.tolerance);
  return friction;
}

/// Confining-pressure target: radius growth to the final radii in the initial cell, then
/// servo-controlled isotropic compression (or expansion) of the box until the pressure is
/// within 1 % at equilibrium.
void compress_to_pressure(Compaction& run, double target_pressure) {
  const CompactionSettings& c = run.settings.compaction;
  const double shrink = run.scale;
  for (int stage = 1; stage <= growth_stages && run.scale < 1.0; ++stage) {
    run.grow_to(std::min(1.0, shrink + (1.0 - shrink) * stage / growth_stages));
    run.advance(chunk_steps);
  }
  for (;;) {
    run.advance(chunk_steps);
    const double p = run.pressure();
    if (std::abs(p - target_pressure) < 1e-2 * target_pressure && run.last_unbalanced < c.tolerance) return;
    const double strain = std::clamp(0.5 * (p - target_pressure) / c.kn, -servo_strain_cap, servo_strain_cap);
    const auto& b = *run.assembly.box;
    ExplicitSolver::resize_box(run.assembly,
                               PeriodicBox{0.0, b.length_x() * (1.0 + strain), 0.0, b.length_y() * (1.0 + strain)});
  }
}

/// What the consolidation reached (the RVE's initial state and its generation record).
struct ConsolidatedState {
  std::size_t steps = 0;
  Eigen::Matrix2d sigma = Eigen::Matrix2d::Zero();
  double pressure = 0.0, unbalanced = 0.0;
  std::vector<ContactHistoryEntry> history;
};

/// Consolidation under the material's own law (after the target is reached): the servo of
/// each cell length (as YADE's PeriTriaxController with stressMask 3) strains the cell by
/// (-sigma_ii - p0) / (2 kn), capped at servo_strain_cap per chunk, until both normal stresses
/// are within the tolerance of p0 at an unbalanced-force ratio below the criterion. The
/// contact history is then read off the touching pairs (normal from first to the nearest
/// image of second, as the periodic RVE's pair; rolling theta_second - theta_first).
ConsolidatedState consolidate(Compaction& run, const ConsolidationSettings& c) {
  const std::string where = run.settings.where + ".consolidation";
  auto law = dem::make_contact_law(c.material, where);
  const double kn = c.material.at("kn").get<double>();
  // The material may be stiffer than the compaction law: the step follows the stiffer one.
  run.options.time_step = std::min(run.options.time_step, 0.25 * std::sqrt(run.inertia_mass / kn));
  run.solver = std::make_unique<ExplicitSolver>(*law, run.options);
  run.law = std::move(law);
  ConsolidatedState k;
  for (;;) {
    if (k.steps >= static_cast<std::size_t>(c.max_steps))
      throw Error(where + fmt::format(".max_steps: the cell did not consolidate to {:g} Pa in {} steps (stresses "
                                      "{:g}, {:g} Pa, unbalanced-force ratio {:g}); raise max_steps or the tolerances",
                                      c.pressure, c.max_steps, -k.sigma(0, 0), -k.sigma(1, 1), k.unbalanced));
    const auto report = run.solver->advance(run.assembly, chunk_steps);
    k.steps += report.steps;
    run.steps += report.steps;
    k.unbalanced = run.last_unbalanced = report.unbalanced_ratio;
    const auto stress = run.solver->stress(run.assembly);
    k.sigma = stress.sigma;
    k.pressure = stress.pressure;
    const double ex = -k.sigma(0, 0) - c.pressure, ey = -k.sigma(1, 1) - c.pressure;
    if (std::abs(ex) < c.tolerance * c.pressure && std::abs(ey) < c.tolerance * c.pressure &&
        k.unbalanced < c.unbalanced_force)
      break;
    const double sx = std::clamp(0.5 * ex / kn, -servo_strain_cap, servo_strain_cap);
    const double sy = std::clamp(0.5 * ey / kn, -servo_strain_cap, servo_strain_cap);
    const auto& b = *run.assembly.box;
    ExplicitSolver::resize_box(run.assembly, PeriodicBox{0.0, b.length_x() * (1.0 + sx), 0.0, b.length_y() * (1.0 + sy)});
  }
  const auto& a = run.assembly;
  const auto& p = a.particles;
  for (std::size_t q = 0; q < a.contacts.size(); ++q) {
    const auto i = a.contacts.first[q], j = a.contacts.second[q];
    double dx = p.x[j] - p.x[i], dy = p.y[j] - p.y[i];
    a.box->minimum_image(dx, dy);
    if (std::sqrt(dx * dx + dy * dy) >= p.radius[i] + p.radius[j]) continue;
    const dem::ContactState& state = a.contacts.state[q];
    const auto first = static_cast<std::int64_t>(std::min(i, j)), second = static_cast<std::int64_t>(std::max(i, j));
    k.history.push_back({.first = first,
                         .second = second,
                         .shear = state.shear,
                         .rolling = i < j ? state.rolling : -state.rolling,
                         .flags = (state.sliding ? contact_history_flag::sliding : 0) |
                                  (state.rolling_sliding ? contact_history_flag::rolling_sliding : 0)});
  }
  std::sort(k.history.begin(), k.history.end(),
            [](const auto& x, const auto& y) { return std::pair{x.first, x.second} < std::pair{y.first, y.second}; });
  return k;
}

/// The cell [lx, ly]: the given size, or from the number of grains and the (initial)
/// porosity; eight of the largest grains must fit across it.
std::array<double, 2> packing_cell(const RandomPackingSettings& s, double solid, double max_radius) {
  double lx, ly;
  if (s.size) {
    lx = (*s.size)[0];
    ly = (*s.size)[1];
  } else {
    const double area = solid / (1.0 - (s.porosity ? *s.porosity : pressure_mode_initial_porosity));
    lx = std::sqrt(area / s.aspect_ratio);
    ly = area / lx;
  }
  if (std::min(lx, ly) < 8.0 * max_radius)
    throw Error(s.where + fmt::format(": the cell ({:g} x {:g} m) is too small for grains of radius {:g} m; use more "
                                      "grains or a larger size",
                                      lx, ly, max_radius));
  return {lx, ly};
}

/// The grains at random centres in the cell [0, lx] x [0, ly], drawn in grain order, then
/// stored in row-major order of cells of two mean radii: neighbours sit close in memory,
/// which keeps the contact loops in cache.
void place_grains(Compaction& run, const std::vector<double>& radii, RandomStream& random, double lx, double ly,
                  double mean_radius) {
  const std::size_t n = radii.size();
  run.assembly.box = PeriodicBox{0.0, lx, 0.0, ly};
  std::vector<std::array<double, 2>> centres(n);
  for (auto& p : centres) {
    p[0] = random.uniform(0.0, lx);
    p[1] = random.uniform(0.0, ly);
  }
  const double cell = 2.0 * mean_radius;
  const auto columns = static_cast<std::size_t>(std::ceil(lx / cell)) + 1;
  const auto cell_of = [&](std::size_t i) {
    return static_cast<std::size_t>(centres[i][1] / cell) * columns + static_cast<std::size_t>(centres[i][0] / cell);
  };
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return cell_of(a) < cell_of(b); });
  run.final_radii.resize(n);
  run.assembly.particles.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    run.final_radii[k] = radii[order[k]];
    run.assembly.particles.add(centres[order[k]][0], centres[order[k]][1], run.final_radii[k],
                               run.settings.compaction.density);
  }
}

/// The placed grains shrunk to the initial packing fraction, with the fictitious inertia,
/// the explicit solver's options and the compaction law of the initial friction.
void start_compaction(Compaction& run, double lx, double ly, double solid, double mean_radius) {
  const CompactionSettings& c = run.settings.compaction;
  // Inertia is fictitious here (only the static end state is kept): the grains lighter than
  // a grain of the mean radius get its mass and rotational inertia, so that one fixed step
  // from the mean grain keeps every stage stable whatever the contacts, instead of a step
  // from the smallest grain (about 2x more steps for the same relaxation).
  run.inertia_mass = c.density * std::numbers::pi * mean_radius * mean_radius;
  run.inertia_floor = 0.5 * run.inertia_mass * mean_radius * mean_radius;
  run.grow_to(std::min(1.0, std::sqrt(initial_packing_fraction * lx * ly / solid)));
  run.options.local_damping = c.local_damping;
  run.options.time_step = 0.25 * std::sqrt(run.inertia_mass / c.kn);
  run.options.skin = 0.3 * mean_radius;
  run.set_law(c.friction);
}

/// What the compaction reached, as the checks and the generation record read it.
struct CompactedPacking {
  double lowest_friction = 0.0;
  double max_overlap = 0.0;      ///< over the mean radius
  double loaded_fraction = 0.0;  ///< grains with two or more contacts
  double pressure = 0.0;
  double porosity = 0.0;  ///< of the periodic cell
};

/// A packing that overlaps beyond compaction.overlap_tolerance or bears no load is an error
/// naming the target that cannot be reached.
void check_compacted(const RandomPackingSettings& s, const CompactedPacking& k) {
  const CompactionSettings& c = s.compaction;
  if (k.max_overlap > c.overlap_tolerance)
    throw Error(s.where + (s.porosity
                               ? fmt::format(".target.porosity: {:g} is out of reach: the packing settles there "
                                             "with overlaps of {:g} mean radii (tolerance {:g}); raise the porosity",
                                             *s.porosity, k.max_overlap, c.overlap_tolerance)
                               : fmt::format(".target.confining_pressure: overlaps of {:g} mean radii exceed "
                                             "compaction.overlap_tolerance; lower the pressure or raise kn",
                                             k.max_overlap)));
  if (!(k.pressure > 0.0) || k.loaded_fraction < minimum_loaded_fraction)
    throw Error(s.where + (s.porosity ? ".target.porosity: " : ".target.confining_pressure: porosity ") +
                fmt::format("{:g} is out of reach: the grains do not form a load-bearing network at this porosity "
                            "({:.3g} % with two or more contacts, compaction friction {:g}); lower the porosity or "
                            "raise compaction.friction",
                            k.porosity, 100.0 * k.loaded_fraction, c.friction));
}

/// The RVE's grains: those whose centres lie in the cell (wrapped), the outer layer of
/// boundary_layer mean radii driven; V = cell area.
void take_cell_grains(const RandomPackingSettings& s, const Assembly& a, double mean_radius, PackingGeometry& g) {
  const auto& b = *a.box;
  const double layer = s.boundary_layer * mean_radius;
  for (std::size_t i = 0; i < a.particles.size(); ++i) {
    double x = a.particles.x[i], y = a.particles.y[i];
    b.wrap(x, y);
    const double r = a.particles.radius[i];
    const double edge = std::min({x - b.x_low, b.x_high - x, y - b.y_low, b.y_high - y});
    g.positions.emplace_back(x, y);
    g.radii.push_back(r);
    g.boundary.push_back(edge < r + layer ? 1 : 0);
  }
  g.volume = a.box->area();
}

/// The method, seed and compaction figures of the packing (the RVE's "generation" record).
nlohmann::json generation_record(const RandomPackingSettings& s, const Compaction& run, const CompactedPacking& k,
                                 double mean_radius) {
  const CompactionSettings& c = s.compaction;
  const auto& b = *run.assembly.box;
  nlohmann::json compaction = {{"kn", c.kn},
                               {"initial_friction", c.friction},
                               {"lowest_friction", k.lowest_friction},
                               {"local_damping", c.local_damping},
                               {"tolerance", c.tolerance},
                               {"density", c.density}};
  if (s.porosity) {
    compaction["servo_pressure"] = c.servo_pressure;
    compaction["settling_rolling_stiffness"] = settling_rolling_stiffness * c.kn * mean_radius * mean_radius;
  }
  return {{"method", s.porosity ? "radius growth under a pressure servo with decreasing friction, fixed cell"
                                : "radius growth + servo isotropic compression"},
          {"seed", s.seed},
          {"steps", run.steps},
          {"time_step", run.options.time_step},
          {"unbalanced_ratio", run.last_unbalanced},
          {"pressure", k.pressure},
          {"cell", {b.length_x(), b.length_y()}},
          {"periodic_porosity", k.porosity},
          {"max_overlap", k.max_overlap},
          {"loaded_fraction", k.loaded_fraction},
          {"compaction", compaction}};
}

}  // namespace

PackingGeometry random_packing(const RandomPackingSettings& s) {
  RandomStream random(s.seed);
  double solid = 0.0;
  std::vector<double> radii = draw_radii(s, random, solid);
  double mean_radius = 0.0;
  for (double r : radii) mean_radius += r;
  mean_radius /= static_cast<double>(radii.size());
  const auto [lx, ly] = packing_cell(s, solid, *std::max_element(radii.begin(), radii.end()));

  Compaction run(s);
  place_grains(run, radii, random, lx, ly, mean_radius);
  start_compaction(run, lx, ly, solid, mean_radius);
  CompactedPacking compacted;
  compacted.lowest_friction = s.compaction.friction;
  if (s.porosity)
    compacted.lowest_friction = grow_to_porosity(run, s.where, *s.porosity, solid / (lx * ly), mean_radius);
  else compress_to_pressure(run, *s.confining_pressure);
  std::optional<ConsolidatedState> consolidated;
  if (s.consolidation) consolidated = consolidate(run, *s.consolidation);
  std::tie(compacted.max_overlap, compacted.loaded_fraction) = overlap_and_network(run.assembly, mean_radius);
  compacted.pressure = run.pressure();
  compacted.porosity = 1.0 - solid / run.assembly.box->area();
  check_compacted(s, compacted);

  PackingGeometry g;
  g.type = "random";
  take_cell_grains(s, run.assembly, mean_radius, g);
  g.generation = generation_record(s, run, compacted, mean_radius);
  if (consolidated) {
    const auto& c = *s.consolidation;
    g.generation["consolidation"] = {{"pressure_target", c.pressure},
                                     {"tolerance", c.tolerance},
                                     {"unbalanced_force", c.unbalanced_force},
                                     {"steps", consolidated->steps},
                                     {"sigma11", consolidated->sigma(0, 0)},
                                     {"sigma22", consolidated->sigma(1, 1)},
                                     {"sigma12", 0.5 * (consolidated->sigma(0, 1) + consolidated->sigma(1, 0))},
                                     {"pressure", consolidated->pressure},
                                     {"unbalanced_ratio", consolidated->unbalanced},
                                     {"contacts", consolidated->history.size()}};
    g.contact_history = std::move(consolidated->history);
    g.initial_pressure = consolidated->pressure;
  }
  return g;
}

}  // namespace polargrain::rve_generator
