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

}  // namespace polargrain::dem
