#pragma once
// Work space of the threaded force evaluation (ContactLawModel::compute with
// ForceOutput::buffers set): the pairs' loads on their b particle are written per pair and
// then gathered per particle, so that no two threads write the same particle and every
// particle's sum keeps the serial order (docs/dem.md §16):
//   load[i] = initial - (loads of the pairs (a, i), in pair order) + (sum over the pairs (i, b))
// which is exactly the order of the serial scatter, hence the same bits for any number of
// threads, the serial path included.
//
//   PairLoadBuffers buffers;
//   buffers.prepare(contacts, particles.size());   // after every change of the pair list
//   ForceOutput out{...};  out.buffers = &buffers;
//   law.compute(in, contacts, trial, out);
// With out.defer_gather the caller runs the gather itself, block by block, fused with its own
// per-particle loop (the explicit solver: one join per step less); out.gather_pending says
// whether it must.
#include <cstdint>
#include <span>
#include <vector>

#include "dem/contact_detection.hpp"

namespace polargrain::dem {

struct PairLoad {
  double force_x = 0.0, force_y = 0.0, moment = 0.0;
};

struct PairLoadBuffers {
  /// Pairs (i, b) are [first_start[i], first_start[i+1]) (the list is sorted by a).
  std::vector<std::uint32_t> first_start;
  /// Pairs (a, i) are second_pairs[second_start[i] .. second_start[i+1]), increasing.
  std::vector<std::uint32_t> second_start, second_pairs;
  std::vector<PairLoad> b_load;  ///< per pair: load on its b particle (zero when inactive)
  std::vector<PairLoad> a_sum;   ///< per particle: sum of its pairs' loads on it as a
  std::size_t pairs = 0, particles = 0;  ///< what the index was prepared for
  bool valid = false;            ///< prepared, and the list sorted with a < b < particles

  /// Indexes `contacts` (O(pairs + particles)); a list that is not sorted by (a, b) leaves
  /// the buffers invalid and compute() then runs serially.
  void prepare(const ContactList& contacts, std::size_t particle_count);
  /// Prepared for a list of this size and these particles (the caller re-prepares after
  /// every change of the list; the sizes only guard against forgetting it).
  bool matches(const ContactList& contacts, std::size_t particle_count) const {
    return valid && pairs == contacts.size() && particles == particle_count;
  }
  /// The gather phase for particles [begin, end): load[i] = initial - (b-side loads of the
  /// pairs (a, i), increasing pair index) + a_sum[i] when i has pairs (i, b) — the serial
  /// scatter's order (the pairs (a, i) precede the pairs (i, b) in the sorted list).
  void gather(std::span<double> force_x, std::span<double> force_y, std::span<double> moment,
              std::size_t begin, std::size_t end) const;
};

}  // namespace polargrain::dem
