#include "experiments/io/guard.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <mutex>

#include "core/errors.hpp"

namespace pkmlab {

namespace {

// ---- inputs

struct Input {
  dev_t dev;
  ino_t ino;
  std::string path;
};
std::mutex inputs_mutex;
std::vector<Input>& inputs() {
  static std::vector<Input> v;
  return v;
}

// ---- temporaries: a fixed table the signal handlers can walk without allocating or locking.

constexpr int kSlots = 256;
constexpr std::size_t kPathMax = 4096;
struct Slot {
  std::atomic<bool> used{false};
  char path[kPathMax];
};
std::array<Slot, kSlots>& slots() {
  static std::array<Slot, kSlots> s;
  return s;
}
std::mutex slots_mutex;

extern "C" void remove_temporaries_and_die(int sig) {
  for (Slot& s : slots())
    if (s.used.load(std::memory_order_acquire)) ::unlink(s.path);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

thread_local StagedOutputs* current_stage = nullptr;

}  // namespace

std::string os_reason(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

void register_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  for (const Input& in : inputs())
    if (in.dev == st.st_dev && in.ino == st.st_ino) return;
  inputs().push_back({st.st_dev, st.st_ino, path});
}

namespace {

// The registered input that `path` is (by identity), if any; a file that does not exist is
// nobody's input.
std::optional<std::string> input_named_by(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return std::nullopt;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  for (const Input& in : inputs())
    if (in.dev == st.st_dev && in.ino == st.st_ino) return in.path;
  return std::nullopt;
}

}  // namespace

void refuse_if_input(const std::string& output) {
  if (const std::optional<std::string> in = input_named_by(output))
    throw Error("refusing to write '" + output + "': it is an input of this run ('" + *in +
                "'); choose another output path");
}

std::optional<std::string> read_regular_file_if_present(const std::string& path,
                                                        std::uint64_t max_bytes, const char* what) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
  if (fd < 0) {
    const int err = errno;
    if (err == ENOENT) return std::nullopt;
    throw Error("cannot open '" + path + "': " + os_reason(err));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    ::close(fd);
    const char* kind = S_ISDIR(st.st_mode)    ? "is a directory, not a regular file"
                       : S_ISFIFO(st.st_mode) ? "is a FIFO (a named pipe), not a regular file"
                                              : "is a device or a socket, not a regular file";
    throw Error("cannot read '" + path + "' as a " + what + ": it " + kind);
  }
  const auto too_large = [&](std::uint64_t n) {
    return Error("cannot read '" + path + "' as a " + what + ": " + std::to_string(n) +
                 " bytes or more, above the " + std::to_string(max_bytes) + " a " + what +
                 " may have");
  };
  if (static_cast<std::uint64_t>(st.st_size) > max_bytes) {
    ::close(fd);
    throw too_large(static_cast<std::uint64_t>(st.st_size));
  }
  std::string text(static_cast<std::size_t>(st.st_size), '\0');
  std::size_t done = 0;
  char extra = 0;
  for (;;) {
    // Up to the size seen, then one byte more: a file that grows while read is still bounded.
    char* at = done < text.size() ? text.data() + done : &extra;
    const std::size_t want = done < text.size() ? text.size() - done : 1;
    const ssize_t r = ::read(fd, at, want);
    if (r < 0 && errno == EINTR) continue;
    if (r < 0) {
      const int err = errno;
      ::close(fd);
      throw Error("cannot read '" + path + "': " + os_reason(err));
    }
    if (r == 0) break;
    if (at == &extra) {
      ::close(fd);
      if (text.size() + 1 > max_bytes) throw too_large(text.size() + 1);
      throw Error("cannot read '" + path + "': it grew while being read");
    }
    done += static_cast<std::size_t>(r);
  }
  ::close(fd);
  text.resize(done);
  return text;
}

std::optional<std::string> read_input_file_if_present(const std::string& path,
                                                      std::uint64_t max_bytes, const char* what) {
  std::optional<std::string> text = read_regular_file_if_present(path, max_bytes, what);
  if (text) register_input(path);
  return text;
}

std::string read_input_file(const std::string& path, std::uint64_t max_bytes, const char* what) {
  std::optional<std::string> text = read_input_file_if_present(path, max_bytes, what);
  if (!text) throw Error("cannot open '" + path + "': " + os_reason(ENOENT));
  return std::move(*text);
}

bool is_input(const std::string& path) { return input_named_by(path).has_value(); }

void clear_inputs() {
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  inputs().clear();
}

void install_cleanup_on_signals() {
  static std::once_flag once;
  std::call_once(once, [] {
    for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
      struct sigaction sa {};
      sa.sa_handler = &remove_temporaries_and_die;
      sigemptyset(&sa.sa_mask);
      sa.sa_flags = 0;
      ::sigaction(sig, &sa, nullptr);
    }
  });
}

TemporaryFile::TemporaryFile(const std::string& path) {
  if (path.size() + 1 > kPathMax) return;  // not cleaned up on a signal; still removed normally
  const std::lock_guard<std::mutex> lock(slots_mutex);
  for (int i = 0; i < kSlots; ++i) {
    Slot& s = slots()[static_cast<std::size_t>(i)];
    if (s.used.load(std::memory_order_relaxed)) continue;
    std::memcpy(s.path, path.c_str(), path.size() + 1);
    s.used.store(true, std::memory_order_release);
    slot_ = i;
    return;
  }
}

TemporaryFile::~TemporaryFile() {
  if (slot_ < 0) return;
  const std::lock_guard<std::mutex> lock(slots_mutex);
  slots()[static_cast<std::size_t>(slot_)].used.store(false, std::memory_order_release);
}

const std::string& temporary_host() {
  static const std::string host = [] {
    char name[256] = {0};
    if (::gethostname(name, sizeof name - 1) != 0 || name[0] == 0) return std::string("host");
    std::string h(name);
    for (char& c : h)
      if (c == '/' || c == '.') c = '_';  // one path component, no dot: the name parses back
    return h;
  }();
  return host;
}

std::string temporary_suffix() {
  static std::atomic<unsigned long> counter{0};
  return ".tmp." + temporary_host() + "." + std::to_string(static_cast<long long>(::getpid())) +
         "." + std::to_string(counter.fetch_add(1));
}

namespace {

// The first of the next 64 names `path + temporary_suffix()` that `create` (O_EXCL or mkdir)
// makes anew; a name that exists, whatever it is, is skipped. `create` returns -1 with errno.
template <class Create>
std::pair<int, std::string> create_new_name(const std::string& path, const char* what,
                                            Create create) {
  for (int attempt = 0; attempt < 64; ++attempt) {
    std::string tmp = path + temporary_suffix();
    const int r = create(tmp);
    if (r >= 0) return {r, std::move(tmp)};
    const int err = errno;
    if (err != EEXIST)
      throw Error("cannot create the temporary " + std::string(what) + " '" + tmp + "' (for '" +
                  path + "'): " + os_reason(err));
  }
  throw Error("cannot create a temporary " + std::string(what) + " beside '" + path +
              "': 64 names in a row exist already (planted under this process's names?)");
}

}  // namespace

CreatedTemporary create_temporary_file(const std::string& path) {
  auto [fd, tmp] = create_new_name(path, "file", [](const std::string& t) {
    return ::open(t.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_NOFOLLOW | O_CLOEXEC, 0666);
  });
  return {fd, std::move(tmp)};
}

std::string create_temporary_directory(const std::string& path) {
  return create_new_name(path, "folder",
                         [](const std::string& t) { return ::mkdir(t.c_str(), 0777); })
      .second;
}

int open_own_regular_file(const std::string& path, int flags, const char* what) {
  const int fd = ::open(path.c_str(), flags | O_NOFOLLOW | O_NONBLOCK | O_CLOEXEC, 0666);
  if (fd < 0) {
    const int err = errno;
    if (err == ELOOP)
      throw Error("refusing the " + std::string(what) + " '" + path +
                  "': it is a symbolic link, which pkmlab never follows; remove it");
    throw Error("cannot open the " + std::string(what) + " '" + path + "': " + os_reason(err));
  }
  struct stat st {};
  const bool regular = ::fstat(fd, &st) == 0 && S_ISREG(st.st_mode);
  if (!regular || st.st_nlink != 1) {
    ::close(fd);
    throw Error("refusing the " + std::string(what) + " '" + path + "': " +
                (!regular ? std::string("it is not a regular file (a FIFO, a device or a folder)")
                          : "it has " + std::to_string(st.st_nlink) +
                                " hard links (another file's contents)") +
                "; remove it");
  }
  return fd;
}

OutputLock::OutputLock(const std::string& dir, const std::string& name,
                       const std::string& command) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create directory '" + dir + "': " + ec.message());
  path_ = (std::filesystem::path(dir) / (".pkmlab-" + name + ".lock")).string();
  // Anything else planted there could be a file the lock's record would overwrite.
  fd_ = open_own_regular_file(path_, O_RDWR | O_CREAT, "lock file");
  if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
    const int err = errno;
    char holder[512] = {0};
    const ssize_t n = ::pread(fd_, holder, sizeof holder - 1, 0);
    ::close(fd_);
    fd_ = -1;
    std::string who = n > 0 ? std::string(holder, static_cast<std::size_t>(n)) : "";
    while (!who.empty() && (who.back() == '\n' || who.back() == ' ')) who.pop_back();
    std::string one_line;
    for (const char c : who) one_line += c == '\n' ? std::string("; ") : std::string(1, c);
    who = std::move(one_line);
    if (err == EWOULDBLOCK)
      throw Error("'" + dir + "' is being written by another pkmlab run" +
                  (who.empty() ? std::string() : " (" + who + ")") + " (lock '" + path_ +
                  "'); wait for it to finish or write elsewhere (--out / --results)");
    throw Error("cannot lock '" + path_ + "': " + os_reason(err));
  }
  const std::string text =
      "pid " + std::to_string(static_cast<long long>(::getpid())) + "\ncommand " + command + "\n";
  if (::ftruncate(fd_, 0) == 0) {
    const ssize_t w = ::pwrite(fd_, text.data(), text.size(), 0);
    (void)w;  // the record is informative only
  }
  registration_ = std::make_unique<TemporaryFile>(path_);
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(path_.c_str());
  ::close(fd_);  // releases the lock
}

StagedOutputs::StagedOutputs() : previous_(current_stage) { current_stage = this; }

StagedOutputs::~StagedOutputs() {
  current_stage = previous_;
  if (committed_) return;
  for (const Staged& s : staged_) ::unlink(s.temporary.c_str());
}

bool is_manifest_name(const std::string& path) {
  const std::string f = std::filesystem::path(path).filename().string();
  return f == "run.json" || (f.size() > 9 && f.compare(f.size() - 9, 9, ".run.json") == 0);
}

void commit_file(const std::string& temporary, const std::string& path) {
  if (current_stage != nullptr) {
    // A later write of the same path in this set replaces the earlier one.
    for (auto& s : current_stage->staged_)
      if (s.path == path && !s.temporary.empty()) {
        ::unlink(s.temporary.c_str());
        s.temporary.clear();
      }
    current_stage->staged_.push_back({temporary, path, std::make_unique<TemporaryFile>(temporary)});
    return;
  }
  if (std::rename(temporary.c_str(), path.c_str()) != 0) {
    const int err = errno;
    ::unlink(temporary.c_str());
    throw Error("cannot rename '" + temporary + "' to '" + path + "': " + os_reason(err));
  }
}

}  // namespace pkmlab
