// Reading a batch input one record set at a time, in bounded memory.
//
// A batch input is either
//  * one record file (records.hpp) with a `set` column: the rows of a set
//    must be contiguous (sort the file by set). A set is complete when the
//    next row names another set, so only one set is held at a time. A set id
//    that turns up again after other sets is an error on that second run of
//    rows (its earlier rows were already fitted on their own). That check
//    keeps a 64-bit hash per set id: 16 bytes per set, the only memory
//    that grows with the input (16 MB at 10^6 sets);
//  * one record file without a `set` column: one set, named after the file;
//  * a directory: every entry named *.csv (any case; not recursive) is
//    streamed as one record file: a file is one set named after the file,
//    or, with a `set` column, one set per id named "FILE/ID", and a bad set
//    fails alone. An entry named *.csv that cannot be read (a dangling link,
//    a FIFO, a subdirectory) is one failed set. Every other entry is skipped
//    and listed in skipped(), with the reason.
//
// What fails where:
//  * whole-input problems (unreadable file or directory, bad header) throw
//    Error from the constructor or Next(): the batch cannot start;
//  * a bad row (any record-file error: field count, time, speed, pool,
//    splits) fails its set, which is still delivered, with the reason;
//  * malformed CSV (e.g. a stray quote), where the row's set cannot be read,
//    fails the set being read when it occurs (or the next one, before the
//    first set): a record may have been lost, so no fit is made;
//  * a set with a duplicate distance or times that do not grow fails.
// Every set that appears in the input is delivered exactly once per run of
// rows; none is dropped.
#ifndef SWIMFIT_BATCH_RECORD_STREAM_HPP_
#define SWIMFIT_BATCH_RECORD_STREAM_HPP_

#include <cstdint>
#include <cstdio>
#include <deque>
#include <memory>
#include <string>
#include <vector>

#include "swimfit/io/records.hpp"

namespace swimfit {

// A directory entry a batch did not read, and why.
struct SkippedEntry {
  std::string path;
  std::string reason;
};

// One record set of a batch input, or why it cannot be fitted.
struct BatchItem {
  std::size_t index = 0;  // 0-based position in the input
  std::string id;         // the set id
  RecordSet records;      // one set, sorted by distance (empty on error)
  std::string error;      // non-empty: the set failed to read ("file:line: reason")
  int first_line = 0;     // where the set starts (0 for a directory entry)
};

class RecordSetStream {
 public:
  // Opens a file or a directory; throws Error(kRecords) if it cannot.
  explicit RecordSetStream(const std::string& path);
  ~RecordSetStream();
  RecordSetStream(const RecordSetStream&) = delete;
  RecordSetStream& operator=(const RecordSetStream&) = delete;

  // The next set; false at the end of the input.
  bool Next(BatchItem* item);

  // Progress: how far through the input (0..1), from bytes for a file and
  // files for a directory.
  double fraction() const;
  const std::string& path() const { return path_; }
  // Directory entries not read (empty for a file input).
  const std::vector<SkippedEntry>& skipped() const { return skipped_; }

  class Source;  // implementation

 private:
  std::string path_;
  std::unique_ptr<Source> source_;
  std::vector<SkippedEntry> skipped_;
  std::deque<BatchItem> ready_;  // sets read but not yet taken
  std::size_t next_index_ = 0;
};

}  // namespace swimfit

#endif  // SWIMFIT_BATCH_RECORD_STREAM_HPP_
