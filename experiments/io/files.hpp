// Result files: written atomically, CSV with round-trip doubles, run provenance (run.json).
// Outputs are byte-reproducible: no wall-clock time, no locale, shortest round-trip doubles.
#pragma once

#include <cstdint>
#include <initializer_list>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <ostream>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "core/errors.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

// The git hash of the build (compile definition PKMLAB_GIT_HASH), "unknown" without one.
const char* pkmlab_version();

// A file written under a new temporary name (`path + temporary_suffix()`, created exclusively:
// io/guard.hpp) and renamed over `path` by commit(): `path` never
// holds a half-written file. Without commit() (an exception, an early return) the destructor
// removes the temporary file, and so do the signal handlers (io/guard.hpp). Parent directories
// are created. A path that is one of the run's inputs is refused. Within a StagedOutputs the
// rename waits for the whole set. Errors throw pkmlab::Error naming the path and the OS reason.
class AtomicFile {
 public:
  explicit AtomicFile(std::string path);
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  std::ostream& stream();
  // Flushes, checks every write, fsyncs, closes and renames over path. Once only.
  void commit();

  const std::string& path() const { return path_; }
  const std::string& temp_path() const { return tmp_path_; }
  // The system's reason of the first failed write ("No space left on device").
  std::string error_text() const;

 private:
  class Buffer;
  std::string path_, tmp_path_;
  std::unique_ptr<TemporaryFile> registration_;  // removed on SIGINT/SIGTERM
  std::unique_ptr<Buffer> buf_;
  std::unique_ptr<std::ostream> out_;
  bool committed_ = false;
};

void write_text_atomic(const std::string& path, std::string_view text);

// The shortest decimal text that reads back (strtod) as exactly v; locale-independent.
// Throws pkmlab::Error for a non-finite value.
std::string format_double(double v);
// format_double of the value, or "" (an empty CSV cell) without one.
std::string format_double(const std::optional<double>& v);

// A CSV field as RFC 4180 quotes it: as is, or in double quotes (a quote doubled) when it holds a
// comma, a quote or a line break.
std::string csv_field(const std::string& s);
// A markdown table cell's text: '|' and '\\' escaped, so that a label cannot split the row.
std::string md_cell(const std::string& s);

// CSV (RFC 4180 quoting for header names; "\n" line ends) over a stream. Doubles are written as
// the shortest round-trip representation. A non-finite value throws pkmlab::Error naming the
// column and the row, and nothing of that row is written; an empty cell is written only for an
// explicit std::nullopt through the std::optional overload.
class CsvWriter {
 public:
  explicit CsvWriter(std::ostream& out) : out_(out) {}
  // Over an AtomicFile: a failed write names the file and the system's reason.
  explicit CsvWriter(AtomicFile& file) : out_(file.stream()), file_(&file) {}

  void header(const std::vector<std::string>& names);
  void row(std::span<const double> values);
  void row(std::initializer_list<double> values) { row(std::span<const double>(values)); }
  void row(const std::vector<double>& values) { row(std::span<const double>(values)); }
  void row(std::span<const std::optional<double>> values);
  void row(const std::vector<std::optional<double>>& values) {
    row(std::span<const std::optional<double>>(values));
  }
  // Numbers, then text cells (RFC 4180-quoted) at the row's end: a status, a reason.
  void row(std::span<const std::optional<double>> values, std::span<const std::string> text);

  std::size_t rows() const { return rows_; }  // data rows written (without the header)
  std::size_t columns() const { return names_.size(); }

 private:
  std::string column_name(std::size_t i) const;
  void check_width(std::size_t n) const;
  void emit(const std::string& line);

  std::ostream& out_;
  const AtomicFile* file_ = nullptr;
  std::vector<std::string> names_;
  bool has_header_ = false;
  std::size_t rows_ = 0;
};

// Writes the CSV file `path` atomically (nothing of it on an Error): the header, then the rows
// that rows(csv) writes.
template <class Rows>
void write_csv(const std::string& path, const std::vector<std::string>& header, Rows&& rows) {
  AtomicFile file(path);
  CsvWriter csv(file);
  csv.header(header);
  rows(csv);
  file.commit();
}

// Provenance of a run, written beside its results.
struct RunInfo {
  std::string command;                // the command line (see command_line())
  std::string config_file;            // as given on the command line; may be empty
  std::string config_text;            // the configuration as read (reproduces the run)
  std::optional<std::uint64_t> seed;  // random seed, for runs that draw random numbers
  // A composed configuration (extends): every file of the chain with its text, bases first;
  // config_text is then the merged document. Empty for a single file.
  std::vector<std::pair<std::string, std::string>> config_files;
};

// The version of the result sets' layout, recorded in every run.json as "schema" (the README's
// migration note says what changed between versions).
inline constexpr int kResultSchema = 2;  // 2: each machine's results under results/<machine>/

// argv joined with spaces, each argument shell-quoted where needed.
std::string command_line(int argc, const char* const* argv);

// Writes dir/run.json atomically:
//   {"pkmlab_version": ..., "schema": kResultSchema, "command": ...,
//    "config": {"file": ..., "text": ...}, "seed": ...,
//    <the members of extra>}
// with "config": {..., "files": [{"path": ..., "text": ...}, ...]} for a composed configuration.
// `extra` must be null or an object whose keys do not clash with those above.
void write_run_info(const std::string& dir, const RunInfo& info,
                    const nlohmann::json& extra = nlohmann::json::object());
// The provenance of a single-file output (kinematics --out F, inverse-dynamics --out F), in its
// own file `F.run.json`: a folder's run.json (a user's, or another set's manifest) is never
// replaced by it.
std::string single_file_run_info_path(const std::string& output);
void write_run_info_file(const std::string& path, const RunInfo& info,
                         const nlohmann::json& extra = nlohmann::json::object());

// A JSON result file read back (a run.json, a study's summary): read_input_file_if_present
// (a regular file of at most kMaxResultBytes, registered as an input), then parsed; nullopt when
// absent; "PATH: not valid JSON: ..." on a syntax error.
std::optional<nlohmann::json> read_json_input_if_present(const std::string& path);

// JSON with indent 2 and a trailing newline, atomically. A non-finite number anywhere in `j`
// (which nlohmann would write as null) throws pkmlab::Error naming its JSON pointer.
void write_json_atomic(const std::string& path, const nlohmann::json& j);

}  // namespace pkmlab
