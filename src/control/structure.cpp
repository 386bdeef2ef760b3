#include "swimfit/control/structure.hpp"

#include <stdexcept>
#include <string>

#include "swimfit/core/limits.hpp"
#include "swimfit/core/text.hpp"

namespace swimfit {
namespace {

void Validate(const std::vector<ArcKind>& arcs) {
  if (arcs.empty()) throw std::invalid_argument("empty control structure");
  if (arcs.size() > kMaxArcs) {
    // The global search grows exponentially with the free arcs.
    throw std::invalid_argument(std::to_string(arcs.size()) + " arcs: a structure has at most " +
                                std::to_string(kMaxArcs) +
                                " (the paper's longest candidate has six)");
  }
  if (arcs.front() != ArcKind::kFull) {
    // V(0) = 0: a glide or a cruise at rest does nothing (section 3, case 2).
    throw std::invalid_argument("a control structure must start with full thrust '1'");
  }
  for (std::size_t i = 1; i < arcs.size(); ++i) {
    if (arcs[i] == arcs[i - 1]) {
      throw std::invalid_argument("two equal arcs in a row: merge them");
    }
  }
}

}  // namespace

Structure::Structure(std::vector<ArcKind> arcs) : arcs_(std::move(arcs)) { Validate(arcs_); }

Structure Structure::Parse(std::string_view text) {
  std::string_view s = TrimBlanks(text);
  if (!s.empty() && s.front() == '{') {
    if (s.back() != '}')
      throw std::invalid_argument("unbalanced braces in '" + std::string(text) + "'");
    s = TrimBlanks(s.substr(1, s.size() - 2));
  }
  std::vector<ArcKind> arcs;
  while (true) {
    const auto comma = s.find(',');
    const std::string_view token = TrimBlanks(s.substr(0, comma));
    if (token == "1") {
      arcs.push_back(ArcKind::kFull);
    } else if (token == "uc") {
      arcs.push_back(ArcKind::kCruise);
    } else if (token == "0") {
      arcs.push_back(ArcKind::kGlide);
    } else {
      throw std::invalid_argument("'" + std::string(token) + "' in '" + std::string(text) +
                                  "' is not an arc: expected 1, uc or 0");
    }
    if (comma == std::string_view::npos) break;
    s = s.substr(comma + 1);
  }
  try {
    return Structure(std::move(arcs));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument("'" + std::string(text) + "': " + e.what());
  }
}

std::string Structure::ToString() const {
  std::string out;
  for (std::size_t i = 0; i < arcs_.size(); ++i) {
    if (i) out += ',';
    switch (arcs_[i]) {
      case ArcKind::kFull:
        out += "1";
        break;
      case ArcKind::kCruise:
        out += "uc";
        break;
      case ArcKind::kGlide:
        out += "0";
        break;
    }
  }
  return out;
}

std::size_t Structure::energy_arc() const {
  for (std::size_t i = arcs_.size(); i-- > 0;) {
    if (arcs_[i] != ArcKind::kGlide) return i;
  }
  return 0;  // unreachable: Validate() guarantees a leading full arc
}

bool Structure::ends_with_glide() const { return arcs_.back() == ArcKind::kGlide; }

std::size_t Structure::free_arcs() const {
  // The energy arc is fixed by E(tf) = 0; a closing glide fills up tf.
  const std::size_t fixed = ends_with_glide() ? 2 : 1;
  return arcs_.size() - fixed;
}

const std::vector<Structure>& PaperCandidates() {
  static const std::vector<Structure> candidates = [] {
    std::vector<Structure> c;
    for (const char* s : {"1", "1,0", "1,0,1,0", "1,0,1,0,1,0", "1,uc,0", "1,uc,1,0", "1,0,uc,0",
                          "1,0,uc,1,0", "1,0,1,uc,0", "1,uc,0,1,uc,0"}) {
      c.push_back(Structure::Parse(s));
    }
    return c;
  }();
  return candidates;
}

const Structure& CruiseGlide() {
  static const Structure s({ArcKind::kFull, ArcKind::kCruise, ArcKind::kGlide});
  return s;
}

const Structure& FullGlide() {
  static const Structure s({ArcKind::kFull, ArcKind::kGlide});
  return s;
}

}  // namespace swimfit
