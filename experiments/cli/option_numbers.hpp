// The numbers of a command-line option that takes a fixed count of them (kinematics' --point,
// --joints and --guess, draw's --point).
#pragma once

#include <fmt/core.h>

#include <cmath>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "core/task_space.hpp"

namespace pkmlab {

// `count` finite numbers, as a TaskVector. Throws Error "<option> takes three numbers, got N" or
// "<option>: X is not a finite number".
inline TaskVector option_numbers(const std::vector<double>& v, int count, const char* option) {
  if (static_cast<int>(v.size()) != count) {
    const std::string word = count == 3 ? "three" : count == 6 ? "six" : std::to_string(count);
    throw Error(fmt::format("{} takes {} numbers, got {}", option, word, v.size()));
  }
  for (double x : v)
    if (!std::isfinite(x)) throw Error(fmt::format("{}: {} is not a finite number", option, x));
  return Eigen::Map<const TaskVector>(v.data(), count);
}

}  // namespace pkmlab
