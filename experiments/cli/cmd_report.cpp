// pkmlab report: results/REPORT.md from the result files of the runs (report/report.hpp).
#include <fmt/core.h>

#include "experiments/cli/commands.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/report/report.hpp"

namespace pkmlab {

int run_report(const ReportOptions& opt, const std::string& command_line) {
  report::check_output(opt.results, opt.out);
  // A single file: its folder (the results folder, or the user's) is not the report's set.
  OutputSession session = OutputSession::single_file(opt.out, "report", command_line);
  write_text_atomic(opt.out, report::assemble(opt.results, command_line));
  session.commit();
  fmt::print("wrote {}\n", opt.out);
  return 0;
}

}  // namespace pkmlab
