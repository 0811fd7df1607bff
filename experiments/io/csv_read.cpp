#include "experiments/io/csv_read.hpp"

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>
#include <system_error>

#include "core/errors.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace {

struct Field {
  std::string text;
  bool quoted = false;
};

struct Record {
  std::size_t line = 0;  // where the record begins
  std::vector<Field> fields;
};

std::string where(const std::string& path, std::size_t line) {
  return path + ":" + std::to_string(line) + ": ";
}

// A cell's text for a message: quoted, shortened, control characters escaped.
std::string show(std::string_view s) {
  std::string out = "'";
  for (std::size_t i = 0; i < s.size() && i < 40; ++i) {
    const char c = s[i];
    if (c == '\n')
      out += "\\n";
    else if (c == '\r')
      out += "\\r";
    else
      out += c;
  }
  if (s.size() > 40) out += "...";
  return out + "'";
}

std::vector<Record> parse_records(const std::string& s, const std::string& path) {
  std::vector<Record> records;
  const std::size_t n = s.size();
  std::size_t i = 0;
  std::size_t line = 1;
  while (i < n) {
    Record rec;
    rec.line = line;
    for (;;) {
      Field f;
      if (i < n && s[i] == '"') {
        f.quoted = true;
        const std::size_t open_line = line;
        ++i;
        for (;;) {
          if (i >= n)
            throw Error(where(path, open_line) + "column " + std::to_string(rec.fields.size() + 1) +
                        ": unterminated quoted field");
          const char c = s[i];
          if (c == '"') {
            if (i + 1 < n && s[i + 1] == '"') {
              f.text += '"';
              i += 2;
            } else {
              ++i;
              break;
            }
          } else {
            if (c == '\n') ++line;
            f.text += c;
            ++i;
          }
        }
        if (i + 1 < n && s[i] == '\r' && s[i + 1] == '\n') ++i;
        if (i < n && s[i] != ',' && s[i] != '\n')
          throw Error(where(path, line) + "column " + std::to_string(rec.fields.size() + 1) +
                      ": text after the closing quote of a quoted field");
      } else {
        const std::size_t start = i;
        while (i < n && s[i] != ',' && s[i] != '\n') ++i;
        f.text.assign(s, start, i - start);
        if (!f.text.empty() && f.text.back() == '\r' && (i >= n || s[i] == '\n')) f.text.pop_back();
      }
      rec.fields.push_back(std::move(f));
      if (i >= n) break;
      if (s[i] == ',') {
        ++i;
        continue;
      }
      ++i;  // '\n'
      ++line;
      break;
    }
    records.push_back(std::move(rec));
  }
  return records;
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

bool contains(const std::vector<std::string>& v, std::string_view s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

}  // namespace

bool CsvTable::has(std::string_view name) const { return contains(names_, name); }

std::size_t CsvTable::index(std::string_view name) const {
  const auto it = std::find(names_.begin(), names_.end(), name);
  if (it == names_.end()) throw Error(path_ + ": no column '" + std::string(name) + "'");
  return static_cast<std::size_t>(it - names_.begin());
}

const std::vector<double>& CsvTable::column(std::string_view name) const {
  const std::size_t j = index(name);
  if (empties_[j] > 0) {
    std::size_t r = 0;
    while (r < rows_ && !std::isnan(values_[j][r])) ++r;
    throw Error(where(path_, line_of_row(r)) + "column " + std::to_string(j + 1) + " ('" +
                names_[j] + "'): empty cell (" + std::to_string(empties_[j]) +
                " in this column) where a number is required");
  }
  return values_[j];
}

std::vector<std::optional<double>> CsvTable::optional_column(std::string_view name) const {
  const std::size_t j = index(name);
  std::vector<std::optional<double>> out(rows_);
  for (std::size_t r = 0; r < rows_; ++r)
    if (!std::isnan(values_[j][r])) out[r] = values_[j][r];
  return out;
}

std::optional<double> CsvTable::at(std::size_t row, std::string_view name) const {
  const std::size_t j = index(name);
  if (row >= rows_)
    throw Error(path_ + ": row " + std::to_string(row) + " out of range (" + std::to_string(rows_) +
                " data rows)");
  const double v = values_[j][row];
  if (std::isnan(v)) return std::nullopt;
  return v;
}

std::size_t CsvTable::line_of_row(std::size_t row) const {
  if (row >= row_line_.size())
    throw Error(path_ + ": row " + std::to_string(row) + " out of range (" + std::to_string(rows_) +
                " data rows)");
  return row_line_[row];
}

CsvTable read_csv(const std::string& path, const CsvReadOptions& options) {
  const std::optional<std::string> read =
      read_input_file_if_present(path, kMaxResultBytes, "CSV file");
  if (!read) throw Error("cannot open CSV '" + path + "': " + std::strerror(ENOENT));
  const std::string& text = *read;
  if (text.empty()) throw Error(path + ": empty file (no header)");

  std::vector<Record> records = parse_records(text, path);

  CsvTable t;
  t.path_ = path;
  // Header.
  const Record& head = records.front();
  for (std::size_t j = 0; j < head.fields.size(); ++j) {
    const std::string& name = head.fields[j].text;
    if (name.empty())
      throw Error(where(path, head.line) + "column " + std::to_string(j + 1) +
                  ": empty column name");
    if (contains(t.names_, name))
      throw Error(where(path, head.line) + "column " + std::to_string(j + 1) +
                  ": duplicate column name '" + name + "'");
    t.names_.push_back(name);
  }
  if (!options.expect_header.empty()) {
    const auto& want = options.expect_header;
    const std::size_t common = std::min(want.size(), t.names_.size());
    for (std::size_t j = 0; j < common; ++j)
      if (t.names_[j] != want[j])
        throw Error(where(path, head.line) + "column " + std::to_string(j + 1) +
                    ": unexpected header: expected '" + want[j] + "', found " + show(t.names_[j]));
    if (want.size() != t.names_.size())
      throw Error(where(path, head.line) + "unexpected header: expected " +
                  std::to_string(want.size()) + " columns, found " +
                  std::to_string(t.names_.size()) +
                  (want.size() > t.names_.size() ? " (first missing: '" + want[common] + "')"
                                                 : " (first extra: '" + t.names_[common] + "')"));
  }
  for (const std::string& name : options.require_columns)
    if (!contains(t.names_, name))
      throw Error(where(path, head.line) + "missing required column '" + name + "'");

  const std::size_t ncol = t.names_.size();
  const bool all_may_be_empty = contains(options.allow_empty, "*");
  std::vector<bool> may_be_empty(ncol);
  for (std::size_t j = 0; j < ncol; ++j)
    may_be_empty[j] = all_may_be_empty || contains(options.allow_empty, t.names_[j]);

  t.values_.assign(ncol, {});
  t.empties_.assign(ncol, 0);
  const std::size_t nrows = records.size() - 1;
  for (auto& col : t.values_) col.reserve(nrows);
  t.row_line_.reserve(nrows);

  for (std::size_t r = 1; r < records.size(); ++r) {
    const Record& rec = records[r];
    const bool blank =
        rec.fields.size() == 1 && !rec.fields[0].quoted && rec.fields[0].text.empty();
    if (blank && !(ncol == 1 && may_be_empty[0])) throw Error(where(path, rec.line) + "blank line");
    if (rec.fields.size() != ncol)
      throw Error(where(path, rec.line) + "row has " + std::to_string(rec.fields.size()) +
                  " cells for " + std::to_string(ncol) + " columns");
    for (std::size_t j = 0; j < ncol; ++j) {
      const auto col = [&] {
        return where(path, rec.line) + "column " + std::to_string(j + 1) + " ('" + t.names_[j] +
               "'): ";
      };
      std::string_view cell = trim(rec.fields[j].text);
      if (cell.empty()) {
        if (!may_be_empty[j]) throw Error(col() + "empty cell where a number is required");
        t.values_[j].push_back(std::numeric_limits<double>::quiet_NaN());
        ++t.empties_[j];
        continue;
      }
      std::string_view num = cell;
      if (num.size() > 1 && num.front() == '+' && num[1] != '-' && num[1] != '+')
        num.remove_prefix(1);
      double v = 0.0;
      const auto res = std::from_chars(num.data(), num.data() + num.size(), v);
      if (res.ec == std::errc::result_out_of_range)
        throw Error(col() + "number " + show(cell) + " out of the range of double");
      if (res.ec != std::errc() || res.ptr != num.data() + num.size())
        throw Error(col() + "not a number: " + show(cell));
      if (!std::isfinite(v)) throw Error(col() + "non-finite value " + show(cell));
      t.values_[j].push_back(v);
    }
    t.row_line_.push_back(rec.line);
  }
  t.rows_ = nrows;
  return t;
}

}  // namespace pkmlab
