#include "core/errors.hpp"

#include <cstdio>

namespace pkmlab {

std::string ParameterError::format_value(double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.17g", v);
  return buf;
}

}  // namespace pkmlab
