// Fuzzes the text-to-number (and text-to-enum) parsers behind the command
// line, each on the whole input:
//  * ParseTime (io/records.hpp) and ParseTimeOption (src/cli/model_source.hpp,
//    for --time and --target-time). Oracle: a grammar of our own,
//    [blanks] ((digits ':'){0,2} digits ['.' digits]) [blanks], values read
//    by strtod. Accepted => the grammar holds, the value is finite and > 0
//    and equals the oracle's; the grammar holds, every part reads without
//    ERANGE, seconds < 60 with minutes, minutes < 60 with hours, and the
//    total is finite and > 0 => accepted. ParseTimeOption agrees with
//    ParseTime, rejecting with Error(kUsage) named after the option.
//  * ParseDragGrid (--sweep-drag FROM:TO:STEP, std::stod inside): accepted
//    => 1..10^5 finite positive points, non-decreasing, the first at FROM,
//    none past TO + STEP/1000.
//  * Structure::Parse (--candidates, spec structures): accepted => starts
//    with a full arc, no two equal arcs in a row, round-trips through
//    ToString and ToPaperString.
//  * ParsePool, ParseResidualKind, ParseStrategyKind: round trips.
//  * CLI11's own number conversions for the option types the commands bind
//    (double, optional<double>, int, uint64, size_t, vector<double>): the
//    input split at '\n' is the argument list of a CLI11 app with the real
//    model and uncertainty options (AddModelOptions, AddUncertaintyOptions)
//    and the other numeric options; CLI::ParseError is the expected
//    rejection. Then LoadModel with explicit values (accepted => a, b, E0
//    finite and > 0), MonteCarloFromCli (accepted => samples > 0, sigmas in
//    range) and, for --sweep-drag, ParseDragGrid as above.
// std::invalid_argument is the documented rejection of ParseTime,
// ParseDragGrid and Structure::Parse; Error(kUsage) that of the CLI
// helpers.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "fuzz_support.hpp"
#include "model_source.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/residual_kind.hpp"
#include "swimfit/planning/plan.hpp"
#include "swimfit/planning/simulate.hpp"
#include "swimfit/uncertainty/drag_sweep.hpp"
#include "uncertainty_options.hpp"

namespace {

using swimfit::Error;
using swimfit::ErrorKind;
using swimfit::fuzz::Finding;

std::string_view TrimBlanks(std::string_view s) {
  const char* ws = " \t\r\n\f\v";
  const auto b = s.find_first_not_of(ws);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(ws) - b + 1);
}

bool Digits(std::string_view s) {
  if (s.empty()) return false;
  for (char c : s) {
    if (c < '0' || c > '9') return false;
  }
  return true;
}

// strtod of a whole digit string; *range set on ERANGE.
double Read(std::string_view s, bool* range) {
  const std::string t(s);
  errno = 0;
  const double v = std::strtod(t.c_str(), nullptr);
  if (errno == ERANGE) *range = true;
  return v;
}

struct TimeOracle {
  bool grammar = false;      // the text is shaped like a time
  bool must_accept = false;  // ... and its value is unambiguous and valid
  double value = 0.0;
};

TimeOracle OracleTime(std::string_view text) {
  TimeOracle o;
  const std::string_view s = TrimBlanks(text);
  std::vector<std::string_view> parts;
  for (std::size_t pos = 0;;) {
    const auto colon = s.find(':', pos);
    parts.push_back(s.substr(pos, colon == std::string_view::npos ? colon : colon - pos));
    if (colon == std::string_view::npos) break;
    pos = colon + 1;
  }
  if (parts.size() > 3) return o;
  for (std::size_t i = 0; i + 1 < parts.size(); ++i) {
    if (!Digits(parts[i])) return o;
  }
  const std::string_view last = parts.back();
  const auto dot = last.find('.');
  if (dot == std::string_view::npos
          ? !Digits(last)
          : !(Digits(last.substr(0, dot)) && Digits(last.substr(dot + 1)))) {
    return o;
  }
  o.grammar = true;
  bool range = false;
  const double seconds = Read(last, &range);
  const double minutes = parts.size() >= 2 ? Read(parts[parts.size() - 2], &range) : 0.0;
  const double hours = parts.size() == 3 ? Read(parts[0], &range) : 0.0;
  double total = seconds;
  bool valid = true;
  if (parts.size() >= 2) {
    valid = seconds < 60.0 && (parts.size() < 3 || minutes < 60.0);
    total += 60.0 * minutes;
    if (parts.size() == 3) total += 3600.0 * hours;
  }
  o.value = total;
  o.must_accept = valid && !range && std::isfinite(total) && total > 0.0;
  return o;
}

void CheckTime(const std::string& text) {
  const TimeOracle oracle = OracleTime(text);
  std::optional<double> t;
  std::string why;
  try {
    t = swimfit::ParseTime(text);
  } catch (const std::invalid_argument& e) {
    why = e.what();
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ParseTime", e);
  }
  if (t) {
    if (!std::isfinite(*t) || !(*t > 0.0)) Finding("ParseTime accepted a time of %g s", *t);
    if (!oracle.grammar) Finding("ParseTime accepted a text that is not shaped like a time");
    if (*t != oracle.value) {
      Finding("ParseTime read %.17g s, the oracle %.17g s", *t, oracle.value);
    }
  } else {
    if (oracle.must_accept) {
      Finding("ParseTime rejected a valid time (oracle: %.17g s): %s", oracle.value, why.c_str());
    }
    // "a reason that quotes the text" (what() stops at a NUL byte).
    if (!TrimBlanks(text).empty() && text.find('\0') == std::string::npos &&
        why.find("'" + text + "'") == std::string::npos) {
      Finding("ParseTime's reason does not quote the text: %s", why.c_str());
    }
  }
  // ParseTimeOption: the same, as a usage error of the option.
  try {
    const double v = swimfit::cli::ParseTimeOption(text, "--time");
    if (!t || v != *t) Finding("ParseTimeOption accepted %.17g, ParseTime did not agree", v);
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kUsage, "", 0, "ParseTimeOption");
    if (t) Finding("ParseTimeOption rejected what ParseTime accepted: %s", e.what());
    if (e.reason().rfind("--time: ", 0) != 0) {
      Finding("ParseTimeOption's reason does not name the option: %s", e.what());
    }
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ParseTimeOption", e);
  }
}

void CheckDragGrid(const std::string& text, const char* where) {
  std::vector<double> grid;
  try {
    grid = swimfit::ParseDragGrid(text);
  } catch (const std::invalid_argument&) {
    return;
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException(where, e);
  }
  // Accepted: FROM:TO:STEP with three numbers (as std::stod reads them).
  const auto c1 = text.find(':');
  const auto c2 = text.find(':', c1 + 1);
  const double from = std::strtod(text.substr(0, c1).c_str(), nullptr);
  const double to = std::strtod(text.substr(c1 + 1, c2 - c1 - 1).c_str(), nullptr);
  const double step = std::strtod(text.substr(c2 + 1).c_str(), nullptr);
  if (grid.empty() || grid.size() > 100000) Finding("%s: %zu points", where, grid.size());
  if (grid.front() != from) Finding("%s: first point %.17g, FROM %.17g", where, grid.front(), from);
  for (std::size_t i = 0; i < grid.size(); ++i) {
    if (!std::isfinite(grid[i]) || !(grid[i] > 0.0)) Finding("%s: point %g", where, grid[i]);
    if (i && grid[i] < grid[i - 1]) Finding("%s: point %zu decreases", where, i);
  }
  const double slack = step * 1e-3 + 1e-12 * std::fabs(to);
  if (grid.back() > to + slack) {
    Finding("%s: last point %.17g beyond TO %.17g (step %.17g)", where, grid.back(), to, step);
  }
}

void CheckStructure(const std::string& text) {
  swimfit::Structure s;
  try {
    s = swimfit::Structure::Parse(text);
  } catch (const std::invalid_argument&) {
    return;
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("Structure::Parse", e);
  }
  if (s.size() == 0 || s[0] != swimfit::ArcKind::kFull) {
    Finding("Structure::Parse accepted '%s'", s.ToString().c_str());
  }
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i] == s[i - 1]) Finding("Structure::Parse accepted '%s'", s.ToString().c_str());
  }
  try {
    if (swimfit::Structure::Parse(s.ToString()) != s ||
        swimfit::Structure::Parse(s.ToPaperString()) != s) {
      Finding("Structure '%s' does not round-trip", s.ToString().c_str());
    }
  } catch (const std::exception& e) {
    Finding("Structure '%s' does not re-parse: %s", s.ToString().c_str(), e.what());
  }
}

void CheckNames(const std::string& text) {
  if (const auto pool = swimfit::ParsePool(text)) {
    const auto again = swimfit::ParsePool(pool->name);
    if (!again || again->name != pool->name || !(pool->length_m > 0.0) || !(pool->unit_m > 0.0)) {
      Finding("ParsePool: '%s' does not round-trip", pool->name.c_str());
    }
  }
  if (const auto kind = swimfit::ParseResidualKind(text)) {
    if (swimfit::ParseResidualKind(swimfit::ToString(*kind)) != kind) {
      Finding("ParseResidualKind does not round-trip");
    }
  }
  if (const auto kind = swimfit::ParseStrategyKind(text)) {
    if (*kind == swimfit::StrategyKind::kSpeedProfile) {
      Finding("ParseStrategyKind returned the speed-profile kind");
    }
  }
}

// The command line: the input's lines are the arguments. Only for inputs
// with a '-' (every option has one; without, CLI11 has only extras to
// reject), as building the app is most of this target's time.
void CheckCommandLine(const std::string& text) {
  if (text.find('-') == std::string::npos) return;
  std::vector<std::string> args;
  for (std::size_t pos = 0; pos <= text.size();) {
    const auto nl = text.find('\n', pos);
    args.push_back(text.substr(pos, nl == std::string::npos ? nl : nl - pos));
    pos = nl == std::string::npos ? text.size() + 1 : nl + 1;
    if (args.size() > 64) break;
  }
  swimfit::cli::ModelSource model;
  swimfit::cli::UncertaintyCliOptions uncertainty;
  std::optional<double> distance, percent, drag;
  double resolution = 0.1, noise = 0.0, tf = 48.30;
  int threads = 0;
  std::size_t chunk = 16, sets = 1000;
  std::vector<double> distances;
  CLI::App app{"fuzz"};
  swimfit::cli::AddModelOptions(&app, model);
  swimfit::cli::AddUncertaintyOptions(&app, &uncertainty, true);
  app.add_option("--distance", distance);
  app.add_option("--percent", percent);
  app.add_option("--drag", drag);
  app.add_option("--resolution", resolution);
  app.add_option("--noise", noise);
  app.add_option("--tf", tf);
  app.add_option("--threads", threads);
  app.add_option("--chunk", chunk);
  app.add_option("--sets", sets);
  app.add_option("--distances", distances)->delimiter(',');
  try {
    std::vector<std::string> reversed(args.rbegin(), args.rend());
    app.parse(reversed);
  } catch (const CLI::ParseError&) {
    return;
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("CLI11 parse", e);
  }
  // Only the explicit values: a spec or fit file would be read.
  model.spec_path.clear();
  model.fit_path.clear();
  try {
    const auto loaded = swimfit::cli::LoadModel(model);
    const auto& m = loaded.model;
    if (!(std::isfinite(m.a) && m.a > 0.0 && std::isfinite(m.b) && m.b > 0.0 &&
          std::isfinite(m.E0) && m.E0 > 0.0)) {
      Finding("LoadModel accepted a=%g b=%g E0=%g", m.a, m.b, m.E0);
    }
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kUsage, "", 0, "LoadModel(--a --b --E0)");
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("LoadModel(--a --b --E0)", e);
  }
  try {
    if (const auto mc = swimfit::cli::MonteCarloFromCli(uncertainty)) {
      if (!(mc->samples > 0) || !(std::isfinite(mc->time_half_width) && mc->time_half_width >= 0) ||
          !(std::isfinite(mc->time_sigma) && mc->time_sigma >= 0) ||
          !(mc->drag_rel_sigma >= 0.0 && mc->drag_rel_sigma < 1.0)) {
        Finding("MonteCarloFromCli accepted samples=%d half-width=%g sigma=%g drag sigma=%g",
                mc->samples, mc->time_half_width, mc->time_sigma, mc->drag_rel_sigma);
      }
    }
  } catch (const Error& e) {
    swimfit::fuzz::CheckInputError(e, ErrorKind::kUsage, "", 0, "MonteCarloFromCli");
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("MonteCarloFromCli", e);
  }
  if (!uncertainty.sweep_drag.empty()) CheckDragGrid(uncertainty.sweep_drag, "--sweep-drag");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  CheckTime(text);
  CheckDragGrid(text, "ParseDragGrid");
  CheckStructure(text);
  CheckNames(text);
  CheckCommandLine(text);
  return 0;
}
