#include "figure_options.hpp"

#include <fmt/format.h>

#include <charconv>
#include <string>
#include <system_error>

#include "swimfit/core/error.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit::cli {
namespace {

// A whole decimal number of pixels, nothing before or after it.
bool ParsePixels(const std::string& text, int* value) {
  if (text.empty() || text.size() > 6) return false;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), *value);
  return ec == std::errc() && end == text.data() + text.size();
}

}  // namespace

void AddFigureOptions(CLI::App* cmd, FigureCliOptions* o) {
  cmd->add_option("--png-size", o->png_size,
                  "PNG size in pixels, WIDTHxHEIGHT (default: the figure's own, 1000 wide, "
                  "scaled by --dpi/96)");
  cmd->add_option("--dpi", o->dpi,
                  fmt::format("PNG resolution: pixels, text and lines scale by DPI/96, so "
                              "that printed at DPI a figure keeps its size ({}-{}; default {})",
                              kMinDpi, kMaxDpi, RenderOptions::kScreenDpi));
}

RenderOptions RenderOptionsFromCli(const FigureCliOptions& o, bool plotting) {
  if (!plotting && (!o.png_size.empty() || o.dpi != RenderOptions::kScreenDpi)) {
    throw Error(ErrorKind::kUsage, "", 0, "--png-size and --dpi go with --plots DIR");
  }
  RenderOptions r;
  r.dpi = o.dpi;
  if (!o.png_size.empty()) {
    const std::size_t x = o.png_size.find_first_of("xX");
    if (x == std::string::npos || !ParsePixels(o.png_size.substr(0, x), &r.png_width) ||
        !ParsePixels(o.png_size.substr(x + 1), &r.png_height)) {
      throw Error(ErrorKind::kUsage, "", 0,
                  "--png-size '" + ToPrintableLine(o.png_size) +
                      "' is not WIDTHxHEIGHT in whole pixels (e.g. 2000x1300)");
    }
    if (r.png_width == 0 || r.png_height == 0) {
      throw Error(ErrorKind::kUsage, "", 0, "--png-size needs a width and a height above 0");
    }
  }
  CheckRenderOptions(r, "--png-size/--dpi");
  return r;
}

}  // namespace swimfit::cli
