#include "solvers/montecarlo.hpp"

#include <sched.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <exception>
#include <mutex>
#include <optional>
#include <thread>

#include "core/errors.hpp"

namespace pkmlab {

double Distribution::sample(rng::CounterRng& r) const {
  switch (kind) {
    case Kind::Fixed:
      return a;
    case Kind::Uniform:
      return b == a ? a : r.uniform(a, b);
    case Kind::Normal:
      return b == 0.0 ? a : a + b * r.normal();
  }
  return a;
}

double percentile_sorted(const std::vector<double>& x, double p) {
  if (x.empty()) throw Error("percentile of an empty sample");
  if (!(p >= 0.0 && p <= 100.0)) throw Error("percentile: p must lie in [0, 100]");
  const double pos = static_cast<double>(x.size() - 1) * p / 100.0;
  const auto lo = static_cast<std::size_t>(std::floor(pos));
  const std::size_t hi = std::min(lo + 1, x.size() - 1);
  const double frac = pos - static_cast<double>(lo);
  return frac == 0.0 ? x[lo] : x[lo] + frac * (x[hi] - x[lo]);
}

SampleStats sample_stats(std::vector<double> v) {
  SampleStats s;
  s.n = v.size();
  if (v.empty()) return s;
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!std::isfinite(v[i]))
      throw Error("sample statistics: non-finite value at index " + std::to_string(i));
  std::sort(v.begin(), v.end());
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.std = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  s.min = v.front();
  s.max = v.back();
  s.p5 = percentile_sorted(v, 5);
  s.p50 = percentile_sorted(v, 50);
  s.p95 = percentile_sorted(v, 95);
  return s;
}

int default_jobs() {
  // The CPUs this process may run on (a launcher's binding, taskset, a Slurm allocation), else
  // the hardware's.
  cpu_set_t set;
  CPU_ZERO(&set);
  if (::sched_getaffinity(0, sizeof set, &set) == 0) {
    const int n = CPU_COUNT(&set);
    if (n > 0) return n;
  }
  const unsigned n = std::thread::hardware_concurrency();
  return n == 0 ? 1 : static_cast<int>(n);
}

namespace {

// The trials of one rank on a pool of worker threads, handed out in local order and collected in
// a ring of results so that workers run at most `window` trials ahead of the consumer.
class LocalPool {
 public:
  // This rank's trials: first, first + stride, ... (count of them); nothing is stored per
  // trial, so the memory does not grow with the number of trials.
  LocalPool(std::int64_t first, std::int64_t stride, std::size_t count, int jobs, int window,
            const TrialFn& fn)
      : first_(first),
        stride_(stride),
        count_(count),
        window_(static_cast<std::size_t>(std::max(1, window))),
        slots_(window_),
        fn_(fn) {
    const int n = static_cast<int>(std::min<std::size_t>(static_cast<std::size_t>(jobs), count_));
    for (int w = 0; w < n; ++w) threads_.emplace_back([this, w] { work(w); });
  }
  ~LocalPool() {
    {
      std::lock_guard<std::mutex> lk(m_);
      stop_ = true;
    }
    space_.notify_all();
    for (auto& t : threads_) t.join();
  }
  LocalPool(const LocalPool&) = delete;
  LocalPool& operator=(const LocalPool&) = delete;

  std::size_t size() const { return count_; }

  // The result of local trial j (in order j = 0, 1, ...); `tick` runs about every 0.25 s while
  // waiting. Rethrows a trial's exception.
  std::string take(std::size_t j, const std::function<void()>& tick) {
    std::unique_lock<std::mutex> lk(m_);
    for (;;) {
      if (error_) std::rethrow_exception(error_);
      if (slots_[j % window_]) break;
      if (done_.wait_for(lk, std::chrono::milliseconds(250)) == std::cv_status::timeout && tick) {
        lk.unlock();
        tick();
        lk.lock();
      }
    }
    std::string out = std::move(*slots_[j % window_]);
    slots_[j % window_].reset();
    consumed_ = j + 1;
    lk.unlock();
    space_.notify_all();
    return out;
  }

 private:
  void work(int w) {
    for (;;) {
      std::size_t j = 0;
      {
        std::unique_lock<std::mutex> lk(m_);
        space_.wait(lk, [&] { return stop_ || next_ >= count_ || next_ < consumed_ + window_; });
        if (stop_ || next_ >= count_) return;
        j = next_++;
      }
      std::optional<std::string> result;
      try {
        result = fn_(w, first_ + static_cast<std::int64_t>(j) * stride_);
      } catch (...) {
        std::lock_guard<std::mutex> lk(m_);
        if (!error_) error_ = std::current_exception();
        stop_ = true;
        done_.notify_all();
        space_.notify_all();
        return;
      }
      {
        std::lock_guard<std::mutex> lk(m_);
        slots_[j % window_] = std::move(result);
      }
      done_.notify_all();
    }
  }

  std::int64_t first_, stride_;
  std::size_t count_;
  std::size_t window_;
  std::vector<std::optional<std::string>> slots_;
  const TrialFn& fn_;
  std::mutex m_;
  std::condition_variable done_, space_;
  std::size_t next_ = 0, consumed_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
  std::vector<std::thread> threads_;
};

}  // namespace

void run_trials(const ProcessGroup& group, std::int64_t begin, std::int64_t end,
                const RunnerOptions& opt, const TrialFn& trial, const SinkFn& sink,
                const ProgressFn& progress) {
  if (opt.jobs < 1) throw Error("run_trials: jobs must be >= 1");
  if (end < begin) throw Error("run_trials: end < begin");
  const int R = group.size(), r = group.rank();
  const std::int64_t first = begin + r;
  const auto mine = static_cast<std::size_t>(first < end ? (end - first + R - 1) / R : 0);
  LocalPool pool(first, R, mine, opt.jobs, opt.jobs * opt.window_per_worker, trial);
  std::int64_t done = 0;
  const std::function<void()> tick = [&] {
    if (progress) progress(done);
  };
  if (!group.is_root()) {
    for (std::size_t j = 0; j < pool.size(); ++j) group.send(0, pool.take(j, {}));
  } else {
    std::size_t j_local = 0;
    for (std::int64_t k = begin; k < end; ++k) {
      const int source = static_cast<int>((k - begin) % R);
      std::string result = source == 0 ? pool.take(j_local++, tick) : group.receive(source);
      sink(k, std::move(result));
      ++done;
      if (progress) progress(done);
    }
  }
  group.barrier();  // a rank done early waits asleep, not spinning in the next collective
}

}  // namespace pkmlab
