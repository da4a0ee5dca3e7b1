#pragma once
// Memory a run needs, estimated from the mesh size before anything large is allocated, so
// an absurd mesh is refused with the estimate instead of running out of memory
// (docs/fem/outputs_restart_mpi.md §7). The estimate counts the stored types: per node the
// coordinates and the adjacency, per free dof the stiffness nonzeros (pattern + values,
// also CHOLMOD's copy) and the solver vectors, per Gauss point the strain, stress and
// tangent (and their output copies), plus the sparse factor, whose fill grows like
// n log2 n for a 2D mesh with a fill-reducing ordering (checked against the measured peak
// memory, see the doc).
#include <filesystem>
#include <string>

#include "core/vtk_xml_writer.hpp"

namespace polargrain::fem_driver {

struct MemoryEstimate {
  double nodes = 0;
  double elements = 0;
  double dofs = 0;
  double bytes = 0;  ///< peak resident memory [B]
};

/// The estimate for a mesh of `nodes` nodes and `elements` Q4 elements (doubles: the
/// counts of an absurd config do not fit in an int).
MemoryEstimate estimate_memory(double nodes, double elements);

/// Physical memory of this machine [B] (sysconf), the bound a run must fit in.
double physical_memory_bytes();

/// Throws polargrain::Error "<what>: ... needs about X GB, more than the Y GB of memory"
/// when the estimate exceeds `available_bytes`, or when the dof count does not fit the
/// 32-bit dof numbering. `what` names the file and key ("cfg.json: mesh.nx x mesh.ny =
/// 31623 x 31622").
void check_memory(const MemoryEstimate& estimate, const std::string& what,
                  double available_bytes = physical_memory_bytes());

/// Bytes the outputs of a run write (docs/fem/outputs_restart_mpi.md §7): per step a VTU
/// and a results.h5 group (doubles: d and the nodal strain and stress per node, strain and
/// stress at the 4 Gauss points per element). The VTU holds per node its point and 31
/// field values (272 bytes as Float64), per element its connectivity, offset and type
/// (41 bytes): binary, those bytes times the share zlib leaves of them on the shipped
/// configs (bench/RESULTS.md, "Output-size estimate of the binary VTU"); ASCII, 16
/// characters per number. A run is refused only when its outputs cannot fit.
double estimate_output_bytes(double nodes, double elements, double steps, bool vtu, bool hdf5,
                             vtk::Encoding encoding = vtk::Encoding::binary);

/// Bytes free for this user on the file system that holds `dir` (or its nearest existing
/// parent); infinity when that cannot be told.
double free_disk_bytes(const std::filesystem::path& dir);

/// Throws polargrain::Error "<what>: the outputs need about X, more than the Y free in DIR"
/// when `bytes` exceeds `available_bytes`. `what` names the file and key
/// ("cfg.json: loading.steps = 1000000").
void check_output_space(double bytes, const std::string& what, const std::filesystem::path& dir,
                        double available_bytes);

/// Bytes as "12.3 GB" / "456 MB" / "7.8 kB".
std::string format_bytes(double bytes);

}  // namespace polargrain::fem_driver
