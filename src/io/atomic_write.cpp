#include "swimfit/io/atomic_write.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <string>
#include <system_error>
#include <utility>

#include "swimfit/io/error.hpp"

namespace swimfit {
namespace {

namespace fs = std::filesystem;

[[noreturn]] void Fail(const std::string& path, const std::string& reason) {
  throw InputError(InputKind::kOutput, path, 0, reason);
}

std::string ErrnoText(int err) { return std::strerror(err); }

// Closes and removes the temporary file unless released.
class TempFile {
 public:
  TempFile(int fd, std::string path) : fd_(fd), path_(std::move(path)) {}
  ~TempFile() {
    if (fd_ >= 0) ::close(fd_);
    if (!path_.empty()) ::unlink(path_.c_str());
  }
  TempFile(const TempFile&) = delete;
  TempFile& operator=(const TempFile&) = delete;

  int fd() const { return fd_; }
  const std::string& path() const { return path_; }
  // Closes the descriptor; returns 0 or an errno value.
  int Close() {
    const int rc = ::close(fd_);
    fd_ = -1;
    return rc == 0 ? 0 : errno;
  }
  void Release() { path_.clear(); }

 private:
  int fd_;
  std::string path_;
};

// Flushes a directory entry to disk; failures are ignored (best effort: some
// file systems do not support fsync on directories).
void SyncDirectory(const fs::path& dir) {
  const int fd = ::open(dir.empty() ? "." : dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) return;
  (void)::fsync(fd);
  ::close(fd);
}

}  // namespace

void WriteFileAtomically(const std::string& path, std::string_view contents) {
  if (path.empty()) Fail(path, "cannot write: the output path is empty");
  const fs::path target(path);
  std::error_code ec;
  if (fs::is_directory(target, ec)) Fail(path, "cannot write: it is a directory");
  const fs::path dir = target.parent_path();
  if (!dir.empty() && !fs::is_directory(dir, ec)) {
    Fail(path, "cannot write: the directory '" + dir.string() + "' does not exist");
  }

  std::string tmpl = (dir / ("." + target.filename().string() + ".tmp.XXXXXX")).string();
  const int fd = ::mkstemp(tmpl.data());
  if (fd < 0) Fail(path, "cannot create a temporary file next to it: " + ErrnoText(errno));
  TempFile tmp(fd, tmpl);

  // mkstemp makes the file 0600; result files are for everyone to read.
  mode_t mode = 0644;
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) mode = st.st_mode & 07777;
  (void)::fchmod(tmp.fd(), mode);

  const char* p = contents.data();
  std::size_t left = contents.size();
  while (left > 0) {
    const ssize_t n = ::write(tmp.fd(), p, left);
    if (n < 0) {
      if (errno == EINTR) continue;
      Fail(path, "cannot write: " + ErrnoText(errno));
    }
    p += n;
    left -= static_cast<std::size_t>(n);
  }
  (void)::fsync(tmp.fd());  // best effort
  if (const int err = tmp.Close()) Fail(path, "cannot write: " + ErrnoText(err));

  fs::rename(tmp.path(), target, ec);
  if (ec) Fail(path, "cannot replace the file: " + ec.message());
  tmp.Release();
  SyncDirectory(dir);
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

}  // namespace swimfit
