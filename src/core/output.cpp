#include "swimfit/core/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <mutex>
#include <set>
#include <system_error>
#include <thread>

#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"

namespace swimfit {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& reason) {
  throw Error(ErrorKind::kOutput, path, 0, reason);
}

std::string ErrnoText(int err) { return std::strerror(err); }

// What an interrupt must clean up.
struct Cleanup {
  std::mutex mutex;
  std::set<std::string> temporaries;
  std::set<pid_t> children;
};
Cleanup& Registry() {
  static Cleanup* cleanup = new Cleanup;  // never destroyed: the watcher may outlive main
  return *cleanup;
}

// Flushes a directory entry to disk; failures are ignored (best effort: some
// file systems do not support fsync on directories).
void SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

// The checks every target gets, when staged and again at commit.
void CheckTarget(const std::string& path) {
  if (path.empty()) Fail(path, "cannot write: the output file name is empty");
  std::error_code ec;
  const fs::path target(path);
  if (fs::is_directory(target, ec)) Fail(path, "cannot write: it is a directory");
  if (IsKnownInput(path)) Fail(path, "refusing to overwrite an input file");
  const fs::path dir = target.parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    Fail(path, "cannot write: the directory '" + dir.string() + "' does not exist");
  }
  if (target.filename().empty() || target.filename() == "." || target.filename() == "..") {
    Fail(path, "cannot write: the path names a directory, not a file");
  }
}

void WriteAll(int fd, std::string_view contents, const std::string& path) {
  const char* p = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(path, "cannot write: " + ErrnoText(errno));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
}

// mkstemp makes the file 0600; result files are for everyone to read, and an
// existing file keeps its mode.
void SetMode(int fd, const std::string& target) {
  mode_t mode = 0644;
  struct stat st;
  if (::stat(target.c_str(), &st) == 0) mode = st.st_mode & 07777;
  (void)::fchmod(fd, mode);
}

std::string DirectoryOf(const std::string& path) {
  const fs::path dir = fs::path(path).parent_path();
  return dir.empty() ? "." : dir.string();
}

void RemoveTemporary(const std::string& path) {
  if (path.empty()) return;
  ::unlink(path.c_str());
  UntrackTemporary(path);
}

}  // namespace

std::string MakeTemporary(const std::string& dir, const std::string& stem) {
  std::string name = (fs::path(dir) / ("." + stem + ".XXXXXX")).string();
  const int fd = ::mkostemp(name.data(), O_CLOEXEC);
  if (fd < 0) Fail(dir, "cannot create a temporary file: " + ErrnoText(errno));
  ::close(fd);
  TrackTemporary(name);
  return name;
}

void EnsureDirectory(const std::string& dir) {
  if (dir.empty()) Fail(dir, "the output directory name is empty");
  std::error_code ec;
  const fs::path p(dir);
  if (fs::exists(p, ec)) {
    if (!fs::is_directory(p, ec)) Fail(dir, "exists but is not a directory");
    return;
  }
  fs::create_directories(p, ec);
  if (ec) Fail(dir, "cannot create the directory: " + ec.message());
  if (!fs::is_directory(p, ec)) Fail(dir, "cannot create the directory");
}

OutputSet::~OutputSet() {
  for (const Staged& s : staged_) RemoveTemporary(s.temporary);
}

OutputSet::Staged& OutputSet::Stage(const std::string& path) {
  CheckTarget(path);
  for (const Staged& s : staged_) {
    if (s.target == path) Fail(path, "is written twice by one command");
  }
  // A leading '.' hides the temporary; the stem keeps only safe characters,
  // so the name can be quoted anywhere (gnuplot's command line).
  std::string stem;
  for (char c : fs::path(path).filename().string()) {
    stem +=
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '_' || c == '-' ? c : '_';
  }
  staged_.push_back(Staged{path, MakeTemporary(DirectoryOf(path), stem.substr(0, 64))});
  return staged_.back();
}

void OutputSet::Add(const std::string& path, std::string_view contents) {
  Staged& s = Stage(path);
  const int fd = ::open(s.temporary.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd < 0) Fail(path, "cannot write a temporary file: " + ErrnoText(errno));
  try {
    SetMode(fd, path);
    WriteAll(fd, contents, path);
  } catch (...) {
    ::close(fd);
    throw;
  }
  (void)::fsync(fd);  // best effort
  if (::close(fd) != 0) Fail(path, "cannot write: " + ErrnoText(errno));
}

std::string OutputSet::AddExternal(const std::string& path) {
  Staged& s = Stage(path);
  const int fd = ::open(s.temporary.c_str(), O_WRONLY | O_CLOEXEC);
  if (fd >= 0) {
    SetMode(fd, path);
    ::close(fd);
  }
  return fs::path(s.temporary).filename().string();
}

std::string OutputSet::TemporaryName(const std::string& path) const {
  for (const Staged& s : staged_) {
    if (s.target == path) return fs::path(s.temporary).filename().string();
  }
  return "";
}

void OutputSet::Commit() {
  // Every target again: an input may have been opened since it was staged.
  // A failed commit spends the set: its temporaries go at once.
  try {
    for (const Staged& s : staged_) CheckTarget(s.target);
  } catch (...) {
    for (const Staged& s : staged_) RemoveTemporary(s.temporary);
    staged_.clear();
    throw;
  }
  // Hard links keep the old files until every rename has succeeded.
  std::vector<std::string> backups(staged_.size());
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    struct stat st;
    if (::lstat(staged_[i].target.c_str(), &st) != 0) continue;
    std::string backup = MakeTemporary(DirectoryOf(staged_[i].target), "backup");
    ::unlink(backup.c_str());
    if (::link(staged_[i].target.c_str(), backup.c_str()) == 0) {
      backups[i] = backup;
    } else {
      UntrackTemporary(backup);
    }
  }
  std::size_t done = 0;
  std::string error;
  for (; done < staged_.size(); ++done) {
    if (::rename(staged_[done].temporary.c_str(), staged_[done].target.c_str()) != 0) {
      error = staged_[done].target + ": cannot replace the file: " + ErrnoText(errno);
      break;
    }
    UntrackTemporary(staged_[done].temporary);
  }
  if (!error.empty()) {
    for (std::size_t i = 0; i < done; ++i) {
      if (!backups[i].empty()) {
        ::rename(backups[i].c_str(), staged_[i].target.c_str());
        UntrackTemporary(backups[i]);
        backups[i].clear();
      } else {
        ::unlink(staged_[i].target.c_str());
      }
    }
  }
  for (const std::string& b : backups) RemoveTemporary(b);
  for (std::size_t i = 0; i < staged_.size(); ++i) {
    if (i >= done) RemoveTemporary(staged_[i].temporary);
  }
  std::set<std::string> dirs;
  for (const Staged& s : staged_) dirs.insert(DirectoryOf(s.target));
  staged_.clear();
  if (!error.empty()) Fail("", error + " (no file of the set was changed)");
  for (const std::string& d : dirs) SyncDirectory(d);
}

StreamedOutput::StreamedOutput(const std::string& path) : target_(path) {
  CheckTarget(path);
  temporary_ = MakeTemporary(DirectoryOf(path), fs::path(path).filename().string().substr(0, 64));
  const int fd = ::open(temporary_.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (fd >= 0) SetMode(fd, path);
  file_ = fd >= 0 ? ::fdopen(fd, "wb") : nullptr;
  if (!file_) {
    const int err = errno;
    if (fd >= 0) ::close(fd);
    RemoveTemporary(temporary_);
    Fail(path, "cannot create the output file: " + ErrnoText(err));
  }
}

StreamedOutput::~StreamedOutput() {
  if (file_) std::fclose(file_);
  RemoveTemporary(temporary_);
}

void StreamedOutput::Commit() {
  const bool flushed = std::fflush(file_) == 0 && !std::ferror(file_);
  const int err = errno;
  if (flushed) (void)::fsync(::fileno(file_));
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!flushed || !closed) Fail(target_, "cannot write: " + ErrnoText(err));
  CheckTarget(target_);
  if (::rename(temporary_.c_str(), target_.c_str()) != 0) {
    Fail(target_, "cannot replace the file: " + ErrnoText(errno));
  }
  UntrackTemporary(temporary_);
  temporary_.clear();
  SyncDirectory(DirectoryOf(target_));
}

void WriteStdout(std::string_view text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size()) {
    Fail("<stdout>", "cannot write: " + ErrnoText(errno));
  }
}

void FlushStdout() {
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    Fail("<stdout>", "cannot write: " + ErrnoText(errno ? errno : EIO));
  }
}

void TrackTemporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  Registry().temporaries.insert(path);
}

void UntrackTemporary(const std::string& path) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  Registry().temporaries.erase(path);
}

void TrackChild(pid_t pid) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  Registry().children.insert(pid);
}

void UntrackChild(pid_t pid) {
  std::lock_guard<std::mutex> lock(Registry().mutex);
  Registry().children.erase(pid);
}

void ChildSignalReset() {
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
}

void InstallInterruptCleanup() {
  static std::once_flag once;
  std::call_once(once, [] {
    sigset_t set;
    sigemptyset(&set);
    sigaddset(&set, SIGINT);
    sigaddset(&set, SIGTERM);
    sigaddset(&set, SIGHUP);
    pthread_sigmask(SIG_BLOCK, &set, nullptr);
    // The watcher runs ordinary code (it is not a signal handler), so it
    // may lock and unlink freely.
    std::thread([set] {
      int sig = 0;
      while (sigwait(&set, &sig) != 0) {
      }
      // The lock is held until the process is gone: a thread that sees a
      // child die of the SIGKILL below (UntrackChild takes the lock) must
      // not go on to report that as a failure of its own and exit first.
      Registry().mutex.lock();
      for (pid_t pid : Registry().children) ::kill(pid, SIGKILL);
      for (const std::string& path : Registry().temporaries) ::unlink(path.c_str());
      Registry().temporaries.clear();
      // Die by the signal, as the shell expects of an interrupted command.
      ::signal(sig, SIG_DFL);
      sigset_t one;
      sigemptyset(&one);
      sigaddset(&one, sig);
      pthread_sigmask(SIG_UNBLOCK, &one, nullptr);
      ::raise(sig);
      ::_exit(128 + sig);
    }).detach();
  });
}

}  // namespace swimfit
