#include "swimfit/core/input_file.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <mutex>
#include <set>
#include <utility>

namespace swimfit {
namespace {

using Identity = std::pair<dev_t, ino_t>;

std::mutex& InputsMutex() {
  static std::mutex m;
  return m;
}
std::set<Identity>& Inputs() {
  static std::set<Identity> inputs;
  return inputs;
}

void Remember(const struct stat& st) {
  std::lock_guard<std::mutex> lock(InputsMutex());
  Inputs().insert({st.st_dev, st.st_ino});
}

// Opens `path` read-only and checks that it is a regular file. O_NONBLOCK so
// that opening a FIFO with no writer does not hang; it is cleared again.
int OpenRegular(const std::string& path, ErrorKind kind, struct stat* st) {
  const auto fail = [&](const std::string& reason) -> int { throw Error(kind, path, 0, reason); };
  if (path.empty()) fail("the file name is empty");
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOCTTY | O_NONBLOCK);
  if (fd < 0) {
    const int err = errno;
    switch (err) {
      case ENOENT: {
        struct stat lst;
        if (::lstat(path.c_str(), &lst) == 0 && S_ISLNK(lst.st_mode)) {
          return fail("is a symbolic link to a file that does not exist");
        }
        return fail("does not exist");
      }
      case ELOOP:
        return fail("is a symbolic link loop");
      case EACCES:
        return fail("cannot be read: permission denied");
      case ENOTDIR:
        return fail("does not exist (a part of its path is not a directory)");
      case ENAMETOOLONG:
        return fail("the file name is too long");
      default:
        return fail(std::string("cannot be opened: ") + std::strerror(err));
    }
  }
  if (::fstat(fd, st) != 0) {
    const int err = errno;
    ::close(fd);
    fail(std::string("cannot be read: ") + std::strerror(err));
  }
  if (S_ISDIR(st->st_mode)) {
    ::close(fd);
    fail("is a directory, not a file");
  }
  if (!S_ISREG(st->st_mode)) {
    ::close(fd);
    fail("is not a regular file (a FIFO, device or socket)");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) (void)::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  Remember(*st);
  return fd;
}

std::string Bytes(std::uintmax_t n) {
  if (n >= (1u << 20)) return fmt::format("{:.1f} MiB", static_cast<double>(n) / (1u << 20));
  return fmt::format("{} bytes", n);
}

}  // namespace

int LineOfOffset(std::string_view text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + offset, '\n'));
}

std::string ReadInputFile(const std::string& path, ErrorKind kind, std::uintmax_t max_bytes) {
  struct stat st;
  const int fd = OpenRegular(path, kind, &st);
  const auto too_large = [&] {
    ::close(fd);
    throw Error(kind, path, 0,
                fmt::format("is larger than the limit of {} for one input file", Bytes(max_bytes)));
  };
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes) too_large();
  std::string text;
  text.reserve(static_cast<std::size_t>(st.st_size));
  char buffer[1 << 16];
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      throw Error(kind, path, 0, std::string("cannot be read: ") + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buffer, static_cast<std::size_t>(n));
    if (text.size() > max_bytes) too_large();  // it grew while being read
  }
  ::close(fd);
  const std::size_t nul = text.find('\0');
  if (nul != std::string::npos) {
    throw Error(kind, path, LineOfOffset(text, nul), "holds a NUL byte: not a text file");
  }
  return text;
}

InputStream OpenInputStream(const std::string& path, ErrorKind kind) {
  struct stat st;
  const int fd = OpenRegular(path, kind, &st);
  std::FILE* f = ::fdopen(fd, "rb");
  if (!f) {
    const int err = errno;
    ::close(fd);
    throw Error(kind, path, 0, std::string("cannot be read: ") + std::strerror(err));
  }
  return InputStream(f);
}

bool IsKnownInput(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) != 0) return false;
  std::lock_guard<std::mutex> lock(InputsMutex());
  return Inputs().count({st.st_dev, st.st_ino}) > 0;
}

void MarkAsInput(const std::string& path) {
  struct stat st;
  if (::stat(path.c_str(), &st) == 0) Remember(st);
}

}  // namespace swimfit
