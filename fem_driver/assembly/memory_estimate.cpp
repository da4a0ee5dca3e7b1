#include "fem_driver/assembly/memory_estimate.hpp"

#include <unistd.h>

#include <cmath>
#include <limits>
#include <spdlog/fmt/fmt.h>

#include "core/error.hpp"
#include "core/generalized_vectors.hpp"
#include "fem_driver/assembly/assembly.hpp"

namespace polargrain::fem_driver {

namespace {

// Interior node of a Q4 mesh: 9 neighbour nodes x 3 dofs = 27 nonzeros per stiffness column.
constexpr double nonzeros_per_dof = 27.0;
// Nonzeros of the Cholesky factor per dof and per log2(dofs) (nested-dissection fill of a
// 2D mesh); with it the whole estimate matches the measured peak RSS of fem_driver on
// 100 x 100 and 300 x 300 rectangles within 15 % and 2 % (docs/fem/outputs_restart_mpi.md §7).
constexpr double factor_fill_per_dof_log2 = 4.0;

}  // namespace

MemoryEstimate estimate_memory(double nodes, double elements) {
  MemoryEstimate m;
  m.nodes = nodes;
  m.elements = elements;
  m.dofs = dofs_per_node * nodes;
  const double gauss_points = gauss_points_per_element * elements;
  const double value_and_index = sizeof(double) + sizeof(int);
  // Node coordinates, adjacency while the pattern is built (a sorted int list of the 16
  // entries per node before de-duplication, and the vector headers).
  const double per_node = sizeof(Eigen::Vector2d) + 16 * sizeof(int) + 3 * sizeof(void*) +
                          2 * 7 * sizeof(double);  // + nodal strain and stress of the output
  const double per_element = sizeof(std::array<int, 4>) + sizeof(long long);
  // The stiffness (values + row indices) held by the assembler and copied by the solver,
  // and ~10 dof-size vectors (d, f_ext, f_int, residual, free parts, the solution).
  const double per_dof = 2 * nonzeros_per_dof * value_and_index + 10 * sizeof(double) +
                         2 * sizeof(int);  // equation numbers
  // Strain, stress, tangent in the solver; strain and stress copies in the step output
  // (twice: the current and the last step) and the position.
  const double per_gauss_point = sizeof(GeneralizedStrain) + sizeof(GeneralizedStress) + sizeof(Matrix7) +
                                 4 * sizeof(Vector7) + sizeof(Eigen::Vector2d);
  const double factor = m.dofs > 1 ? factor_fill_per_dof_log2 * m.dofs * std::log2(m.dofs) * value_and_index : 0.0;
  m.bytes = per_node * nodes + per_element * elements + per_dof * m.dofs + per_gauss_point * gauss_points + factor;
  return m;
}

double physical_memory_bytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGE_SIZE);
  if (pages <= 0 || page <= 0) return std::numeric_limits<double>::infinity();
  return static_cast<double>(pages) * static_cast<double>(page);
}

std::string format_bytes(double bytes) {
  if (bytes >= 1e12) return fmt::format("{:.3g} TB", bytes / 1e12);
  if (bytes >= 1e9) return fmt::format("{:.3g} GB", bytes / 1e9);
  if (bytes >= 1e6) return fmt::format("{:.3g} MB", bytes / 1e6);
  return fmt::format("{:.3g} kB", bytes / 1e3);
}

void check_memory(const MemoryEstimate& m, const std::string& what, double available_bytes) {
  if (m.dofs > static_cast<double>(std::numeric_limits<int>::max()))
    throw Error(fmt::format("{}: {:.4g} nodes ({:.4g} dofs) exceed the 32-bit dof numbering ({} dofs at most) "
                            "and would need about {} of memory (this machine has {})",
                            what, m.nodes, m.dofs, std::numeric_limits<int>::max(), format_bytes(m.bytes),
                            format_bytes(available_bytes)));
  if (m.bytes > available_bytes)
    throw Error(fmt::format("{}: {:.4g} elements, {:.4g} dofs need about {} of memory, more than the {} of "
                            "this machine; use a coarser mesh",
                            what, m.elements, m.dofs, format_bytes(m.bytes), format_bytes(available_bytes)));
}

double estimate_output_bytes(double nodes, double elements, double steps, bool vtu, bool hdf5,
                             vtk::Encoding encoding) {
  // VTU: the point (3), displacement (3), rotation, 9 stress scalars, 6 strain scalars, the
  // stress tensor (9) and couple stress (3) per node; 4 + 1 Int64 and a UInt8 per quad.
  constexpr double vtu_numbers_per_node = 34.0;
  constexpr double vtu_raw_bytes_per_node = 8.0 * vtu_numbers_per_node;
  constexpr double vtu_raw_bytes_per_element = 5 * 8.0 + 1.0;
  constexpr double zlib_share_of_point_bytes = 0.75;
  constexpr double zlib_share_of_cell_bytes = 0.15;
  constexpr double vtu_xml_bytes = 2700.0;  // the XML of the 23 arrays, either encoding
  constexpr double ascii_bytes_per_number = 16.0;
  constexpr double ascii_bytes_per_element = 4 * 5.0 + 6.0 + 2.0;
  // results.h5: d (3) and nodal strain and stress (7 + 7) per node; 4 Gauss points x 14.
  constexpr double hdf5_bytes_per_node = 17 * 8.0;
  constexpr double hdf5_bytes_per_element = 4 * 14 * 8.0;
  double per_step = 0.0;
  if (vtu) per_step += vtu_xml_bytes;
  if (vtu && encoding == vtk::Encoding::binary)
    per_step += zlib_share_of_point_bytes * vtu_raw_bytes_per_node * nodes +
                zlib_share_of_cell_bytes * vtu_raw_bytes_per_element * elements;
  if (vtu && encoding == vtk::Encoding::ascii)
    per_step += ascii_bytes_per_number * vtu_numbers_per_node * nodes + ascii_bytes_per_element * elements;
  if (hdf5) per_step += hdf5_bytes_per_node * nodes + hdf5_bytes_per_element * elements;
  return per_step * steps;
}

double free_disk_bytes(const std::filesystem::path& dir) {
  std::filesystem::path existing = std::filesystem::absolute(dir);
  std::error_code error;
  while (!std::filesystem::exists(existing, error) && existing.has_parent_path() && existing != existing.parent_path())
    existing = existing.parent_path();
  const std::filesystem::space_info space = std::filesystem::space(existing, error);
  if (error || space.available == static_cast<std::uintmax_t>(-1)) return std::numeric_limits<double>::infinity();
  return static_cast<double>(space.available);
}

void check_output_space(double bytes, const std::string& what, const std::filesystem::path& dir,
                        double available_bytes) {
  if (bytes > available_bytes)
    throw Error(fmt::format("{}: the outputs need about {}, more than the {} free in {}; use fewer steps or "
                            "output.vtu/output.hdf5 = false",
                            what, format_bytes(bytes), format_bytes(available_bytes), dir.string()));
}

}  // namespace polargrain::fem_driver
