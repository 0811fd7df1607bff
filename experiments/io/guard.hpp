// What a run may touch, and how it leaves the disk: the run's inputs are never written, one
// writer at a time per output set (an advisory lock), a set of outputs appears whole or not at
// all (staged temporaries renamed at the end, the manifest run.json last), and no temporary
// file outlives the process, even after SIGINT or SIGTERM.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace pkmlab {

// The system's text for errno value `err` ("No space left on device"), "unknown error" for 0.
std::string os_reason(int err);

// ---- inputs
// Records a file the run reads (a configuration, a result file a report reads), by identity
// (device and inode), when it exists.
void register_input(const std::string& path);
// Throws Error when `output` is one of the registered inputs (the same file, whatever its
// name): "refusing to write 'OUT': it is an input of this run ('IN')".
void refuse_if_input(const std::string& output);
// Forgets every registered input (tests).
void clear_inputs();
// True when `path` is one of the registered inputs.
bool is_input(const std::string& path);

// Reads the whole of an input file, refusing what is not a regular file (a FIFO, a device, a
// folder: opened without blocking, checked before a byte is read) or is larger than
// `max_bytes`: "'PATH': not a regular file" / "'PATH': N bytes, more than the M a WHAT may
// have". Registers the file as an input. Throws Error naming the path and the system's reason.
std::string read_input_file(const std::string& path, std::uint64_t max_bytes, const char* what);
// The same, or nullopt when there is no such file (an optional input).
std::optional<std::string> read_input_file_if_present(const std::string& path,
                                                      std::uint64_t max_bytes, const char* what);
// The same without registering the file as an input: the program's own bookkeeping (a set's
// journal and file list).
std::optional<std::string> read_regular_file_if_present(const std::string& path,
                                                        std::uint64_t max_bytes, const char* what);
// The limits: a configuration file, a result file read back (JSON, CSV, trials.csv).
inline constexpr std::uint64_t kMaxConfigBytes = 4ull << 20;  // 4 MiB
inline constexpr std::uint64_t kMaxResultBytes = 1ull << 30;  // 1 GiB

// ---- temporaries
// Installs handlers for SIGINT, SIGTERM and SIGHUP that remove every live temporary file and
// lock file of the process, then end it with the signal's default action. Idempotent.
void install_cleanup_on_signals();
// A live temporary (or lock) file, removed by the signal handlers while registered.
class TemporaryFile {
 public:
  explicit TemporaryFile(const std::string& path);
  ~TemporaryFile();
  TemporaryFile(const TemporaryFile&) = delete;
  TemporaryFile& operator=(const TemporaryFile&) = delete;

 private:
  int slot_ = -1;
};

// ---- temporary files on disk
// The suffix of this process's next temporary name: ".tmp.<host>.<pid>.<n>" (n counts up).
std::string temporary_suffix();
// The <host> of those names (this host's name, '.' and '/' replaced by '_').
const std::string& temporary_host();
// A new file `path + temporary_suffix()`, created exclusively (O_CREAT | O_EXCL, mode 0666 less
// the umask): a link, FIFO or file planted under a name is never opened or followed, the next
// name is tried. The descriptor is write-only and close-on-exec. Throws Error naming `path`.
struct CreatedTemporary {
  int fd;
  std::string path;
};
CreatedTemporary create_temporary_file(const std::string& path);
// The same for a directory (mkdir, which never follows a planted name).
std::string create_temporary_directory(const std::string& path);
// Opens a file of the program's own (a lock, trials.csv) with `flags` (O_CREAT allowed, mode
// 0666), never through a link (O_NOFOLLOW) and never blocking on a FIFO (O_NONBLOCK), and
// refuses it unless it is a regular file of one link: "refusing the WHAT 'PATH': it is a
// symbolic link ...". Returns the descriptor.
int open_own_regular_file(const std::string& path, int flags, const char* what);
// Removes what writers on this host left under `dir` when they died (SIGKILL, a crash): files
// and folders named "<x>.tmp.<host>.<pid>.<n>" of this host, or "<x>.tmp.<pid>" (the names of
// earlier versions), whose pid is no running process; up to 4 levels deep, links not followed,
// never a temporary named by an unfinished commit (`.pkmlab-*.commit`, below). Returns how many.
// With `prefix`, only the files of `dir` itself (not its subfolders) whose name begins with it.
std::size_t remove_dead_temporaries(const std::string& dir, const std::string& prefix = {});

// ---- one writer per output set
// An advisory lock (flock) on DIR/.pkmlab-NAME.lock for the lifetime of the object: a second
// run that writes the same set is refused at once, naming the directory and the running
// process. The lock file records the holder's pid and command; it is removed on release. A lock
// path that is a link, a FIFO, another non-regular file or a file with other hard links is
// refused, never opened through.
class OutputLock {
 public:
  // Creates `dir` if needed. Throws Error when another process holds the lock.
  OutputLock(const std::string& dir, const std::string& name, const std::string& command);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  int fd_ = -1;
  std::unique_ptr<TemporaryFile> registration_;
};

// ---- a set of outputs, whole or nothing
// While a StagedOutputs is alive on the calling thread, every file committed through
// commit_file() (AtomicFile::commit, the figures) is written, synced and kept under its
// temporary name; commit_set() moves them into place, every run.json last. Without it (an
// error, an exception) the destructor removes them: nothing of the set appears.
class StagedOutputs {
 public:
  StagedOutputs();
  ~StagedOutputs();
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  // Commits the set of `dir` named `name` (OutputSession): a journal
  // (`dir/.pkmlab-NAME.commit`) listing the renames is made durable first, so that a crash during
  // the renames is completed by the next run of the set (recover_output_set); then the files of
  // the set's previous commit (`dir/.pkmlab-NAME.files`) that this one did not write are removed,
  // and the new list replaces it. `also` names files of the set written outside the stage (Monte
  // Carlo's trials.csv).
  // Without `keep_list` (a single-file set, whose files are replaced by name) no list is kept
  // and nothing else removed.
  void commit_set(const std::string& dir, const std::string& name,
                  const std::vector<std::string>& also = {}, bool keep_list = true);
  std::size_t size() const { return staged_.size(); }

 private:
  friend void commit_file(const std::string& temporary, const std::string& path);
  struct Staged {
    std::string temporary, path;
    std::unique_ptr<TemporaryFile> registration;
  };
  std::vector<Staged> staged_;
  StagedOutputs* previous_ = nullptr;
  bool committed_ = false;
};

// Under the set's lock: completes a commit of the set `name` in `dir` that a crash interrupted
// (its journal), then removes the temporaries of dead writers under `dir`.
// `prefix` as for remove_dead_temporaries.
void recover_output_set(const std::string& dir, const std::string& name,
                        const std::string& prefix = {});

// One run's output set: the lock on it, the previous run's leftovers recovered, and its staged
// files. commit() publishes the set (commit_set); without it (an error) nothing of the set
// appears and the lock is released.
class OutputSession {
 public:
  // A set that is the folder's (or the command's files in a shared results tree): what the
  // previous commit of `name` wrote and this one did not is removed.
  OutputSession(const std::string& dir, const std::string& name, const std::string& command)
      : OutputSession(dir, name, command, std::string()) {}
  // A single-file output (`--out F`) and its provenance F.run.json: the set is these two files,
  // locked and journalled by F's name ("NAME.F"), and nothing else in F's folder is touched.
  static OutputSession single_file(const std::string& output, const std::string& name,
                                   const std::string& command);
  void commit() { staged_.commit_set(dir_, name_, {}, file_prefix_.empty()); }

 private:
  OutputSession(const std::string& dir, const std::string& name, const std::string& command,
                const std::string& file_prefix)
      : lock_(dir, name, command), dir_(dir), name_(name), file_prefix_(file_prefix) {
    recover_output_set(dir_, name_, file_prefix_);
  }
  OutputLock lock_;
  std::string dir_, name_, file_prefix_;
  StagedOutputs staged_;
};

// A manifest, committed after every other file of its set: "run.json" or "<file>.run.json".
bool is_manifest_name(const std::string& path);

// Moves a complete temporary file into place: at once (rename), or staged when a
// StagedOutputs is active. Throws Error naming both paths and the system's reason.
void commit_file(const std::string& temporary, const std::string& path);

}  // namespace pkmlab
