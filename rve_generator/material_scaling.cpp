#include "rve_generator/material_scaling.hpp"

#include <cmath>
#include <map>

#include "core/error.hpp"
#include "rve_generator/assemble.hpp"

namespace polargrain::rve_generator {

int length_exponent(const std::string& law, const std::string& parameter) {
  // Dimensions of dem's contact-law parameters (docs/dem.md), per unit thickness.
  static const std::map<std::string, int> exponents{
      {"kn", 0},                         // N/m per m of thickness = Pa
      {"ks", 0},                         // Pa
      {"kr", 2},                         // N m/rad per m = N ~ kn R^2
      {"contact_kn", 0},                 // Pa (cohesive_bond after breakage)
      {"contact_ks", 0},                 // Pa
      {"contact_kr", 2},                 // N
      {"friction", 0},                   // Coulomb coefficient
      {"rolling_friction", 0},           // eta_r, |m| <= eta_r R* |N|
      {"damping_ratio", 0},              // fraction of critical
      {"interaction_radius_factor", 0},  // multiple of Ra + Rb
      {"tensile_strength", 1},           // bond force at breakage, N/m
      {"shear_cohesion", 1},             // N/m
  };
  const auto it = exponents.find(parameter);
  if (it == exponents.end())
    throw Error("scaling: contact law \"" + law + "\": parameter \"" + parameter +
                "\" has no known dimension, so it cannot be rescaled consistently");
  return it->second;
}

nlohmann::json scale_material(const nlohmann::json& material, double s) {
  nlohmann::json scaled = material;
  const std::string law = material.value("law", "");
  for (auto& [name, value] : scaled.items()) {
    if (name == "law") continue;
    const int exponent = length_exponent(law, name);
    if (exponent != 0) {
      if (!value.is_number()) throw Error("scaling: material." + name + " must be a number");
      value = value.get<double>() * std::pow(s, exponent);
    }
  }
  return scaled;
}

Rve scale_rve(const Rve& rve, double mean_radius) {
  if (!(mean_radius > 0.0)) throw Error("scaling: mean radius must be > 0");
  const double s = mean_radius / rve.statistics.mean_radius;
  // The centroid stays at the origin, so no re-centring (which would perturb the last bits).
  Rve scaled = rve;
  for (auto& p : scaled.positions) p *= s;
  for (double& r : scaled.radii) r *= s;
  scaled.volume = rve.volume * s * s;
  scaled.generator_config["scaling"] = {{"mean_radius", mean_radius}, {"factor", s}, {"from_key", rve.key}};
  Rve result = with_material(scaled, scale_material(rve.material, s));
  if (rve.contact_history.empty()) return result;
  // The consolidated history scales with the packing: shear springs are lengths (x s), the
  // rolling springs rotations and the pressure a stress (unchanged).
  result.contact_history = rve.contact_history;
  for (ContactHistoryEntry& h : result.contact_history) h.shear *= s;
  result.initial_pressure = rve.initial_pressure;
  result.key = rve_content_hash(result);
  return result;
}

}  // namespace polargrain::rve_generator
