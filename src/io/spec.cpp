#include "swimfit/io/spec.hpp"

#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "swimfit/core/error.hpp"
#include "swimfit/core/input_file.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

namespace fs = std::filesystem;

constexpr const char* kDefaultASource =
    "Kolmogorov & Duplishcheva (1992), as used by Wang & Wang (2006)";

int LineOf(const toml::node& n) { return static_cast<int>(n.source().begin.line); }
int LineOf(const toml::key& k) { return static_cast<int>(k.source().begin.line); }

std::string TypeName(const toml::node& n) {
  switch (n.type()) {
    case toml::node_type::table:
      return "a table";
    case toml::node_type::array:
      return "an array";
    case toml::node_type::string:
      return "a string";
    case toml::node_type::integer:
      return "an integer";
    case toml::node_type::floating_point:
      return "a number";
    case toml::node_type::boolean:
      return "a boolean";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

// toml++ tables iterate in key order; users expect the order of the file.
template <typename T>
void SortByLine(std::vector<T>& v) {
  std::stable_sort(v.begin(), v.end(), [](const T& a, const T& b) { return a.line < b.line; });
}

// Reads one spec, turning every problem into an Error at its line.
// What toml++ is given: ASCII only. Debian's toml++ 3.3.0 has undefined
// behaviour on ill-formed UTF-8 and on many non-ASCII characters wherever it
// asks whether a character is whitespace (is_non_ascii_horizontal_whitespace
// reaches __builtin_unreachable; marzer/tomlplusplus#190): after a value, after
// a quote inside a bare value, after a backslash in a multi-line string. TOML
// allows non-ASCII characters only inside strings and comments, so the spec
// is transcribed to ASCII with the same meaning: in a string, each non-ASCII
// character becomes its \uXXXX (or \UXXXXXXXX) escape, a literal string that
// holds one becomes the equivalent basic string; in a comment it becomes '?'.
// Whatever this lexer takes for a string, the text toml++ sees is ASCII, so a
// mistake here can only make a syntax error, never reach that case. Line
// breaks are kept, so toml++'s line numbers stay right.
struct AsciiToml {
  std::string text;
  std::size_t error_offset = std::string_view::npos;  // where transcription failed
  std::string error;
};

AsciiToml TranscribeToAscii(std::string_view t) {
  AsciiToml out;
  out.text.reserve(t.size());
  const auto fail = [&](std::size_t at, std::string reason) {
    out.error_offset = at;
    out.error = std::move(reason);
    return out;
  };
  const auto starts = [&](std::size_t i, std::string_view what) {
    return t.compare(i, what.size(), what) == 0;
  };
  const auto non_ascii = [&](std::size_t i) {
    return i < t.size() && static_cast<unsigned char>(t[i]) >= 0x80;
  };
  // The code point of the (valid, checked before) UTF-8 sequence at i.
  const auto escape = [&](std::size_t* i) {
    const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(t[k]); };
    const unsigned char c = byte(*i);
    const int n = c >= 0xF0 ? 4 : c >= 0xE0 ? 3 : 2;
    char32_t cp = c & (n == 4 ? 0x07 : n == 3 ? 0x0F : 0x1F);
    for (int k = 1; k < n; ++k) cp = (cp << 6) | (byte(*i + k) & 0x3F);
    *i += n;
    return cp > 0xFFFF ? fmt::format("\\U{:08X}", static_cast<unsigned>(cp))
                       : fmt::format("\\u{:04X}", static_cast<unsigned>(cp));
  };
  const auto has_non_ascii = [&](std::size_t from, std::size_t to) {
    for (std::size_t k = from; k < to && k < t.size(); ++k) {
      if (non_ascii(k)) return true;
    }
    return false;
  };
  std::size_t i = 0;
  while (i < t.size()) {
    const char c = t[i];
    if (c == '#') {  // a comment, to the end of the line
      while (i < t.size() && t[i] != '\n') {
        if (non_ascii(i)) {
          out.text += '?';
          ++i;
          while (i < t.size() && (static_cast<unsigned char>(t[i]) & 0xC0) == 0x80) ++i;
        } else {
          out.text += t[i++];
        }
      }
      continue;
    }
    if (c != '"' && c != '\'') {
      if (non_ascii(i)) {
        return fail(i,
                    "a non-ASCII character outside a string or comment (TOML allows them only "
                    "there: quote the key or the value)");
      }
      out.text += c;
      ++i;
      continue;
    }
    // A string: find its end as TOML does.
    const bool multi = starts(i, std::string(3, c));
    const bool basic = c == '"';
    const std::size_t open = multi ? 3 : 1;
    std::size_t j = i + open;
    while (j < t.size()) {
      if (multi ? starts(j, std::string(3, c)) : (t[j] == c || t[j] == '\n')) break;
      j += basic && t[j] == '\\' ? 2 : 1;
    }
    j = std::min(j, t.size());  // an escape may have stepped past the end
    const std::size_t close = j < t.size() && t[j] == c ? (multi ? 3 : 1) : 0;
    // Up to two quotes more belong to a multi-line string ("""a"""").
    std::size_t extra = 0;
    if (multi && close) {
      while (extra < 2 && j + 3 + extra < t.size() && t[j + 3 + extra] == c) ++extra;
    }
    const std::size_t end = std::min(t.size(), j + close + extra);
    if (!has_non_ascii(i, end)) {  // ASCII: as it is
      out.text.append(t.substr(i, end - i));
      i = end;
      continue;
    }
    out.text += multi ? "\"\"\"" : "\"";
    std::size_t k = i + open;
    while (k < j) {
      const char ch = t[k];
      if (non_ascii(k)) {
        out.text += escape(&k);
      } else if (basic && ch == '\\') {
        // An escape: a backslash, then an ASCII character, or (multi-line)
        // blanks and a line break. A non-ASCII character is no escape.
        std::size_t m = k + 1;
        while (multi && m < j && (t[m] == ' ' || t[m] == '\t')) ++m;
        if (multi && m < j && (t[m] == '\n' || t[m] == '\r')) {
          out.text.append(t.substr(k, m - k));
          k = m;
        } else if (non_ascii(k + 1) || (multi && non_ascii(m))) {
          return fail(k, "a backslash before a non-ASCII character is not a TOML escape");
        } else {
          out.text.append(t.substr(k, std::min<std::size_t>(2, j - k)));
          k += 2;
        }
      } else if (!basic && (ch == '\\' || ch == '"')) {  // literal text, escaped
        out.text += '\\';
        out.text += ch;
        ++k;
      } else {
        out.text += ch;
        ++k;
      }
    }
    if (basic) {
      out.text.append(t.substr(j, end - j));  // closing quotes as they are
    } else {
      out.text.append(extra, '\'');  // the extra quotes are the string's own
      if (close) out.text += multi ? "\"\"\"" : "\"";
    }
    i = end;
  }
  return out;
}

class SpecReader {
 public:
  SpecReader(std::string path, bool check_records)
      : path_(std::move(path)), check_records_(check_records) {}

  [[noreturn]] void Fail(int line, const std::string& reason) const {
    throw Error(ErrorKind::kSpec, path_, line, reason);
  }

  // Rejects keys of `table` not in `allowed`; `where` names the table.
  void CheckKeys(const toml::table& table, std::initializer_list<std::string_view> allowed,
                 const std::string& where) const {
    for (const auto& [key, node] : table) {
      (void)node;
      bool ok = false;
      std::string list;
      for (std::string_view a : allowed) {
        ok = ok || key.str() == a;
        if (!list.empty()) list += ", ";
        list += a;
      }
      if (!ok) {
        Fail(LineOf(key), "unknown key '" + std::string(key.str()) + "' in " + where +
                              " (allowed: " + list + ")");
      }
    }
  }

  const toml::table& Table(const toml::node& n, const std::string& what) const {
    const toml::table* t = n.as_table();
    if (!t) Fail(LineOf(n), what + " must be a table, not " + TypeName(n));
    return *t;
  }

  std::string String(const toml::node& n, const std::string& what) const {
    const auto* s = n.as_string();
    if (!s) Fail(LineOf(n), what + " must be a string, not " + TypeName(n));
    // "\u0000" is valid TOML, but no C string or report line survives it.
    if (s->get().find('\0') != std::string::npos) {
      Fail(LineOf(n), what + " holds a NUL character (\\u0000)");
    }
    return s->get();
  }

  double Number(const toml::node& n, const std::string& what) const {
    double v = 0.0;
    if (const auto* f = n.as_floating_point()) {
      v = f->get();
    } else if (const auto* i = n.as_integer()) {
      v = static_cast<double>(i->get());
    } else {
      Fail(LineOf(n), what + " must be a number, not " + TypeName(n));
    }
    if (!std::isfinite(v)) Fail(LineOf(n), what + " must be finite, not " + FormatNumber(v));
    return v;
  }

  double InRange(const toml::node& n, const Range& range, const std::string& what) const {
    const double v = Number(n, what);
    const std::string reason = OutOfRange(range, v, what);
    if (!reason.empty()) Fail(LineOf(n), reason);
    return v;
  }

  std::vector<double> RangeArray(const toml::node& n, const Range& range,
                                 const std::string& what) const {
    const toml::array* a = n.as_array();
    if (!a) Fail(LineOf(n), what + " must be an array of numbers, not " + TypeName(n));
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
      out.push_back(InRange(*a->get(i), range, what + " element " + std::to_string(i + 1)));
    }
    return out;
  }

  // A structure string, checked and put in canonical form ("1,uc,0").
  std::string StructureText(const toml::node& n, const std::string& what) const {
    const std::string s = String(n, what);
    try {
      return Structure::Parse(s).ToString();
    } catch (const std::invalid_argument& e) {
      Fail(LineOf(n), what + ": " + e.what());
    }
  }

  // The spec as toml++ may be given it (TranscribeToAscii), or throws: the
  // text is not UTF-8, or holds a non-ASCII character where TOML allows none.
  std::string AsciiSpecText(std::string_view text) const {
    const std::size_t bad = FindInvalidUtf8(text);
    if (bad != std::string::npos) {
      Fail(LineOfOffset(text, bad),
           fmt::format("invalid UTF-8 (byte 0x{:02X}): a spec is UTF-8 text",
                       static_cast<unsigned char>(text[bad])));
    }
    AsciiToml ascii = TranscribeToAscii(text);
    if (ascii.error_offset != std::string_view::npos) {
      Fail(LineOfOffset(text, ascii.error_offset), ascii.error);
    }
    return std::move(ascii.text);
  }

  FitSpec Read() {
    const std::string text = AsciiSpecText(ReadInputFile(path_, ErrorKind::kSpec));

    toml::table root;
    try {
      root = toml::parse(text, path_);
    } catch (const toml::parse_error& e) {
      Fail(static_cast<int>(e.source().begin.line),
           "TOML syntax error: " + std::string(e.description()));
    }

    FitSpec spec;
    spec.path = path_;
    spec.name = fs::path(path_).stem().string();
    spec.a_source = kDefaultASource;
    CheckKeys(root,
              {"name", "description", "records", "model", "stage1", "stage2", "report", "expected",
               "published"},
              "the spec");

    if (const toml::node* n = root.get("name")) spec.name = String(*n, "'name'");
    if (const toml::node* n = root.get("description")) {
      spec.description = String(*n, "'description'");
    }
    const toml::node* records = root.get("records");
    if (!records) Fail(0, "missing key 'records' (the record file, relative to the spec)");
    ReadRecordsPath(*records, spec);

    if (const toml::node* n = root.get("model")) ReadModel(Table(*n, "[model]"), spec);
    if (const toml::node* n = root.get("stage1")) {
      const toml::table& t = Table(*n, "[stage1]");
      CheckKeys(t, {"distances"}, "[stage1]");
      if (const toml::node* d = t.get("distances")) {
        spec.stage1_distances = RangeArray(*d, kDistanceRange, "stage1.distances");
      }
    }
    if (const toml::node* n = root.get("stage2")) ReadStage2(Table(*n, "[stage2]"), spec);
    if (const toml::node* n = root.get("report")) ReadReport(Table(*n, "[report]"), spec);
    if (const toml::node* n = root.get("expected")) ReadExpected(Table(*n, "[expected]"), spec);
    if (const toml::node* n = root.get("published")) {
      ReadPublished(Table(*n, "[published]"), spec);
    }
    return spec;
  }

 private:
  void ReadRecordsPath(const toml::node& n, FitSpec& spec) const {
    const std::string rel = String(n, "'records'");
    if (rel.empty()) Fail(LineOf(n), "'records' is empty: name the record file");
    fs::path p(rel);
    if (p.is_relative()) p = fs::path(path_).parent_path() / p;
    p = p.lexically_normal();
    spec.records_path = p.string();
    if (!check_records_) return;
    try {
      (void)OpenInputStream(spec.records_path, ErrorKind::kSpec);
    } catch (const Error& e) {
      std::string reason = "records file '" + spec.records_path + "' " + e.reason();
      if (e.reason() == "does not exist") {
        reason += " ('" + rel + "' is taken relative to the spec's directory)";
      }
      Fail(LineOf(n), reason);
    }
  }

  void ReadModel(const toml::table& t, FitSpec& spec) const {
    CheckKeys(t, {"a", "a_source"}, "[model]");
    if (const toml::node* n = t.get("a")) {
      spec.a = InRange(*n, kDragRange, "model.a");
      // Another value than the paper's needs its own source.
      if (spec.a != 0.32) spec.a_source.clear();
    }
    if (const toml::node* n = t.get("a_source")) spec.a_source = String(*n, "model.a_source");
  }

  void ReadStage2(const toml::table& t, FitSpec& spec) const {
    CheckKeys(t, {"distances", "residual", "candidates", "grid_step"}, "[stage2]");
    if (const toml::node* n = t.get("distances")) {
      spec.stage2_distances = RangeArray(*n, kDistanceRange, "stage2.distances");
    }
    if (const toml::node* n = t.get("residual")) {
      const std::string s = String(*n, "stage2.residual");
      const auto kind = ParseResidualKind(s);
      if (!kind) {
        Fail(LineOf(*n), "unknown residual '" + s + "' (expected relative, absolute or time)");
      }
      spec.residual = *kind;
    }
    if (const toml::node* n = t.get("candidates")) {
      const toml::array* a = n->as_array();
      if (!a) {
        Fail(LineOf(*n),
             "stage2.candidates must be an array of structure strings such as "
             "\"1,uc,0\", not " +
                 TypeName(*n));
      }
      if (a->empty()) {
        Fail(LineOf(*n), "stage2.candidates is empty: leave it out to use the paper's ten");
      }
      for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node& e = *a->get(i);
        const std::string what = "stage2.candidates element " + std::to_string(i + 1);
        const std::string s = String(e, what);
        try {
          spec.candidates.push_back(Structure::Parse(s));
        } catch (const std::invalid_argument& ex) {
          Fail(LineOf(e), "bad control structure in " + what + ": " + ex.what());
        }
      }
    }
    if (const toml::node* n = t.get("grid_step")) {
      spec.grid_step = InRange(*n, kGridStepRange, "stage2.grid_step");
    }
  }

  void ReadReport(const toml::table& t, FitSpec& spec) const {
    CheckKeys(t, {"reference_E0", "plan_times"}, "[report]");
    if (const toml::node* n = t.get("reference_E0")) {
      spec.reference_E0 = InRange(*n, kEnergyRange, "report.reference_E0");
    }
    if (const toml::node* n = t.get("plan_times")) {
      spec.plan_times = RangeArray(*n, kRaceTimeRange, "report.plan_times");
    }
  }

  void ReadExpected(const toml::table& t, FitSpec& spec) const {
    for (const auto& [key, node] : t) {
      const std::string name(key.str());
      const std::string where = "expected." + name;
      if (name == "structure") {
        spec.expected_structure = StructureText(node, where);
        continue;
      }
      const toml::table& v = Table(node, where + " (write { value = ..., tolerance = ... })");
      CheckKeys(v, {"value", "tolerance"}, where);
      ExpectedValue e;
      e.name = name;
      e.line = LineOf(key);
      const toml::node* value = v.get("value");
      if (!value) Fail(LineOf(key), where + " has no 'value'");
      e.value = Number(*value, where + ".value");
      const toml::node* tol = v.get("tolerance");
      if (!tol) Fail(LineOf(key), where + " has no 'tolerance'");
      e.tolerance = Number(*tol, where + ".tolerance");
      if (e.tolerance < 0.0) {
        Fail(LineOf(*tol),
             where + ".tolerance must not be negative, not " + FormatNumber(e.tolerance));
      }
      spec.expected.push_back(std::move(e));
    }
    SortByLine(spec.expected);
  }

  void ReadPublished(const toml::table& t, FitSpec& spec) const {
    for (const auto& [key, node] : t) {
      const std::string name(key.str());
      const std::string where = "published." + name;
      if (name == "structure") {
        spec.published_structure = StructureText(node, where);
        continue;
      }
      const toml::table& v =
          Table(node, where + " (write { value = ..., decimals = ..., note = \"...\" })");
      CheckKeys(v, {"value", "decimals", "note"}, where);
      PublishedValue p;
      p.name = name;
      p.line = LineOf(key);
      const toml::node* value = v.get("value");
      if (!value) Fail(LineOf(key), where + " has no 'value'");
      p.value = Number(*value, where + ".value");
      if (const toml::node* d = v.get("decimals")) {
        const auto* i = d->as_integer();
        if (!i) Fail(LineOf(*d), where + ".decimals must be an integer, not " + TypeName(*d));
        if (i->get() < 0 || i->get() > 10) {
          Fail(LineOf(*d),
               where + ".decimals must be between 0 and 10, not " + std::to_string(i->get()));
        }
        p.decimals = static_cast<int>(i->get());
      }
      if (const toml::node* note = v.get("note")) p.note = String(*note, where + ".note");
      spec.published.push_back(std::move(p));
    }
    SortByLine(spec.published);
  }

  std::string path_;
  bool check_records_ = true;  // the records file must exist and be readable
};

}  // namespace

FitSpec ReadSpec(const std::string& path, bool check_records) {
  return SpecReader(path, check_records).Read();
}

FitSpec DefaultSpec(const std::string& records_path) {
  FitSpec spec;
  spec.records_path = records_path;
  spec.a = 0.32;
  spec.a_source = kDefaultASource;
  spec.residual = ResidualKind::kRelative;
  return spec;
}

}  // namespace swimfit
