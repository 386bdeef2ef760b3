// Text from the user is bytes: swimfit keeps it as given in its text output
// and makes it valid wherever a format demands more (UTF-8 in JSON, inert
// literals in gnuplot scripts, single lines in comments).
#ifndef SWIMFIT_CORE_TEXT_HPP_
#define SWIMFIT_CORE_TEXT_HPP_

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace swimfit {

// The byte offset of the first byte of `text` that does not start a
// well-formed UTF-8 sequence (overlong forms, surrogates and code points
// above U+10FFFF are ill-formed), or std::string_view::npos if all is valid.
std::size_t FindInvalidUtf8(std::string_view text);

inline bool IsValidUtf8(std::string_view text) {
  return FindInvalidUtf8(text) == std::string_view::npos;
}

// `text` with every ill-formed UTF-8 byte replaced by U+FFFD (one per byte,
// as the Unicode standard's "maximal subpart" practice for single bytes).
// Sets *replaced (when given) to whether anything was replaced.
std::string ToValidUtf8(std::string_view text, bool* replaced = nullptr);

// A decimal number that is all of `text`: an optional '-', digits, an
// optional fraction and exponent ("1.5", "-2", "3e-2"). No blanks, no '+',
// no hex, no inf or nan: std::nullopt for anything else or an overflow.
std::optional<double> ParseFiniteNumber(std::string_view text);

// `text` without leading and trailing blanks (space, tab, CR, LF, FF, VT).
std::string_view TrimBlanks(std::string_view text);

// `text` with ASCII letters in lower (upper) case; other bytes as they are.
std::string AsciiLower(std::string_view text);
std::string AsciiUpper(std::string_view text);
// Whether two texts are equal but for the case of ASCII letters, compared in
// place (no lower-cased copies).
bool EqualIgnoringAsciiCase(std::string_view x, std::string_view y);

// `text` with every blank removed: "25 m" -> "25m", for keywords such as
// pool names where users put spaces anywhere.
std::string WithoutBlanks(std::string_view text);

// A number the way a person writes it in a message: 50, 91.44, 105.35
// (up to 10 significant digits, no trailing zeros).
std::string FormatNumber(double x);

// The edit distance between two short words (column names, subcommands):
// the fewest insertions, deletions, substitutions of bytes and swaps of two
// neighbours that turn one into the other (optimal string alignment).
// Quadratic: for names, not for text.
std::size_t EditDistance(std::string_view a, std::string_view b);

// A spread (a standard error, an interval's half-width) to two significant
// digits, never in exponent form: 44, 4.4, 0.044, 563 (a whole number keeps
// its digits).
std::string FormatSpread(double x);

// The text every one of `texts` is, or "" when they differ or there are none
// (the swimmer of a record set, when one swimmer swam them all).
std::string CommonText(const std::vector<std::string>& texts);

// The pace of `speed` (m/s) per 100 of a unit of `unit_m` metres named
// `unit`, as swimmers read it: "57.12 per 100 m", "1:02.50 per 100 yd".
std::string FormatPacePer100(double speed, double unit_m, std::string_view unit);

// `x` with `decimals` digits after the point, never "-0.000" (a value that
// rounds to zero prints as zero): for tables a spreadsheet reads.
std::string FormatFixed(double x, int decimals);

// A time to the hundredth of a second, as race timing gives it.
double RoundToHundredth(double seconds);

// A lap as results print it: the difference of the two cumulative times to
// the hundredth (so that printed laps add up to the printed final time).
double LapToHundredth(double time, double previous_time);

// A race time as swimmers write it and ParseTime reads it back: 47.61,
// 1:45.35 or 1:02:03.50 (to the hundredth); "never" when not finite.
std::string FormatRaceTime(double seconds);

// `text` as one printable line: valid UTF-8, each control character (C0,
// DEL) replaced by a space. For comments and one-line labels.
std::string ToPrintableLine(std::string_view text);

// The same, but line breaks and tabs are kept: for messages on a terminal.
std::string ToPrintableText(std::string_view text);

// A CSV cell, quoted only when it needs it (RFC 4180: a comma, a quote or a
// line break inside; quotes doubled).
std::string CsvCell(std::string_view cell);

// A cell of user text (an athlete's name) in a CSV meant for a spreadsheet:
// one printable line, and a text that a spreadsheet would run as a formula
// (starting with = + - @) is kept as text by a leading apostrophe.
std::string SpreadsheetTextCell(std::string_view text);

}  // namespace swimfit

#endif  // SWIMFIT_CORE_TEXT_HPP_
