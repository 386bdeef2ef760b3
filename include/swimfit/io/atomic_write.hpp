// Writing result files so that a reader never sees half of one.
#ifndef SWIMFIT_IO_ATOMIC_WRITE_HPP_
#define SWIMFIT_IO_ATOMIC_WRITE_HPP_

#include <string>
#include <string_view>

namespace swimfit {

// Writes `contents` to a temporary file in the directory of `path`, flushes it
// to disk (best effort) and renames it over `path`, so `path` holds either its
// old contents or all of the new ones. The directory must exist. A new file
// gets mode 0644; an existing file keeps its mode. Throws
// InputError(kOutput, path, 0, reason) on failure, leaving no temporary file.
void WriteFileAtomically(const std::string& path, std::string_view contents);

// Creates `dir` and its missing parents. Throws InputError(kOutput, dir, 0,
// reason) when that fails or when `dir` exists but is not a directory.
void EnsureDirectory(const std::string& dir);

}  // namespace swimfit

#endif  // SWIMFIT_IO_ATOMIC_WRITE_HPP_
