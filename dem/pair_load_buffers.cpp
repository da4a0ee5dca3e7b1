#include "dem/pair_load_buffers.hpp"

namespace polargrain::dem {

void PairLoadBuffers::prepare(const ContactList& contacts, std::size_t particle_count) {
  const std::size_t n = contacts.size();
  pairs = n;
  particles = particle_count;
  valid = false;
  for (std::size_t k = 0; k < n; ++k) {
    const std::uint32_t a = contacts.first[k], b = contacts.second[k];
    if (!(a < b && b < particle_count) || (k > 0 && a < contacts.first[k - 1])) return;
  }
  first_start.assign(particle_count + 1, 0);
  second_start.assign(particle_count + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    ++first_start[contacts.first[k] + 1];
    ++second_start[contacts.second[k] + 1];
  }
  for (std::size_t i = 0; i < particle_count; ++i) {
    first_start[i + 1] += first_start[i];
    second_start[i + 1] += second_start[i];
  }
  second_pairs.resize(n);
  {
    std::vector<std::uint32_t> fill(second_start.begin(), second_start.end() - 1);
    for (std::size_t k = 0; k < n; ++k) second_pairs[fill[contacts.second[k]]++] = static_cast<std::uint32_t>(k);
  }
  b_load.resize(n);
  a_sum.resize(particle_count);
  valid = true;
}

void PairLoadBuffers::gather(std::span<double> force_x, std::span<double> force_y, std::span<double> moment,
                             std::size_t begin, std::size_t end) const {
  for (std::size_t i = begin; i < end; ++i) {
    double fx = force_x[i], fy = force_y[i], m = moment[i];
    for (std::uint32_t s = second_start[i]; s < second_start[i + 1]; ++s) {
      const PairLoad& load = b_load[second_pairs[s]];
      fx -= load.force_x;
      fy -= load.force_y;
      m += load.moment;
    }
    if (first_start[i] != first_start[i + 1]) {
      fx += a_sum[i].force_x;
      fy += a_sum[i].force_y;
      m += a_sum[i].moment;
    }
    force_x[i] = fx;
    force_y[i] = fy;
    moment[i] = m;
  }
}

}  // namespace polargrain::dem
