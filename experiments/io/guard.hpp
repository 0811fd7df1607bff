// What a run may touch, and how it leaves the disk: the run's inputs are never written, one
// writer at a time per output set (an advisory lock), a set of outputs appears whole or not at
// all (staged temporaries renamed at the end, the manifest run.json last), and no temporary
// file outlives the process, even after SIGINT or SIGTERM.
#pragma once

#include <memory>
#include <string>
#include <vector>

namespace pkmlab {

// ---- inputs
// Records a file the run reads (a configuration, a result file a report reads), by identity
// (device and inode), when it exists.
void register_input(const std::string& path);
// Throws Error when `output` is one of the registered inputs (the same file, whatever its
// name): "refusing to write 'OUT': it is an input of this run ('IN')".
void refuse_if_input(const std::string& output);
// Forgets every registered input (tests).
void clear_inputs();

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

// ---- one writer per output set
// An advisory lock (flock) on DIR/.pkmlab-NAME.lock for the lifetime of the object: a second
// run that writes the same set is refused at once, naming the directory and the running
// process. The lock file records the holder's pid and command; it is removed on release.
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
// temporary name; commit_all() renames them into place in order, every run.json last. Without
// commit_all() (an error, an exception) the destructor removes them: nothing of the set
// appears.
class StagedOutputs {
 public:
  StagedOutputs();
  ~StagedOutputs();
  StagedOutputs(const StagedOutputs&) = delete;
  StagedOutputs& operator=(const StagedOutputs&) = delete;
  void commit_all();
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

// One run's output set: the lock on it and its staged files. commit() publishes the set; without
// it (an error) nothing of the set appears and the lock is released.
class OutputSession {
 public:
  OutputSession(const std::string& dir, const std::string& name, const std::string& command)
      : lock_(dir, name, command) {}
  void commit() { staged_.commit_all(); }

 private:
  OutputLock lock_;
  StagedOutputs staged_;
};

// Moves a complete temporary file into place: at once (rename), or staged when a
// StagedOutputs is active. Throws Error naming both paths and the system's reason.
void commit_file(const std::string& temporary, const std::string& path);

}  // namespace pkmlab
