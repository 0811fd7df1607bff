#include "experiments/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <streambuf>
#include <system_error>

#include "experiments/io/guard.hpp"

#ifndef PKMLAB_GIT_HASH
#define PKMLAB_GIT_HASH "unknown"
#endif

namespace pkmlab {

const char* pkmlab_version() { return PKMLAB_GIT_HASH; }

// ---------------------------------------------------------------------------------------------
// AtomicFile

// A stream buffer over a POSIX file descriptor that keeps the errno of its first failed write.
class AtomicFile::Buffer : public std::streambuf {
 public:
  explicit Buffer(int fd) : fd_(fd), data_(1 << 16) {
    setp(data_.data(), data_.data() + data_.size());
  }
  ~Buffer() override { close_fd(); }
  Buffer(const Buffer&) = delete;
  Buffer& operator=(const Buffer&) = delete;

  int error() const { return error_; }
  bool drain() {
    const std::size_t n = static_cast<std::size_t>(pptr() - pbase());
    const bool ok = write_all(pbase(), n);
    setp(data_.data(), data_.data() + data_.size());
    return ok;
  }
  // fsync and close; false (with error()) on failure.
  bool sync_and_close() {
    if (fd_ < 0) return error_ == 0;
    if (error_ == 0 && ::fsync(fd_) != 0) error_ = errno;
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0 && error_ == 0) error_ = errno;
    return error_ == 0;
  }
  void close_fd() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }

 protected:
  int_type overflow(int_type ch) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(ch, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(ch);
      pbump(1);
    }
    return traits_type::not_eof(ch);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool write_all(const char* p, std::size_t n) {
    if (error_ != 0) return false;
    if (fd_ < 0) {
      error_ = EBADF;
      return false;
    }
    while (n > 0) {
      const ssize_t w = ::write(fd_, p, n);
      if (w < 0) {
        if (errno == EINTR) continue;
        error_ = errno;
        return false;
      }
      p += w;
      n -= static_cast<std::size_t>(w);
    }
    return true;
  }

  int fd_ = -1;
  int error_ = 0;
  std::vector<char> data_;
};

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
  if (path_.empty()) throw Error("AtomicFile: empty path");
  refuse_if_input(path_);
  const std::filesystem::path parent = std::filesystem::path(path_).parent_path();
  if (!parent.empty()) {
    std::error_code ec;
    std::filesystem::create_directories(parent, ec);
    if (ec)
      throw Error("cannot create directory '" + parent.string() + "' for '" + path_ +
                  "': " + ec.message());
  }
  const CreatedTemporary created = create_temporary_file(path_);
  tmp_path_ = created.path;
  const int fd = created.fd;
  registration_ = std::make_unique<TemporaryFile>(tmp_path_);
  buf_ = std::make_unique<Buffer>(fd);
  out_ = std::make_unique<std::ostream>(buf_.get());
}

std::string AtomicFile::error_text() const {
  const int err = buf_ ? buf_->error() : 0;
  return err != 0 ? os_reason(err) : "the stream failed";
}

AtomicFile::~AtomicFile() {
  out_.reset();
  buf_.reset();  // closes the descriptor if still open
  if (!committed_) ::unlink(tmp_path_.c_str());
}

std::ostream& AtomicFile::stream() { return *out_; }

void AtomicFile::commit() {
  if (committed_) throw Error("AtomicFile: '" + path_ + "' already committed");
  out_->flush();
  const bool stream_ok = static_cast<bool>(*out_) && buf_->drain();
  const bool closed_ok = buf_->sync_and_close() && stream_ok;
  if (!closed_ok) {
    const int err = buf_->error() != 0 ? buf_->error() : EIO;
    ::unlink(tmp_path_.c_str());
    throw Error("cannot write '" + path_ + "': " + os_reason(err));
  }
  committed_ = true;  // the temporary now belongs to commit_file (renamed, or staged)
  commit_file(tmp_path_, path_);
}

void write_text_atomic(const std::string& path, std::string_view text) {
  AtomicFile f(path);
  f.stream().write(text.data(), static_cast<std::streamsize>(text.size()));
  f.commit();
}

// ---------------------------------------------------------------------------------------------
// CSV

std::string format_double(const std::optional<double>& v) {
  return v ? format_double(*v) : std::string();
}

std::string format_double(double v) {
  if (!std::isfinite(v)) throw Error("format_double: non-finite value");
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, res.ptr);
}

std::string csv_field(const std::string& s) {
  if (s.find_first_of(",\"\r\n") == std::string::npos) return s;
  std::string out = "\"";
  for (const char ch : s) {
    if (ch == '"') out += '"';
    out += ch;
  }
  out += '"';
  return out;
}

std::string md_cell(const std::string& s) {
  std::string out;
  for (const char ch : s) {
    if (ch == '|' || ch == '\\') out += '\\';
    out += ch;
  }
  return out;
}

std::string CsvWriter::column_name(std::size_t i) const {
  if (has_header_ && i < names_.size())
    return "'" + names_[i] + "' (column " + std::to_string(i + 1) + ")";
  return "column " + std::to_string(i + 1);
}

void CsvWriter::check_width(std::size_t n) const {
  if (has_header_ && n != names_.size())
    throw Error("CSV data row " + std::to_string(rows_ + 1) + " has " + std::to_string(n) +
                " values for " + std::to_string(names_.size()) + " columns");
}

void CsvWriter::emit(const std::string& line) {
  out_ << line;
  if (!out_) {
    if (file_ != nullptr)
      throw Error("cannot write '" + file_->path() + "' (CSV data row " +
                  std::to_string(rows_ + 1) + "): " + file_->error_text());
    throw Error("CSV: write failed at data row " + std::to_string(rows_ + 1));
  }
}

void CsvWriter::header(const std::vector<std::string>& names) {
  if (has_header_ || rows_ > 0) throw Error("CSV: header must come first, once");
  if (names.empty()) throw Error("CSV: empty header");
  std::string line;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) line += ',';
    line += csv_field(names[i]);
  }
  line += '\n';
  names_ = names;
  has_header_ = true;
  emit(line);
}

void CsvWriter::row(std::span<const double> values) {
  check_width(values.size());
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (!std::isfinite(values[i]))
      throw Error("CSV " + column_name(i) + ", data row " + std::to_string(rows_ + 1) +
                  ": non-finite value " + (std::isnan(values[i]) ? "nan" : "inf"));
    if (i > 0) line += ',';
    line += format_double(values[i]);
  }
  line += '\n';
  emit(line);
  ++rows_;
}

void CsvWriter::row(std::span<const std::optional<double>> values) { row(values, {}); }

void CsvWriter::row(std::span<const std::optional<double>> values,
                    std::span<const std::string> text) {
  check_width(values.size() + text.size());
  std::string line;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (values[i] && !std::isfinite(*values[i]))
      throw Error("CSV " + column_name(i) + ", data row " + std::to_string(rows_ + 1) +
                  ": non-finite value " + (std::isnan(*values[i]) ? "nan" : "inf") +
                  " (use std::nullopt for an empty cell)");
    if (i > 0) line += ',';
    if (values[i]) line += format_double(*values[i]);
  }
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (i > 0 || !values.empty()) line += ',';
    line += csv_field(text[i]);
  }
  line += '\n';
  emit(line);
  ++rows_;
}

// ---------------------------------------------------------------------------------------------
// Provenance and JSON

std::string command_line(int argc, const char* const* argv) {
  std::string out;
  for (int i = 0; i < argc; ++i) {
    const std::string_view a = argv[i] ? argv[i] : "";
    if (i > 0) out += ' ';
    const bool safe = !a.empty() && a.find_first_not_of(
                                        "abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ"
                                        "0123456789_./=:,+-@%") == std::string_view::npos;
    if (safe) {
      out += a;
    } else {
      out += '\'';
      for (const char ch : a) {
        if (ch == '\'')
          out += "'\\''";
        else
          out += ch;
      }
      out += '\'';
    }
  }
  return out;
}

namespace {

std::string pointer_token(const std::string& key) {
  std::string out;
  for (const char ch : key) {
    if (ch == '~')
      out += "~0";
    else if (ch == '/')
      out += "~1";
    else
      out += ch;
  }
  return out;
}

void require_finite(const nlohmann::json& j, const std::string& ptr, const std::string& path) {
  if (j.is_number_float()) {
    const double v = j.get<double>();
    if (!std::isfinite(v))
      throw Error("cannot write '" + path + "': non-finite number at JSON pointer '" + ptr +
                  "' (JSON has no nan/inf)");
  } else if (j.is_object()) {
    for (auto it = j.begin(); it != j.end(); ++it)
      require_finite(it.value(), ptr + "/" + pointer_token(it.key()), path);
  } else if (j.is_array()) {
    for (std::size_t i = 0; i < j.size(); ++i)
      require_finite(j[i], ptr + "/" + std::to_string(i), path);
  }
}

}  // namespace

std::optional<nlohmann::json> read_json_input_if_present(const std::string& path) {
  const std::optional<std::string> text =
      read_input_file_if_present(path, kMaxResultBytes, "result file");
  if (!text) return std::nullopt;
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw Error(path + ": not valid JSON: " + e.what());
  }
}

void write_json_atomic(const std::string& path, const nlohmann::json& j) {
  require_finite(j, "", path);
  std::string text;
  try {
    text = j.dump(2);
  } catch (const nlohmann::json::exception& e) {
    throw Error("cannot write '" + path + "': " + e.what());
  }
  text += '\n';
  write_text_atomic(path, text);
}

void write_run_info(const std::string& dir, const RunInfo& info, const nlohmann::json& extra) {
  write_run_info_file((std::filesystem::path(dir) / "run.json").string(), info, extra);
}

std::string single_file_run_info_path(const std::string& output) { return output + ".run.json"; }

void write_run_info_file(const std::string& path, const RunInfo& info,
                         const nlohmann::json& extra) {
  nlohmann::json j = nlohmann::json::object();
  j["pkmlab_version"] = pkmlab_version();
  j["schema"] = kResultSchema;
  j["command"] = info.command;
  j["config"] = {{"file", info.config_file}, {"text", info.config_text}};
  if (!info.config_files.empty()) {
    nlohmann::json files = nlohmann::json::array();
    for (const auto& [file, text] : info.config_files)
      files.push_back({{"path", file}, {"text", text}});
    j["config"]["files"] = std::move(files);
  }
  if (info.seed) j["seed"] = *info.seed;
  if (!extra.is_null()) {
    if (!extra.is_object()) throw Error("write_run_info('" + path + "'): extra must be an object");
    for (auto it = extra.begin(); it != extra.end(); ++it) {
      if (j.contains(it.key()))
        throw Error("write_run_info('" + path + "'): extra key '" + it.key() +
                    "' clashes with a reserved key");
      j[it.key()] = it.value();
    }
  }
  write_json_atomic(path, j);
}

}  // namespace pkmlab
