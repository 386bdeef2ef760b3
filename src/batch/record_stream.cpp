#include "swimfit/batch/record_stream.hpp"

#include <fmt/format.h>
#include <sys/stat.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <deque>
#include <filesystem>
#include <optional>
#include <string_view>
#include <utility>

#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/io/record_rows.hpp"

namespace fs = std::filesystem;

namespace swimfit {
namespace {

// Set ids already seen, as 64-bit FNV-1a hashes in an open-addressing table
// (8 bytes a slot, at most half full). A false "seen again" needs two of the
// ids to collide in 64 bits: about n^2/2^65, 3e-8 at 10^6 sets.
class SeenIds {
 public:
  // True if `id` was inserted before.
  bool Insert(std::string_view id) {
    std::uint64_t h = 1469598103934665603ull;
    for (unsigned char c : id) h = (h ^ c) * 1099511628211ull;
    if (h == 0) h = 1;  // 0 marks an empty slot
    if (2 * (count_ + 1) > slots_.size()) Grow();
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t i = h & mask;; i = (i + 1) & mask) {
      if (slots_[i] == h) return true;
      if (slots_[i] == 0) {
        slots_[i] = h;
        ++count_;
        return false;
      }
    }
  }

 private:
  void Grow() {
    std::vector<std::uint64_t> old = std::move(slots_);
    slots_.assign(std::max<std::size_t>(1024, 2 * old.size()), 0);
    const std::size_t mask = slots_.size() - 1;
    for (std::uint64_t h : old) {
      if (h == 0) continue;
      std::size_t i = h & mask;
      while (slots_[i] != 0) i = (i + 1) & mask;
      slots_[i] = h;
    }
  }
  std::vector<std::uint64_t> slots_;
  std::size_t count_ = 0;
};

std::string FileName(const std::string& path) { return fs::path(path).filename().string(); }

}  // namespace

class RecordSetStream::Source {
 public:
  virtual ~Source() = default;
  // Appends the next set(s) to `ready`; false when the input is exhausted.
  virtual bool Fill(std::deque<BatchItem>* ready) = 0;
  virtual double fraction() const = 0;
};

namespace {

// One record file, read in chunks of 1 MiB.
class FileSource final : public RecordSetStream::Source {
 public:
  // `id_prefix` goes before every set id ("FILE/" in a directory).
  explicit FileSource(std::string path, std::string id_prefix = "")
      : path_(std::move(path)), id_prefix_(std::move(id_prefix)), splitter_(path_) {
    file_ = OpenInputStream(path_, ErrorKind::kRecords);
    struct stat st;
    if (fstat(fileno(file_.get()), &st) == 0) total_ = st.st_size;
    // Read up to the header now, so a bad header stops the batch before it
    // writes anything.
    while (!parser_ && ReadRows()) {
    }
    if (!parser_) {
      throw Fail(0, saw_text_ ? "no header row: the file holds only comments and blank lines"
                              : "the record file is empty");
    }
  }

  bool Fill(std::deque<BatchItem>* ready) override {
    while (true) {
      // Rows already split (the header read may have split some).
      for (; row_ < rows_.size(); ++row_) {
        AddRow(rows_[row_], ready);
      }
      rows_.clear();
      row_ = 0;
      if (!ready->empty()) return true;
      if (done_) break;
      ReadRows();
    }
    if (!data_rows_) {
      throw Fail(parser_->header_line(), "no records: the file has a header but no data rows");
    }
    if (open_) {
      Close(ready);
      return true;
    }
    return false;
  }

  double fraction() const override {
    return total_ > 0 ? std::min(1.0, static_cast<double>(consumed_) / static_cast<double>(total_))
                      : 0.0;
  }

 private:
  Error Fail(int line, const std::string& reason) const {
    return Error(ErrorKind::kRecords, path_, line, reason);
  }

  // Reads one physical line, splits it, and keeps the rows it completes.
  // False at the end of the file.
  bool ReadRows() {
    if (done_) return false;
    std::string_view line;
    if (!NextLine(&line)) {
      done_ = true;
      try {
        splitter_.Finish(&rows_);
      } catch (const Error& e) {
        CsvError(e);
      }
      if (!parser_ && !rows_.empty()) MakeParser();
      return false;
    }
    if (!saw_text_ && line.find_first_not_of(" \t\r\n\f\v") != std::string_view::npos) {
      saw_text_ = true;
    }
    try {
      splitter_.FeedLine(line, &rows_);
    } catch (const Error& e) {
      CsvError(e);
    }
    if (!parser_ && !rows_.empty()) MakeParser();
    return true;
  }

  void MakeParser() {
    parser_.emplace(rows_.front(), path_, splitter_.delimiter());
    row_ = 1;  // the header is not data
  }

  // Malformed CSV: the row's set is unknown. Before the header it is fatal;
  // otherwise it fails the set being read, or the next one.
  void CsvError(const Error& e) {
    if (!parser_ && rows_.empty()) throw e;
    if (open_) {
      if (error_.empty()) error_ = e.what();
    } else if (pending_error_.empty()) {
      pending_error_ = e.what();
    }
  }

  void AddRow(const CsvRow& row, std::deque<BatchItem>* ready) {
    ++data_rows_;
    const std::string set = parser_->has_set_column() ? parser_->SetOf(row) : FileName(path_);
    if (!open_ || set != id_) {
      if (open_) Close(ready);
      Open(set, row.line);
    }
    try {
      Record r = parser_->Parse(row);
      if (error_.empty()) records_.push_back(std::move(r));
    } catch (const Error& e) {
      if (error_.empty()) error_ = e.what();
      records_.clear();
    }
  }

  void Open(const std::string& id, int line) {
    open_ = true;
    id_ = id;
    first_line_ = line;
    records_.clear();
    // The last set's records were moved out with it: room for a typical set
    // (50 to 1500 m) in one allocation rather than a growth at each row.
    records_.reserve(kRowsReserved);
    error_ = std::move(pending_error_);
    pending_error_.clear();
    if (parser_->has_set_column() && seen_.Insert(id) && error_.empty()) {
      error_ = Fail(line, fmt::format("set '{}' appears again here after other sets: the rows "
                                      "of a set must be contiguous in a batch file (sort it by "
                                      "set); its earlier rows were fitted on their own",
                                      id))
                   .what();
    }
  }

  void Close(std::deque<BatchItem>* ready) {
    BatchItem item;
    item.id = parser_->has_set_column() ? id_prefix_ + id_ : id_;
    item.first_line = first_line_;
    if (error_.empty()) {
      try {
        ValidateRecordGroup(&records_, parser_->has_set_column() ? id_ : std::string(), path_);
      } catch (const Error& e) {
        error_ = e.what();
      }
    }
    item.error = std::move(error_);
    if (item.error.empty()) {
      item.records.path = path_;
      item.records.records = std::move(records_);
    }
    records_.clear();
    error_.clear();
    open_ = false;
    ready->push_back(std::move(item));
  }

  // The next physical line of the file, terminator included.
  bool NextLine(std::string_view* line) {
    while (true) {
      const std::string_view rest(buf_.data() + pos_, buf_.size() - pos_);
      const auto nl = FindLineBreak(rest, 0);
      // A '\r' at the end of the buffer may be the first half of "\r\n".
      const bool complete =
          nl != std::string_view::npos && (rest[nl] == '\n' || nl + 1 < rest.size() || eof_);
      if (complete || (eof_ && !rest.empty())) {
        std::size_t p = 0;
        *line = NextPhysicalLine(rest, &p);
        pos_ += p;
        consumed_ += p;
        return true;
      }
      if (eof_) return false;
      // A line never ends: stop before it fills the memory.
      if (rest.size() > kMaxLineBytes) {
        throw Fail(splitter_.line() + 1,
                   fmt::format("the line is longer than the limit of {} bytes", kMaxLineBytes));
      }
      buf_.erase(0, pos_);
      pos_ = 0;
      const std::size_t old = buf_.size();
      // Chunks of 1 MiB, or the whole file when it is smaller (a directory
      // of small record files would otherwise cost 1 MiB each).
      const std::uintmax_t left = total_ > read_ ? total_ - read_ : 0;
      const std::size_t want =
          static_cast<std::size_t>(std::clamp<std::uintmax_t>(left + 1, 4096, kChunk));
      buf_.resize(old + want);
      const std::size_t n = std::fread(buf_.data() + old, 1, want, file_.get());
      buf_.resize(old + n);
      read_ += n;
      if (n < want) {
        if (std::ferror(file_.get())) throw Fail(0, "cannot read the record file: read error");
        eof_ = true;
      }
      if (first_read_) {
        first_read_ = false;
        const std::string_view stripped = StripByteOrderMark(buf_);
        pos_ = buf_.size() - stripped.size();
        consumed_ += pos_;
      }
    }
  }

  static constexpr std::size_t kChunk = 1 << 20;
  std::string path_;
  std::string id_prefix_;
  InputStream file_;  // closed on every path, a throwing constructor too
  std::uintmax_t total_ = 0, consumed_ = 0, read_ = 0;
  std::string buf_;
  std::size_t pos_ = 0;
  bool eof_ = false, first_read_ = true, done_ = false, saw_text_ = false;
  CsvRowSplitter splitter_;
  std::optional<RecordRowParser> parser_;
  std::vector<CsvRow> rows_;
  std::size_t row_ = 0;
  std::size_t data_rows_ = 0;
  // The set being read.
  bool open_ = false;
  std::string id_;
  int first_line_ = 0;
  static constexpr std::size_t kRowsReserved = 6;
  std::vector<Record> records_;
  std::string error_, pending_error_;
  SeenIds seen_;
};

// True for a name ending in ".csv" in any case ("a.CSV" too).
bool HasCsvExtension(const fs::path& p) {
  std::string ext = p.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".csv";
}

// A directory of record files, each streamed by a FileSource of its own, so
// that a bad set fails alone, as in a single file. Every entry is accounted
// for: a *.csv entry (any case) is an input and gets its rows, fitted or
// failed (a dangling link, a FIFO or a subdirectory named *.csv fails with
// its reason); every other entry is skipped with its reason.
class DirectorySource final : public RecordSetStream::Source {
 public:
  DirectorySource(const std::string& dir, std::vector<SkippedEntry>* skipped) {
    std::error_code ec;
    for (fs::directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec)) {
      const fs::path& p = it->path();
      std::error_code type_ec;
      if (HasCsvExtension(p)) {
        files_.push_back(p.string());
        // Listed now, before any output opens: no output may replace it.
        MarkAsInput(p.string());
      } else if (it->is_directory(type_ec)) {
        skipped->push_back({p.string(), "a directory (batch does not look into subdirectories)"});
      } else {
        skipped->push_back({p.string(), "not a record file (its name does not end in .csv)"});
      }
    }
    if (ec) {
      throw Error(ErrorKind::kRecords, dir, 0, "cannot list the directory: " + ec.message());
    }
    if (files_.empty()) {
      throw Error(ErrorKind::kRecords, dir, 0, "the directory holds no *.csv record files");
    }
    std::sort(files_.begin(), files_.end());
    std::sort(skipped->begin(), skipped->end(),
              [](const SkippedEntry& x, const SkippedEntry& y) { return x.path < y.path; });
  }

  bool Fill(std::deque<BatchItem>* ready) override {
    while (true) {
      if (current_) {
        try {
          if (current_->Fill(ready)) return true;
        } catch (const Error& e) {
          // The rest of this file cannot be read: one failed row for it.
          Fail(e, ready);
        }
        current_.reset();
      }
      if (next_ >= files_.size()) return false;
      const std::string& path = files_[next_++];
      try {
        current_ = std::make_unique<FileSource>(path, FileName(path) + "/");
      } catch (const Error& e) {
        Fail(e, ready);
        return true;
      }
    }
  }

  double fraction() const override {
    return files_.empty() ? 1.0 : static_cast<double>(next_) / static_cast<double>(files_.size());
  }

 private:
  void Fail(const Error& e, std::deque<BatchItem>* ready) const {
    BatchItem item;
    item.id = FileName(files_[next_ - 1]);
    item.error = e.what();
    ready->push_back(std::move(item));
  }

  std::vector<std::string> files_;
  std::size_t next_ = 0;
  std::unique_ptr<FileSource> current_;
};

}  // namespace

RecordSetStream::RecordSetStream(const std::string& path) : path_(path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    source_ = std::make_unique<DirectorySource>(path, &skipped_);
  } else {
    source_ = std::make_unique<FileSource>(path);
  }
}

RecordSetStream::~RecordSetStream() = default;

bool RecordSetStream::Next(BatchItem* item) {
  while (ready_.empty()) {
    if (!source_->Fill(&ready_)) return false;
  }
  *item = std::move(ready_.front());
  ready_.pop_front();
  item->index = next_index_++;
  return true;
}

double RecordSetStream::fraction() const { return source_->fraction(); }

}  // namespace swimfit
