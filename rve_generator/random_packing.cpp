#include "rve_generator/random_packing.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>
#include <tuple>
#include <numbers>
#include <vector>

#include "core/error.hpp"
#include "core/log.hpp"
#include "dem/contact_law_registry.hpp"
#include "dem/explicit_solver.hpp"

namespace polargrain::rve {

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
    const auto size = packing.numbers("size", 2, Positive);
    s.size = std::array<double, 2>{size[0], size[1]};
  }
  s.radii = read_grain_size_distribution(packing.child("radii"));
  const ConfigNode target = packing.child("target");
  if (target.has("porosity") == target.has("confining_pressure"))
    target.fail("porosity", "give exactly one of \"porosity\" or \"confining_pressure\"");
  if (target.has("porosity"))
    s.porosity = target.number("porosity", NumberRange{.greater_than = 0.0, .less_than = 1.0});
  else
    s.confining_pressure = target.number("confining_pressure", Positive);
  if (s.size && !s.porosity)
    packing.fail("size", "a cell of given size needs target.porosity (with a confining pressure "
                         "the cell size is an outcome: give n_grains)");
  s.boundary_layer = packing.number_or("boundary_layer", s.boundary_layer, NonNegative);

  CompactionSettings& c = s.compaction;
  const auto compaction = packing.optional_child("compaction");
  const auto material_kn = material.find("kn");
  const bool has_material_kn = material_kn != material.end() && material_kn->is_number();
  if (compaction && compaction->has("kn"))
    c.kn = compaction->number("kn", Positive);
  else if (has_material_kn && material_kn->get<double>() > 0.0)
    c.kn = material_kn->get<double>();
  else
    packing.fail("compaction", "needs kn (the material has no kn to borrow)");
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
  return s;
}

namespace {

using dem::Assembly;
using dem::ExplicitSolver;
using dem::PeriodicBox;

/// Steps between checks, box updates and radius-growth increments.
constexpr std::size_t chunk_steps = 50;
/// Radius-growth stages from the initial (shrunk) radii to the final ones.
constexpr int growth_stages = 200;
/// Packing fraction of the shrunk radii at which random placement starts.
constexpr double initial_packing_fraction = 0.35;
/// Fraction of grains with two or more contacts below which a packing is not load-bearing.
constexpr double minimum_loaded_fraction = 0.75;
/// Below this fraction of grains with two or more contacts, during the relaxation after a
/// friction reduction, the packing has unjammed.
constexpr double unjammed_loaded_fraction = 0.1;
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

struct Compaction {
  const RandomPackingSettings& settings;
  Assembly assembly;
  std::unique_ptr<dem::ContactLaw> law;
  std::unique_ptr<ExplicitSolver> solver;
  std::size_t steps = 0;
  double last_unbalanced = 1.0;

  void advance(std::size_t n) {
    if (steps + n > static_cast<std::size_t>(settings.compaction.max_steps))
      throw Error(settings.where + ".compaction.max_steps: the packing did not reach equilibrium in " +
                  std::to_string(settings.compaction.max_steps) + " steps (unbalanced-force ratio " +
                  std::to_string(last_unbalanced) + "); raise max_steps or the tolerance");
    const auto report = solver->advance(assembly, n);
    steps += report.steps;
    last_unbalanced = report.unbalanced_ratio;
  }
  double pressure() const { return solver->stress(assembly).pressure; }
  /// Same law and solver settings with another friction (contact states carry over).
  void set_friction(double friction, const dem::ExplicitOptions& options) {
    const double kn = settings.compaction.kn;
    auto next = dem::make_contact_law({{"law", "linear_frictional"}, {"kn", kn}, {"ks", 0.5 * kn}, {"friction", friction}},
                                      settings.where + ".compaction");
    solver = std::make_unique<ExplicitSolver>(*next, options);
    law = std::move(next);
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

}  // namespace

PackingGeometry random_packing(const RandomPackingSettings& s) {
  RandomStream random(s.seed);
  double solid = 0.0;
  std::vector<double> radii = draw_radii(s, random, solid);
  const std::size_t n = radii.size();
  double mean_radius = 0.0;
  for (double r : radii) mean_radius += r;
  mean_radius /= static_cast<double>(n);

  // Cell: the given size, or from the number of grains and the (initial) porosity.
  double lx, ly;
  if (s.size) {
    lx = (*s.size)[0];
    ly = (*s.size)[1];
  } else {
    const double area = solid / (1.0 - (s.porosity ? *s.porosity : pressure_mode_initial_porosity));
    lx = std::sqrt(area / s.aspect_ratio);
    ly = area / lx;
  }
  const double max_radius = *std::max_element(radii.begin(), radii.end());
  if (std::min(lx, ly) < 8.0 * max_radius)
    throw Error(s.where + ": the cell (" + std::to_string(lx) + " x " + std::to_string(ly) +
                " m) is too small for grains of radius " + std::to_string(max_radius) +
                " m; use more grains or a larger size");

  const CompactionSettings& c = s.compaction;
  Compaction run{s, Assembly{}, nullptr, nullptr};
  run.assembly.box = PeriodicBox{0.0, lx, 0.0, ly};
  const double shrink = std::sqrt(initial_packing_fraction * lx * ly / solid);
  // Centres drawn in grain order, then the grains stored in row-major order of cells of two
  // mean radii: neighbours sit close in memory, which keeps the contact loops in cache.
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
  std::vector<double> drawn = std::move(radii);
  radii.assign(n, 0.0);
  run.assembly.particles.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    radii[k] = drawn[order[k]];
    run.assembly.particles.add(centres[order[k]][0], centres[order[k]][1], std::min(1.0, shrink) * radii[k], c.density);
  }
  // Inertia is fictitious here (only the static end state is kept): the grains lighter than
  // a grain of the mean radius get that mass (and inertia 1/2 m R^2), so that one fixed step
  // from the mean grain keeps every stage stable whatever the contacts, instead of a step
  // from the smallest grain (about 2x more steps for the same relaxation).
  const double inertia_mass = c.density * std::numbers::pi * mean_radius * mean_radius;
  const auto set_grain_radius = [&](std::size_t i, double r) {
    auto& p = run.assembly.particles;
    p.set_radius(i, r);
    p.mass[i] = std::max(c.density * std::numbers::pi * r * r, inertia_mass);
    p.inertia[i] = 0.5 * p.mass[i] * r * r;
  };
  for (std::size_t i = 0; i < n; ++i) set_grain_radius(i, run.assembly.particles.radius[i]);
  dem::ExplicitOptions options;
  options.local_damping = c.local_damping;
  options.time_step = 0.25 * std::sqrt(inertia_mass / c.kn);
  options.skin = 0.3 * mean_radius;
  run.set_friction(c.friction, options);

  // 1. Radius growth in the fixed cell.
  for (int stage = 1; stage <= growth_stages && shrink < 1.0; ++stage) {
    const double scale = shrink + (1.0 - shrink) * stage / growth_stages;
    for (std::size_t i = 0; i < n; ++i) set_grain_radius(i, scale * radii[i]);
    run.advance(chunk_steps);
  }

  // 2. Confining pressure: servo-controlled isotropic compression (or expansion) of the box.
  //    Porosity: relaxation at the fixed cell; while the overlaps exceed the tolerance the
  //    compaction friction is lowered step by step (the grains slide into denser
  //    arrangements), the usual way of reaching a target porosity between the frictional
  //    and the frictionless jamming porosities.
  const double target_pressure = s.confining_pressure.value_or(0.0);
  double friction = c.friction;
  double max_overlap = 0.0, loaded_fraction = 0.0;
  std::optional<Assembly> jammed;  // last state that was jammed with too large overlaps
  double jammed_friction = friction, jammed_overlap = 0.0, reduction = 0.7;
  int retreats = 0;
  for (;;) {
    run.advance(chunk_steps);
    if (s.confining_pressure) {
      const double p = run.pressure();
      const double error = (p - target_pressure) / target_pressure;
      if (std::abs(error) < 1e-2 && run.last_unbalanced < c.tolerance) break;
      // Box strain per chunk from the pressure error against a stiffness of order kn,
      // capped so that the packing stays near equilibrium.
      const double rate = std::clamp(0.5 * (p - target_pressure) / c.kn, -2e-4, 2e-4);
      const auto& b = *run.assembly.box;
      ExplicitSolver::resize_box(run.assembly, PeriodicBox{0.0, b.length_x() * (1.0 + rate), 0.0,
                                                           b.length_y() * (1.0 + rate)});
      continue;
    }
    if (run.last_unbalanced >= c.tolerance) {
      // A packing that unjams after a friction reduction takes long to come to rest (the
      // grains rattle at fixed volume and cannot re-jam); its network is gone well before:
      // retreat as soon as almost no grain keeps two contacts.
      if (!jammed || retreats >= 8) continue;
      std::tie(max_overlap, loaded_fraction) = overlap_and_network(run.assembly, mean_radius);
      if (loaded_fraction >= unjammed_loaded_fraction) continue;
    } else {
      std::tie(max_overlap, loaded_fraction) = overlap_and_network(run.assembly, mean_radius);
    }
    const bool loaded = loaded_fraction >= minimum_loaded_fraction && run.pressure() > 0.0;
    log::debug("random packing: step {} friction {:.4g} max overlap {:.4g} loaded {:.3f} pressure {:.4g}",
               run.steps, friction, max_overlap, loaded_fraction, run.pressure());
    if (!loaded && jammed && retreats < 8) {
      // Lowered too far: the packing unjammed (at fixed volume it cannot re-jam). Back to
      // the last jammed state and a smaller reduction of the friction.
      run.assembly = *jammed;
      reduction = std::sqrt(reduction);
      ++retreats;
      friction = jammed_friction * reduction;
      run.set_friction(friction, options);
      continue;
    }
    if (loaded && max_overlap > c.overlap_tolerance && friction > 0.0) {
      jammed = run.assembly;
      jammed_friction = friction;
      jammed_overlap = max_overlap;
      friction = friction > 0.01 ? reduction * friction : 0.0;
      run.set_friction(friction, options);
      continue;
    }
    break;
  }
  std::tie(max_overlap, loaded_fraction) = overlap_and_network(run.assembly, mean_radius);
  const Assembly& a = run.assembly;
  const double pressure = run.pressure();
  const double cell_area = a.box->area();
  const double porosity = 1.0 - solid / cell_area;
  if (max_overlap > c.overlap_tolerance)
    throw Error(s.where + (s.porosity ? ".target.porosity: " + std::to_string(*s.porosity) +
                                            " is out of reach: even frictionless, the relaxed packing keeps overlaps of " +
                                            std::to_string(max_overlap) + " mean radii (tolerance " +
                                            std::to_string(c.overlap_tolerance) + "); raise the porosity"
                                      : ".target.confining_pressure: overlaps of " + std::to_string(max_overlap) +
                                            " mean radii exceed compaction.overlap_tolerance; lower the pressure or raise kn"));
  if (jammed && (!(pressure > 0.0) || loaded_fraction < minimum_loaded_fraction))
    throw Error(s.where + ".target.porosity: " + std::to_string(porosity) +
                " is out of reach for this packing: it stays jammed with overlaps of " +
                std::to_string(jammed_overlap) + " mean radii (tolerance " + std::to_string(c.overlap_tolerance) +
                ") down to compaction friction " + std::to_string(jammed_friction) + " and unjams below " +
                std::to_string(friction) + " (a finite-size jump); change the seed or the porosity, or "
                "raise compaction.overlap_tolerance");
  if (!(pressure > 0.0) || loaded_fraction < minimum_loaded_fraction)
    throw Error(s.where + (s.porosity ? ".target.porosity: " : ".target.confining_pressure: porosity ") +
                std::to_string(porosity) +
                " is out of reach: the grains do not form a load-bearing network at this porosity (" +
                std::to_string(100.0 * loaded_fraction) + " % with two or more contacts, compaction friction " +
                std::to_string(friction) + "); lower the porosity or raise compaction.friction");

  // 3. The RVE: the grains whose centres lie in the cell (wrapped), V = cell area, outer layer driven.
  PackingGeometry g;
  g.type = "random";
  const auto& b = *a.box;
  const double layer = s.boundary_layer * mean_radius;
  for (std::size_t i = 0; i < n; ++i) {
    double x = a.particles.x[i], y = a.particles.y[i];
    b.wrap(x, y);
    const double r = a.particles.radius[i];
    const double edge = std::min({x - b.x_low, b.x_high - x, y - b.y_low, b.y_high - y});
    g.positions.emplace_back(x, y);
    g.radii.push_back(r);
    g.boundary.push_back(edge < r + layer ? 1 : 0);
  }
  g.volume = cell_area;
  g.generation = {{"method", s.confining_pressure ? "radius growth + servo isotropic compression"
                                                  : "radius growth at fixed cell"},
                  {"seed", s.seed},
                  {"steps", run.steps},
                  {"time_step", options.time_step},
                  {"unbalanced_ratio", run.last_unbalanced},
                  {"pressure", pressure},
                  {"cell", {b.length_x(), b.length_y()}},
                  {"periodic_porosity", porosity},
                  {"max_overlap", max_overlap},
                  {"loaded_fraction", loaded_fraction},
                  {"compaction", {{"kn", c.kn}, {"initial_friction", c.friction}, {"final_friction", friction}, {"local_damping", c.local_damping},
                                  {"tolerance", c.tolerance}, {"density", c.density}}}};
  return g;
}

}  // namespace polargrain::rve
