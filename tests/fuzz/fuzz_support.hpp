// Helpers shared by the libFuzzer targets: a per-process scratch directory
// (under /dev/shm when it exists) for readers that take a path, and one way
// to report a finding.
//
// A target treats the rejections its API documents (swimfit::Error, and
// std::invalid_argument where the header says so) as expected. Anything else
// (another exception, a broken property) is a finding: Finding() prints it
// and aborts, so that libFuzzer saves the input as crash-<sha1>.
#ifndef SWIMFIT_TESTS_FUZZ_FUZZ_SUPPORT_HPP_
#define SWIMFIT_TESTS_FUZZ_FUZZ_SUPPORT_HPP_

#include <unistd.h>

#include <cstdarg>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <system_error>
#include <typeinfo>

#include "swimfit/core/error.hpp"

namespace swimfit::fuzz {

namespace fs = std::filesystem;

[[noreturn]] inline void Finding(const char* format, ...) __attribute__((format(printf, 1, 2)));
[[noreturn]] inline void Finding(const char* format, ...) {
  std::fputs("\n==swimfit-fuzz== FINDING: ", stderr);
  va_list args;
  va_start(args, format);
  std::vfprintf(stderr, format, args);
  va_end(args);
  std::fputs("\n", stderr);
  std::fflush(stderr);
  std::abort();
}

// An exception no documented rejection covers.
[[noreturn]] inline void UnexpectedException(const char* where, const std::exception& e) {
  Finding("%s threw an undocumented %s: %s", where, typeid(e).name(), e.what());
}

// The scratch directory of this process, created on first use and removed
// at a normal exit: <base>/swimfit-fuzz-<target>-<pid>, where <base> is
// $SWIMFIT_FUZZ_SCRATCH (scripts/fuzz sets it, and removes it afterwards,
// which also covers a crash), else /dev/shm, else $TMPDIR or /tmp.
class Scratch {
 public:
  static Scratch& Get(const char* target) {
    static Scratch scratch(target);
    return scratch;
  }
  ~Scratch() {
    std::error_code ignored;
    fs::remove_all(dir_, ignored);
  }
  const fs::path& dir() const { return dir_; }

  // Writes `size` bytes to `name` in the scratch directory; returns the path.
  std::string Write(const std::string& name, const void* data, std::size_t size) const {
    const fs::path p = dir_ / name;
    std::FILE* f = std::fopen(p.c_str(), "wb");
    if (!f) Finding("cannot write the scratch file %s", p.c_str());
    if (size && std::fwrite(data, 1, size, f) != size) Finding("short write to %s", p.c_str());
    if (std::fclose(f) != 0) Finding("cannot close %s", p.c_str());
    return p.string();
  }

 private:
  explicit Scratch(const char* target) {
    std::error_code ec;
    fs::path base;
    if (const char* s = std::getenv("SWIMFIT_FUZZ_SCRATCH"); s && *s) {
      base = s;
    } else if (fs::is_directory("/dev/shm", ec)) {
      base = "/dev/shm";
    } else {
      const char* tmp = std::getenv("TMPDIR");
      base = tmp && *tmp ? tmp : "/tmp";
    }
    dir_ = base / ("swimfit-fuzz-" + std::string(target) + "-" + std::to_string(::getpid()));
    fs::create_directories(dir_, ec);
    if (ec) Finding("cannot create %s: %s", dir_.c_str(), ec.message().c_str());
  }
  fs::path dir_;
};

// The lowest file descriptor not in use: what the next open() returns. Equal
// before and after a call unless the call leaked a descriptor.
inline int LowestFreeFd() {
  const int fd = ::dup(2);
  if (fd >= 0) ::close(fd);
  return fd;
}

// Checks what every Error promises: the expected kind and file, a line
// that is 0 or within the input (`max_line`), and a reason.
inline void CheckInputError(const Error& e, ErrorKind kind, const std::string& file, int max_line,
                            const char* where) {
  if (e.kind() != kind) {
    Finding("%s: Error of kind %d, expected %d: %s", where, static_cast<int>(e.kind()),
            static_cast<int>(kind), e.what());
  }
  if (e.file() != file) {
    Finding("%s: Error names file '%s', expected '%s': %s", where, e.file().c_str(), file.c_str(),
            e.what());
  }
  if (e.line() < 0 || e.line() > max_line) {
    Finding("%s: Error at line %d, outside 0..%d: %s", where, e.line(), max_line, e.what());
  }
  if (e.reason().empty()) Finding("%s: Error without a reason: %s", where, e.what());
}

// 1 + the number of line breaks in `text`: the highest line a parser can
// name (a syntax error at the end of the input is on the line after the last).
inline int LineBound(const std::string& text) {
  // The readers' line breaks: "\n", "\r\n" and a lone "\r" (as old Macs wrote).
  int n = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] == '\n' || (text[i] == '\r' && (i + 1 == text.size() || text[i + 1] != '\n'))) ++n;
  }
  return n;
}

}  // namespace swimfit::fuzz

#endif  // SWIMFIT_TESTS_FUZZ_FUZZ_SUPPORT_HPP_
