// Reading back the numeric CSV files that CsvWriter (experiments/io.hpp) writes: a header of
// names, then rows of doubles. Values round-trip exactly (shortest representation in, strtod-
// exact parsing out). Errors throw pkmlab::Error as "<file>:<line>: column <n> ('<name>'): why".
//
// Accepted: RFC 4180 quoting (a quoted field may hold commas, doubled quotes and newlines),
// "\n" or "\r\n" line ends, a missing final newline. Cells are decimal numbers as std::from_chars
// reads them (no locale; surrounding blanks are ignored). Rejected: a missing or unreadable
// file, an empty file, an empty or duplicate column name, a row with the wrong number of cells,
// a blank line, text or a number out of double's range, nan/inf, and an empty cell in a column
// not listed in CsvReadOptions::allow_empty.
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace pkmlab {

struct CsvReadOptions {
  // If non-empty, the header must be exactly these names in this order.
  std::vector<std::string> expect_header;
  // If non-empty, these columns must be present (any order, others allowed).
  std::vector<std::string> require_columns;
  // Columns whose cells may be empty (CsvWriter's std::nullopt); "*" allows it in every column.
  std::vector<std::string> allow_empty;
};

class CsvTable {
 public:
  const std::string& path() const { return path_; }
  const std::vector<std::string>& names() const { return names_; }
  std::size_t rows() const { return rows_; }
  std::size_t cols() const { return names_.size(); }

  bool has(std::string_view name) const;
  // Column index of `name`; throws pkmlab::Error naming the file and the column if absent.
  std::size_t index(std::string_view name) const;

  // All values of a column. Throws if the column is absent or has an empty cell (use
  // optional_column for those).
  const std::vector<double>& column(std::string_view name) const;
  // The values of a column with nullopt for the empty cells.
  std::vector<std::optional<double>> optional_column(std::string_view name) const;
  // One cell (row 0 = the first data row); nullopt for an empty cell.
  std::optional<double> at(std::size_t row, std::string_view name) const;

  // The file line (1-based) on which data row `row` begins, for error messages.
  std::size_t line_of_row(std::size_t row) const;

 private:
  friend CsvTable read_csv(const std::string& path, const CsvReadOptions& options);
  std::string path_;
  std::vector<std::string> names_;
  std::size_t rows_ = 0;
  std::vector<std::vector<double>> values_;  // per column; NaN marks an empty cell
  std::vector<std::size_t> empties_;         // per column: number of empty cells
  std::vector<std::size_t> row_line_;        // per row: its first line in the file
};

CsvTable read_csv(const std::string& path, const CsvReadOptions& options = {});

}  // namespace pkmlab
