// pkmlab_bench_plants: runs the benchmarks of bench_plants.cpp (any --benchmark_* flag works)
// and prints the time of one Table-2 IDC run on the Simbody plant over that on ours (real and
// CPU time: on a shared machine the CPU-time ratio is the steadier one).
#include <benchmark/benchmark.h>

#include <cstdio>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace {

// Forwards everything to the display reporter and keeps the real time per run name.
class RatioReporter final : public benchmark::BenchmarkReporter {
 public:
  explicit RatioReporter(benchmark::BenchmarkReporter* display) : display_(display) {}
  bool ReportContext(const Context& context) override { return display_->ReportContext(context); }
  void ReportRuns(const std::vector<Run>& runs) override {
    for (const Run& r : runs)
      if (r.run_type == Run::RT_Iteration && !r.error_occurred)
        times_[r.benchmark_name()] = {r.GetAdjustedRealTime(), r.GetAdjustedCPUTime()};
    display_->ReportRuns(runs);
  }
  void Finalize() override { display_->Finalize(); }
  // Real and CPU time per run (ms), by benchmark name.
  const std::map<std::string, std::pair<double, double>>& times() const { return times_; }

 private:
  benchmark::BenchmarkReporter* display_;
  std::map<std::string, std::pair<double, double>> times_;
};

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  RatioReporter reporter(benchmark::CreateDefaultDisplayReporter());
  benchmark::RunSpecifiedBenchmarks(&reporter);
  const auto& t = reporter.times();
  const auto rigid = t.find("BM_Table2IdcRun/0"), simbody = t.find("BM_Table2IdcRun/1");
  if (rigid != t.end() && simbody != t.end() && rigid->second.first > 0 && rigid->second.second > 0)
    std::fprintf(stderr,
                 "one Table-2 IDC run: rigid %.2f ms, simbody %.2f ms real time (ratio %.1f); "
                 "CPU time ratio simbody / rigid = %.1f\n",
                 rigid->second.first, simbody->second.first,
                 simbody->second.first / rigid->second.first,
                 simbody->second.second / rigid->second.second);
  benchmark::Shutdown();
  return 0;
}
