// Control structures: the order of full-thrust, cruise and glide arcs.
//
// Section 3 of the paper shows (from eq. 24 and the transversality condition
// 18) that for tf > Tc an optimal control cannot start with u = 0 nor end with
// u = 1, and restricts the switching count to get ten candidates: four normal
// (bang-bang) ones and six with a singular arc uc.
#ifndef SWIMFIT_CONTROL_STRUCTURE_HPP_
#define SWIMFIT_CONTROL_STRUCTURE_HPP_

#include <string>
#include <string_view>
#include <vector>

namespace swimfit {

enum class ArcKind {
  kFull,    // u = 1, written "1"
  kCruise,  // u = uc, singular arc at constant speed, written "uc"
  kGlide,   // u = 0, written "0"
};

// A control structure such as {1,uc,0}.
class Structure {
 public:
  Structure() = default;
  explicit Structure(std::vector<ArcKind> arcs);

  // Parses "1,uc,0" (braces and spaces allowed: "{1, uc, 0}"). Throws
  // std::invalid_argument with the reason if the text is not a structure or
  // breaks the paper's rules (must start with 1; a cruise must follow a
  // powered or glide arc, never start the race; no two equal arcs in a row).
  static Structure Parse(std::string_view text);

  const std::vector<ArcKind>& arcs() const { return arcs_; }
  std::size_t size() const { return arcs_.size(); }
  ArcKind operator[](std::size_t i) const { return arcs_[i]; }

  // "1,uc,0", the form used in spec files and JSON.
  std::string ToString() const;
  // "{1,uc,0}", the paper's notation.
  std::string ToPaperString() const { return "{" + ToString() + "}"; }

  // Index of the last powered (full or cruise) arc: the arc whose duration
  // is set by the energy constraint E(tf) = 0 (eq. 11) when it binds.
  std::size_t energy_arc() const;
  // True when the structure ends with a glide (every candidate but {1}).
  bool ends_with_glide() const;
  // Number of arcs whose duration is a free optimisation variable: all but
  // the energy arc and the closing glide (whose duration fills up tf).
  std::size_t free_arcs() const;

  bool operator==(const Structure& other) const { return arcs_ == other.arcs_; }
  bool operator!=(const Structure& other) const { return !(*this == other); }

 private:
  std::vector<ArcKind> arcs_;
};

// The ten candidates of section 3, in the paper's order.
const std::vector<Structure>& PaperCandidates();

// {1,uc,0}: full thrust, cruise at constant speed, glide. The optimum of every
// race from 50 to 200 m that the paper fits (section 4), and the only
// structure with an exact closed-form optimum (eqs. 28-31).
const Structure& CruiseGlide();
// {1,0}: full thrust, then glide. The optimum while the race is shorter than
// the cruise threshold.
const Structure& FullGlide();

}  // namespace swimfit

#endif  // SWIMFIT_CONTROL_STRUCTURE_HPP_
