// pkmlab montecarlo: the command; the study itself is experiments/studies/montecarlo/run.hpp.
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <string>

#include "experiments/cli/commands.hpp"

namespace pkmlab {

namespace {

using Clock = std::chrono::steady_clock;

// A progress bar on a terminal (stderr), nothing otherwise.
class ProgressBar final : public Progress {
 public:
  void start(std::int64_t first, std::int64_t total) override {
    first_ = first;
    total_ = total;
    tty_ = ::isatty(STDERR_FILENO) == 1;
    t0_ = Clock::now();
  }
  void update(std::int64_t done_here) override { show(done_here, false); }
  void finish(std::int64_t done_here) override {
    if (!tty_) return;
    show(done_here, true);
    if (shown_) std::fputc('\n', stderr);
  }

 private:
  void show(std::int64_t done_here, bool force) {
    if (!tty_) return;
    const auto now = Clock::now();
    if (!force && now - last_ < std::chrono::milliseconds(100)) return;
    last_ = now;
    const double elapsed = std::chrono::duration<double>(now - t0_).count();
    const double rate = elapsed > 0 ? static_cast<double>(done_here) / elapsed : 0.0;
    const std::int64_t done = first_ + done_here;
    const double frac = total_ > 0 ? static_cast<double>(done) / static_cast<double>(total_) : 1;
    const int width = 30;
    const int fill = static_cast<int>(frac * width);
    std::string bar(static_cast<std::size_t>(fill), '=');
    if (fill < width) bar += '>';
    bar.resize(width, ' ');
    const double left = rate > 0 ? static_cast<double>(total_ - done) / rate : 0.0;
    const auto s = static_cast<long>(left);
    std::fprintf(stderr, "\r[%s] %lld/%lld trials  %.1f trials/s  %ld:%02ld left   ", bar.c_str(),
                 static_cast<long long>(done), static_cast<long long>(total_), rate, s / 60,
                 s % 60);
    std::fflush(stderr);
    shown_ = true;
  }

  std::int64_t first_ = 0, total_ = 0;
  bool tty_ = false;
  bool shown_ = false;
  Clock::time_point t0_ = Clock::now(), last_{};
};

}  // namespace

int run_montecarlo(const MonteCarloOptions& opt, const std::string& command_line) {
  ProgressBar bar;
  return run_montecarlo_study(opt, command_line, bar);
}

}  // namespace pkmlab
