// The pieces ParseRecords() (records.hpp) is built from, exposed so that a
// streaming reader (batch/record_stream.hpp) validates rows exactly as a
// whole-file read does, without holding the file in memory:
//
//   physical lines -> CsvRowSplitter -> CsvRow -> RecordRowParser -> Record
//   one set's records -> ValidateRecordGroup (sort, duplicates, growth)
//
// Every error is an Error(kRecords, path, line, reason), as for
// ParseRecords().
#ifndef SWIMFIT_IO_RECORD_ROWS_HPP_
#define SWIMFIT_IO_RECORD_ROWS_HPP_

#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "swimfit/io/records.hpp"

namespace swimfit {

// One CSV row and the physical line it starts on.
struct CsvRow {
  int line = 0;
  std::vector<std::string> fields;
};

// Splits physical lines into RFC 4180 rows (libcsv, strict), one row per
// line: a quoted field still open at the end of a line is an error on that
// line. Comment lines ('#' first non-blank), blank lines and rows whose every
// field is blank (a spreadsheet's empty rows, ",,,") are skipped.
// Lines longer than kMaxLineBytes are an error.
class CsvRowSplitter {
 public:
  explicit CsvRowSplitter(std::string path);
  ~CsvRowSplitter();
  CsvRowSplitter(const CsvRowSplitter&) = delete;
  CsvRowSplitter& operator=(const CsvRowSplitter&) = delete;

  // Feeds the next physical line, terminator included ("\n", "\r\n", "\r",
  // or none for the last line). Appends each row it completes to `out`.
  // Throws on malformed CSV; the splitter is then reset to the start of a
  // row, so a streaming caller may report the error and go on.
  void FeedLine(std::string_view line, std::vector<CsvRow>* out);
  // Ends the input; throws if a quoted field was never closed.
  void Finish(std::vector<CsvRow>* out);
  // True while a row has started but not ended (only on a last line without
  // a line break, until Finish()).
  bool row_open() const { return row_open_; }
  // Physical lines fed so far.
  int line() const { return line_; }
  // The field separator: ',' or, when the first row (the header) has
  // semicolons and no comma outside quotes, ';' (what spreadsheets write
  // where the decimal separator is a comma).
  char delimiter() const { return delimiter_; }
  // Drops a partly read row and resets the parser (after an error).
  void Reset();

 private:
  void DecideDelimiter(std::string_view first_row);

  struct State;
  std::string path_;
  std::unique_ptr<State> state_;
  bool row_open_ = false;
  int line_ = 0;
  char delimiter_ = ',';
  bool delimiter_decided_ = false;
};

// Splits whole physical lines off the front of `text`: the line terminator
// rules of record files ("\n", "\r\n" or a lone "\r"). Returns the line with
// its terminator and advances `pos`; an empty view at the end.
std::string_view NextPhysicalLine(std::string_view text, std::size_t* pos);
// The position of the first '\r' or '\n' at or after `pos`, npos if none:
// find_first_of("\r\n") scans the set once per character of the line.
std::size_t FindLineBreak(std::string_view text, std::size_t pos);

// Column layout from the header row, and per-row parsing against it.
class RecordRowParser {
 public:
  // Validates the header: duplicate or missing columns, and a name that is
  // near a known one ("Distance": did you mean distance_m?) are errors.
  // Other unknown columns ("notes") and unnamed ones (a spreadsheet's empty
  // trailing columns) are ignored: ignored_columns() names them, and an
  // unnamed column must stay empty in every row. `delimiter` is the file's
  // (CsvRowSplitter::delimiter()): with ';', numbers may have a decimal
  // comma ("1:07,2").
  RecordRowParser(const CsvRow& header, std::string path, char delimiter = ',');

  // One data row: field count, distance, time, speeds, pool, splits.
  Record Parse(const CsvRow& row) const;
  // The row's `set` field (trimmed) without parsing the rest, or "" when the
  // file has no set column or the row is too short to hold one. For
  // attributing an error in a row to its set.
  std::string SetOf(const CsvRow& row) const;

  bool has_set_column() const;
  int header_line() const { return header_line_; }
  std::size_t column_count() const { return columns_; }
  // The header's names of the columns it ignores, in file order.
  const std::vector<std::string>& ignored_columns() const { return ignored_; }

 private:
  std::string path_;
  int header_line_ = 0;
  std::size_t columns_ = 0;
  std::map<int, std::size_t> index_;  // Column -> field index
  std::vector<std::size_t> unnamed_;  // field indices of unnamed columns
  std::vector<std::string> ignored_;
  bool yards_ = false;
  bool decimal_comma_ = false;
};

// Sorts one record set by distance (stable) and checks that distances are
// distinct and times grow with distance. `set` names the set in messages
// ("" for a file without a set column).
void ValidateRecordGroup(std::vector<Record>* group, const std::string& set,
                         const std::string& path);

// Removes a UTF-8 byte order mark, as spreadsheet programs write.
std::string_view StripByteOrderMark(std::string_view text);

}  // namespace swimfit

#endif  // SWIMFIT_IO_RECORD_ROWS_HPP_
