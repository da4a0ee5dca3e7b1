#include "fem_driver/io/probe_stress_sampling.hpp"

#include <Eigen/LU>
#include <cmath>
#include <numbers>

#include "core/error.hpp"

namespace polargrain::fem_driver {

SampledStress sampled_stress_from_name(std::string_view name) {
  if (name == "nodal") return SampledStress::nodal;
  if (name == "gauss") return SampledStress::gauss;
  throw Error("probe: unknown stress field '" + std::string(name) + "' (expected nodal or gauss)");
}

ElementCoordinates element_coordinates(const Mesh& mesh, std::size_t element) {
  ElementCoordinates x;
  for (int a = 0; a < nodes_per_element; ++a) x.col(a) = mesh.nodes[mesh.elements[element][a]];
  return x;
}

std::optional<Eigen::Vector2d> natural_coordinates(const ElementCoordinates& x, const Eigen::Vector2d& p) {
  Eigen::Vector2d xi = Eigen::Vector2d::Zero();
  for (int iteration = 0; iteration < 50; ++iteration) {
    const Eigen::Vector2d residual = x * shape_functions(xi) - p;
    const Eigen::Matrix2d J = x * shape_derivatives(xi).transpose();
    const double det = J.determinant();
    if (!(std::abs(det) > 0.0)) return std::nullopt;
    const Eigen::Vector2d step = J.inverse() * residual;
    xi -= step;
    if (!xi.allFinite() || xi.cwiseAbs().maxCoeff() > 1e3) return std::nullopt;
    if (step.cwiseAbs().maxCoeff() < 1e-12) return xi;
  }
  return std::nullopt;
}

StressStencil stress_stencil(const Mesh& mesh, std::size_t element, const Eigen::Vector2d& xi, SampledStress field) {
  StressStencil s;
  if (field == SampledStress::nodal) {
    s.weight = shape_functions(xi);
    for (int a = 0; a < nodes_per_element; ++a) s.index[a] = mesh.elements[element][a];
  } else {
    // Gauss point g sits at the natural coordinates of node g scaled by 1/sqrt(3): the
    // bilinear interpolant through the four points is N_g(sqrt(3) xi).
    s.weight = shape_functions(std::sqrt(3.0) * xi);
    for (int g = 0; g < gauss_points_per_element; ++g)
      s.index[g] = static_cast<int>(gauss_points_per_element * element) + g;
  }
  return s;
}

Vector7 stress_of(const StressStencil& stencil, const StepFields& fields, SampledStress field) {
  const std::vector<Vector7>& stored = field == SampledStress::nodal ? fields.nodal_stress : fields.gauss_stress;
  Vector7 S = Vector7::Zero();
  for (int k = 0; k < 4; ++k) S += stencil.weight[k] * stored[stencil.index[k]];
  return S;
}

std::pair<std::vector<double>, std::vector<double>> gauss_legendre_unit(int n) {
  if (n < 1) throw Error("gauss_legendre_unit: n must be >= 1");
  std::vector<double> points(n), weights(n);
  for (int i = 0; i < n; ++i) {
    // Newton on P_n from the Chebyshev-like guess of the i-th root; P_n and P_n' by the recurrence.
    double z = std::cos(std::numbers::pi * (i + 0.75) / (n + 0.5));
    double derivative = 1.0;
    for (int iteration = 0; iteration < 100; ++iteration) {
      double p0 = 1.0, p1 = z;
      for (int k = 2; k <= n; ++k) {
        const double p2 = ((2.0 * k - 1.0) * z * p1 - (k - 1.0) * p0) / k;
        p0 = p1;
        p1 = p2;
      }
      derivative = n * (z * p1 - p0) / (z * z - 1.0);  // P_n' from P_n = p1, P_{n-1} = p0
      const double dz = p1 / derivative;
      z -= dz;
      if (std::abs(dz) < 1e-16) break;
    }
    points[n - 1 - i] = 0.5 * (1.0 + z);  // ascending on [0, 1]
    weights[n - 1 - i] = 1.0 / ((1.0 - z * z) * derivative * derivative);  // 2/((1-z^2)P'^2) scaled by 1/2
  }
  return {points, weights};
}

double probe_reference_traction(const ProbeSpec& spec, const ProbeSetup& setup, std::string_view boundary_key,
                                std::string_view component_key) {
  const std::string boundary = spec.parameters[std::string(boundary_key)];
  const std::string component = spec.parameters[std::string(component_key)];
  const auto loaded = setup.traction.find(boundary);
  if (loaded == setup.traction.end())
    spec.fail(boundary_key, "'" + boundary + "' carries no traction (loading.traction)");
  const double P = loaded->second[component == "t1" ? 0 : 1];
  if (P == 0.0) spec.fail(component_key, component + " of the traction on '" + boundary + "' is 0");
  return P;
}

int probe_stress_index(std::string_view name) {
  for (int k = 0; k < component::count; ++k)
    if (probe_stress_names[k] == name) return k;
  throw Error("probe: unknown stress component '" + std::string(name) + "'");
}

}  // namespace polargrain::fem_driver
