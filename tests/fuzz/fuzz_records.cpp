// Fuzzes the record reader two ways on the same bytes and checks that they
// agree: ParseRecords() (the whole text in memory) and RecordSetStream (the
// batch reader, from a file, one set at a time).
//
// What must agree follows from the two contracts (io/records.hpp,
// batch/record_stream.hpp):
//  * The stream throws Error only for whole-input problems (empty file,
//    no header, bad header, malformed CSV before the header is complete, no
//    data rows); each of these also makes ParseRecords throw. Row problems,
//    later malformed CSV and group checks fail a delivered set instead.
//  * Without a `set` column (or with no usable header) the input is one set:
//    ParseRecords accepts <=> the stream delivers exactly one set and it has
//    no error; then both hold the same records (every field, in the same
//    order), and the set is named after the file.
//  * With a `set` column the stream also fails a set whose rows come back
//    after other sets. So: ParseRecords rejects => the stream throws or
//    fails a set; the stream fails no set => ParseRecords accepts and the
//    sets, concatenated in delivery order, are its records; ParseRecords
//    accepts => every failed set is one that was delivered before.
//  * Each delivered set: index 0, 1, 2, ...; records only when no error;
//    first_line is its first record's line.
// Everything else about the texts of the errors may differ (the stream reads
// line by line and reports a set's first problem; ParseRecords splits the
// whole file first), so it is not compared.
//
// The stream reads 1 MiB chunks. About one input in 64 (chosen by a hash of
// the input, so it reproduces) is prefixed by a comment line that puts a
// chunk boundary at a hash-chosen offset inside the input, to exercise lines
// and "\r\n" pairs split across chunks; the comment changes nothing else.
#include <unistd.h>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "swimfit/batch/record_stream.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/record_rows.hpp"
#include "swimfit/io/records.hpp"

namespace {

using swimfit::BatchItem;
using swimfit::Error;
using swimfit::ErrorKind;
using swimfit::Record;
using swimfit::RecordSet;
using swimfit::fuzz::Finding;

constexpr std::size_t kStreamChunk = std::size_t{1} << 20;  // record_stream.cpp's kChunk

enum class Header { kNone, kNoSetColumn, kSetColumn };

// NextPhysicalLine() (record_rows.hpp) by hand, for the harness's own passes:
// the library's find_first_of() calls memchr once per byte, which ASan
// intercepts, and the 1 MiB padding line would cost a lot.
std::string_view NextLine(std::string_view text, std::size_t* pos) {
  if (*pos >= text.size()) return {};
  std::size_t end = *pos;
  while (end < text.size() && text[end] != '\n' && text[end] != '\r') ++end;
  if (end < text.size()) {
    if (text[end] == '\r' && end + 1 < text.size() && text[end + 1] == '\n') ++end;
    ++end;
  }
  const std::string_view line = text.substr(*pos, end - *pos);
  *pos = end;
  return line;
}

// What the header says, with the same pieces both readers are built from:
// kNone when there is no header row or it is invalid (both readers then
// reject the input as a whole).
Header ReadHeader(std::string_view text, const std::string& path) {
  try {
    text = swimfit::StripByteOrderMark(text);
    swimfit::CsvRowSplitter splitter(path);
    std::vector<swimfit::CsvRow> rows;
    std::size_t pos = 0;
    while (rows.empty() && pos < text.size()) splitter.FeedLine(NextLine(text, &pos), &rows);
    if (rows.empty()) splitter.Finish(&rows);
    if (rows.empty()) return Header::kNone;
    const swimfit::RecordRowParser parser(rows.front(), path);
    return parser.has_set_column() ? Header::kSetColumn : Header::kNoSetColumn;
  } catch (const Error&) {
    return Header::kNone;
  }
}

int PhysicalLines(std::string_view text) {
  text = swimfit::StripByteOrderMark(text);
  int n = 0;
  std::size_t pos = 0;
  while (pos < text.size()) {
    NextLine(text, &pos);
    ++n;
  }
  return n;
}

std::string Describe(const Record& r) {
  std::string s = "line " + std::to_string(r.line) + " distance " + std::to_string(r.distance_m) +
                  " time '" + r.time_text + "' set '" + r.set + "' splits";
  for (double t : r.splits_s) s += " " + std::to_string(t);
  return s;
}

bool SameRecord(const Record& a, const Record& b) {
  return a.distance_m == b.distance_m && a.time_s == b.time_s && a.time_text == b.time_text &&
         a.line == b.line && a.athlete == b.athlete && a.stroke == b.stroke && a.sex == b.sex &&
         a.pool == b.pool && a.competition == b.competition && a.date == b.date &&
         a.source == b.source && a.set == b.set && a.splits_s == b.splits_s;
}

void CheckSameRecords(const std::vector<Record>& whole, const std::vector<Record>& streamed) {
  if (whole.size() != streamed.size()) {
    Finding("disagreement: ParseRecords read %zu records, the stream %zu", whole.size(),
            streamed.size());
  }
  for (std::size_t i = 0; i < whole.size(); ++i) {
    if (!SameRecord(whole[i], streamed[i])) {
      Finding("disagreement: record %zu differs: ParseRecords {%s}, stream {%s}", i,
              Describe(whole[i]).c_str(), Describe(streamed[i]).c_str());
    }
  }
}

struct WholeResult {
  bool ok = false;
  RecordSet set;
  std::string error;
};

WholeResult ReadWhole(const std::string& text, const std::string& path, int lines) {
  WholeResult r;
  try {
    r.set = swimfit::ParseRecords(text, path);
    r.ok = true;
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kRecords, path, lines, "ParseRecords");
    r.error = e.what();
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ParseRecords", e);
  }
  if (r.ok) {
    if (r.set.records.empty()) Finding("ParseRecords accepted a file with no records");
    if (r.set.path != path) Finding("ParseRecords: RecordSet.path is '%s'", r.set.path.c_str());
  }
  return r;
}

struct StreamResult {
  bool threw = false;
  std::string error;  // what it threw
  std::vector<BatchItem> items;
};

StreamResult ReadStream(const std::string& path, int lines) {
  StreamResult r;
  try {
    swimfit::RecordSetStream stream(path);
    BatchItem item;
    while (true) {
      const double before = stream.fraction();
      if (!(before >= 0.0 && before <= 1.0)) Finding("stream fraction() = %g", before);
      if (!stream.Next(&item)) break;
      r.items.push_back(std::move(item));
      item = BatchItem{};
    }
    if (stream.fraction() != 1.0) {
      Finding("stream fraction() = %.17g at the end of the input", stream.fraction());
    }
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kRecords, path, lines, "RecordSetStream");
    r.threw = true;
    r.error = e.what();
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("RecordSetStream", e);
  }
  return r;
}

// Checks that hold for every delivered set.
void CheckItems(const StreamResult& s, const std::string& path) {
  for (std::size_t i = 0; i < s.items.size(); ++i) {
    const BatchItem& item = s.items[i];
    if (item.index != i) Finding("stream: set %zu has index %zu", i, item.index);
    if (!item.error.empty()) {
      if (!item.records.records.empty()) {
        Finding("stream: set '%s' failed (%s) but holds %zu records", item.id.c_str(),
                item.error.c_str(), item.records.records.size());
      }
      continue;
    }
    const auto& recs = item.records.records;
    if (recs.empty()) Finding("stream: set '%s' has neither records nor an error", item.id.c_str());
    if (item.records.path != path) Finding("stream: set path '%s'", item.records.path.c_str());
    int first = recs.front().line;
    for (const Record& r : recs) first = std::min(first, r.line);
    if (item.first_line != first) {
      Finding("stream: set '%s' first_line %d, but its first record is on line %d", item.id.c_str(),
              item.first_line, first);
    }
  }
}

void Check(const std::string& text, const std::string& path, const std::string& file_name) {
  const int lines = PhysicalLines(text);
  const Header header = ReadHeader(text, path);
  const WholeResult whole = ReadWhole(text, path, lines);
  const int fd = swimfit::fuzz::LowestFreeFd();
  const StreamResult stream = ReadStream(path, lines);
  if (swimfit::fuzz::LowestFreeFd() != fd) {
    Finding("RecordSetStream leaked file descriptor %d (%s)", fd,
            stream.threw ? ("it threw: " + stream.error).c_str() : "it did not throw");
  }
  CheckItems(stream, path);

  if (header == Header::kNone && whole.ok) {
    Finding("ParseRecords accepted a file whose header the row parser rejects");
  }
  if (stream.threw && whole.ok) {
    Finding("disagreement: the stream rejected the whole input (%s), ParseRecords accepted it",
            stream.error.c_str());
  }
  if (stream.threw) return;
  if (header == Header::kNone) {
    Finding("the stream accepted an input whose header the row parser rejects");
  }

  if (header != Header::kSetColumn) {
    // One set, named after the file.
    if (stream.items.size() != 1) {
      Finding("stream delivered %zu sets from a file without a set column", stream.items.size());
    }
    const BatchItem& item = stream.items.front();
    if (item.id != file_name) Finding("stream: the set is named '%s'", item.id.c_str());
    if (whole.ok != item.error.empty()) {
      Finding("disagreement: ParseRecords %s, the stream %s",
              whole.ok ? "accepted" : ("rejected (" + whole.error + ")").c_str(),
              item.error.empty() ? "accepted" : ("rejected (" + item.error + ")").c_str());
    }
    if (whole.ok) CheckSameRecords(whole.set.records, item.records.records);
    return;
  }

  // A batch file.
  bool any_error = false;
  std::vector<std::string> ids;
  for (const BatchItem& item : stream.items) {
    if (!item.error.empty()) {
      any_error = true;
      if (whole.ok && std::find(ids.begin(), ids.end(), item.id) == ids.end()) {
        Finding(
            "disagreement: ParseRecords accepted the file, the stream failed set '%s', "
            "which it had not delivered before: %s",
            item.id.c_str(), item.error.c_str());
      }
    } else {
      for (const Record& r : item.records.records) {
        if (r.set != item.id) {
          Finding("stream: set '%s' holds a record of set '%s'", item.id.c_str(), r.set.c_str());
        }
      }
    }
    ids.push_back(item.id);
  }
  if (!whole.ok && !any_error) {
    Finding("disagreement: ParseRecords rejected the file (%s), the stream failed no set",
            whole.error.c_str());
  }
  if (!any_error) {
    std::vector<Record> streamed;
    for (const BatchItem& item : stream.items) {
      streamed.insert(streamed.end(), item.records.records.begin(), item.records.records.end());
    }
    CheckSameRecords(whole.set.records, streamed);
  }
}

std::uint64_t Hash(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 1469598103934665603ull;
  for (std::size_t i = 0; i < size; ++i) h = (h ^ data[i]) * 1099511628211ull;
  return h;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  auto& scratch = swimfit::fuzz::Scratch::Get("records");
  std::string text(reinterpret_cast<const char*>(data), size);
  const std::uint64_t h = Hash(data, size);
  if (size > 0 && h % 64 == 0) {
    // A comment line of kStreamChunk - k bytes: the first chunk ends k bytes
    // into the input.
    const std::size_t k = (h >> 6) % (size + 1);
    std::string padded = "#";
    padded.append(kStreamChunk - k - 2, 'x');
    padded += '\n';
    text = padded + text;
  }
  const std::string name = "records.csv";
  const std::string path = scratch.Write(name, text.data(), text.size());
  Check(text, path, name);
  return 0;
}
