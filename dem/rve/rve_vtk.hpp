#pragma once
// A DEM state's grains and contacts for ParaView and OVITO (core/vtk_xml_writer): two
// PolyData files of one dem::RveState (make_rve_state of a generated RVE, a state a solver
// left, or dem::to_rve_state of a Gauss point's history):
//   <stem>_grains.vtp    the real discs as vertices at their current centres x = centroid +
//                        X + u, point data radius, boundary (1 = driven), pinned (1 = a
//                        periodic RVE's held translation), u (u1, u2, 0) from the reference,
//                        theta, velocity (v1, v2, 0), angular_velocity, force (resultant
//                        contact force on the grain, f1, f2, 0), moment and grain_stress;
//   <stem>_contacts.vtp  each pair as a line between its centres (an image particle's at the
//                        image's place), cell data first and second (the grains, an image's
//                        master for an image), normal_force N (tension positive),
//                        shear_force T, rolling_moment M (docs/dem.md: the pair's Q), the
//                        contact force f = N n + T t on the first grain (f1, f2, 0),
//                        bonded, broken, active, sliding, rolling_sliding, image (0/1).
// grain_stress: the 9 components of VTK's row-major 3x3 tensor,
//   sigma_p,ij = (1/A_p) sum_c f_i (x_c - x_p)_j,   A_p = pi R_p^2,
// with f the contact force ON the grain and x_c the contact point on the reference branch
// (small-displacement kinematics, contact_state.hpp), zeros out of plane: the convention of
// the homogenized stress (docs/dem.md eq 8), so that sum_p A_p sigma_p = V sigma (the
// contact sum of homogenize(), exactly: x_c - x_a + x_b - x_c = X_b - X_a per pair).
// The time (FieldData TimeValue) is `time` when given.
#include <filesystem>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "core/vtk_xml_writer.hpp"
#include "dem/laws/contact_law.hpp"
#include "dem/rve/rve_state.hpp"

namespace polargrain::dem {

struct RveVtk {
  vtk::Dataset grains{vtk::Dataset::Kind::poly_data};
  vtk::Dataset contacts{vtk::Dataset::Kind::poly_data};
};

/// The grains and contacts of `state`; the pair forces are one evaluation of `law` at the
/// state's DOFs from its committed pair states (what homogenize() sums).
RveVtk rve_vtk(const RveState& state, const ContactLaw& law, std::optional<double> time = std::nullopt);

/// Writes <stem>_grains.vtp and <stem>_contacts.vtp (each through core/atomic_file);
/// returns the two paths.
std::pair<std::filesystem::path, std::filesystem::path> write_rve_vtk(
    const std::filesystem::path& stem, const RveState& state, const ContactLaw& law,
    vtk::Encoding encoding = vtk::Encoding::binary, std::optional<double> time = std::nullopt);

/// A time series of one RVE's states in a folder: <dir>/<prefix>NNNN_{grains,contacts}.vtp
/// per written state and <dir>/grains.pvd, <dir>/contacts.pvd listing them by time (both
/// rewritten, through core/atomic_file, after every state: a stopped run leaves valid
/// collections of what it wrote).
class RveVtkSeries {
 public:
  explicit RveVtkSeries(std::filesystem::path dir, std::string prefix = "step_",
                        vtk::Encoding encoding = vtk::Encoding::binary);
  /// Writes the state as entry `index` (the NNNN of its files) at `time`; returns its two paths.
  std::pair<std::filesystem::path, std::filesystem::path> write(int index, double time, const RveState& state,
                                                                const ContactLaw& law);
  const std::filesystem::path& dir() const { return dir_; }
  std::size_t size() const { return grain_entries_.size(); }

 private:
  std::filesystem::path dir_;
  std::string prefix_;
  vtk::Encoding encoding_;
  std::vector<std::pair<double, std::string>> grain_entries_, contact_entries_;
};

}  // namespace polargrain::dem
