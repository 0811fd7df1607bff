// pkmlab report: results/REPORT.md from the result files of the runs (report/report.hpp).
#include <fmt/core.h>

#include <filesystem>

#include "experiments/cli/commands.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab {

int run_report(const ReportOptions& opt, const std::string& command_line) {
  report::check_output(opt.results, opt.out);
  const std::string dir = std::filesystem::path(opt.out).parent_path().string();
  OutputSession session(dir.empty() ? "." : dir, "report", command_line);
  write_text_atomic(opt.out, report::assemble(opt.results, command_line));
  session.commit();
  fmt::print("wrote {}\n", opt.out);
  return 0;
}

}  // namespace pkmlab
