#ifndef SWIMFIT_IO_RESIDUAL_KIND_HPP_
#define SWIMFIT_IO_RESIDUAL_KIND_HPP_

#include <optional>
#include <string>
#include <string_view>

namespace swimfit {

// What a stage-2 residual measures for a record (distance d, time t):
//  kRelative: (D*(t) - d)/d, the paper's choice (it reproduces E0* = 176);
//  kAbsolute: D*(t) - d in metres;
//  kTime:     T*(d) - t in seconds, T* the minimum time to swim d.
enum class ResidualKind { kRelative, kAbsolute, kTime };

inline std::string_view ToString(ResidualKind k) {
  switch (k) {
    case ResidualKind::kRelative:
      return "relative";
    case ResidualKind::kAbsolute:
      return "absolute";
    case ResidualKind::kTime:
      return "time";
  }
  return "relative";
}

inline std::optional<ResidualKind> ParseResidualKind(std::string_view s) {
  if (s == "relative") return ResidualKind::kRelative;
  if (s == "absolute") return ResidualKind::kAbsolute;
  if (s == "time") return ResidualKind::kTime;
  return std::nullopt;
}

}  // namespace swimfit

#endif  // SWIMFIT_IO_RESIDUAL_KIND_HPP_
