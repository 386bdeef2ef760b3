// Rendering figures with gnuplot (Debian's gnuplot-nox: terminals svg and
// pngcairo).
//
// A figure is its data (a CSV table, so that a user can replot it with any
// tool) and a gnuplot script that plots that CSV. Rendering a figure called
// NAME into DIR writes
//     DIR/NAME.csv  the data (header row, one column per quantity; a column
//                   shorter than the others is padded with empty cells,
//                   which gnuplot reads as missing)
//     DIR/NAME.gp   the script; `cd DIR && gnuplot NAME.gp` replots it
//     DIR/NAME.svg, DIR/NAME.png
// All four are written to hidden temporary files and renamed into place
// together, and only when gnuplot succeeded: a reader never sees half a
// figure, nor a new script beside an old picture.
#ifndef SWIMFIT_PLOTTING_GNUPLOT_HPP_
#define SWIMFIT_PLOTTING_GNUPLOT_HPP_

#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace swimfit {

class OutputSet;

// A column-oriented table. Columns may differ in length (a figure's curve and
// its record points share one CSV).
class CsvTable {
 public:
  // Adds a numeric column, each value written so that it reads back exactly;
  // NaN and infinite values become empty cells.
  void AddColumn(std::string name, const std::vector<double>& values);
  void AddTextColumn(std::string name, std::vector<std::string> values);
  std::string ToCsv() const;
  std::size_t columns() const { return names_.size(); }

 private:
  std::vector<std::string> names_;
  std::vector<std::vector<std::string>> cells_;
};

struct Figure {
  std::string name;         // file stem, e.g. "fig1_switch_times"
  std::string description;  // one line, for the script's header comment
  CsvTable data;
  // gnuplot commands that draw the figure on the current terminal, reading
  // the CSV through the variable `datafile` (columns by their header names).
  // Run once per terminal after `reset`, so they must set everything they use.
  // The variables mx and my are the figure's size over the terminal's (in
  // pixels scaled by the dpi): margins given as fractions of the figure,
  // times them, stay the same in pixels on a PNG of another size.
  std::string body;
  int width = 1000;  // pixels (PNG) and SVG user units
  int height = 650;
};

struct RenderOptions {
  // The gnuplot executable: a path, or a name looked up on PATH. Empty: the
  // environment variable SWIMFIT_GNUPLOT if set, else "gnuplot".
  std::string gnuplot;
  std::string font = "DejaVu Sans,13";
  // The PNG's size in pixels; 0: the figure's own size scaled by dpi / 96.
  int png_width = 0;
  int png_height = 0;
  // The resolution the PNG is meant for (dots per inch). A figure's own size
  // is laid out for a 96 dpi screen; at D dpi its PNG has D / 96 times the
  // pixels, and its text, lines and points are D / 96 times as thick, so that
  // it prints at the same physical size and looks the same, only sharper.
  // With png_width and png_height, only the text and lines scale. The SVG is
  // vector art and keeps the figure's own size.
  int dpi = kScreenDpi;
  static constexpr int kScreenDpi = 96;
};

// The PNG size and resolution limits (RenderOptions), as [lo, hi].
inline constexpr int kMinPngPixels = 200, kMaxPngPixels = 10000;
inline constexpr int kMinDpi = 48, kMaxDpi = 600;
// A PNG at most this many times smaller each way than the figure's layout at
// its dpi (the script's mx, my), so that margins kept in pixels leave room.
inline constexpr double kMaxMarginScale = 2.0;

// Throws Error(kUsage) naming `what` unless options' PNG size and dpi are
// within the limits above (a size of 0 is the default; width and height come
// together). StageFigures also refuses a figure whose scaled PNG would exceed
// kMaxPngPixels a side, or a PNG size below its layout over kMaxMarginScale.
void CheckRenderOptions(const RenderOptions& options, const std::string& what);

// The PNG size of `figure` under `options`: {width, height} in pixels.
std::pair<int, int> PngSize(const Figure& figure, const RenderOptions& options);

// The complete script for `figure` (what RenderFigures writes as NAME.gp).
std::string GnuplotScript(const Figure& figure, const RenderOptions& options = {});

// Renders every figure into `dir` (created if missing) as staged files of
// `outputs` (core/output.hpp): the CSV, the script, the SVG and the PNG of
// every figure change together when `outputs` is committed, or not at all.
// One gnuplot process per core renders its share of the figures in turn;
// one that runs past the timeout (kGnuplotTimeoutSeconds, or
// SWIMFIT_GNUPLOT_TIMEOUT seconds) is killed. Throws Error(kOutput, path, 0, reason) when `dir`
// cannot be created or written, when gnuplot is not installed (the message
// says how to install it), when gnuplot fails (its own error message is
// included) or when it leaves an empty file.
void StageFigures(const std::vector<Figure>& figures, const std::string& dir, OutputSet& outputs,
                  const RenderOptions& options = {});

// StageFigures into a set of their own, committed at once.
void RenderFigures(const std::vector<Figure>& figures, const std::string& dir,
                   const RenderOptions& options = {});

// `text` as an inert gnuplot string expression, the only way text that is
// not swimfit's own (a spec's description, an athlete's or a file's name)
// enters a script: single-quoted, where gnuplot expands neither backquotes
// nor @macros, with quotes doubled; line breaks joined in as "\n"; other
// control characters (NUL, CR, tab) as spaces; invalid UTF-8 as U+FFFD.
std::string GnuplotString(std::string_view text);

// Throws std::logic_error (a bug in swimfit, not in the input) unless
// `script` is inert: no backquote outside single quotes, no @macro, no shell
// command (!), no word that runs or loads commands (system, shell, load,
// call, eval, evaluate, import, save, cd, pipe), no unterminated string and
// no comment continued onto the next line. GnuplotScript() checks every
// script it returns.
void CheckScriptInert(std::string_view script);

}  // namespace swimfit

#endif  // SWIMFIT_PLOTTING_GNUPLOT_HPP_
