#include "swimfit/plotting/gnuplot.hpp"

#include <fcntl.h>
#include <fmt/format.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>
#include <thread>
#include <utility>
#include <vector>

#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/output.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit_version.hpp"

namespace swimfit {
namespace {

namespace fs = std::filesystem;

// A figure's name is a file stem that the scripts and the command line quote
// without escaping: letters, digits and '_' only, by construction.
void CheckFigureName(const std::string& name) {
  const bool ok = !name.empty() && std::all_of(name.begin(), name.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
  if (!ok)
    throw std::logic_error("figure name '" + ToPrintableLine(name) + "' is not a plain file stem");
}

// Text for a '#' comment line: one line, and never ending in a backslash
// (gnuplot would continue the comment into the next command).
std::string GnuplotComment(std::string_view text) {
  std::string line = ToPrintableLine(text);
  while (!line.empty() && (line.back() == '\\' || line.back() == ' ')) line.pop_back();
  for (char& c : line) {
    if (c == '`') c = '\'';
  }
  return line;
}

// The gnuplot executable, resolved here rather than by execvp() in the child
// so that "not installed" is told apart from "failed" before anything runs.
std::string FindGnuplot(const RenderOptions& options) {
  std::string name = options.gnuplot;
  if (name.empty()) {
    const char* env = std::getenv("SWIMFIT_GNUPLOT");
    name = (env && *env) ? env : "gnuplot";
  }
  const std::string advice =
      "install gnuplot (Debian: apt-get install gnuplot-nox, or scripts/install-deps), or set "
      "SWIMFIT_GNUPLOT to its path";
  if (name.find('/') != std::string::npos) {
    if (::access(name.c_str(), X_OK) == 0) return name;
    throw Error(ErrorKind::kOutput, name, 0,
                "cannot render figures: gnuplot is not executable here; " + advice);
  }
  const char* path = std::getenv("PATH");
  std::stringstream dirs(path ? path : "/usr/bin:/bin");
  std::string dir;
  while (std::getline(dirs, dir, ':')) {
    const fs::path candidate = fs::path(dir.empty() ? "." : dir) / name;
    if (::access(candidate.c_str(), X_OK) == 0) return candidate.string();
  }
  throw Error(ErrorKind::kOutput, "", 0,
              "cannot render figures: '" + name + "' was not found on PATH; " + advice);
}

std::string ReadWholeFile(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Seconds a gnuplot process may run: SWIMFIT_GNUPLOT_TIMEOUT, else the limit.
double GnuplotTimeout() {
  if (const char* env = std::getenv("SWIMFIT_GNUPLOT_TIMEOUT")) {
    char* end = nullptr;
    const double v = std::strtod(env, &end);
    if (end != env && *end == '\0' && v > 0.0 && std::isfinite(v)) return v;
  }
  return kGnuplotTimeoutSeconds;
}

// The temporary names (in the output directory) of one figure's files.
struct Outputs {
  const Figure* figure = nullptr;
  std::string csv_tmp, gp_tmp, svg_tmp, png_tmp;
};

// One gnuplot process rendering several figures, one script after another.
// A process per figure would cost each figure gnuplot's start-up and cairo's
// font set-up (about half of a small figure's time); one process per core
// keeps the parallelism.
struct Batch {
  std::vector<Outputs> figures;
  pid_t pid = -1;
  std::string log_path;  // full path of gnuplot's stdout and stderr
  std::string spawn_error;
};

// Starts gnuplot on the batch's scripts inside `dir`:
//     gnuplot -e "datafile='.A.csv.X'; svgout='.A.svg.X'; ..." .A.gp.X -e ... .B.gp.X
// The variables are set before each script since gnuplot keeps them from one
// script to the next. Every name is a temporary of ours ([A-Za-z0-9._-]
// only), so single quotes are safe. fork()+execv() rather than std::system():
// no shell, so no quoting of the user's directory name can go wrong.
void Spawn(const std::string& gnuplot, const fs::path& dir, Batch& batch) {
  std::vector<std::string> args{gnuplot};
  for (Outputs& o : batch.figures) {
    args.push_back("-e");
    args.push_back("datafile='" + o.csv_tmp + "'; svgout='" + o.svg_tmp + "'; pngout='" +
                   o.png_tmp + "'");
    args.push_back(o.gp_tmp);
  }
  const std::string dir_text = dir.string();
  // Everything the child needs is prepared before fork(): after it only
  // async-signal-safe calls (the parent may have threads).
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  try {
    batch.log_path = MakeTemporary(dir_text, "gnuplot.log");
  } catch (const Error& e) {
    batch.spawn_error = e.reason();
    return;
  }
  const int log_fd = ::open(batch.log_path.c_str(), O_WRONLY | O_TRUNC | O_CLOEXEC);
  if (log_fd < 0) {
    batch.spawn_error = "cannot open " + batch.log_path + ": " + std::strerror(errno);
    return;
  }
  const int devnull = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ChildSignalReset();  // the parent blocks SIGINT/SIGTERM for its watcher
    if (::chdir(dir_text.c_str()) != 0) ::_exit(126);
    if (devnull >= 0) ::dup2(devnull, STDIN_FILENO);
    ::dup2(log_fd, STDOUT_FILENO);
    ::dup2(log_fd, STDERR_FILENO);
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  const int fork_errno = errno;
  ::close(log_fd);
  if (devnull >= 0) ::close(devnull);
  if (pid < 0) {
    batch.spawn_error = std::string("cannot start gnuplot: ") + std::strerror(fork_errno);
    return;
  }
  batch.pid = pid;
  TrackChild(pid);
}

// Waits for the batch, killing it past the timeout; returns the reason it
// failed, or "" on success.
std::string Finish(const fs::path& dir, Batch& batch, double timeout_s) {
  if (!batch.spawn_error.empty()) return batch.spawn_error;
  int status = 0;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  bool timed_out = false;
  for (;;) {
    const pid_t r = ::waitpid(batch.pid, &status, WNOHANG);
    if (r == batch.pid) break;
    if (r < 0 && errno != EINTR) {
      UntrackChild(batch.pid);
      return std::string("waitpid: ") + std::strerror(errno);
    }
    if (!timed_out && std::chrono::steady_clock::now() > deadline) {
      ::kill(batch.pid, SIGKILL);
      timed_out = true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  UntrackChild(batch.pid);
  std::string log = ReadWholeFile(batch.log_path);
  // gnuplot names the script it stopped in: the user knows it as NAME.gp.
  for (const Outputs& o : batch.figures) {
    for (std::size_t at; (at = log.find(o.gp_tmp)) != std::string::npos;) {
      log.replace(at, o.gp_tmp.size(), o.figure->name + ".gp");
    }
  }
  log = ToValidUtf8(log);
  while (!log.empty() && (log.back() == '\n' || log.back() == ' ')) log.pop_back();
  if (timed_out) {
    return fmt::format(
        "gnuplot did not finish within {:g} s and was stopped (set "
        "SWIMFIT_GNUPLOT_TIMEOUT to allow longer)",
        timeout_s);
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    const std::string how = WIFEXITED(status) ? fmt::format("exit status {}", WEXITSTATUS(status))
                                              : fmt::format("signal {}", WTERMSIG(status));
    return fmt::format("gnuplot failed ({}){}{}", how, log.empty() ? "" : ": ", log);
  }
  std::error_code ec;
  for (const Outputs& o : batch.figures) {
    for (const auto& tmp : {o.svg_tmp, o.png_tmp}) {
      if (fs::file_size(dir / tmp, ec) == 0 || ec) {
        return "gnuplot wrote no output for " + o.figure->name + (log.empty() ? "" : ": " + log);
      }
    }
  }
  return "";
}

}  // namespace

void CsvTable::AddColumn(std::string name, const std::vector<double>& values) {
  std::vector<std::string> cells;
  cells.reserve(values.size());
  // The shortest text that reads back as the same double: the CSV is the
  // figure's data exactly, and short where the numbers are.
  for (double v : values) cells.push_back(std::isfinite(v) ? fmt::format("{}", v) : "");
  AddTextColumn(std::move(name), std::move(cells));
}

void CsvTable::AddTextColumn(std::string name, std::vector<std::string> values) {
  names_.push_back(std::move(name));
  cells_.push_back(std::move(values));
}

std::string CsvTable::ToCsv() const {
  std::size_t rows = 0;
  for (const auto& c : cells_) rows = std::max(rows, c.size());
  std::string out;
  for (std::size_t j = 0; j < names_.size(); ++j) out += (j ? "," : "") + CsvCell(names_[j]);
  out += '\n';
  for (std::size_t i = 0; i < rows; ++i) {
    for (std::size_t j = 0; j < cells_.size(); ++j) {
      if (j) out += ',';
      if (i < cells_[j].size()) out += CsvCell(cells_[j][i]);
    }
    out += '\n';
  }
  return out;
}

std::string GnuplotString(std::string_view text) {
  // Runs of text go in single quotes, where gnuplot expands neither
  // backquotes nor macros and no character is special but the quote itself.
  // A quote or a line break cannot be written inside one (gnuplot's scanner
  // misreads a doubled quote next to the opening one), so each is joined in
  // as a double-quoted literal of ours, "'" or "\n".
  const std::string valid = ToValidUtf8(text);
  std::string out;
  std::string run;
  const auto append = [&out](const std::string& piece) {
    if (!out.empty()) out += '.';
    out += piece;
  };
  const auto flush = [&] {
    if (!run.empty()) append("'" + run + "'");
    run.clear();
  };
  for (char c : valid) {
    const auto u = static_cast<unsigned char>(c);
    if (c == '\'') {
      flush();
      append("\"'\"");
    } else if (c == '\n') {
      flush();
      append("\"\\n\"");
    } else if (u < 0x20 || u == 0x7F) {
      run += ' ';  // NUL, CR, tab and the other controls: nothing to draw
    } else {
      run += c;
    }
  }
  flush();
  return out.empty() ? "''" : out;
}

void CheckScriptInert(std::string_view script) {
  // The words that make gnuplot run a command, read a file as commands or
  // evaluate a string as commands. swimfit's scripts never use them.
  static const char* const kForbiddenWords[] = {"system",   "shell",  "load", "call", "eval",
                                                "evaluate", "import", "save", "cd",   "pipe"};
  const auto fail = [&](std::size_t line, const std::string& what) {
    throw std::logic_error(
        fmt::format("gnuplot script line {} would not be inert: {}", line, what));
  };
  std::size_t line = 1;
  bool statement_start = true;
  for (std::size_t i = 0; i < script.size(); ++i) {
    const char c = script[i];
    if (c == '\n') {
      ++line;
      statement_start = true;
      continue;
    }
    if (c == '\'') {  // single-quoted: '' is a quote, a line break ends it badly
      for (++i;; ++i) {
        if (i >= script.size() || script[i] == '\n') fail(line, "unterminated single quote");
        if (script[i] == '\'') {
          if (i + 1 < script.size() && script[i + 1] == '\'') {
            ++i;
            continue;
          }
          break;
        }
      }
      statement_start = false;
      continue;
    }
    if (c == '"') {  // double-quoted: backslash escapes; no backquote may appear
      for (++i;; ++i) {
        if (i >= script.size() || script[i] == '\n') fail(line, "unterminated double quote");
        if (script[i] == '\\') {
          ++i;
          if (i < script.size() && script[i] == '\n') fail(line, "line continued inside a string");
          continue;
        }
        if (script[i] == '`') fail(line, "a backquote in a double-quoted string");
        if (script[i] == '@') fail(line, "an @ in a double-quoted string");
        if (script[i] == '"') break;
      }
      statement_start = false;
      continue;
    }
    if (c == '#') {  // a comment: to the end of the line, never continued
      const std::size_t end = std::min(script.find('\n', i), script.size());
      const std::string_view comment = script.substr(i, end - i);
      if (comment.find('`') != std::string_view::npos) fail(line, "a backquote in a comment");
      if (!comment.empty() && comment.back() == '\\') fail(line, "a comment continued");
      i = end - 1;
      continue;
    }
    if (c == '`') fail(line, "a backquote");
    if (c == '@') fail(line, "a macro (@)");
    if (c == ';' || c == '{') {
      statement_start = true;
      continue;
    }
    if (c == ' ' || c == '\t') continue;
    if (c == '!' && statement_start) fail(line, "a shell command (!)");
    statement_start = false;
    if (std::isalpha(static_cast<unsigned char>(c)) || c == '_') {
      std::size_t j = i;
      while (j < script.size() &&
             (std::isalnum(static_cast<unsigned char>(script[j])) || script[j] == '_')) {
        ++j;
      }
      const std::string_view word = script.substr(i, j - i);
      for (const char* bad : kForbiddenWords) {
        if (word == bad) fail(line, fmt::format("the command word '{}'", word));
      }
      i = j - 1;
    }
  }
}

std::string GnuplotScript(const Figure& figure, const RenderOptions& options) {
  const std::string font = GnuplotString(options.font);
  std::string s;
  CheckFigureName(figure.name);
  s += fmt::format("# {}: {}\n", figure.name, GnuplotComment(figure.description));
  s += fmt::format("# Written by swimfit {}. Replot with: cd <this directory> && gnuplot {}.gp\n",
                   SWIMFIT_VERSION, figure.name);
  s += "# The data are in " + figure.name + ".csv (columns named in its header row).\n";
  s += fmt::format("if (!exists(\"datafile\")) datafile = \"{}.csv\"\n", figure.name);
  s += fmt::format("if (!exists(\"svgout\")) svgout = \"{}.svg\"\n", figure.name);
  s += fmt::format("if (!exists(\"pngout\")) pngout = \"{}.png\"\n", figure.name);
  // One body, two terminals: a loop rather than `replot`, which cannot
  // repeat a multiplot.
  s += "do for [pass = 1:2] {\n";
  s += "  reset\n";
  s += "  set encoding utf8\n";
  s += "  if (pass == 1) {\n";
  s += fmt::format(
      "    set terminal svg size {},{} dynamic enhanced font {} background rgb \"white\"\n",
      figure.width, figure.height, font);
  s += "    set output svgout\n";
  s += "    mx = 1\n    my = 1\n";
  s += "  } else {\n";
  const double scale = static_cast<double>(options.dpi) / RenderOptions::kScreenDpi;
  const auto [png_width, png_height] = PngSize(figure, options);
  s += fmt::format(
      "    set terminal pngcairo size {},{} enhanced font {} fontscale {:.6g} linewidth {:.6g} "
      "pointscale {:.6g} background rgb \"white\"\n",
      png_width, png_height, font, scale, scale, scale);
  s += "    set output pngout\n";
  // A PNG of another size or shape keeps the figure's margins in (scaled)
  // pixels, so that titles and axis labels are not clipped.
  s += fmt::format("    mx = {:.9g}\n    my = {:.9g}\n", figure.width * scale / png_width,
                   figure.height * scale / png_height);
  s += "  }\n";
  s += "  set datafile separator comma\n";
  s += "  set datafile columnheaders\n";
  std::istringstream body(figure.body);
  std::string line;
  while (std::getline(body, line)) s += "  " + line + "\n";
  s += "  set output\n";
  s += "}\n";
  // gnuplot keeps variables from one script to the next (`gnuplot a.gp b.gp`):
  // b.gp must not plot a.gp's data.
  s += "undefine datafile svgout pngout\n";
  CheckScriptInert(s);
  return s;
}

std::pair<int, int> PngSize(const Figure& figure, const RenderOptions& options) {
  if (options.png_width > 0 && options.png_height > 0) {
    return {options.png_width, options.png_height};
  }
  const double scale = static_cast<double>(options.dpi) / RenderOptions::kScreenDpi;
  return {static_cast<int>(std::lround(figure.width * scale)),
          static_cast<int>(std::lround(figure.height * scale))};
}

void CheckRenderOptions(const RenderOptions& options, const std::string& what) {
  const auto check = [&](int value, int lo, int hi, const char* name, bool zero_ok) {
    if ((value == 0 && zero_ok) || (value >= lo && value <= hi)) return;
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("{}: {} {} is outside [{}, {}]", what, name, value, lo, hi));
  };
  check(options.png_width, kMinPngPixels, kMaxPngPixels, "PNG width", true);
  check(options.png_height, kMinPngPixels, kMaxPngPixels, "PNG height", true);
  check(options.dpi, kMinDpi, kMaxDpi, "dpi", false);
  if ((options.png_width == 0) != (options.png_height == 0)) {
    throw Error(ErrorKind::kUsage, "", 0, what + ": give both the PNG width and height");
  }
}

void StageFigures(const std::vector<Figure>& figures, const std::string& dir, OutputSet& outputs,
                  const RenderOptions& options) {
  CheckRenderOptions(options, "figure options");
  for (const Figure& f : figures) {
    const auto [w, h] = PngSize(f, options);
    if (w > kMaxPngPixels || h > kMaxPngPixels) {
      throw Error(ErrorKind::kUsage, "", 0,
                  fmt::format("figure {} would be {}x{} pixels at {} dpi, more than {} a side: "
                              "lower the dpi or give the PNG size",
                              f.name, w, h, options.dpi, kMaxPngPixels));
    }
    // Margins kept in pixels (mx, my) leave the panels no room on a PNG
    // much smaller than the figure's layout at that dpi.
    const double scale = static_cast<double>(options.dpi) / RenderOptions::kScreenDpi;
    const int min_w = static_cast<int>(std::ceil(f.width * scale / kMaxMarginScale));
    const int min_h = static_cast<int>(std::ceil(f.height * scale / kMaxMarginScale));
    if (w < min_w || h < min_h) {
      throw Error(ErrorKind::kUsage, "", 0,
                  fmt::format("--png-size {}x{} is too small for figure {} at {} dpi: its titles "
                              "and labels need at least {}x{} (or a lower --dpi)",
                              w, h, f.name, options.dpi, min_w, min_h));
    }
  }
  const std::string gnuplot = FindGnuplot(options);
  EnsureDirectory(dir);
  const fs::path out(dir);
  std::vector<Outputs> staged;
  for (const Figure& f : figures) {
    const std::string stem = (out / f.name).string();
    Outputs o;
    o.figure = &f;
    outputs.Add(stem + ".csv", f.data.ToCsv());
    o.csv_tmp = outputs.TemporaryName(stem + ".csv");
    outputs.Add(stem + ".gp", GnuplotScript(f, options));
    o.gp_tmp = outputs.TemporaryName(stem + ".gp");
    o.svg_tmp = outputs.AddExternal(stem + ".svg");
    o.png_tmp = outputs.AddExternal(stem + ".png");
    staged.push_back(o);
  }
  if (figures.empty()) return;
  const auto cores = static_cast<std::size_t>(ResolveThreads(0));
  std::vector<Batch> batches(std::min(cores, figures.size()));
  for (std::size_t i = 0; i < staged.size(); ++i) {
    batches[i % batches.size()].figures.push_back(staged[i]);
  }
  for (Batch& batch : batches) Spawn(gnuplot, out, batch);
  // Every batch is waited for (no zombies) before the first failure is thrown.
  const double timeout = GnuplotTimeout();
  std::string first_error, first_path;
  for (Batch& batch : batches) {
    const std::string error = Finish(out, batch, timeout);
    if (!batch.log_path.empty()) {
      ::unlink(batch.log_path.c_str());
      UntrackTemporary(batch.log_path);
    }
    if (!error.empty() && first_error.empty()) {
      first_error = error;
      // Name the script gnuplot stopped in when its message says which.
      first_path = (out / (batch.figures.front().figure->name + ".gp")).string();
      for (const Outputs& o : batch.figures) {
        if (error.find("\"" + o.figure->name + ".gp\"") != std::string::npos) {
          first_path = (out / (o.figure->name + ".gp")).string();
        }
      }
    }
  }
  if (!first_error.empty()) throw Error(ErrorKind::kOutput, first_path, 0, first_error);
}

void RenderFigures(const std::vector<Figure>& figures, const std::string& dir,
                   const RenderOptions& options) {
  OutputSet outputs;
  StageFigures(figures, dir, outputs, options);
  outputs.Commit();
}

}  // namespace swimfit
