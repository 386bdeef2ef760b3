// How the fitted b and E0* depend on the drag coefficient a, which the
// records cannot fix (the paper takes a = 0.32 /m from the men's freestyle
// active-drag data of its ref. [12], Kolmogorov & Duplishcheva 1992).
//
// Why both grow with a: stage 1 makes full thrust swim the sprint distance D
// in T. With V near Ve for most of a sprint, D ~ Ve*T - ln(2)/a, so Ve =
// (D + ln(2)/a)/T falls only slowly with a, while b = a*Ve^2 grows almost in
// proportion to a. E0 is spent as b per metre at full thrust, so the feasible
// interval (b*D_full(T_sprint), b*D_full(T_next)) and E0* move with b.
#ifndef SWIMFIT_UNCERTAINTY_DRAG_SWEEP_HPP_
#define SWIMFIT_UNCERTAINTY_DRAG_SWEEP_HPP_

#include <string>
#include <vector>

#include "swimfit/calibration/calibrate.hpp"

namespace swimfit {

struct DragSweepPoint {
  double a = 0.0;
  bool ok = false;
  std::string reason;  // why the fit failed, when !ok
  FitSummary fit;      // when ok
};

// from, from + step, ..., to (the end included within step/1000). Throws
// std::invalid_argument unless 0 < from <= to and step > 0, or for more than
// 10^5 points.
std::vector<double> DragGrid(double from, double to, double step);

// "0.25:0.50:0.01" -> DragGrid(0.25, 0.50, 0.01). Throws std::invalid_argument.
std::vector<double> ParseDragGrid(const std::string& text);

// Calibrates at every a (threads: 0 = all cores). A failed fit is a point
// with ok = false and its reason, not an exception.
std::vector<DragSweepPoint> SweepDrag(const FitSpec& spec, const RecordSet& records,
                                      const std::vector<double>& drags,
                                      const SolverOptions& solver = {}, int threads = 1);

std::string FormatDragSweepReport(const std::vector<DragSweepPoint>& points);
std::string DragSweepJson(const std::vector<DragSweepPoint>& points);  // a JSON array as text
// The sweep as its report prints it, for a spreadsheet: a_per_m,status,b_npkg,
// Ve_mps,E0_jpkg,E0_lo_jpkg,E0_hi_jpkg,E0_on_bound,cost,Tc_s,structure,reason.
std::string DragSweepCsv(const std::vector<DragSweepPoint>& points);

}  // namespace swimfit

#endif  // SWIMFIT_UNCERTAINTY_DRAG_SWEEP_HPP_
