// Files for the tests: the source tree (PKMLAB_SOURCE_DIR, set by ctest) and a fresh temporary
// directory per test, removed afterwards.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pkmlab::testing {

// The source root: $PKMLAB_SOURCE_DIR (set by ctest), else derived from this header's path.
inline std::string source_dir() {
  if (const char* env = std::getenv("PKMLAB_SOURCE_DIR")) return env;
  // tests/support/files.hpp -> the source root.
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path().string();
}

// A new empty directory under the system's temporary directory, named after `tag`, the process
// and a counter; removed with its contents when the object dies unless keep() was called.
class TempDir {
 public:
  explicit TempDir(const std::string& tag) {
    static std::atomic<int> counter{0};
    path_ = std::filesystem::temp_directory_path() /
            ("pkmlab_" + tag + "_" + std::to_string(::getpid()) + "_" + std::to_string(counter++));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    if (!keep_) std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  void keep() { keep_ = true; }  // e.g. on failure, for inspection

 private:
  std::filesystem::path path_;
  bool keep_ = false;
};

// A fixture with a fresh temporary directory per test (a TempDir named after `tag`): path(name)
// is a file in it.
class TempDirTest : public ::testing::Test {
 protected:
  explicit TempDirTest(const std::string& tag) : tmp_(tag) {}
  std::string path(const std::string& name) const { return tmp_.file(name); }

  TempDir tmp_;
};

// The whole file as bytes ("" if it cannot be read).
inline std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Every entry below `dir` (recursively) that keep(entry) accepts, as its path relative to `dir`,
// sorted.
template <class Keep>
std::vector<std::string> entries_below(const std::filesystem::path& dir, Keep&& keep) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::recursive_directory_iterator(dir))
    if (keep(e)) out.push_back(std::filesystem::relative(e.path(), dir).string());
  std::sort(out.begin(), out.end());
  return out;
}

// Every entry below `dir`, relative to it, sorted.
inline std::vector<std::string> entries_below(const std::filesystem::path& dir) {
  return entries_below(dir, [](const std::filesystem::directory_entry&) { return true; });
}

}  // namespace pkmlab::testing
