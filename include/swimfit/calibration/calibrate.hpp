// The two-stage calibration of Wang & Wang (2006), section 3:
//
//  Stage 1. b from the sprint record(s), assumed swum at full thrust (eq. 30):
//           least squares over SprintResidual; Ve = sqrt(b/a), r = 2*sqrt(a*b).
//  Stage 2. The feasible E0 interval: full thrust must last the whole sprint
//           record (E0 >= b*D_full(T_sprint), eq. 29) and must not last the
//           whole shortest stage-2 record (E0 < b*D_full(T_next)). Then, for
//           each candidate structure, E0 by bounded least squares over the
//           stage-2 records (OptimalRecordResidual); the structure with the
//           lowest final cost wins. Optionally the paper's own method too: a
//           grid over E0 with a given step.
#ifndef SWIMFIT_CALIBRATION_CALIBRATE_HPP_
#define SWIMFIT_CALIBRATION_CALIBRATE_HPP_

#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swimfit/calibration/fit_warning.hpp"
#include "swimfit/control/optimal.hpp"
#include "swimfit/io/records.hpp"
#include "swimfit/io/residual_kind.hpp"
#include "swimfit/io/spec.hpp"

namespace swimfit {

// How a Ceres solve ended.
struct SolverStatus {
  std::string termination;  // Ceres' termination type, e.g. "CONVERGENCE"
  std::string message;      // Ceres' message
  bool usable = false;      // Ceres' IsSolutionUsable()
  int iterations = 0;
  double initial_cost = 0.0;
  double final_cost = 0.0;  // 0.5 * sum of squared residuals
};

// A fitted parameter with what is known of its uncertainty.
struct FittedValue {
  double value = 0.0;
  // Standard error from ceres::Covariance, the residuals scaled by
  // sigma^2 = 2*cost/(n - p). Absent when the stage is exactly determined or
  // the value sits on a bound; `uncertainty_note` then says which.
  std::optional<double> standard_error;
  int degrees_of_freedom = 0;  // n - p behind standard_error
  std::string uncertainty_note;
  bool on_lower_bound = false;
  bool on_upper_bound = false;
};

struct Stage1Result {
  std::vector<double> distances;  // the records used (m)
  FittedValue b;                  // N/kg
  double Ve = 0.0;                // m/s
  double r = 0.0;                 // 1/s
  SolverStatus status;
};

// A local minimum of a structure's stage-2 cost, polished by Ceres.
struct EnergyMinimum {
  double E0 = 0.0;  // J/kg
  double cost = 0.0;
  bool on_bound = false;
};

// What the global search of stage 2 (calibration/energy_scan.hpp) found for
// one structure.
struct GlobalEnergySearch {
  std::size_t evaluations = 0;  // cost evaluations of the scan
  // Under the scan's premise (monotone residuals, checked at every sample),
  // the global minimum lies in this bracket, which holds the fit.
  std::pair<double, double> bracket{0.0, 0.0};
  // How far below the fit's cost the bound reaches outside the bracket, on
  // cells too narrow to split: 0 when the bracket is proved (+inf when the
  // premise failed).
  double gap = 0.0;
  bool monotone = true;
  // Every local minimum found, in ascending E0; the fit is the lowest.
  std::vector<EnergyMinimum> minima;
  // Where the local solve from the interval's midpoint stopped, and whether
  // the scan moved the fit away from it (to a lower minimum).
  EnergyMinimum local;
  bool moved = false;
  bool certified() const { return gap == 0.0; }
};

struct CandidateFit {
  Structure structure;
  FittedValue E0;  // J/kg
  double cost = 0.0;
  SolverStatus status;
  // What the structure is at each stage-2 record at the fitted E0 ("1,0" when
  // {1,uc,0}'s cruise has zero length there).
  std::vector<Structure> effective;
  // Absent when the fit was local only: FitEnergy's `global_search` off, or
  // a structure searched (SolverOptions::search_every_structure: every one
  // with a free arc but {1,uc,0}).
  std::optional<GlobalEnergySearch> search;
  // Set when this is the fit of an earlier candidate, that structure: every
  // structure with a cruise holds {1,uc,0}'s optimum at every E0 and tf
  // (docs/optimality.md), so their stage 2 is one problem, fitted once.
  std::optional<Structure> shares_fit_of;
  // A searched candidate's local fit started again from the global E0 of
  // the best structure solved exactly, because that start found a lower
  // cost: the E0 of the first, midpoint start it replaced.
  std::optional<double> restarted_from_local;
};

struct GridFit {
  double step = 1.0;
  std::size_t points = 0;
  Structure structure;  // the winner on the grid
  double E0 = 0.0;
  double cost = 0.0;
  std::vector<std::pair<Structure, double>> best_per_candidate;  // E0 per structure
};

// The plan of a record at the fitted parameters.
struct RecordResult {
  Record record;
  int stage = 0;                          // 1, 2, or 0 (not used by the fit, predicted only)
  double predicted_distance = 0.0;        // D*(t) (m)
  double relative_error = 0.0;            // (D* - d)/d
  double predicted_time = 0.0;            // T*(d) (s)
  std::optional<CandidateSolution> plan;  // at tf = the record's time
};

// What one stage-2 record says alone: the E0 at which the winning structure
// swims it in exactly its time. The record's own range of E0 runs from the
// sprint's need (the feasible interval's lower end) to the store that full
// thrust spends over the whole record.
struct ImpliedEnergy {
  Record record;
  std::pair<double, double> range{0.0, 0.0};  // J/kg
  // Absent when no E0 of the range gives the record's time; `outside` then
  // says which way: -1 the model swims it farther even at the range's lowest
  // store, +1 not even full thrust from rest reaches it.
  std::optional<double> E0;
  int outside = 0;
  // dE0/dt at E0 (J/kg per s, negative: a slower time means a smaller store):
  // how far the record's timing moves what it says.
  double per_second = 0.0;
};

struct FitResult {
  FitSpec spec;
  RecordSet records;
  ModelParameters model;  // a, fitted b and E0
  Stage1Result stage1;
  std::vector<double> stage2_distances;
  std::pair<double, double> E0_interval;  // feasible (lo, hi) (J/kg)
  std::vector<CandidateFit> candidates;
  std::size_t best = 0;
  std::optional<GridFit> grid;
  double critical_time = 0.0;      // Tc at the fitted E0 (s)
  double critical_distance = 0.0;  // Dmax = E0/b (m)
  std::vector<RecordResult> record_results;
  // The records evaluated at spec.reference_E0 (the paper's 176) with the
  // winning structure.
  std::optional<std::vector<RecordResult>> reference_results;
  // The optimal plan at each of spec.plan_times (full fits): the winner among
  // the candidates (SolveOptimalWinner).
  std::vector<CandidateSolution> plans;
  // What the plans were solved with (full fits): the model and the solver
  // options, by which DerivedQuantities knows them for its own.
  ModelParameters plans_model;
  SolverOptions plans_options;
  // Records the model cannot fit as they stand (PaperFitWarnings).
  std::vector<FitWarning> warnings;
  // Each stage-2 record alone (ImpliedEnergies), in stage-2 order; empty in
  // a lean fit.
  std::vector<ImpliedEnergy> implied;
  const CandidateFit& winner() const { return candidates[best]; }
};

// The values of a fit as one flat row: what batch output, the drag sweep and
// the Monte Carlo samples keep of each calibration.
struct FitSummary {
  double a = 0.0, b = 0.0, Ve = 0.0, r = 0.0, E0 = 0.0;
  double E0_lo = 0.0, E0_hi = 0.0;  // the feasible E0 interval (J/kg)
  bool E0_on_bound = false;
  std::string structure;  // the winner, "1,uc,0"
  double cost = 0.0;
  double critical_time = 0.0;
  std::vector<double> predicted_times;  // T*(d) per record, in file order (s)
};

FitSummary SummarizeFit(const FitResult& fit);

// How much a calibration computes beyond b, E0 and the predicted times.
enum class Detail {
  kFull,  // standard errors, plans for every record, the grid, reference and plans of the spec
  kLean,  // none of those, nor the warnings: for batch runs and Monte Carlo, where only the
          // values matter (the typing-slip check still throws)
};

// The longest record that stage 1 takes by default as the sprint swum at
// full thrust (m; 50 yd is 45.72 m).
inline constexpr double kLongestSprint = 50.0;

// Runs both stages. Throws Error: kRecords when the records do not fit
// the spec's stages (missing distance, too few records, no record of
// kLongestSprint or less when the spec names no stage-1 distance), kSpec for a grid
// with no point or too many, kInfeasible for an empty E0 interval or a
// record the fitted model swims in more than ten times its time (a typing
// slip, not a result), kSolver when Ceres fails. The result's warnings are
// PaperFitWarnings' (a full fit's only).
FitResult Calibrate(const FitSpec& spec, const RecordSet& records,
                    const SolverOptions& options = {}, Detail detail = Detail::kFull);

// SummarizeFit(Calibrate(spec, records, options, Detail::kLean)), to the
// last bit and with the same errors, without building the FitResult: what
// batch runs, Monte Carlo and the drag sweep keep of each calibration. With
// {1,uc,0} alone and its certificate holding, it copies each record only
// into the stages' lists.
FitSummary CalibrateLean(const FitSpec& spec, const RecordSet& records,
                         const SolverOptions& options = {});

// What a fit of the paper's model cannot honestly say, one warning each:
//   record-unreachable          a stage-2 record farther than full thrust
//                               from rest covers in its time: no E0 reaches it;
//   record-faster-than-shorter, record-much-slower-than-shorter
//                               SpeedOrderWarnings (calibration/record_checks.hpp);
//   record-beyond-model         a record longer than 200 m (no aerobic supply);
//   stroke-not-freestyle        StrokeWarning (calibration/record_checks.hpp);
//   columns-ignored             IgnoredColumnsWarning (the same).
std::vector<FitWarning> PaperFitWarnings(const FitResult& fit);
// The E0 each stage-2 record implies alone, with the fit's winning structure,
// a and b: a root of D*(t; E0) = d, which is monotone in E0, on the record's
// own range. Where the records imply far-apart stores, the model's misfit,
// not timing noise, is what limits E0.
std::vector<ImpliedEnergy> ImpliedEnergies(const FitResult& fit, const SolverOptions& options = {});

// Stage 1 alone: b from sprint records under full thrust.
Stage1Result FitSprint(double a, const std::vector<Record>& sprint, ResidualKind kind,
                       bool standard_errors = true);

// Stage 2 for one structure: E0 on [lo, hi]. Ceres from the midpoint; then,
// with `global_search`, the branch and bound of calibration/energy_scan.hpp
// over the whole interval, Ceres again from every other local minimum of the
// scan, and the lowest minimum is the fit (CandidateFit::search says what was
// found). A fit that the midpoint start already finds global is returned as
// it was. The search runs for the structures solved exactly ({1,uc,0} and
// those with no free arc); the singular families, whose inner problem is a
// numerical search, keep the local fit (search absent). `start` replaces the
// midpoint as Ceres' first start.
CandidateFit FitEnergy(const Structure& structure, const ModelParameters& model,
                       const std::vector<Record>& records, ResidualKind kind,
                       std::pair<double, double> interval, const SolverOptions& options = {},
                       bool standard_errors = true, bool global_search = true,
                       std::optional<double> start = std::nullopt);

// The paper's grid method: every E0 = k*step in [lo, hi], every candidate.
// Throws Error(kSpec, spec_path) when the grid has no point or more
// than kMaxGridPoints (core/limits.hpp).
GridFit FitEnergyOnGrid(const std::vector<Structure>& candidates, const ModelParameters& model,
                        const std::vector<Record>& records, ResidualKind kind,
                        std::pair<double, double> interval, double step,
                        const SolverOptions& options = {}, const std::string& spec_path = "");

// Every number a fit produces, by name: the vocabulary of [expected] and
// [published] in spec files: "b", "Ve", "r", "E0", "cost", "E0_grid", then
// DerivedQuantities().
std::vector<std::pair<std::string, double>> FitQuantities(const FitResult& result,
                                                          const SolverOptions& options = {});

// The numbers that follow from a, b and E0, recomputed at the given b (the
// fitted one, or another, to replay a published computation that used a
// rounded b); a plan at the very model, times and solver options of the
// fit's own plans is taken from them: "E0_lo", "E0_hi", "critical_time", "critical_distance",
// "D@48.30" (D* at the record time 48.30 s), "rel@48.30" (relative error in
// %), "T@100" (minimum time for 100 m), "plan@48.30.t1", ".t2",
// ".cruise_speed", ".cruise_force", ".distance" for each spec plan time; and
// the same with a "ref." prefix at spec.reference_E0.
std::vector<std::pair<std::string, double>> DerivedQuantities(const FitResult& result, double b,
                                                              const SolverOptions& options = {});

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_CALIBRATE_HPP_
