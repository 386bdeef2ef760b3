// Fuzzes the pacing-profile reader of `swimfit simulate --profile`:
// ParseProfile(text, path) (planning/simulate.hpp).
//
// Expected rejection: Error(kProfile, path, line) with a line in the
// text. On acceptance the strategy must be what the header promises: a
// t -> u profile (pieces with strictly increasing finite ends but the last,
// which is +inf; u in [0, 1]) or a distance -> speed profile (the first at
// distance 0, strictly increasing finite distances, finite speeds >= 0),
// and source = path.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_support.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/planning/simulate.hpp"

namespace {

using swimfit::StrategyKind;
using swimfit::fuzz::Finding;

void CheckStrategy(const swimfit::Strategy& s, const std::string& path) {
  if (s.source != path) Finding("ParseProfile: source '%s'", s.source.c_str());
  if (s.kind == StrategyKind::kTimeProfile) {
    if (s.time_profile.empty() || !s.speed_profile.empty()) {
      Finding("ParseProfile: t,u profile with %zu pieces and %zu speed targets",
              s.time_profile.size(), s.speed_profile.size());
    }
    double prev = 0.0;
    for (std::size_t i = 0; i < s.time_profile.size(); ++i) {
      const auto& p = s.time_profile[i];
      const bool last = i + 1 == s.time_profile.size();
      if (!(p.u >= 0.0 && p.u <= 1.0)) Finding("ParseProfile accepted u = %g", p.u);
      if (last ? !(std::isinf(p.t_end) && p.t_end > 0) : !std::isfinite(p.t_end)) {
        Finding("ParseProfile: piece %zu ends at %g", i, p.t_end);
      }
      if (!(p.t_end > prev)) {
        Finding("ParseProfile: piece %zu ends at %g, not after %g", i, p.t_end, prev);
      }
      prev = p.t_end;
    }
  } else if (s.kind == StrategyKind::kSpeedProfile) {
    if (s.speed_profile.empty() || !s.time_profile.empty()) {
      Finding("ParseProfile: distance,speed profile with %zu targets and %zu pieces",
              s.speed_profile.size(), s.time_profile.size());
    }
    for (std::size_t i = 0; i < s.speed_profile.size(); ++i) {
      const auto& t = s.speed_profile[i];
      if (!std::isfinite(t.from_distance) || !std::isfinite(t.speed) || !(t.speed >= 0.0)) {
        Finding("ParseProfile accepted target %zu: %g m -> %g m/s", i, t.from_distance, t.speed);
      }
      if (i == 0 ? t.from_distance != 0.0
                 : !(t.from_distance > s.speed_profile[i - 1].from_distance)) {
        Finding("ParseProfile: target %zu at %g m after %g m", i, t.from_distance,
                i ? s.speed_profile[i - 1].from_distance : 0.0);
      }
    }
  } else {
    Finding("ParseProfile returned strategy kind %d", static_cast<int>(s.kind));
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  const std::string path = "profile.csv";
  try {
    CheckStrategy(swimfit::ParseProfile(text, path), path);
  } catch (const swimfit::Error& e) {
    swimfit::fuzz::CheckInputError(e, swimfit::ErrorKind::kProfile, path,
                                   swimfit::fuzz::LineBound(text), "ParseProfile");
  } catch (const std::exception& e) {
    swimfit::fuzz::UnexpectedException("ParseProfile", e);
  }
  return 0;
}
