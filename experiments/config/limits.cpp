#include "experiments/config/limits.hpp"

#include <fmt/core.h>

#include <cmath>

#include "core/errors.hpp"

namespace pkmlab::limits {

std::string bytes_text(double b) {
  if (b >= 1e9) return fmt::format("{:.3g} GB", b / 1e9);
  if (b >= 1e6) return fmt::format("{:.3g} MB", b / 1e6);
  return fmt::format("{:.3g} kB", b / 1e3);
}

long sample_count(const std::string& option, double duration, double rate_hz, int columns) {
  if (!(rate_hz > 0.0) || !std::isfinite(rate_hz))
    throw Error(fmt::format("{} {}: must be a positive number of samples per second", option,
                            ParameterError::format_value(rate_hz)));
  const double rows = std::round(duration * rate_hz) + 1;
  check_count(option, rate_hz, rows, "rows", kMaxSamples, columns * kCsvBytesPerValue);
  return static_cast<long>(rows);
}

void check_count(const std::string& field, double value, double count, const std::string& what,
                 double limit, double bytes_each) {
  if (count <= limit) return;
  throw Error(fmt::format("{} = {}: {:.6g} {}{} exceed the limit of {:.6g} {}", field,
                          ParameterError::format_value(value), count, what,
                          bytes_each > 0 ? " (about " + bytes_text(count * bytes_each) + ")" : "",
                          limit, what));
}

}  // namespace pkmlab::limits
