// The Monte-Carlo runner (after Drake's systems/analysis/monte_carlo.h: a factory and a seed per
// trial, so any trial can be replayed alone):
//  - trial k draws its random numbers from counter streams keyed by (study seed, k, purpose)
//    alone (trial_rng), never from a generator shared between trials;
//  - run_trials() runs trials on N worker threads (each with its own simulator: worker w is
//    always the same thread) and, under MPI, over the ranks, and hands every trial's result to
//    the root in increasing trial order, whatever finishes first; so the output is the same
//    bytes for any number of threads and ranks;
//  - sample statistics of the outcomes (mean, std, percentiles).
// Nothing here knows what a trial is: the caller's trial function returns its result as text.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "core/counter_rng.hpp"
#include "solvers/process_group.hpp"

namespace pkmlab {

// One uncertain quantity.
struct Distribution {
  enum class Kind { Fixed, Uniform, Normal };
  Kind kind = Kind::Fixed;
  double a = 0.0;  // Fixed: the value; Uniform: the lower end; Normal: the mean
  double b = 0.0;  // Uniform: the upper end (>= a); Normal: the standard deviation (>= 0)

  static Distribution fixed(double value) { return {Kind::Fixed, value, 0.0}; }
  static Distribution uniform(double lo, double hi) { return {Kind::Uniform, lo, hi}; }
  static Distribution normal(double mean, double sigma) { return {Kind::Normal, mean, sigma}; }

  // A value: Fixed draws nothing, Uniform one word (lo + (hi - lo) u), Normal one polar pair or
  // more. A zero width returns the centre exactly (a; for Uniform a == b).
  double sample(rng::CounterRng& r) const;
  bool zero_width() const {
    return kind == Kind::Fixed || b == a || (kind == Kind::Normal && b == 0.0);
  }
};

// The stream of trial k of the study `seed` for one purpose (one uncertain quantity: the caller
// numbers them, and a new quantity takes a new number, so adding one never changes the others'
// draws: common random numbers across study variants and across controllers).
inline rng::CounterRng trial_rng(std::uint64_t seed, std::int64_t trial, std::uint64_t purpose) {
  return rng::CounterRng(rng::derive_key(seed, static_cast<std::uint64_t>(trial), purpose));
}

// Sample statistics. Percentiles interpolate linearly between order statistics (Hyndman & Fan
// type 7, numpy's default): p-th percentile of sorted x_0..x_{n-1} at position (n - 1) p / 100.
// std is the sample standard deviation (n - 1 in the denominator; 0 for n = 1).
struct SampleStats {
  std::size_t n = 0;
  double mean = 0, std = 0, min = 0, p5 = 0, p50 = 0, p95 = 0, max = 0;
};
// Throws pkmlab::Error for a non-finite value; n = 0 gives all zeros.
SampleStats sample_stats(std::vector<double> values);
// p in [0, 100] of an ascending, non-empty vector.
double percentile_sorted(const std::vector<double>& sorted, double p);

struct RunnerOptions {
  int jobs = 1;               // worker threads on this rank (>= 1)
  int window_per_worker = 4;  // results a worker may finish ahead of the root's writing
};

// The number of CPUs this process may run on (its affinity mask, e.g. a launcher's binding),
// at least 1: the default of --jobs.
int default_jobs();

// trial(worker, k): trial k on worker thread `worker` in [0, jobs) of this rank; must be
// thread-safe for distinct workers. sink(k, result): on the root only, for every k of
// [begin, end) in increasing order, on the calling thread. progress(done): on the root, after
// each sink and about every 0.25 s while waiting. Collective: every rank of the group calls it
// with the same arguments. Trial k runs on rank (k - begin) mod size. An exception thrown by a
// trial stops this rank's workers and is rethrown here (under MPI, abort the group then).
using TrialFn = std::function<std::string(int worker, std::int64_t trial)>;
using SinkFn = std::function<void(std::int64_t trial, std::string&& result)>;
using ProgressFn = std::function<void(std::int64_t done)>;
void run_trials(const ProcessGroup& group, std::int64_t begin, std::int64_t end,
                const RunnerOptions& options, const TrialFn& trial, const SinkFn& sink,
                const ProgressFn& progress = {});

}  // namespace pkmlab
