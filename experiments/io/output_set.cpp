// A set of outputs committed whole: the journal, the previous commit's file list, and the
// temporaries of dead writers (io/guard.hpp).
#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <string_view>

#include "core/errors.hpp"
#include "experiments/io/guard.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

fs::path journal_path(const std::string& dir, const std::string& name) {
  return fs::path(dir) / (".pkmlab-" + name + ".commit");
}
fs::path list_path(const std::string& dir, const std::string& name) {
  return fs::path(dir) / (".pkmlab-" + name + ".files");
}

// `p` relative to `dir` when it lies inside it, else absolute: the journal and the file list stay
// valid from any working directory.
std::string relative_to(const std::string& dir, const std::string& p) {
  const fs::path base = fs::absolute(dir).lexically_normal();
  const fs::path abs = fs::absolute(p).lexically_normal();
  const fs::path rel = abs.lexically_relative(base);
  if (rel.empty() || *rel.begin() == "..") return abs.string();
  return rel.string();
}
std::string resolve(const std::string& dir, const std::string& stored) {
  const fs::path p(stored);
  return p.is_absolute() ? stored : (fs::path(dir) / p).string();
}

void fsync_directory(const fs::path& d) {
  const int fd = ::open(d.empty() ? "." : d.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// Writes `text` durably under `path` (an exclusive temporary, fsync, rename, the folder's fsync),
// outside any StagedOutputs.
void write_durably(const std::string& path, const std::string& text) {
  const CreatedTemporary t = create_temporary_file(path);
  bool ok = true;
  for (std::size_t done = 0; ok && done < text.size();) {
    const ssize_t w = ::write(t.fd, text.data() + done, text.size() - done);
    if (w < 0 && errno == EINTR) continue;
    ok = w > 0;
    if (ok) done += static_cast<std::size_t>(w);
  }
  int err = ok ? 0 : errno;
  if (ok && ::fsync(t.fd) != 0) err = errno;
  if (::close(t.fd) != 0 && err == 0) err = errno;
  if (err == 0 && std::rename(t.path.c_str(), path.c_str()) != 0) err = errno;
  if (err != 0) {
    ::unlink(t.path.c_str());
    throw Error("cannot write '" + path + "': " + os_reason(err));
  }
  fsync_directory(fs::path(path).parent_path());
}

// A journal or a file list (the program's own: read, never registered as an input).
std::optional<nlohmann::json> read_json_if_present(const fs::path& p) {
  const std::optional<std::string> text =
      read_regular_file_if_present(p.string(), 16 << 20, "pkmlab set record");
  if (!text) return std::nullopt;
  try {
    return nlohmann::json::parse(*text);
  } catch (const nlohmann::json::exception& e) {
    throw Error("'" + p.string() + "' is not valid JSON (" + e.what() + "); remove it");
  }
}

// Removes a file of the set's previous commit: a regular file only (never a folder, never
// through a link: lstat), never one of this run's inputs; then its folder, if that is now empty
// and not the set's own folder.
void remove_stale(const std::string& dir, const std::string& path) {
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0 || !S_ISREG(st.st_mode) || is_input(path)) return;
  ::unlink(path.c_str());
  const fs::path parent = fs::path(path).parent_path();
  if (!parent.empty() &&
      fs::absolute(parent).lexically_normal() != fs::absolute(dir).lexically_normal())
    ::rmdir(parent.c_str());  // fails, harmlessly, when not empty
}

// Carries out a journal: the renames whose temporary is still there, the removals, the new list.
void carry_out(const std::string& dir, const std::string& name, const nlohmann::json& j) {
  std::set<std::string> dirs;
  for (const auto& r : j.at("rename")) {
    const std::string from = resolve(dir, r.at(0).get<std::string>());
    const std::string to = resolve(dir, r.at(1).get<std::string>());
    struct stat st {};
    if (::lstat(from.c_str(), &st) != 0) continue;  // renamed before the interruption
    if (std::rename(from.c_str(), to.c_str()) != 0)
      throw Error("cannot rename '" + from + "' to '" + to + "': " + os_reason(errno));
    dirs.insert(fs::path(to).parent_path().string());
  }
  for (const std::string& d : dirs) fsync_directory(d);
  for (const auto& r : j.at("remove")) remove_stale(dir, resolve(dir, r.get<std::string>()));
  if (!j.at("files").is_null()) {
    try {
      write_durably(list_path(dir, name).string(), j.at("files").dump(1) + "\n");
    } catch (const Error&) {
      return;  // the set is in place; the journal stays, and the set's next run writes the list
    }
  }
  ::unlink(journal_path(dir, name).c_str());
  fsync_directory(dir);
}

// "<x>.tmp.<host>.<pid>.<n>" or "<x>.tmp.<pid>": the writer's pid when the name is one of ours
// and of this host, else 0.
long temporary_pid(std::string_view file, const std::string& host) {
  const std::size_t at = file.rfind(".tmp.");
  if (at == std::string_view::npos || at == 0) return 0;
  const std::string_view rest = file.substr(at + 5);
  const auto digits = [](std::string_view s) {
    return !s.empty() && s.size() < 10 &&
           std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
  };
  if (digits(rest)) return std::stol(std::string(rest));  // an earlier version's name
  const std::size_t last = rest.rfind('.');
  if (last == std::string_view::npos) return 0;
  const std::size_t mid = rest.rfind('.', last - 1);
  if (mid == std::string_view::npos || last == 0) return 0;
  if (rest.substr(0, mid) != host || !digits(rest.substr(mid + 1, last - mid - 1)) ||
      !digits(rest.substr(last + 1)))
    return 0;
  return std::stol(std::string(rest.substr(mid + 1, last - mid - 1)));
}

}  // namespace

void StagedOutputs::commit_set(const std::string& dir, const std::string& name,
                               const std::vector<std::string>& also, bool keep_list) {
  if (committed_) throw Error("StagedOutputs: committed twice");
  nlohmann::json renames = nlohmann::json::array();
  std::set<std::string> files;
  // Every result, then the manifests: a reader who finds run.json finds the whole set.
  for (const bool manifests : {false, true})
    for (const Staged& s : staged_) {
      if (s.temporary.empty() || is_manifest_name(s.path) != manifests) continue;
      const std::string to = relative_to(dir, s.path);
      renames.push_back({relative_to(dir, s.temporary), to});
      files.insert(to);
    }
  for (const std::string& p : also) files.insert(relative_to(dir, p));
  // A destination that cannot take a file (a folder of that name) stops the commit before
  // anything of the set moves.
  for (const Staged& s : staged_) {
    struct stat st {};
    if (!s.temporary.empty() && ::lstat(s.path.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
      throw Error("cannot write '" + s.path + "': a folder of that name is in the way");
  }
  nlohmann::json remove = nlohmann::json::array();
  if (const auto old = keep_list ? read_json_if_present(list_path(dir, name)) : std::nullopt;
      old && old->is_array())
    for (const auto& f : *old)
      if (f.is_string() && files.count(f.get<std::string>()) == 0) remove.push_back(f);
  const nlohmann::json journal = {{"rename", renames},
                                  {"remove", remove},
                                  {"files", keep_list ? nlohmann::json(files) : nlohmann::json()}};
  write_durably(journal_path(dir, name).string(), journal.dump(1) + "\n");
  // From here the set is committed: a crash is completed by the next run (recover_output_set).
  for (Staged& s : staged_) s.registration.reset();  // a signal must not remove them now
  try {
    carry_out(dir, name, journal);
  } catch (const Error& e) {
    // The journal stands and its temporaries stay for the set's next run to complete.
    for (Staged& s : staged_) s.temporary.clear();
    throw Error(std::string(e.what()) + " (the set's journal '" + journal_path(dir, name).string() +
                "' stays: the next run of this set completes it)");
  }
  for (Staged& s : staged_) s.temporary.clear();
  committed_ = true;
}

OutputSession OutputSession::single_file(const std::string& output, const std::string& name,
                                         const std::string& command) {
  const fs::path p(output);
  const std::string dir = p.parent_path().empty() ? "." : p.parent_path().string();
  return OutputSession(dir, name + "." + p.filename().string(), command,
                       p.filename().string() + ".");
}

void recover_output_set(const std::string& dir, const std::string& name,
                        const std::string& prefix) {
  if (const auto j = read_json_if_present(journal_path(dir, name))) {
    try {
      carry_out(dir, name, *j);
    } catch (const nlohmann::json::exception& e) {
      throw Error("'" + journal_path(dir, name).string() + "': not a pkmlab commit journal (" +
                  e.what() + "); remove it");
    }
  }
  remove_dead_temporaries(dir, prefix);
}

std::size_t remove_dead_temporaries(const std::string& dir, const std::string& prefix) {
  const std::string& host = temporary_host();
  std::error_code ec;
  // What unfinished commits still need.
  std::set<std::string> needed;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string f = e.path().filename().string();
    if (f.rfind(".pkmlab-", 0) != 0 || e.path().extension() != ".commit") continue;
    try {
      if (const auto j = read_json_if_present(e.path()))
        for (const auto& r : j->at("rename"))
          needed.insert(
              fs::absolute(resolve(dir, r.at(0).get<std::string>())).lexically_normal().string());
    } catch (const std::exception&) {
      return 0;  // an unreadable journal: remove nothing; its own set's next run reports it
    }
  }
  std::size_t removed = 0, seen = 0;
  fs::recursive_directory_iterator it(dir, fs::directory_options::skip_permission_denied, ec);
  for (; !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (++seen > 200000) break;  // a folder this large is not a result set: stop looking
    const fs::path p = it->path();
    const bool is_dir = it->is_directory(ec) && !it->is_symlink(ec);
    if (!prefix.empty()) {
      if (is_dir) it.disable_recursion_pending();
      if (p.filename().string().rfind(prefix, 0) != 0) continue;
    }
    const long pid = temporary_pid(p.filename().string(), host);
    if (pid <= 0) {
      if (is_dir && it.depth() >= 3) it.disable_recursion_pending();
      continue;
    }
    if (is_dir) it.disable_recursion_pending();
    if (pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;  // alive, or unsure
    if (needed.count(fs::absolute(p).lexically_normal().string()) != 0) continue;
    std::error_code rec;
    if (is_dir)
      fs::remove_all(p, rec);
    else
      fs::remove(p, rec);
    if (!rec) ++removed;
  }
  return removed;
}

}  // namespace pkmlab
