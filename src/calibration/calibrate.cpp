#include "swimfit/calibration/calibrate.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <algorithm>
#include <boost/math/tools/roots.hpp>
#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <stdexcept>

#include "swimfit/calibration/cruise_glide_fit.hpp"
#include "swimfit/calibration/energy_scan.hpp"
#include "swimfit/calibration/record_checks.hpp"
#include "swimfit/calibration/residuals.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/parallel.hpp"
#include "swimfit/core/text.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {
namespace {

// A continuation (local) inner solve counts as confirmed when the global
// solves give the same cost to this relative tolerance (or the same residual
// to it, absolute: 1e-9 relative distance error is 0.1 um on 100 m).
constexpr double kConfirmTolerance = 1e-9;

SolverStatus StatusOf(const ceres::Solver::Summary& summary) {
  SolverStatus s;
  s.termination = ceres::TerminationTypeToString(summary.termination_type);
  s.message = summary.message;
  s.usable = summary.IsSolutionUsable();
  s.iterations = static_cast<int>(summary.iterations.size());
  s.initial_cost = summary.initial_cost;
  s.final_cost = summary.final_cost;
  return s;
}

// Standard error of the single parameter `x` of `problem`, its residuals
// scaled by the estimated variance sigma^2 = 2*cost/(n - p): the residuals
// carry no given weights, so their scale comes from the fit itself.
void AddUncertainty(ceres::Problem& problem, double* x, int residual_count, double cost,
                    FittedValue& fitted) {
  const int dof = residual_count - 1;
  if (fitted.on_lower_bound || fitted.on_upper_bound) {
    fitted.uncertainty_note = "on a bound: no standard error (the optimum is not interior)";
    return;
  }
  if (dof <= 0) {
    fitted.uncertainty_note = fmt::format(
        "exactly determined ({} record{}, 1 parameter): no residual-based standard error",
        residual_count, residual_count == 1 ? "" : "s");
    return;
  }
  ceres::Covariance::Options options;
  options.algorithm_type = ceres::DENSE_SVD;
  ceres::Covariance covariance(options);
  std::vector<std::pair<const double*, const double*>> blocks{{x, x}};
  if (!covariance.Compute(blocks, &problem)) {
    fitted.uncertainty_note = "covariance rank-deficient: the value is not determined locally";
    return;
  }
  double c = 0.0;
  covariance.GetCovarianceBlock(x, x, &c);
  const double sigma2 = 2.0 * cost / dof;
  fitted.standard_error = std::sqrt(c * sigma2);
  fitted.degrees_of_freedom = dof;
  fitted.uncertainty_note =
      fmt::format("from the residual scatter, {} degree{} of freedom", dof, dof == 1 ? "" : "s");
}

void MarkBounds(double lo, double hi, FittedValue& fitted) {
  const double tol = 1e-7 * std::max(1.0, hi - lo);
  fitted.on_lower_bound = fitted.value - lo <= tol;
  fitted.on_upper_bound = hi - fitted.value <= tol;
}

double FullThrustDistance(double a, double b, double t) { return FullThrust(a, b, 0.0, t).D; }

std::vector<Record> Select(const RecordSet& records, const std::vector<double>& distances,
                           const std::string& stage, const std::string& spec_path) {
  std::vector<Record> out;
  for (double d : distances) {
    const Record* r = records.Find(d);
    if (!r) {
      throw Error(
          ErrorKind::kSpec, spec_path, 0,
          fmt::format("{} asks for a {:g} m record, but {} has none", stage, d, records.path));
    }
    out.push_back(*r);
  }
  return out;
}

RecordResult Evaluate(const Record& record, int stage, const Structure& structure,
                      const ModelParameters& model, const SolverOptions& options) {
  RecordResult out;
  out.record = record;
  out.stage = stage;
  CandidateSolution plan = SolveCandidate(structure, model, record.time_s, options);
  out.predicted_distance = plan.distance;
  out.relative_error = (plan.distance - record.distance_m) / record.distance_m;
  out.predicted_time = MinimumTime(structure, model, record.distance_m, options);
  out.plan = std::move(plan);
  return out;
}

std::string Key(double x) { return fmt::format("{:.2f}", x); }
std::string DistanceKey(double d) { return fmt::format("{:g}", d); }

const std::vector<Structure>& CandidatesOf(const FitSpec& spec) {
  return spec.candidates.empty() ? PaperCandidates() : spec.candidates;
}

// The feasible E0 interval (section 3, after eq. 30): full thrust must last
// every sprint record, E0 >= b*D_full(T_sprint), and must not last the whole
// shortest stage-2 record, E0 < b*D_full(T_next).
std::pair<double, double> FeasibleEnergyInterval(double a, double b,
                                                 const std::vector<Record>& sprint,
                                                 const Record& next) {
  double lo = 0.0;
  for (const auto& r : sprint) lo = std::max(lo, b * FullThrustDistance(a, b, r.time_s));
  return {lo, b * FullThrustDistance(a, b, next.time_s)};
}

// Which records feed which stage.
struct Stages {
  std::vector<double> stage1, stage2;  // distances (m), stage 2 in ascending order
  std::vector<Record> sprint, longer;  // their records
  // Where each of `longer` is in the record set (RecordSet::Find's record).
  std::vector<std::size_t> longer_index;
  std::string file;  // the file that errors about the stages name
  int StageOf(double d) const {
    if (std::find(stage1.begin(), stage1.end(), d) != stage1.end()) return 1;
    if (std::find(stage2.begin(), stage2.end(), d) != stage2.end()) return 2;
    return 0;
  }
};

// One record set, the stages of the spec (or by default the first record
// for stage 1 and all others for stage 2), each stage-2 record longer than
// every sprint record. Throws Error naming the file at fault.
Stages AssignStages(const FitSpec& spec, const RecordSet& records) {
  if (records.records.size() < 2) {
    throw Error(ErrorKind::kRecords, records.path, 0,
                fmt::format("{} record{} found; the calibration needs a sprint record for "
                            "stage 1 and at least one longer record for stage 2",
                            records.records.size(), records.records.size() == 1 ? "" : "s"));
  }
  // One record set per fit: a file with several (a `set` column naming more
  // than one) is a batch file, and mixing sets would fit nonsense.
  for (const auto& r : records.records) {
    if (r.set != records.records.front().set) {
      throw Error(ErrorKind::kRecords, records.path, r.line,
                  fmt::format("the file holds more than one record set ('{}' and '{}' in "
                              "the set column); a fit takes one set",
                              records.records.front().set, r.set));
    }
  }
  RequireOneStrokeAndPool(records, /*turns=*/false);
  Stages s;
  s.stage1 = spec.stage1_distances;
  if (s.stage1.empty()) {
    // Stage 1 takes the race swum at full thrust (eq. 30): a sprint. A
    // longer shortest record would give a b without a word of warning, so
    // it must be named in a spec.
    const Record& shortest = records.records.front();
    if (shortest.distance_m > kLongestSprint * (1.0 + 1e-12)) {
      throw Error(
          ErrorKind::kRecords, records.path, shortest.line,
          fmt::format("the shortest record is {:g} m: stage 1 fits b from a sprint of "
                      "{:g} m or less, which the model swims at full thrust (eq. 30); add "
                      "a {:g} m record, or name the stage-1 distance in a fit spec "
                      "([stage1] distances = [{:g}]) to fit b from it anyway",
                      shortest.distance_m, kLongestSprint, kLongestSprint, shortest.distance_m));
    }
    s.stage1.push_back(shortest.distance_m);
  }
  s.stage2 = spec.stage2_distances;
  if (s.stage2.empty()) {
    for (const auto& r : records.records) {
      if (std::find(s.stage1.begin(), s.stage1.end(), r.distance_m) == s.stage1.end()) {
        s.stage2.push_back(r.distance_m);
      }
    }
  }
  std::sort(s.stage2.begin(), s.stage2.end());
  // Errors about the stages name the spec, or the records file when the fit
  // was asked for without one (`swimfit fit --records`).
  s.file = spec.path.empty() ? records.path : spec.path;
  s.sprint = Select(records, s.stage1, "[stage1]", s.file);
  s.longer = Select(records, s.stage2, "[stage2]", s.file);
  for (double d : s.stage2) {
    s.longer_index.push_back(static_cast<std::size_t>(records.Find(d) - records.records.data()));
  }
  if (s.longer.empty()) {
    throw Error(ErrorKind::kRecords, records.path, 0,
                "no record left for stage 2: it needs a record longer than the sprint");
  }
  double longest_sprint = 0.0;
  for (const auto& r : s.sprint) longest_sprint = std::max(longest_sprint, r.distance_m);
  for (const auto& r : s.longer) {
    if (r.distance_m <= longest_sprint) {
      throw Error(
          ErrorKind::kSpec, s.file, 0,
          fmt::format("the {:g} m record is in stage 2 but not longer than the {:g} m sprint "
                      "record of stage 1",
                      r.distance_m, longest_sprint));
    }
  }
  return s;
}

// Stage 2 for every candidate into out.candidates, out.best the lowest cost
// (the earliest on a tie, so that a structure collapsing into an earlier one
// does not win). Throws Error(kSolver) when a solve fails.
void FitCandidates(const std::vector<Structure>& candidates, const std::vector<Record>& longer,
                   bool standard_errors, const SolverOptions& options,
                   const std::string& records_path, FitResult& out) {
  const ResidualKind kind = out.spec.residual;
  // The first candidate with a cruise, whose fit the others with one share:
  // placed, they all swim {1,uc,0}'s optimum, the same D*(tf; E0).
  std::optional<std::size_t> holds_optimum;
  std::vector<std::size_t> fitted;  // the candidates fitted on their own
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const bool cruises = SwimsTheGlobalOptimum(candidates[i]);
    if (cruises && holds_optimum && !options.search_every_structure) continue;
    if (cruises && !holds_optimum) holds_optimum = i;
    fitted.push_back(i);
  }
  // The fits are independent: they run as tasks of the caller's threads
  // (one inside a Monte Carlo's parallel loop), each to the same result as
  // alone. An exception is rethrown for the earliest candidate in the list,
  // as a loop in order would.
  std::vector<std::optional<CandidateFit>> fits(candidates.size());
  ParallelForWithinInOrder(fitted.size(), [&](std::size_t k) {
    const std::size_t i = fitted[k];
    fits[i] = FitEnergy(candidates[i], out.model, longer, kind, out.E0_interval, options,
                        standard_errors);
  });
  for (std::size_t i : fitted) {
    if (!fits[i]) throw std::logic_error("stage 2: a candidate's fit did not run");
  }
  const std::size_t first = out.candidates.size();
  for (std::size_t i = 0; i < candidates.size(); ++i) {
    const Structure& structure = candidates[i];
    if (!fits[i]) {
      CandidateFit shared = out.candidates[first + *holds_optimum];
      shared.shares_fit_of = shared.structure;
      shared.structure = structure;
      // What this structure is at each record, solved as its own fit would
      // (its collapse tolerance is the options', {1,uc,0}'s its own).
      shared.effective.clear();
      const ModelParameters fitted_model{out.model.a, out.model.b, shared.E0.value};
      for (const Record& r : longer) {
        shared.effective.push_back(
            SolveCandidate(structure, fitted_model, r.time_s, options).effective);
      }
      out.candidates.push_back(std::move(shared));
      continue;
    }
    out.candidates.push_back(std::move(*fits[i]));
    const CandidateFit& fit = out.candidates.back();
    if (!fit.status.usable) {
      // The time residual has no value where a record's distance is out of
      // the structure's reach (T* is infinite), which is where Ceres stops.
      const std::string why =
          kind == ResidualKind::kTime
              ? " (with the time residual, an E0 at which the structure cannot reach a "
                "record's distance leaves the residual undefined; try the relative residual)"
              : "";
      throw Error(ErrorKind::kSolver, records_path, 0,
                  fmt::format("stage 2 for {} failed: {}{}", structure.ToPaperString(),
                              fit.status.message, why));
    }
    if (fit.cost < out.candidates[out.best].cost * (1.0 - 1e-9)) {
      out.best = out.candidates.size() - 1;
    }
  }
  // The fits of the structures whose inner optimum is a numerical search
  // are local (too dear to scan): with options.search_every_structure, every
  // structure with a free arc.
  // Where the best structure solved exactly found its global E0 elsewhere,
  // each starts again from there and keeps the lower cost, so that the
  // table does not set a local minimum beside a global one.
  const CandidateFit* exact = nullptr;
  for (const CandidateFit& c : out.candidates) {
    if (c.search && (!exact || c.cost < exact->cost)) exact = &c;
  }
  if (!exact) return;
  const double exact_E0 = exact->E0.value;
  const double same = 1e-6 * (out.E0_interval.second - out.E0_interval.first);
  for (CandidateFit& c : out.candidates) {
    if (c.search || std::abs(c.E0.value - exact_E0) <= same) continue;
    CandidateFit again = FitEnergy(c.structure, out.model, longer, kind, out.E0_interval, options,
                                   standard_errors, false, exact_E0);
    if (again.status.usable && again.cost < c.cost * (1.0 - 1e-9)) {
      again.restarted_from_local = c.E0.value;
      c = std::move(again);
    }
  }
  for (std::size_t i = 0; i < out.candidates.size(); ++i) {
    if (out.candidates[i].cost < out.candidates[out.best].cost * (1.0 - 1e-9)) out.best = i;
  }
}

std::vector<RecordResult> EvaluateRecords(const RecordSet& records, const Stages& stages,
                                          const Structure& winner, const ModelParameters& model,
                                          const SolverOptions& options) {
  std::vector<RecordResult> out;
  for (const auto& r : records.records) {
    out.push_back(Evaluate(r, stages.StageOf(r.distance_m), winner, model, options));
  }
  return out;
}

// Throws Error(kInfeasible) for a record the fitted model swims in more than
// ten times its time: a typing slip (1:08.0 for a 200 m), not a result.
void CheckTypingSlip(const std::string& path, const Record& r, double predicted_time) {
  if (!(predicted_time <= 10.0 * r.time_s)) {
    throw Error(
        ErrorKind::kInfeasible, path, r.line,
        fmt::format("the fitted model swims {:g} m in {}, more than ten times the "
                    "record's {}: check the time (m:ss.hh) and the distance",
                    r.distance_m, FormatRaceTime(predicted_time), FormatRaceTime(r.time_s)));
  }
}

// D* at a record's time and its T*, for {1,uc,0} at the fitted model.
struct CruiseGlideRecordValue {
  double distance = 0.0, time = 0.0;
};

// Record `r` alone. `at_record`, when given, is the optimum at the record's
// time (the certified fit's last evaluation); T* starts from its cruise
// speed.
CruiseGlideRecordValue EvaluateCruiseGlideRecord(const ModelParameters& model, const Record& r,
                                                 const CruiseGlideValue* at_record) {
  const CruiseGlideValue at = at_record ? *at_record : CruiseGlideOptimum(model, r.time_s);
  // T* lies near the record's time, and its cruise speed near the record's.
  return {at.distance,
          CruiseGlideMinimumTime(model, r.distance_m,
                                 at.singular ? at.Vc : std::numeric_limits<double>::quiet_NaN())};
}

// The optimum at the time of record `index` of the set from the certified
// fit (`at_E0`, in the order of stages.longer), or nullptr for a record it
// did not fit.
const CruiseGlideValue* CertifiedValue(const Stages& stages, std::size_t index,
                                       const std::vector<CruiseGlideValue>* at_E0) {
  if (!at_E0) return nullptr;
  for (std::size_t k = 0; k < stages.longer_index.size(); ++k) {
    if (stages.longer_index[k] == index) return &(*at_E0)[k];
  }
  return nullptr;
}

// The same for {1,uc,0} without the plans: a lean calibration keeps only the
// distances and times.
std::vector<RecordResult> EvaluateCruiseGlideRecords(const RecordSet& records, const Stages& stages,
                                                     const ModelParameters& model,
                                                     const std::vector<CruiseGlideValue>* at_E0) {
  std::vector<RecordResult> out;
  out.reserve(records.records.size());
  for (std::size_t i = 0; i < records.records.size(); ++i) {
    const Record& r = records.records[i];
    const CruiseGlideRecordValue v =
        EvaluateCruiseGlideRecord(model, r, CertifiedValue(stages, i, at_E0));
    RecordResult rr;
    rr.record = r;
    rr.stage = stages.StageOf(r.distance_m);
    rr.predicted_distance = v.distance;
    rr.relative_error = (rr.predicted_distance - r.distance_m) / r.distance_m;
    rr.predicted_time = v.time;
    out.push_back(std::move(rr));
  }
  return out;
}

// The certified stage 2 of {1,uc,0} (cruise_glide_fit.hpp) as a candidate.
CandidateFit CertifiedCandidate(const CertifiedEnergyFit& fit, std::size_t records) {
  CandidateFit c;
  c.structure = CruiseGlide();
  c.E0.value = fit.E0;
  c.E0.uncertainty_note = "not computed (a lean fit)";
  c.cost = fit.cost;
  c.status.termination = "CONVERGENCE";
  c.status.message = "TinySolver; the minimum is the only one (convex on its bracket)";
  c.status.usable = true;
  c.status.iterations = fit.iterations;
  c.status.final_cost = fit.cost;
  // The certificate holds the records on the singular solution at E0
  // (inside its core).
  c.effective.assign(records, CruiseGlide());
  GlobalEnergySearch search;
  // Values of E0 at which the cost was evaluated, as the scan counts them:
  // every point evaluates every record.
  search.evaluations = static_cast<std::size_t>(fit.evaluations) / records;
  search.bracket = fit.bracket;
  search.gap = 0.0;
  search.local = {fit.E0, fit.cost, false};
  search.minima = {search.local};
  c.search = std::move(search);
  return c;
}

// Stage 1 and what it leaves stage 2: b from the sprint under full thrust
// (eq. 30), and the feasible E0 interval at that b.
struct StageOne {
  Stage1Result stage1;
  ModelParameters model;  // a and b (E0 not yet fitted)
  std::pair<double, double> interval;
};

// Throws Error(kSolver) when stage 1 fails, Error(kInfeasible) when it
// leaves no E0.
StageOne FitStageOne(const FitSpec& spec, const Stages& stages, const RecordSet& records,
                     bool full) {
  StageOne out;
  out.stage1 = FitSprint(spec.a, stages.sprint, spec.residual, full);
  if (!out.stage1.status.usable) {
    throw Error(ErrorKind::kSolver, records.path, 0,
                "stage 1 (b from the sprint record) failed: " + out.stage1.status.message);
  }
  out.model.a = spec.a;
  out.model.b = out.stage1.b.value;
  const Record& next = stages.longer.front();
  out.interval = FeasibleEnergyInterval(spec.a, out.model.b, stages.sprint, next);
  const auto [lo, hi] = out.interval;
  if (!(lo < hi)) {
    throw Error(
        ErrorKind::kInfeasible, records.path, next.line,
        fmt::format("the feasible E0 interval is empty: full thrust for the {:g} m record's "
                    "{:.2f} s spends {:.2f} J/kg, no more than the {:.2f} J/kg the sprint needs",
                    next.distance_m, next.time_s, hi, lo));
  }
  return out;
}

// Whether the spec fits {1,uc,0} alone, the structure with a lean fit.
bool CruiseGlideOnly(const FitSpec& spec) {
  const std::vector<Structure>& candidates = CandidatesOf(spec);
  return candidates.size() == 1 && candidates.front() == CruiseGlide();
}

}  // namespace

Stage1Result FitSprint(double a, const std::vector<Record>& sprint, ResidualKind kind,
                       bool standard_errors) {
  Stage1Result out;
  for (const auto& r : sprint) out.distances.push_back(r.distance_m);
  if (!standard_errors) {
    // Without standard errors no Problem is needed to compute them from:
    // TinySolver, the same least squares. With several sprint records its b
    // is the minimum to 1e-13; Ceres' stops up to about 1e-8 of b short.
    const SprintFit tiny = FitSprintTiny(a, sprint, kind);
    if (tiny.converged) {
      out.status.termination = "CONVERGENCE";
      out.status.message = "TinySolver";
      out.status.usable = true;
      out.status.iterations = tiny.iterations;
      out.b.value = tiny.b;
      out.Ve = TerminalSpeed(a, tiny.b);
      out.r = RateConstant(a, tiny.b);
      return out;
    }
  }
  // Start from the b whose terminal speed is 10 % above the mean speed.
  double b = 0.0;
  for (const auto& r : sprint) {
    const double Ve0 = 1.1 * r.distance_m / r.time_s;
    b += a * Ve0 * Ve0 / static_cast<double>(sprint.size());
  }
  ceres::Problem problem;
  for (const auto& r : sprint) {
    problem.AddResidualBlock(SprintResidual::Create(a, r.distance_m, r.time_s, kind), nullptr, &b);
  }
  problem.SetParameterLowerBound(&b, 0, 1e-9);
  ceres::Solver::Summary summary;
  ceres::Solve(LeastSquaresOptions(), &problem, &summary);
  out.status = StatusOf(summary);
  out.b.value = b;
  out.Ve = TerminalSpeed(a, b);
  out.r = RateConstant(a, b);
  if (standard_errors && out.status.usable) {
    AddUncertainty(problem, &b, static_cast<int>(sprint.size()), summary.final_cost, out.b);
  }
  return out;
}

namespace {

// {1,uc,0}, the structures with no free arc in closed form, and unless
// every structure is searched all the others (the singular families by
// Pontryagin, the bang-bang ones at their Lagrange point): their inner
// problem has no search to lose its way.
bool SolvedExactly(const Structure& structure, const SolverOptions& options) {
  return structure.free_arcs() == 0 || structure == CruiseGlide() ||
         !options.search_every_structure;
}

// Stage 2 for one structure by Ceres from `start`: first with continuation in
// the inner solves; if a global solve at the end point finds a farther
// control, the continuation lost the optimum on the way and the fit is redone
// with global inner solves throughout.
CandidateFit SolveEnergyFrom(const Structure& structure, const ModelParameters& model,
                             const std::vector<Record>& records, ResidualKind kind,
                             std::pair<double, double> interval, const SolverOptions& options,
                             double start, bool standard_errors) {
  CandidateFit out;
  out.structure = structure;
  double E0 = 0.0;
  ceres::Solver::Summary summary;
  for (bool continuation : {true, false}) {
    E0 = start;
    ceres::Problem problem;
    std::vector<const OptimalRecordResidual*> residuals;  // owned by `problem`
    for (const auto& r : records) {
      auto* residual = new OptimalRecordResidual(structure, model.a, model.b, r.distance_m,
                                                 r.time_s, kind, options);
      residual->set_continuation(continuation);
      residuals.push_back(residual);
      problem.AddResidualBlock(residual, nullptr, &E0);
    }
    problem.SetParameterLowerBound(&E0, 0, interval.first);
    problem.SetParameterUpperBound(&E0, 0, interval.second);
    ceres::Solve(LeastSquaresOptions(), &problem, &summary);
    // Structures solved exactly have no continuation to confirm. The others:
    // the cost Ceres reports is that of the inner optima as the continuation
    // found them when it accepted E0, so it stands only if the global inner
    // solves at E0 give the same cost (the continuation's state is that of
    // Ceres' last trial point, which may have been rejected: solving each
    // record again from it would not tell).
    bool confirmed = SolvedExactly(structure, options);
    if (!confirmed) {
      double global_cost = 0.0;
      for (const OptimalRecordResidual* r : residuals) {
        const double g = r->GlobalResidual(E0);
        global_cost += 0.5 * g * g;
      }
      confirmed = std::abs(global_cost - summary.final_cost) <=
                  kConfirmTolerance * std::max(summary.final_cost, 1e-12);
    }
    if (!confirmed && continuation) continue;
    out.status = StatusOf(summary);
    out.cost = summary.final_cost;
    out.E0.value = E0;
    // A failed solve has nothing to give the covariance (and Ceres would
    // evaluate at a point where the residuals fail); the caller reports it.
    if (!out.status.usable) return out;
    MarkBounds(interval.first, interval.second, out.E0);
    if (standard_errors) {
      AddUncertainty(problem, &E0, static_cast<int>(records.size()), summary.final_cost, out.E0);
    }
    break;
  }
  return out;
}

EnergyMinimum MinimumOf(const CandidateFit& fit) {
  return {fit.E0.value, fit.cost, fit.E0.on_lower_bound || fit.E0.on_upper_bound};
}

}  // namespace

CandidateFit FitEnergy(const Structure& structure, const ModelParameters& model,
                       const std::vector<Record>& records, ResidualKind kind,
                       std::pair<double, double> interval, const SolverOptions& options,
                       bool standard_errors, bool global_search, std::optional<double> start) {
  const auto [lo, hi] = interval;
  CandidateFit out = SolveEnergyFrom(structure, model, records, kind, interval, options,
                                     start.value_or(0.5 * (lo + hi)), standard_errors);
  if (!out.status.usable) return out;
  // The scan needs a global inner solve at each sample: affordable where the
  // structure is solved exactly (a microsecond or two a record), not where
  // it is a search (about a millisecond a record).
  if (global_search && SolvedExactly(structure, options)) {
    GlobalEnergySearch search;
    search.local = MinimumOf(out);
    // The scan's residuals from global inner solves: it jumps across the
    // interval, where a continuation would carry one optimum into another.
    std::vector<std::unique_ptr<OptimalRecordResidual>> residuals;
    for (const auto& r : records) {
      residuals.push_back(std::make_unique<OptimalRecordResidual>(
          structure, model.a, model.b, r.distance_m, r.time_s, kind, options));
    }
    const EnergyScan scan = ScanEnergyCost(
        [&](double E0, std::vector<double>& rs) {
          rs.clear();
          for (const auto& r : residuals) rs.push_back(r->GlobalResidual(E0));
        },
        interval, {out.E0.value, out.cost});
    search.evaluations = scan.samples.size();
    search.bracket = scan.bracket;
    search.gap = scan.gap;
    search.monotone = scan.monotone;
    search.minima.push_back(search.local);
    // A sample below the local fit: Ceres again from there.
    std::optional<CandidateFit> lower;
    if (scan.best_cost < out.cost * (1.0 - 1e-9)) {
      lower = SolveEnergyFrom(structure, model, records, kind, interval, options, scan.best_E0,
                              standard_errors);
      if (!lower->status.usable) return *lower;
      search.minima.push_back(MinimumOf(*lower));
      search.moved = true;
    }
    // The other local minima of the samples, polished for the report.
    const double same = 1e-6 * (hi - lo);
    const auto known = [&](double E0) {
      return std::any_of(search.minima.begin(), search.minima.end(),
                         [&](const EnergyMinimum& m) { return std::abs(m.E0 - E0) <= same; });
    };
    for (std::size_t k : SampledLocalMinima(scan)) {
      const double left = scan.samples[k == 0 ? 0 : k - 1].E0;
      const double right = scan.samples[std::min(k + 1, scan.samples.size() - 1)].E0;
      const auto basin = [&](const EnergyMinimum& m) { return left <= m.E0 && m.E0 <= right; };
      if (std::any_of(search.minima.begin(), search.minima.end(), basin)) continue;
      const CandidateFit polished = SolveEnergyFrom(structure, model, records, kind, interval,
                                                    options, scan.samples[k].E0, false);
      if (polished.status.usable && !known(polished.E0.value)) {
        search.minima.push_back(MinimumOf(polished));
      }
    }
    std::sort(search.minima.begin(), search.minima.end(),
              [](const EnergyMinimum& x, const EnergyMinimum& y) { return x.E0 < y.E0; });
    if (lower) out = std::move(*lower);
    // The scan's gap is against the lowest cost it knew; restated against
    // the fit's, which Ceres may have taken lower still.
    if (std::isfinite(search.gap) && search.gap > 0.0) {
      search.gap = std::max(0.0, search.gap - (scan.best_cost - out.cost));
    }
    out.search = std::move(search);
  }
  const ModelParameters fitted{model.a, model.b, out.E0.value};
  for (const auto& r : records) {
    out.effective.push_back(SolveCandidate(structure, fitted, r.time_s, options).effective);
  }
  return out;
}

GridFit FitEnergyOnGrid(const std::vector<Structure>& candidates, const ModelParameters& model,
                        const std::vector<Record>& records, ResidualKind kind,
                        std::pair<double, double> interval, double step,
                        const SolverOptions& options, const std::string& spec_path) {
  GridFit out;
  out.step = step;
  out.cost = std::numeric_limits<double>::infinity();
  // In doubles first: a tiny step must not overflow the integer grid index.
  const double first_d = std::ceil(interval.first / step - 1e-12);
  const double last_d = std::floor(interval.second / step + 1e-12);
  const double points = last_d - first_d + 1.0;
  if (!(step > 0.0) || !(points >= 1.0)) {
    throw Error(ErrorKind::kSpec, spec_path, 0,
                fmt::format("stage2.grid_step = {:g} J/kg leaves no grid point in the "
                            "feasible E0 interval ({:.4f}, {:.4f}): use a smaller step",
                            step, interval.first, interval.second));
  }
  if (points > static_cast<double>(kMaxGridPoints)) {
    throw Error(ErrorKind::kSpec, spec_path, 0,
                fmt::format("stage2.grid_step = {:g} J/kg makes {:.3g} grid points over the "
                            "feasible E0 interval ({:.4f}, {:.4f}); the limit is {}",
                            step, points, interval.first, interval.second, kMaxGridPoints));
  }
  const long first = static_cast<long>(first_d);
  const long last = static_cast<long>(last_d);
  out.points = static_cast<std::size_t>(last - first + 1);
  for (const auto& structure : candidates) {
    std::vector<std::unique_ptr<OptimalRecordResidual>> residuals;
    for (const auto& r : records) {
      residuals.push_back(std::make_unique<OptimalRecordResidual>(
          structure, model.a, model.b, r.distance_m, r.time_s, kind, options));
    }
    double best_E0 = 0.0, best_cost = std::numeric_limits<double>::infinity();
    // Continuation along the grid, the picked point confirmed by global inner
    // solves; without confirmation the scan is redone globally.
    for (bool continuation : {true, false}) {
      best_cost = std::numeric_limits<double>::infinity();
      std::vector<double> best_residuals;
      for (auto& res : residuals) res->set_continuation(continuation);
      for (long k = first; k <= last; ++k) {
        const double E0 = static_cast<double>(k) * step;
        double cost = 0.0;
        std::vector<double> rs;
        for (const auto& res : residuals) {
          rs.push_back(res->Residual(E0));
          cost += 0.5 * rs.back() * rs.back();
        }
        if (cost < best_cost * (1.0 - 1e-12)) {
          best_cost = cost;
          best_E0 = E0;
          best_residuals = rs;
        }
      }
      bool confirmed = true;
      for (std::size_t i = 0; i < residuals.size(); ++i) {
        confirmed =
            confirmed && std::abs(best_residuals[i] - residuals[i]->GlobalResidual(best_E0)) <=
                             kConfirmTolerance;
      }
      if (confirmed || !continuation) break;
    }
    out.best_per_candidate.emplace_back(structure, best_E0);
    // Lowest cost wins; the earliest candidate on a tie (within rounding).
    if (best_cost < out.cost * (1.0 - 1e-9)) {
      out.cost = best_cost;
      out.E0 = best_E0;
      out.structure = structure;
    }
  }
  return out;
}

FitResult Calibrate(const FitSpec& spec, const RecordSet& records, const SolverOptions& options,
                    Detail detail) {
  const bool full = detail == Detail::kFull;
  FitResult out;
  out.spec = spec;
  out.records = records;
  const Stages stages = AssignStages(spec, records);
  out.stage2_distances = stages.stage2;

  StageOne one = FitStageOne(spec, stages, records, full);
  out.stage1 = std::move(one.stage1);
  out.model = one.model;
  out.E0_interval = one.interval;

  // Stage 2: E0 for every candidate; the lowest cost wins. A lean fit of
  // {1,uc,0} alone is certified where it can be.
  const std::vector<Structure>& candidates = CandidatesOf(spec);
  std::optional<CertifiedEnergyFit> certified;
  if (!full && CruiseGlideOnly(spec)) {
    certified = FitCruiseGlideEnergy(out.model.a, out.model.b, stages.longer, spec.residual,
                                     out.E0_interval);
  }
  if (certified) {
    out.candidates.push_back(CertifiedCandidate(*certified, stages.longer.size()));
    out.best = 0;
  } else {
    FitCandidates(candidates, stages.longer, full, options, records.path, out);
  }
  if (full && spec.grid_step) {
    out.grid = FitEnergyOnGrid(candidates, out.model, stages.longer, spec.residual, out.E0_interval,
                               *spec.grid_step, options, stages.file);
  }
  out.model.E0 = out.winner().E0.value;
  out.critical_time = CriticalTime(out.model);
  out.critical_distance = CriticalDistance(out.model);

  const Structure& winner = out.winner().structure;
  out.record_results = !full && winner == CruiseGlide()
                           ? EvaluateCruiseGlideRecords(records, stages, out.model,
                                                        certified ? &certified->at_E0 : nullptr)
                           : EvaluateRecords(records, stages, winner, out.model, options);
  for (const RecordResult& rr : out.record_results) {
    CheckTypingSlip(records.path, rr.record, rr.predicted_time);
  }
  if (!full) {
    for (auto& r : out.record_results) r.plan.reset();
    return out;
  }
  out.warnings = PaperFitWarnings(out);
  out.implied = ImpliedEnergies(out, options);
  if (spec.reference_E0) {
    const ModelParameters reference{out.model.a, out.model.b, *spec.reference_E0};
    out.reference_results = EvaluateRecords(records, stages, winner, reference, options);
  }
  for (double tf : spec.plan_times) {
    out.plans.push_back(SolveOptimalWinner(candidates, out.model, tf, options));
  }
  out.plans_model = out.model;
  out.plans_options = options;
  return out;
}

FitSummary CalibrateLean(const FitSpec& spec, const RecordSet& records,
                         const SolverOptions& options) {
  if (!CruiseGlideOnly(spec)) return SummarizeFit(Calibrate(spec, records, options, Detail::kLean));
  const Stages stages = AssignStages(spec, records);
  const StageOne one = FitStageOne(spec, stages, records, /*full=*/false);
  const std::optional<CertifiedEnergyFit> fit =
      FitCruiseGlideEnergy(one.model.a, one.model.b, stages.longer, spec.residual, one.interval);
  // Where the certificate does not hold, the general fit decides, as in
  // Calibrate.
  if (!fit) return SummarizeFit(Calibrate(spec, records, options, Detail::kLean));
  FitSummary s;
  const ModelParameters model{one.model.a, one.model.b, fit->E0};
  s.a = model.a;
  s.b = model.b;
  s.Ve = one.stage1.Ve;
  s.r = one.stage1.r;
  s.E0 = model.E0;
  s.E0_lo = one.interval.first;
  s.E0_hi = one.interval.second;
  s.E0_on_bound = false;  // the certificate holds only inside the interval
  s.structure = CruiseGlide().ToString();
  s.cost = fit->cost;
  s.critical_time = CriticalTime(model);
  s.predicted_times.reserve(records.records.size());
  for (std::size_t i = 0; i < records.records.size(); ++i) {
    s.predicted_times.push_back(
        EvaluateCruiseGlideRecord(model, records.records[i], CertifiedValue(stages, i, &fit->at_E0))
            .time);
  }
  for (std::size_t i = 0; i < records.records.size(); ++i) {
    CheckTypingSlip(records.path, records.records[i], s.predicted_times[i]);
  }
  return s;
}

std::vector<ImpliedEnergy> ImpliedEnergies(const FitResult& fit, const SolverOptions& options) {
  std::vector<ImpliedEnergy> out;
  const double a = fit.model.a, b = fit.model.b;
  const Structure& winner = fit.winner().structure;
  for (double d : fit.stage2_distances) {
    const Record* r = fit.records.Find(d);
    if (!r) continue;
    ImpliedEnergy e;
    e.record = *r;
    e.range = {fit.E0_interval.first, b * FullThrustDistance(a, b, r->time_s)};
    const auto miss = [&](double E0) {
      return SolveCandidate(winner, ModelParameters{a, b, E0}, r->time_s, options).distance - d;
    };
    // D* rises with E0: a root exists only between a short and a long end.
    if (!(e.range.first < e.range.second) || miss(e.range.first) >= 0.0) {
      e.outside = -1;
    } else if (miss(e.range.second) < 0.0) {
      e.outside = 1;
    } else {
      std::uintmax_t iterations = 100;
      const auto [x0, x1] = boost::math::tools::toms748_solve(
          miss, e.range.first, e.range.second, boost::math::tools::eps_tolerance<double>(44),
          iterations);
      e.E0 = 0.5 * (x0 + x1);
      // The implicit function theorem on D*(t; E0) = d, both partial
      // derivatives from one Jet evaluation (envelope theorem).
      using Jet2 = ceres::Jet<double, 2>;
      const CandidateSolution at =
          SolveCandidate(winner, ModelParameters{a, b, *e.E0}, r->time_s, options);
      const Jet2 D = OptimalDistance(at, a, Jet2(b), Jet2(*e.E0, 0), Jet2(r->time_s, 1));
      e.per_second = -D.v[1] / D.v[0];
    }
    out.push_back(std::move(e));
  }
  return out;
}

std::vector<FitWarning> PaperFitWarnings(const FitResult& fit) {
  std::vector<FitWarning> out;
  const double a = fit.model.a, b = fit.model.b;
  const auto label = [](const Record& r) { return DistanceLabel(r); };
  for (const RecordResult& rr : fit.record_results) {
    const Record& r = rr.record;
    // Full thrust from rest is the farthest any store takes the swimmer in
    // the record's time (eq. 28): past it, no E0 fits the record.
    const double reach = FullThrust(a, b, 0.0, r.time_s).D;
    if (rr.stage != 1 && reach < r.distance_m * (1.0 - 1e-9)) {
      out.push_back({"record-unreachable", label(r),
                     fmt::format("no energy store reaches {} in {}: with the b of the sprint "
                                 "record, full thrust from rest covers only {:.2f} m in that "
                                 "time; check the times, or the model cannot fit this swimmer",
                                 label(r), FormatRaceTime(r.time_s), reach),
                     r.line});
    }
    if (r.distance_m > kPaperLongestRace * (1.0 + 1e-12)) {
      out.push_back({"record-beyond-model", label(r),
                     fmt::format("the paper's model has no aerobic supply and is meant for races "
                                 "of {:g} m or less; fit --model aerobic for {:g} m",
                                 kPaperLongestRace, r.distance_m),
                     r.line});
    }
  }
  for (FitWarning& w : SpeedOrderWarnings(fit.records)) out.push_back(std::move(w));
  if (auto stroke = StrokeWarning(fit.records, a)) out.push_back(*stroke);
  if (auto columns = IgnoredColumnsWarning(fit.records)) out.push_back(*columns);
  return out;
}

FitSummary SummarizeFit(const FitResult& fit) {
  FitSummary s;
  s.a = fit.model.a;
  s.b = fit.model.b;
  s.Ve = fit.stage1.Ve;
  s.r = fit.stage1.r;
  s.E0 = fit.model.E0;
  s.E0_lo = fit.E0_interval.first;
  s.E0_hi = fit.E0_interval.second;
  s.E0_on_bound = fit.winner().E0.on_lower_bound || fit.winner().E0.on_upper_bound;
  s.structure = fit.winner().structure.ToString();
  s.cost = fit.winner().cost;
  s.critical_time = fit.critical_time;
  for (const RecordResult& rr : fit.record_results) s.predicted_times.push_back(rr.predicted_time);
  return s;
}

std::vector<std::pair<std::string, double>> DerivedQuantities(const FitResult& r, double b,
                                                              const SolverOptions& options) {
  std::vector<std::pair<std::string, double>> q;
  const double a = r.model.a;
  // The E0 interval at this b.
  std::vector<Record> sprint;
  for (double d : r.stage1.distances) sprint.push_back(*r.records.Find(d));
  const auto [lo, hi] =
      FeasibleEnergyInterval(a, b, sprint, *r.records.Find(r.stage2_distances.front()));
  q.emplace_back("E0_lo", lo);
  q.emplace_back("E0_hi", hi);
  const std::vector<Structure>& candidates = CandidatesOf(r.spec);
  const Structure& winner = r.winner().structure;
  // The fit's own plans where these are the same optima (the same model,
  // time and solver options).
  const auto own_plan = [&](const ModelParameters& model,
                            std::size_t i) -> const CandidateSolution* {
    const bool same = r.plans.size() == r.spec.plan_times.size() && options == r.plans_options &&
                      model.a == r.plans_model.a && model.b == r.plans_model.b &&
                      model.E0 == r.plans_model.E0 && r.plans[i].tf == r.spec.plan_times[i];
    return same ? &r.plans[i] : nullptr;
  };
  auto add = [&](const std::string& prefix, const ModelParameters& model) {
    q.emplace_back(prefix + "critical_time", CriticalTime(model));
    q.emplace_back(prefix + "critical_distance", CriticalDistance(model));
    for (const auto& record : r.records.records) {
      const RecordResult rr = Evaluate(record, 0, winner, model, options);
      const std::string t = Key(record.time_s);
      q.emplace_back(prefix + "D@" + t, rr.predicted_distance);
      q.emplace_back(prefix + "rel@" + t, 100.0 * rr.relative_error);
      q.emplace_back(prefix + "T@" + DistanceKey(record.distance_m), rr.predicted_time);
    }
    for (std::size_t i = 0; i < r.spec.plan_times.size(); ++i) {
      const double tf = r.spec.plan_times[i];
      const CandidateSolution* own = own_plan(model, i);
      const CandidateSolution w = own ? *own : SolveOptimalWinner(candidates, model, tf, options);
      const std::string p = prefix + "plan@" + Key(tf) + ".";
      const std::vector<double> switches = w.SwitchTimes();
      if (switches.size() > 0) q.emplace_back(p + "t1", switches[0]);
      if (switches.size() > 1) q.emplace_back(p + "t2", switches[1]);
      q.emplace_back(p + "cruise_speed", w.CruiseSpeed());
      q.emplace_back(p + "cruise_force", w.CruiseForce());
      q.emplace_back(p + "distance", w.distance);
    }
  };
  add("", ModelParameters{a, b, r.model.E0});
  if (r.spec.reference_E0) add("ref.", ModelParameters{a, b, *r.spec.reference_E0});
  return q;
}

std::vector<std::pair<std::string, double>> FitQuantities(const FitResult& r,
                                                          const SolverOptions& options) {
  std::vector<std::pair<std::string, double>> q;
  q.emplace_back("b", r.stage1.b.value);
  q.emplace_back("Ve", r.stage1.Ve);
  q.emplace_back("r", r.stage1.r);
  q.emplace_back("E0", r.model.E0);
  q.emplace_back("cost", r.winner().cost);
  if (r.grid) q.emplace_back("E0_grid", r.grid->E0);
  for (auto& x : DerivedQuantities(r, r.model.b, options)) q.push_back(std::move(x));
  return q;
}

}  // namespace swimfit
