#include "swimfit/core/limits.hpp"

#include <fmt/format.h>

#include <cmath>

#include "swimfit/core/error.hpp"

namespace swimfit {

std::string OutOfRange(const Range& range, double v, std::string_view where) {
  if (range.Contains(v)) return "";
  const std::string unit = range.unit.empty() ? "" : " " + std::string(range.unit);
  return fmt::format("{} = {} is outside the valid range of the {}, [{:g}, {:g}]{}", where, v,
                     range.name, range.lo, range.hi, unit);
}

void CheckTrajectorySamples(double duration_s, double resolution_s) {
  const double n = std::floor(duration_s / resolution_s);
  if (n > static_cast<double>(kMaxTrajectorySamples)) {
    throw Error(ErrorKind::kUsage, "", 0,
                fmt::format("--resolution {} s gives {:.0f} samples over {:.2f} s; at most "
                            "{} are written",
                            resolution_s, n, duration_s, kMaxTrajectorySamples));
  }
}

}  // namespace swimfit
