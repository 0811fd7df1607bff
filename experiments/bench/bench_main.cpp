// `pkmlab bench [--out DIR] [--benchmark_* ...]`: the benchmarks of bench_closed_loop.cpp and
// bench_montecarlo.cpp. With --out, Google Benchmark's JSON (its context: date, host, CPUs,
// clock, load) goes to DIR/bench.json with DIR/run.json beside it, staged and committed whole;
// the figures are wall-clock times on a shared machine, not reproducible.
#include <benchmark/benchmark.h>
#include <fmt/core.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "core/errors.hpp"
#include "experiments/cli/commands.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

int run_bench(std::vector<std::string> args, const std::string& command) {
  namespace fs = std::filesystem;
  std::optional<std::string> out;
  std::vector<std::string> pass;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--out") {
      if (i + 1 >= args.size()) throw Error("bench --out: needs a directory");
      out = args[++i];
    } else if (args[i].rfind("--out=", 0) == 0) {
      out = args[i].substr(6);
    } else {
      pass.push_back(args[i]);
    }
  }
  std::optional<OutputSession> session;
  std::optional<TemporaryFile> registration;
  std::string raw;
  struct RemoveAtExit {  // the raw file goes on every path out, an error's too
    const std::string& path;
    ~RemoveAtExit() {
      if (!path.empty()) std::remove(path.c_str());
    }
  } remove_raw{raw};
  if (out) {
    for (const std::string& a : pass)
      if (a.rfind("--benchmark_out", 0) == 0)
        throw Error("bench: --out writes DIR/bench.json; drop " + a);
    session.emplace(*out, "bench", command);
    // A new file of ours (created exclusively), which Google Benchmark then reopens by name:
    // never a name planted beforehand.
    const CreatedTemporary t = create_temporary_file((fs::path(*out) / ".bench.json.raw").string());
    ::close(t.fd);
    raw = t.path;
    registration.emplace(raw);
    pass.push_back("--benchmark_out=" + raw);
    pass.push_back("--benchmark_out_format=json");
  }
  std::vector<char*> argv;
  static std::string prog = "pkmlab bench";
  argv.push_back(prog.data());
  for (auto& a : pass) argv.push_back(a.data());
  int argc = static_cast<int>(argv.size());
  benchmark::Initialize(&argc, argv.data());
  if (benchmark::ReportUnrecognizedArguments(argc, argv.data())) return 2;
  const std::size_t ran = benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  if (ran == 0) {
    // An empty selection writes nothing and says so, with or without --out.
    std::string filter = "(none given)";
    for (const std::string& a : pass)
      if (a.rfind("--benchmark_filter=", 0) == 0) filter = a.substr(19);
    throw Error("bench: no benchmark matches --benchmark_filter=" + filter +
                "; `pkmlab bench --benchmark_list_tests` lists them");
  }
  if (out) {
    nlohmann::json j;
    {
      std::ifstream in(raw);
      if (!in) throw Error("bench: Google Benchmark wrote no " + raw);
      j = nlohmann::json::parse(in, nullptr, false);
    }
    if (j.is_discarded()) throw Error("bench: " + raw + " is not valid JSON");
    const std::string path = (fs::path(*out) / "bench.json").string();
    write_json_atomic(path, j);
    write_run_info(*out, RunInfo{command, "", "", std::nullopt, {}},
                   {{"outputs", {path}}, {"reproducible", false}});
    session->commit();
    fmt::print("wrote {} and {}\n", path, (fs::path(*out) / "run.json").string());
  }
  return 0;
}

}  // namespace pkmlab
