#include "swimfit/io/records.hpp"

#include <csv.h>
#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <unordered_map>
#include <utility>
#include <vector>

#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/io/record_rows.hpp"

namespace swimfit {
namespace {

// A race date as ISO 8601 (2009-07-28), read from the forms spreadsheets
// write without doubt: 2009-07-28, 2009/07/28, and day first with dots,
// 28.07.2009 or 28.7.2009. A date with slashes and a year last is day first
// when its first number is above 12, month first when its second is; one
// that could be either (07/08/2009), a bare year or any other text stays as
// given. A recognised form that is no calendar date (31.02.2009) is an error
// on its line: `fail` builds it.
template <typename Fail>
std::string IsoDate(const std::string& text, const Fail& fail) {
  std::vector<int> parts;
  std::vector<char> separators;
  std::size_t i = 0;
  while (i < text.size()) {
    std::size_t j = i;
    while (j < text.size() && text[j] >= '0' && text[j] <= '9') ++j;
    if (j == i || j - i > 4) return text;
    parts.push_back(std::stoi(text.substr(i, j - i)));
    if (j == text.size()) break;
    separators.push_back(text[j]);
    i = j + 1;
    if (i == text.size()) return text;
  }
  if (parts.size() != 3 || separators[0] != separators[1]) return text;
  const char sep = separators[0];
  int y = 0, m = 0, d = 0;
  const bool year_first = text.find_first_of("-./") == 4;
  if (year_first && (sep == '-' || sep == '/')) {
    y = parts[0], m = parts[1], d = parts[2];
  } else if (!year_first && text.size() - text.find_last_of(sep) == 5 && sep == '.') {
    d = parts[0], m = parts[1], y = parts[2];
  } else if (!year_first && text.size() - text.find_last_of(sep) == 5 && sep == '/') {
    if (parts[0] > 12 && parts[1] <= 12) {
      d = parts[0], m = parts[1], y = parts[2];
    } else if (parts[1] > 12 && parts[0] <= 12) {
      m = parts[0], d = parts[1], y = parts[2];
    } else if (parts[0] <= 12 && parts[1] <= 12 && parts[0] > 0 && parts[1] > 0) {
      return text;  // day or month first: not ours to guess
    } else {
      throw fail("date '" + ToPrintableLine(text) + "' is not a calendar date");
    }
  } else {
    return text;
  }
  static const int kDays[] = {31, 29, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  const bool leap = (y % 4 == 0 && y % 100 != 0) || y % 400 == 0;
  if (y < 1800 || m < 1 || m > 12 || d < 1 || d > kDays[m - 1] || (m == 2 && d == 29 && !leap)) {
    throw fail("date '" + ToPrintableLine(text) + "' is not a calendar date");
  }
  return fmt::format("{:04d}-{:02d}-{:02d}", y, m, d);
}

constexpr double kMaxDistanceM = 10000.0;
constexpr double kMaxSpeed = kMeanRaceSpeedRange.hi;  // m/s: faster than any human swimmer
constexpr double kMinSpeed = kMeanRaceSpeedRange.lo;  // m/s: slower than any race

constexpr const char* kTimeHint = "(expected seconds such as 48.30 or m:ss.hh such as 1:45.35)";

std::string Fixed2(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}

bool AllDigits(std::string_view s) {
  return !s.empty() && std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// An unsigned decimal: digits, optionally '.' and more digits. No sign, no
// exponent, no hex: a time or a distance is written like this in a record.
bool IsPlainDecimal(std::string_view s) {
  const auto dot = s.find('.');
  if (dot == std::string_view::npos) return AllDigits(s);
  return AllDigits(s.substr(0, dot)) && AllDigits(s.substr(dot + 1));
}

double ToDouble(std::string_view s) {
  double v = 0.0;
  const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size()) {
    throw std::invalid_argument("not a number");
  }
  return v;
}

// ---------------------------------------------------------------------------
// CSV rows with the physical line each one starts on, via libcsv.

struct CsvState {
  std::vector<CsvRow>* out = nullptr;
  CsvRow current;
  bool row_ended = false;
};

void OnField(void* s, std::size_t len, void* data) {
  auto* st = static_cast<CsvState*>(data);
  st->current.fields.emplace_back(s ? static_cast<const char*>(s) : "", s ? len : 0);
}

void OnRowEnd(int /*terminator*/, void* data) {
  auto* st = static_cast<CsvState*>(data);
  st->out->push_back(std::move(st->current));
  st->current = CsvRow{};
  st->row_ended = true;
}

// Rows appended from `from` on whose every field is blank: a spreadsheet's
// empty rows (",,,"), skipped like blank lines.
void DropEmptyRows(std::vector<CsvRow>* rows, std::size_t from) {
  const auto blank = [](const CsvRow& row) {
    return std::all_of(row.fields.begin(), row.fields.end(),
                       [](const std::string& f) { return TrimBlanks(f).empty(); });
  };
  rows->erase(std::remove_if(rows->begin() + static_cast<std::ptrdiff_t>(from), rows->end(), blank),
              rows->end());
}

// ---------------------------------------------------------------------------
// Columns.

enum class Column {
  kDistanceM,
  kDistanceYd,
  kTime,
  kAthlete,
  kStroke,
  kSex,
  kPool,
  kCompetition,
  kDate,
  kSource,
  kSet,
  kSplits,
};

const std::map<std::string, Column>& ColumnNames() {
  static const std::map<std::string, Column> names = {
      {"distance_m", Column::kDistanceM},
      {"distance_yd", Column::kDistanceYd},
      {"time", Column::kTime},
      {"athlete", Column::kAthlete},
      {"stroke", Column::kStroke},
      {"sex", Column::kSex},
      {"pool", Column::kPool},
      {"competition", Column::kCompetition},
      {"date", Column::kDate},
      {"source", Column::kSource},
      {"set", Column::kSet},
      {"splits", Column::kSplits},
  };
  return names;
}

// The known column an unknown (lower-case) header name most likely means, if
// any: a usual synonym, a known name it begins or that begins with it
// ("distance", "time (s)"), or one a typing slip away (one edit for names of
// four letters or fewer, two for longer ones). Names far from all of them
// ("notes") mean nothing to the reader.
std::optional<std::string> NearColumn(const std::string& name) {
  static const std::map<std::string, std::string> synonyms = {
      {"dist", "distance_m"}, {"meters", "distance_m"}, {"metres", "distance_m"},
      {"m", "distance_m"},    {"yards", "distance_yd"}, {"yd", "distance_yd"},
      {"seconds", "time"},    {"secs", "time"},         {"result", "time"},
      {"name", "athlete"},    {"swimmer", "athlete"},   {"gender", "sex"},
      {"course", "pool"},     {"meet", "competition"},  {"event", "competition"},
      {"split", "splits"},
  };
  if (const auto it = synonyms.find(name); it != synonyms.end()) return it->second;
  const auto word_char = [](char c) { return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9'); };
  for (const auto& [known, column] : ColumnNames()) {
    (void)column;
    if (name.size() >= 3 && known.compare(0, name.size(), name) == 0) return known;
    if (name.size() > known.size() && name.compare(0, known.size(), known) == 0 &&
        !word_char(name[known.size()])) {
      return known;
    }
  }
  std::optional<std::string> best;
  std::size_t best_distance = name.size() <= 4 ? 2 : 3;
  for (const auto& [known, column] : ColumnNames()) {
    (void)column;
    const std::size_t d = EditDistance(name, known);
    if (d < best_distance) {
      best_distance = d;
      best = known;
    }
  }
  return best;
}

// A number written with a decimal comma, as in files separated by
// semicolons ("1:07,2", "48,30"), with a decimal point.
std::string WithDecimalPoint(std::string text) {
  std::replace(text.begin(), text.end(), ',', '.');
  return text;
}

// In a row with more fields than the header: two neighbours that look like
// a number split at a decimal comma ("1:07" and "2"), joined back.
std::optional<std::string> DecimalCommaSplit(const CsvRow& row) {
  for (std::size_t i = 0; i + 1 < row.fields.size(); ++i) {
    const std::string_view left = TrimBlanks(row.fields[i]);
    const std::string_view right = TrimBlanks(row.fields[i + 1]);
    if (!left.empty() && left.back() >= '0' && left.back() <= '9' && !right.empty() &&
        right.size() <= 2 && AllDigits(right)) {
      return std::string(left) + "," + std::string(right);
    }
  }
  return std::nullopt;
}

std::string KnownColumnList() {
  std::string out;
  for (const auto& [name, col] : ColumnNames()) {
    (void)col;
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}

// The split times of a `splits` field: separated by ';' (each split may have
// blanks around it, none may be empty: an empty one would re-space the
// others), or, without any ';', by blanks.
std::vector<std::string_view> SplitTokens(std::string_view text) {
  std::vector<std::string_view> out;
  if (TrimBlanks(text).empty()) return out;
  const bool semicolons = text.find(';') != std::string_view::npos;
  std::size_t pos = 0;
  while (pos <= text.size()) {
    const auto sep = text.find_first_of(semicolons ? ";" : " \t", pos);
    const std::string_view tok =
        text.substr(pos, sep == std::string_view::npos ? std::string_view::npos : sep - pos);
    pos = sep == std::string_view::npos ? text.size() + 1 : sep + 1;
    if (semicolons) {
      if (TrimBlanks(tok).empty()) {
        throw std::invalid_argument("split " + std::to_string(out.size() + 1) +
                                    " is empty (two ';' in a row, or one at an end): every split "
                                    "must be given, or the others would be re-spaced");
      }
      out.push_back(TrimBlanks(tok));
    } else if (!tok.empty()) {
      out.push_back(tok);
    }
  }
  return out;
}

// A split as the file has it and in seconds, so that a message compares like
// with like: "1:02.5 = 62.50 s".
std::string AsTyped(std::string_view tok, double seconds) {
  const std::string in_seconds = Fixed2(seconds) + " s";
  return tok.find(':') == std::string_view::npos ? in_seconds
                                                 : std::string(tok) + " = " + in_seconds;
}

std::vector<double> ParseSplits(std::string_view text, double final_time) {
  std::vector<double> out;
  int index = 0;
  for (const std::string_view tok : SplitTokens(text)) {
    ++index;
    double t = 0.0;
    try {
      t = ParseTime(tok);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("split " + std::to_string(index) + ": " + e.what());
    }
    if (!out.empty() && t <= out.back()) {
      throw std::invalid_argument("split " + std::to_string(index) + " (" + AsTyped(tok, t) +
                                  ") is not after split " + std::to_string(index - 1) + " (" +
                                  Fixed2(out.back()) +
                                  " s): splits are cumulative and must increase");
    }
    if (t > final_time) {
      throw std::invalid_argument("split " + std::to_string(index) + " (" + AsTyped(tok, t) +
                                  ") is after the final time " + Fixed2(final_time) + " s");
    }
    out.push_back(t);
  }
  return out;
}

}  // namespace

bool SameDistance(double a, double b) { return std::fabs(a - b) <= 1e-9 * std::max(1.0, b); }

const Record* RecordSet::Find(double distance_m) const {
  for (const Record& r : records) {
    if (SameDistance(r.distance_m, distance_m)) return &r;
  }
  return nullptr;
}

double ParseTime(std::string_view text) {
  const std::string_view s = TrimBlanks(text);
  // Built for a message only: every record's time passes here.
  const auto quoted = [&] { return "'" + std::string(text) + "'"; };
  if (s.empty()) throw std::invalid_argument("time is empty " + std::string(kTimeHint));
  if (s.front() == '-') {
    throw std::invalid_argument("time " + quoted() + " is negative: a time must be positive");
  }
  // h:mm:ss.hh at most: the fields between colons, a fourth marking too many.
  struct Parts {
    std::array<std::string_view, 4> field;
    std::size_t count = 0;
    std::size_t size() const { return count; }
    std::string_view operator[](std::size_t i) const { return field[i]; }
    std::string_view back() const { return field[count - 1]; }
  } parts;
  std::size_t pos = 0;
  while (parts.count < parts.field.size()) {
    const auto colon = s.find(':', pos);
    parts.field[parts.count++] =
        s.substr(pos, colon == std::string_view::npos ? std::string_view::npos : colon - pos);
    if (colon == std::string_view::npos) break;
    pos = colon + 1;
  }
  const auto not_a_time = [&] {
    std::string hint;
    if (s.find(',') != std::string_view::npos) {
      std::string point(s);
      std::replace(point.begin(), point.end(), ',', '.');
      hint = ": write " + point + " with a decimal point";
    }
    return std::invalid_argument("time " + quoted() + " is not a time " + kTimeHint + hint);
  };
  if (parts.size() > 3) throw not_a_time();
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!AllDigits(parts[i])) throw not_a_time();
  }
  if (!IsPlainDecimal(parts.back())) throw not_a_time();

  double seconds = 0.0, minutes = 0.0, hours = 0.0;
  try {
    seconds = ToDouble(parts.back());
    if (parts.size() >= 2) minutes = ToDouble(parts[parts.size() - 2]);
    if (parts.size() == 3) hours = ToDouble(parts[0]);
  } catch (const std::invalid_argument&) {
    throw not_a_time();  // out of range
  }
  double total = seconds;
  if (parts.size() >= 2) {
    if (seconds >= 60.0) {
      throw std::invalid_argument("time " + quoted() + " has " + std::string(parts.back()) +
                                  " seconds: with minutes given, the seconds must be below 60");
    }
    if (parts.size() == 3 && minutes >= 60.0) {
      throw std::invalid_argument("time " + quoted() + " has " +
                                  std::string(parts[parts.size() - 2]) +
                                  " minutes: with hours given, the minutes must be below 60");
    }
    total += 60.0 * minutes;
    if (parts.size() == 3) total += 3600.0 * hours;
  }
  if (!std::isfinite(total)) throw not_a_time();
  if (total <= 0.0)
    throw std::invalid_argument("time " + quoted() + " is zero: a time must be positive");
  return total;
}

// ---------------------------------------------------------------------------
// CsvRowSplitter

struct CsvRowSplitter::State {
  csv_parser parser;
  CsvState st;
  State() {
    if (csv_init(&parser, CSV_STRICT | CSV_STRICT_FINI | CSV_APPEND_NULL) != 0) {
      throw std::bad_alloc();
    }
  }
  ~State() { csv_free(&parser); }
};

CsvRowSplitter::CsvRowSplitter(std::string path)
    : path_(std::move(path)), state_(std::make_unique<State>()) {}

CsvRowSplitter::~CsvRowSplitter() = default;

void CsvRowSplitter::Reset() {
  state_ = std::make_unique<State>();
  csv_set_delim(&state_->parser, delimiter_);
  row_open_ = false;
}

void CsvRowSplitter::DecideDelimiter(std::string_view line) {
  // Outside quotes: a spreadsheet saving "CSV" where the decimal separator is
  // a comma separates fields with semicolons.
  std::size_t commas = 0, semicolons = 0;
  bool quoted = false;
  for (char c : line) {
    if (c == '"') quoted = !quoted;
    if (quoted) continue;
    commas += c == ',';
    semicolons += c == ';';
  }
  if (semicolons > 0 && commas == 0) delimiter_ = ';';
  csv_set_delim(&state_->parser, delimiter_);
  delimiter_decided_ = true;
}

void CsvRowSplitter::FeedLine(std::string_view phys, std::vector<CsvRow>* out) {
  ++line_;
  if (phys.size() > kMaxLineBytes) {
    Reset();
    throw Error(ErrorKind::kRecords, path_, line_,
                fmt::format("the line is longer than the limit of {} bytes", kMaxLineBytes));
  }
  if (!row_open_) {
    const std::string_view t = TrimBlanks(phys);
    if (t.empty() || t.front() == '#') return;
    if (!delimiter_decided_) DecideDelimiter(t);
    state_->st.current.line = line_;
  }
  CsvState& st = state_->st;
  st.out = out;
  st.row_ended = false;
  const std::size_t before = out->size();
  const std::size_t n =
      csv_parse(&state_->parser, phys.data(), phys.size(), OnField, OnRowEnd, &st);
  DropEmptyRows(out, before);
  if (n != phys.size()) {
    const std::string reason =
        std::string("malformed CSV: ") + csv_strerror(csv_error(&state_->parser)) +
        " (a quote inside a field must be doubled, and a quoted field must start and end with a "
        "quote)";
    Reset();
    throw Error(ErrorKind::kRecords, path_, line_, reason);
  }
  // A row is one line: a quoted field may hold commas and doubled quotes but
  // not a line break, so that a missing closing quote is caught on its own
  // line instead of swallowing the records after it. A last line without a
  // newline is finished by Finish().
  row_open_ = !st.row_ended;
  const bool terminated = !phys.empty() && (phys.back() == '\n' || phys.back() == '\r');
  if (row_open_ && terminated) {
    Reset();
    throw Error(ErrorKind::kRecords, path_, line_,
                "malformed CSV: a quoted field is not closed on this line (a quote inside a "
                "field must be doubled; a field may not hold a line break)");
  }
}

void CsvRowSplitter::Finish(std::vector<CsvRow>* out) {
  CsvState& st = state_->st;
  st.out = out;
  const int open_line = st.current.line;
  st.row_ended = false;
  const std::size_t before = out->size();
  const int status = csv_fini(&state_->parser, OnField, OnRowEnd, &st);
  DropEmptyRows(out, before);
  if (status != 0) {
    Reset();
    throw Error(ErrorKind::kRecords, path_, open_line,
                "malformed CSV: a quoted field in the row starting on this line is never closed");
  }
  row_open_ = false;
}

std::size_t FindLineBreak(std::string_view text, std::size_t pos) {
  for (std::size_t i = pos; i < text.size(); ++i) {
    if (text[i] == '\n' || text[i] == '\r') return i;
  }
  return std::string_view::npos;
}

std::string_view NextPhysicalLine(std::string_view text, std::size_t* pos) {
  if (*pos >= text.size()) return {};
  const auto nl = FindLineBreak(text, *pos);
  std::size_t end = text.size();
  if (nl != std::string_view::npos) {
    end = nl + 1;
    if (text[nl] == '\r' && end < text.size() && text[end] == '\n') ++end;
  }
  const std::string_view line = text.substr(*pos, end - *pos);
  *pos = end;
  return line;
}

std::string_view StripByteOrderMark(std::string_view text) {
  if (text.size() >= 3 && text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  return text;
}

// ---------------------------------------------------------------------------
// RecordRowParser

RecordRowParser::RecordRowParser(const CsvRow& header, std::string path, char delimiter)
    : path_(std::move(path)),
      header_line_(header.line),
      columns_(header.fields.size()),
      decimal_comma_(delimiter == ';') {
  const auto fail = [&](const std::string& reason) {
    return Error(ErrorKind::kRecords, path_, header.line, reason);
  };
  for (std::size_t i = 0; i < header.fields.size(); ++i) {
    const std::string typed(TrimBlanks(header.fields[i]));
    const std::string name = AsciiLower(typed);
    if (name.empty()) {
      unnamed_.push_back(i);
      ignored_.push_back("column " + std::to_string(i + 1));
      continue;
    }
    const auto it = ColumnNames().find(name);
    if (it == ColumnNames().end()) {
      if (const auto near = NearColumn(name)) {
        throw fail("unknown column '" + typed + "': did you mean " + *near +
                   (*near == "distance_m" ? " (or distance_yd for yards)" : "") +
                   "? (known columns: " + KnownColumnList() + ")");
      }
      ignored_.push_back(typed);
      continue;
    }
    const int col = static_cast<int>(it->second);
    if (index_.count(col)) throw fail("duplicate column '" + name + "'");
    index_[col] = i;
  }
  const bool has_m = index_.count(static_cast<int>(Column::kDistanceM)) > 0;
  const bool has_yd = index_.count(static_cast<int>(Column::kDistanceYd)) > 0;
  if (has_m && has_yd) {
    throw fail("both 'distance_m' and 'distance_yd' columns are given: use one");
  }
  if (!has_m && !has_yd) {
    throw fail(
        "missing required column 'distance_m' (or 'distance_yd'); is the header row missing?");
  }
  if (!index_.count(static_cast<int>(Column::kTime))) {
    throw fail("missing required column 'time'; is the header row missing?");
  }
  yards_ = has_yd;
}

bool RecordRowParser::has_set_column() const {
  return index_.count(static_cast<int>(Column::kSet)) > 0;
}

std::string RecordRowParser::SetOf(const CsvRow& row) const {
  const auto it = index_.find(static_cast<int>(Column::kSet));
  if (it == index_.end() || it->second >= row.fields.size()) return {};
  return std::string(TrimBlanks(row.fields[it->second]));
}

Record RecordRowParser::Parse(const CsvRow& row) const {
  const auto fail = [&](const std::string& reason) {
    return Error(ErrorKind::kRecords, path_, row.line, reason);
  };
  // A spreadsheet may leave out the unnamed columns at the end of a row.
  std::size_t needed = columns_;
  while (needed > 0 && std::find(unnamed_.begin(), unnamed_.end(), needed - 1) != unnamed_.end()) {
    --needed;
  }
  if (row.fields.size() > columns_ || row.fields.size() < needed) {
    const auto split = row.fields.size() > columns_ ? DecimalCommaSplit(row) : std::nullopt;
    throw fail("row has " + std::to_string(row.fields.size()) + " fields but the header (line " +
               std::to_string(header_line_) + ") has " + std::to_string(columns_) + " columns " +
               (split ? "('" + *split + "' looks like a decimal comma: write " +
                            WithDecimalPoint(*split) + " with a decimal point)"
                      : std::string("(quote a field that contains a comma)")));
  }
  for (std::size_t i : unnamed_) {
    if (i < row.fields.size() && !TrimBlanks(row.fields[i]).empty()) {
      throw fail("column " + std::to_string(i + 1) + " has no name in the header (line " +
                 std::to_string(header_line_) + ") but holds '" +
                 std::string(TrimBlanks(row.fields[i])) + "' here: name it or empty it");
    }
  }
  const auto number = [&](std::string text) {
    return decimal_comma_ ? WithDecimalPoint(std::move(text)) : text;
  };
  const auto field = [&](Column c) -> std::string {
    const auto it = index_.find(static_cast<int>(c));
    return it == index_.end() ? std::string() : std::string(TrimBlanks(row.fields[it->second]));
  };
  const Column dist_col = yards_ ? Column::kDistanceYd : Column::kDistanceM;
  const double unit = yards_ ? kMetresPerYard : 1.0;
  const char* unit_name = yards_ ? "yd" : "m";
  Record rec;
  rec.line = row.line;

  const std::string dist_text = number(field(dist_col));
  if (dist_text.empty()) throw fail("distance is empty");
  if (dist_text.front() == '-') {
    throw fail("distance '" + dist_text + "' is negative: it must be positive");
  }
  double dist = 0.0;
  try {
    if (!IsPlainDecimal(dist_text)) throw std::invalid_argument("not a number");
    dist = ToDouble(dist_text);
  } catch (const std::invalid_argument&) {
    throw fail("distance '" + dist_text + "' is not a number (expected e.g. 100)");
  }
  if (!std::isfinite(dist)) throw fail("distance '" + dist_text + "' is not finite");
  if (dist <= 0.0) throw fail("distance '" + dist_text + "' is zero: it must be positive");
  rec.distance_m = dist * unit;
  rec.yards = yards_;
  if (rec.distance_m > kMaxDistanceM) {
    throw fail("distance " + dist_text + " " + unit_name + " is above " +
               FormatNumber(kMaxDistanceM) + " m: not a pool race");
  }

  rec.time_text = field(Column::kTime);
  try {
    rec.time_s = ParseTime(number(rec.time_text));
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
  const double speed = rec.distance_m / rec.time_s;
  if (speed > kMaxSpeed || speed < kMinSpeed) {
    const std::string what = "mean speed " + Fixed2(speed) + " m/s (" + dist_text + " " +
                             unit_name + " in " + rec.time_text + ")";
    if (speed > kMaxSpeed) {
      throw fail(what + " is faster than " + FormatNumber(kMaxSpeed) +
                 " m/s, beyond any swimmer: check the time and the distance unit");
    }
    throw fail(what + " is slower than " + FormatNumber(kMinSpeed) +
               " m/s: check the time and the distance unit");
  }

  rec.athlete = field(Column::kAthlete);
  rec.stroke = field(Column::kStroke);
  rec.sex = field(Column::kSex);
  rec.competition = field(Column::kCompetition);
  rec.date = IsoDate(field(Column::kDate), fail);
  rec.source = field(Column::kSource);
  rec.set = field(Column::kSet);
  const std::string pool = field(Column::kPool);
  if (!pool.empty()) {
    rec.pool = AsciiUpper(pool);
    if (rec.pool != "LCM" && rec.pool != "SCM" && rec.pool != "SCY") {
      throw fail("unknown pool '" + pool +
                 "' (expected LCM for 50 m, SCM for 25 m or SCY for 25 yd)");
    }
    // The distance column's unit must be the pool's.
    if (yards_ && rec.pool != "SCY") {
      throw fail("pool " + rec.pool + " is measured in metres, but the file gives distance_yd");
    }
    if (!yards_ && rec.pool == "SCY") {
      throw fail("pool SCY is measured in yards, but the file gives distance_m");
    }
  }
  const std::string splits = number(field(Column::kSplits));
  try {
    rec.splits_s = ParseSplits(splits, rec.time_s);
  } catch (const std::invalid_argument& e) {
    throw fail(e.what());
  }
  return rec;
}

void ValidateRecordGroup(std::vector<Record>* group, const std::string& set,
                         const std::string& path) {
  if (group->size() > kMaxRecordsPerSet) {
    throw Error(ErrorKind::kRecords, path, (*group)[kMaxRecordsPerSet].line,
                fmt::format("{} has more than {} records: a record set is one swimmer's "
                            "races, one per distance and pool",
                            set.empty() ? std::string("the file") : "set '" + set + "'",
                            kMaxRecordsPerSet));
  }
  const auto shorter = [](const Record& a, const Record& b) { return a.distance_m < b.distance_m; };
  // Most files list a set's records by distance already: no sort's buffer.
  if (!std::is_sorted(group->begin(), group->end(), shorter)) {
    std::stable_sort(group->begin(), group->end(), shorter);
  }
  // For a message only.
  const auto in_set = [&] { return set.empty() ? std::string() : " in set '" + set + "'"; };
  // One swimmer's best at each distance in each pool: a long- and a
  // short-course 100 m are two races (the turns model tells them apart),
  // and times grow with distance within a pool.
  const auto pool_of = [](const Record& r) { return PoolLengthMetres(r.pool); };
  const auto other_pools = [&](const Record& x, const Record& y) {
    const auto p = pool_of(x), q = pool_of(y);
    return p && q && std::fabs(*p - *q) > 1e-9;
  };
  for (std::size_t i = 1; i < group->size(); ++i) {
    const Record& cur = (*group)[i];
    // The record before in the same pool (or in a file without pools).
    std::size_t k = i;
    while (k > 0 && other_pools((*group)[k - 1], cur)) --k;
    if (k == 0) continue;
    const Record& prev = (*group)[k - 1];
    const int later = std::max(prev.line, cur.line);
    if (SameDistance(prev.distance_m, cur.distance_m)) {
      // What would tell the two apart.
      const bool prev_pool = pool_of(prev).has_value(), cur_pool = pool_of(cur).has_value();
      std::string why;
      if (prev_pool != cur_pool) {
        why = fmt::format(
            ": line {} names no pool, so the two cannot be told apart; a distance "
            "comes once per pool",
            prev_pool ? cur.line : prev.line);
      } else if (prev_pool) {
        why = fmt::format(
            ", both in the {} pool: one best per distance and pool; a 'set' column "
            "holds several record sets in one file",
            TrimBlanks(cur.pool));
      } else {
        why =
            "; a distance comes once per pool (give each its pool in a 'pool' column), and a "
            "'set' column holds several record sets in one file";
      }
      throw Error(ErrorKind::kRecords, path, later,
                  "duplicate distance " + FormatNumber(cur.distance_m) + " m" + in_set() +
                      " (lines " + std::to_string(std::min(prev.line, cur.line)) + " and " +
                      std::to_string(later) + ")" + why);
    }
    if (cur.time_s <= prev.time_s) {
      throw Error(ErrorKind::kRecords, path, cur.line,
                  "time " + cur.time_text + " for " + FormatNumber(cur.distance_m) + " m" +
                      in_set() + " is not longer than " + prev.time_text + " for " +
                      FormatNumber(prev.distance_m) + " m (line " + std::to_string(prev.line) +
                      "): times must grow with distance");
    }
  }
}

// ---------------------------------------------------------------------------
// Whole files

RecordSet ParseRecords(std::string_view text, const std::string& path) {
  const auto fail = [&path](int line, const std::string& reason) {
    return Error(ErrorKind::kRecords, path, line, reason);
  };
  text = StripByteOrderMark(text);
  if (TrimBlanks(text).empty()) throw fail(0, "the record file is empty");

  std::vector<CsvRow> rows;
  CsvRowSplitter splitter(path);
  std::size_t pos = 0;
  while (pos < text.size()) splitter.FeedLine(NextPhysicalLine(text, &pos), &rows);
  splitter.Finish(&rows);
  if (rows.empty()) {
    throw fail(0, "no header row: the file holds only comments and blank lines");
  }
  const RecordRowParser parser(rows.front(), path, splitter.delimiter());
  std::vector<Record> records;
  records.reserve(rows.size() - 1);
  for (std::size_t r = 1; r < rows.size(); ++r) records.push_back(parser.Parse(rows[r]));
  if (records.empty()) {
    throw fail(parser.header_line(), "no records: the file has a header but no data rows");
  }

  // Group by set (in order of first appearance), sort each by distance: one
  // pass with a hash map, linear in the number of rows however many sets.
  std::unordered_map<std::string, std::size_t> group_of;
  std::vector<std::vector<Record>> groups;
  for (Record& r : records) {
    const auto [it, added] = group_of.try_emplace(r.set, groups.size());
    if (added) groups.emplace_back();
    groups[it->second].push_back(std::move(r));
  }
  RecordSet out;
  out.path = path;
  out.ignored_columns = parser.ignored_columns();
  out.records.reserve(records.size());
  for (std::vector<Record>& group : groups) {
    ValidateRecordGroup(&group, group.front().set, path);
    for (Record& r : group) out.records.push_back(std::move(r));
  }
  return out;
}

RecordSet ReadRecords(const std::string& path) {
  const std::string text = ReadInputFile(path, ErrorKind::kRecords);
  if (text.empty()) throw Error(ErrorKind::kRecords, path, 0, "the record file is empty");
  return ParseRecords(text, path);
}

double CourseDistance(const Record& r) {
  // Rounded back to the file's digits: 45.72 m is 50 yd, not 49.99999999.
  return r.yards ? std::round(r.distance_m / kMetresPerYard * 1e6) / 1e6 : r.distance_m;
}

const char* CourseUnit(const Record& r) { return r.yards ? "yd" : "m"; }

std::string DistanceLabel(const Record& r) {
  return FormatNumber(CourseDistance(r)) + " " + CourseUnit(r);
}

std::optional<double> PoolLengthMetres(std::string_view code) {
  if (code == "LCM") return 50.0;
  if (code == "SCM") return 25.0;
  if (code == "SCY") return 25.0 * kMetresPerYard;
  return std::nullopt;
}

}  // namespace swimfit
