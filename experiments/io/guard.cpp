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

std::string os_reason(int err) { return err != 0 ? std::strerror(err) : "unknown error"; }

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

void register_input(const std::string& path) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return;
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  for (const Input& in : inputs())
    if (in.dev == st.st_dev && in.ino == st.st_ino) return;
  inputs().push_back({st.st_dev, st.st_ino, path});
}

void refuse_if_input(const std::string& output) {
  struct stat st {};
  if (::stat(output.c_str(), &st) != 0) return;  // a new file is nobody's input
  const std::lock_guard<std::mutex> lock(inputs_mutex);
  for (const Input& in : inputs())
    if (in.dev == st.st_dev && in.ino == st.st_ino)
      throw Error("refusing to write '" + output + "': it is an input of this run ('" + in.path +
                  "'); choose another output path");
}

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

OutputLock::OutputLock(const std::string& dir, const std::string& name,
                       const std::string& command) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw Error("cannot create directory '" + dir + "': " + ec.message());
  path_ = (std::filesystem::path(dir) / (".pkmlab-" + name + ".lock")).string();
  fd_ = ::open(path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
  if (fd_ < 0) {
    const int err = errno;
    throw Error("cannot open the lock file '" + path_ + "': " + os_reason(err));
  }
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

void StagedOutputs::commit_all() {
  if (committed_) throw Error("StagedOutputs: committed twice");
  const auto is_manifest = [](const Staged& s) {
    return std::filesystem::path(s.path).filename() == "run.json";
  };
  // Every result, then the manifests: a reader who finds run.json finds the whole set.
  for (const bool manifests : {false, true})
    for (Staged& s : staged_) {
      if (is_manifest(s) != manifests || s.temporary.empty()) continue;
      if (std::rename(s.temporary.c_str(), s.path.c_str()) != 0) {
        const int err = errno;
        throw Error("cannot rename '" + s.temporary + "' to '" + s.path + "': " + os_reason(err));
      }
      s.temporary.clear();
      s.registration.reset();
    }
  committed_ = true;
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
