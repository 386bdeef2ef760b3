#include "swimfit/core/text.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <vector>

namespace swimfit {
namespace {

// Length of the well-formed UTF-8 sequence starting at text[i], or 0.
// Table 3-7 of the Unicode standard ("Well-Formed UTF-8 Byte Sequences").
std::size_t SequenceLength(std::string_view text, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(text[k]); };
  const unsigned char c = byte(i);
  if (c < 0x80) return 1;
  std::size_t n = 0;
  unsigned char lo = 0x80, hi = 0xBF;  // allowed range of the second byte
  if (c >= 0xC2 && c <= 0xDF) {
    n = 2;
  } else if (c >= 0xE0 && c <= 0xEF) {
    n = 3;
    if (c == 0xE0) lo = 0xA0;  // no overlong forms
    if (c == 0xED) hi = 0x9F;  // no surrogates
  } else if (c >= 0xF0 && c <= 0xF4) {
    n = 4;
    if (c == 0xF0) lo = 0x90;  // no overlong forms
    if (c == 0xF4) hi = 0x8F;  // nothing above U+10FFFF
  } else {
    return 0;
  }
  if (i + n > text.size()) return 0;
  if (byte(i + 1) < lo || byte(i + 1) > hi) return 0;
  for (std::size_t k = 2; k < n; ++k) {
    if (byte(i + k) < 0x80 || byte(i + k) > 0xBF) return 0;
  }
  return n;
}

}  // namespace

std::size_t FindInvalidUtf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = SequenceLength(text, i);
    if (n == 0) return i;
    i += n;
  }
  return std::string_view::npos;
}

std::string ToValidUtf8(std::string_view text, bool* replaced) {
  std::string out;
  out.reserve(text.size());
  bool any = false;
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t n = SequenceLength(text, i);
    if (n == 0) {
      out += "\xEF\xBF\xBD";  // U+FFFD REPLACEMENT CHARACTER
      any = true;
      ++i;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  if (replaced) *replaced = any;
  return out;
}

std::optional<double> ParseFiniteNumber(std::string_view text) {
  if (text.empty()) return std::nullopt;
  // from_chars accepts "inf", "nan" and "infinity": a number starts with a
  // digit, '-' or '.'.
  const char c = text.front() == '-' && text.size() > 1 ? text[1] : text.front();
  if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '.')) return std::nullopt;
  double v = 0.0;
  const auto r =
      std::from_chars(text.data(), text.data() + text.size(), v, std::chars_format::general);
  if (r.ec != std::errc() || r.ptr != text.data() + text.size() || !std::isfinite(v)) {
    return std::nullopt;
  }
  return v;
}

std::string_view TrimBlanks(std::string_view text) {
  const char* blanks = " \t\r\n\f\v";
  const auto b = text.find_first_not_of(blanks);
  if (b == std::string_view::npos) return {};
  const auto e = text.find_last_not_of(blanks);
  return text.substr(b, e - b + 1);
}

std::string AsciiLower(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  }
  return out;
}

bool EqualIgnoringAsciiCase(std::string_view x, std::string_view y) {
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? char(c - 'A' + 'a') : c; };
  return std::equal(x.begin(), x.end(), y.begin(), y.end(),
                    [&](char c, char d) { return lower(c) == lower(d); });
}

std::string WithoutBlanks(std::string_view text) {
  std::string out;
  for (char c : text) {
    if (!std::isspace(static_cast<unsigned char>(c))) out += c;
  }
  return out;
}

std::string FormatNumber(double x) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.10g", x);
  return buf;
}

std::size_t EditDistance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  std::vector<std::size_t> d((n + 1) * (m + 1));
  const auto at = [&](std::size_t i, std::size_t j) -> std::size_t& { return d[i * (m + 1) + j]; };
  for (std::size_t i = 0; i <= n; ++i) at(i, 0) = i;
  for (std::size_t j = 0; j <= m; ++j) at(0, j) = j;
  for (std::size_t i = 1; i <= n; ++i) {
    for (std::size_t j = 1; j <= m; ++j) {
      at(i, j) = std::min(
          {at(i - 1, j) + 1, at(i, j - 1) + 1, at(i - 1, j - 1) + (a[i - 1] != b[j - 1] ? 1 : 0)});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1]) {
        at(i, j) = std::min(at(i, j), at(i - 2, j - 2) + 1);  // two neighbours swapped
      }
    }
  }
  return at(n, m);
}

std::string FormatSpread(double x) {
  if (!std::isfinite(x) || x == 0.0) return FormatNumber(x);
  const int digits = std::max(0, 1 - static_cast<int>(std::floor(std::log10(std::abs(x)))));
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, x);
  return buf;
}

std::string FormatRaceTime(double t) {
  if (!std::isfinite(t)) return "never";
  char buf[64];
  if (t < 60.0) {
    std::snprintf(buf, sizeof buf, "%.2f", t);
    return buf;
  }
  // Beyond the minutes a long long holds (no race's), in seconds, the
  // conversion below being undefined there.
  if (!(t < 1e15)) {
    std::snprintf(buf, sizeof buf, "%.6g", t);
    return buf;
  }
  const double rounded = std::round(t * 100.0) / 100.0;
  const long long minutes = static_cast<long long>(rounded / 60.0);
  const double seconds = rounded - 60.0 * static_cast<double>(minutes);
  if (minutes < 60) {
    std::snprintf(buf, sizeof buf, "%lld:%05.2f", minutes, seconds);
  } else {
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%05.2f", minutes / 60, minutes % 60, seconds);
  }
  return buf;
}

std::string AsciiUpper(std::string_view text) {
  std::string out(text);
  for (char& c : out) {
    if (c >= 'a' && c <= 'z') c = static_cast<char>(c - 'a' + 'A');
  }
  return out;
}

std::string ToPrintableLine(std::string_view text) {
  std::string out = ToValidUtf8(text);
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7F) c = ' ';
  }
  return out;
}

std::string ToPrintableText(std::string_view text) {
  std::string out = ToValidUtf8(text);
  for (char& c : out) {
    const auto u = static_cast<unsigned char>(c);
    if ((u < 0x20 && c != '\n' && c != '\t') || u == 0x7F) c = ' ';
  }
  return out;
}

std::string CsvCell(std::string_view cell) {
  if (cell.find_first_of(",\"\n\r") == std::string_view::npos) return std::string(cell);
  std::string out = "\"";
  for (const char c : cell) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string SpreadsheetTextCell(std::string_view text) {
  std::string line = ToPrintableLine(text);
  if (!line.empty() && (line[0] == '=' || line[0] == '+' || line[0] == '-' || line[0] == '@')) {
    line.insert(0, "'");
  }
  return CsvCell(line);
}

double RoundToHundredth(double seconds) { return std::round(seconds * 100.0) / 100.0; }

double LapToHundredth(double time, double previous_time) {
  return RoundToHundredth(RoundToHundredth(time) - RoundToHundredth(previous_time));
}

std::string CommonText(const std::vector<std::string>& texts) {
  if (texts.empty()) return "";
  for (const std::string& t : texts) {
    if (t != texts.front()) return "";
  }
  return texts.front();
}

std::string FormatPacePer100(double speed, double unit_m, std::string_view unit) {
  return FormatRaceTime(100.0 * unit_m / speed) + " per 100 " + std::string(unit);
}

std::string FormatFixed(double x, int decimals) {
  std::string out = fmt::format("{:.{}f}", x, decimals);
  if (!out.empty() && out[0] == '-' && out.find_first_not_of("0.", 1) == std::string::npos) {
    out.erase(0, 1);
  }
  return out;
}

}  // namespace swimfit
