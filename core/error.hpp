#pragma once
// The one exception type of polargrain. Every CLI catches it at top level, prints its
// message as one line and exits non-zero, so messages must name what and where.
#include <stdexcept>
#include <string>

namespace polargrain {

class Error : public std::runtime_error {
 public:
  explicit Error(const std::string& message) : std::runtime_error(message) {}
};

}  // namespace polargrain
