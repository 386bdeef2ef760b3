// The one way swimfit writes a file. Every command stages its result files
// in an OutputSet and commits them together at the end, so that:
//   - no output overwrites an input: every target is checked, by file
//     identity (device and inode, so links and other spellings of a path are
//     caught), against every file read through core/input_file.hpp, when it
//     is staged and again when it is committed;
//   - a reader never sees half a file: each file is written to a temporary
//     with a unique name (mkstemp) in the target's directory and renamed;
//   - a set changes together or not at all: nothing is renamed until every
//     temporary is complete, and if a rename fails the files already
//     replaced get their old contents back;
//   - an interrupted run (SIGINT, SIGTERM, SIGHUP) leaves no temporary and no
//     child process behind (InstallInterruptCleanup).
#ifndef SWIMFIT_CORE_OUTPUT_HPP_
#define SWIMFIT_CORE_OUTPUT_HPP_

#include <sys/types.h>

#include <cstdio>
#include <string>
#include <string_view>
#include <vector>

namespace swimfit {

// Creates `dir` and its missing parents. Throws Error(kOutput, dir, 0,
// reason) when that fails, when `dir` is empty, or when it exists but is not
// a directory.
void EnsureDirectory(const std::string& dir);

class OutputSet {
 public:
  OutputSet() = default;
  ~OutputSet();  // removes every temporary not committed
  OutputSet(const OutputSet&) = delete;
  OutputSet& operator=(const OutputSet&) = delete;

  // Stages `contents` as the new `path`. Throws Error(kOutput, path, 0,
  // reason) when the path is empty, is a directory, is an input, or its
  // directory does not exist, or when the temporary cannot be written.
  void Add(const std::string& path, std::string_view contents);

  // Stages a file another process writes (gnuplot): creates the empty
  // temporary and returns its name (the last path component, made of
  // [A-Za-z0-9._-] only). Same checks as Add.
  std::string AddExternal(const std::string& path);

  // The temporary file name (last component) staged for `path`.
  std::string TemporaryName(const std::string& path) const;

  // Renames every temporary over its target, all or nothing. Throws
  // Error(kOutput) on failure, with the old files restored.
  void Commit();

  bool empty() const { return staged_.empty(); }

 private:
  struct Staged {
    std::string target;
    std::string temporary;  // full path
  };
  Staged& Stage(const std::string& path);
  std::vector<Staged> staged_;
};

// One output file written as a stream (batch, synthesize): a unique
// temporary beside the target, renamed over it by Commit(). The destructor
// removes the temporary when Commit() was not reached.
class StreamedOutput {
 public:
  // Checks as OutputSet::Add; opens the temporary.
  explicit StreamedOutput(const std::string& path);
  ~StreamedOutput();
  StreamedOutput(const StreamedOutput&) = delete;
  StreamedOutput& operator=(const StreamedOutput&) = delete;

  std::FILE* file() const { return file_; }
  // Flushes, closes and renames; throws Error(kOutput) on any error.
  void Commit();

 private:
  std::string target_, temporary_;
  std::FILE* file_ = nullptr;
};

// Writes `text` to stdout; throws Error(kOutput, "<stdout>", 0, reason)
// on a write error (a full disk, a closed pipe).
void WriteStdout(std::string_view text);

// Flushes stdout; throws as WriteStdout. main() calls it after every command.
void FlushStdout();

// Blocks SIGINT, SIGTERM and SIGHUP in the calling thread (so in every thread
// it starts later) and starts a thread that waits for them. On one, it
// removes every temporary of every live OutputSet and StreamedOutput, kills
// every tracked child process, and ends the process by the same signal.
// Called once, by main(), before any other thread starts.
void InstallInterruptCleanup();

// A child process to kill on an interrupt (gnuplot). The child must restore
// the default signal mask before exec: see ChildSignalReset().
void TrackChild(pid_t pid);
void UntrackChild(pid_t pid);
// Async-signal-safe: for the child after fork(), before exec.
void ChildSignalReset();

// Temporary files to remove on an interrupt (OutputSet and StreamedOutput
// track theirs; gnuplot's logs too).
void TrackTemporary(const std::string& path);
void UntrackTemporary(const std::string& path);

// A unique empty file in `dir` named ".<stem>.XXXXXX" (mkstemp), tracked;
// returns its full path. Throws Error(kOutput, dir, 0, reason).
std::string MakeTemporary(const std::string& dir, const std::string& stem);

}  // namespace swimfit

#endif  // SWIMFIT_CORE_OUTPUT_HPP_
