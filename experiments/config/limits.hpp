// The size limits of a run, stated once: what a configuration or an option may ask for. A
// request beyond them is refused before anything is allocated or written, with the field, the
// value, the limit and the memory or disk it would take.
#pragma once

#include <cstdint>
#include <string>

namespace pkmlab::limits {

inline constexpr double kMaxSamples = 1e6;             // one time series (memory or a CSV file)
inline constexpr double kMaxDuration_s = 1e3;          // simulated time of one run, s
inline constexpr double kMaxRate_hz = 1e6;             // output and sampling rates, Hz
inline constexpr double kMaxControlRate_hz = 1e5;      // sampled-data control, Hz
inline constexpr double kMaxControlUpdates = 2e6;      // sampled-data control updates of one run
inline constexpr double kMaxStepsPerSecond = 1e7;      // CVODE step budget per simulated second
inline constexpr std::int64_t kMaxTrials = 100000000;  // Monte-Carlo trials of one study
inline constexpr double kCsvBytesPerValue = 22;        // a shortest round-trip double and a comma

// "FIELD = VALUE: COUNT WHAT (about SIZE) exceed the limit of LIMIT" when count > limit.
// `bytes_each` sizes one item (0: no size). Throws pkmlab::Error.
void check_count(const std::string& field, double value, double count, const std::string& what,
                 double limit, double bytes_each);

// The samples k / rate_hz, k = 0..n, over [0, duration] for the option `option` (e.g. "--rate"):
// n + 1, after refusing a rate that is not a positive finite number or gives more than
// kMaxSamples rows (naming the rows and the CSV size at `columns` values a row).
long sample_count(const std::string& option, double duration, double rate_hz, int columns);

// "1.2 GB", "35 MB", "512 kB".
std::string bytes_text(double bytes);

}  // namespace pkmlab::limits
