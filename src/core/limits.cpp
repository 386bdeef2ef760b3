#include "swimfit/core/limits.hpp"

#include <fmt/format.h>

namespace swimfit {

std::string OutOfRange(const Range& range, double v, std::string_view where) {
  if (range.Contains(v)) return "";
  const std::string unit = range.unit.empty() ? "" : " " + std::string(range.unit);
  return fmt::format("{} = {} is outside the valid range of the {}, [{:g}, {:g}]{}", where, v,
                     range.name, range.lo, range.hi, unit);
}

}  // namespace swimfit
