#include "swimfit/calibration/aerobic_fit.hpp"

#include <ceres/ceres.h>
#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <memory>
#include <optional>
#include <vector>

#include "swimfit/calibration/baselines.hpp"
#include "swimfit/calibration/calibrate.hpp"
#include "swimfit/calibration/record_checks.hpp"
#include "swimfit/calibration/residuals.hpp"
#include "swimfit/core/error.hpp"
#include "swimfit/core/limits.hpp"
#include "swimfit/core/parallel.hpp"

namespace swimfit {
namespace {

// A continuation fit's cost and the global solves' cost at its end point
// that differ by less than this (relative, or absolute near an exact fit,
// where both are rounding) are the same cost. A race on another local
// optimum moves its residual by far more.
constexpr double kSameCost = 1e-9;
constexpr double kSameCostFloor = 1e-20;

// (D*(T) - d)/d of one record; parameters (b, E0, sigma), the drag a and
// the turn gain, each of the last two a constant block unless it is fitted.
// The turn gain enters the race's distance as n*gain (n walls: the turns
// model's push-off, control/race.hpp), so its derivative is n/d exactly.
class AerobicRecordResidual final : public ceres::SizedCostFunction<1, 3, 1, 1> {
 public:
  AerobicRecordResidual(const RaceGeometry& geometry, double distance, double time,
                        bool turns_model)
      : geometry_(geometry),
        distance_(distance),
        time_(time),
        turns_model_(turns_model),
        walls_(turns_model ? TurnCount(geometry, distance) : 0) {}

  // Continuation: solve each race locally from the optimum of the call
  // before (a fit moves the parameters in small steps), instead of by the
  // global scan; the fit confirms its end point by GlobalResidual().
  void set_continuation(bool on) { continuation_ = on; }

  // The residual at (x, a, gain) from the global solve of the race; that
  // solve becomes the continuation's state, so that a fit resumed at x
  // follows the race's global optimum from there.
  double GlobalResidual(const std::array<double, 3>& x, double a, double gain) const {
    const RaceGeometry g = Geometry(gain);
    const AerobicParameters p{a, x[0], x[1], x[2]};
    const AerobicSolution s = SolveRace(p, g, distance_, time_);
    last_ = s;
    last_at_ = {x[0], x[1], x[2], a, gain};
    return (RaceDistance<double>(g, distance_, s, a, x[0], x[1], x[2], time_) - distance_) /
           distance_;
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const double* x = parameters[0];
    const double a = parameters[1][0];
    const double gain = parameters[2][0];
    try {
      // Levenberg-Marquardt evaluates the residuals at a trial point, then
      // again with the Jacobian once it accepts the point: the race solved
      // for the first is the race of the second.
      const std::array<double, 5> at{x[0], x[1], x[2], a, gain};
      if (continuation_ && last_ && at == last_at_) {
        return EvaluateAt(*last_, parameters, residuals, jacobians);
      }
      const RaceGeometry g = Geometry(gain);
      const AerobicParameters p{a, x[0], x[1], x[2]};
      const AerobicSolution s = continuation_ && last_ ? RefineRace(p, g, distance_, time_, *last_)
                                                       : SolveRace(p, g, distance_, time_);
      if (continuation_) {
        last_ = s;
        last_at_ = at;
      }
      return EvaluateAt(s, parameters, residuals, jacobians);
    } catch (const std::exception&) {
      return false;  // Ceres shortens the step
    }
  }

  // Evaluate with the race's optimum `s` at these parameters given (as
  // Evaluate solves it), through the geometry of the turn gain among them.
  bool EvaluateAt(const AerobicSolution& s, double const* const* parameters, double* residuals,
                  double** jacobians) const {
    const double* x = parameters[0];
    const double a = parameters[1][0];
    const double gain = parameters[2][0];
    const RaceGeometry g = Geometry(gain);
    const bool more = jacobians != nullptr && (jacobians[1] != nullptr || jacobians[2] != nullptr);
    if (!more) {
      // a and the gain held: a stays a double, and the race is evaluated
      // exactly as in a fit of b, E0 and sigma alone.
      using J = ceres::Jet<double, 3>;
      const J D = RaceDistance<J>(g, distance_, s, a, J(x[0], 0), J(x[1], 1), J(x[2], 2), J(time_));
      residuals[0] = (D.a - distance_) / distance_;
      if (jacobians != nullptr && jacobians[0] != nullptr) {
        for (int i = 0; i < 3; ++i) jacobians[0][i] = D.v[i] / distance_;
      }
      return std::isfinite(residuals[0]) && D.v.allFinite();
    }
    using J = ceres::Jet<double, 4>;
    const J D =
        RaceDistance<J>(g, distance_, s, J(a, 3), J(x[0], 0), J(x[1], 1), J(x[2], 2), J(time_));
    residuals[0] = (D.a - distance_) / distance_;
    if (jacobians[0] != nullptr) {
      for (int i = 0; i < 3; ++i) jacobians[0][i] = D.v[i] / distance_;
    }
    if (jacobians[1] != nullptr) jacobians[1][0] = D.v[3] / distance_;
    if (jacobians[2] != nullptr) jacobians[2][0] = static_cast<double>(walls_) / distance_;
    return std::isfinite(residuals[0]) && D.v.allFinite();
  }

 private:
  RaceGeometry Geometry(double gain) const {
    RaceGeometry g = geometry_;
    if (turns_model_) g.turn_distance = gain;
    return g;
  }

  RaceGeometry geometry_;
  double distance_, time_;
  bool turns_model_;
  int walls_;
  bool continuation_ = false;
  mutable std::optional<AerobicSolution> last_;  // continuation state (single-threaded use)
  mutable std::array<double, 5> last_at_{};      // its b, E0, sigma, a and gain
};

// The Gaussian prior on the drag, as one more residual in the records'
// units: weight*(a - mean), weight = (the records' residual scale)/(the
// prior's standard deviation), so that the cost is the negative log
// posterior times that scale squared.
struct DragPrior {
  double mean = 0.0;
  double weight = 0.0;
};
class DragPriorResidual final : public ceres::SizedCostFunction<1, 1> {
 public:
  explicit DragPriorResidual(const DragPrior& prior) : prior_(prior) {}
  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    residuals[0] = prior_.weight * (parameters[0][0] - prior_.mean);
    if (jacobians != nullptr && jacobians[0] != nullptr) jacobians[0][0] = prior_.weight;
    return true;
  }

 private:
  DragPrior prior_;
};

// b for which full thrust from rest covers the shortest record in its time:
// the start of every fit (the paper's stage 1).
double SprintForce(double a, const Record& shortest) {
  return FitSprint(a, {shortest}, ResidualKind::kRelative, false).b.value;
}

// The least-squares options of the paper's fits, without the projected
// line search that Ceres runs after every trust-region step of a bounded
// problem: its cubic interpolation asks for the gradient, so each step
// would solve every race's optimum twice more (a third of the fit's time),
// to enhance a Levenberg-Marquardt step that the trust region already sizes.
ceres::Solver::Options JointFitOptions() {
  ceres::Solver::Options options = LeastSquaresOptions();
  options.max_num_line_search_step_size_iterations = 0;
  return options;
}

// A step whose model gain is below this share of the cost is decided by the
// cost's rounding: the residuals come out of several logarithms and roots,
// and at the minimum the cost of one point varies by some 1e-13 of itself
// from evaluation to evaluation (measured on the world records).
constexpr double kCostRounding = 1e-14;
constexpr double kCostRoundingFloor = 1e-30;  // an exact fit's cost
// Two starts' costs this close (relative) are one minimum's: a hundred
// times the cost's rounding at a minimum (kCostRounding).
constexpr double kSameMinimum = 1e-12;

// Stops Levenberg-Marquardt at the first step it rejects that could have
// gained no more than the cost's rounding: from there on it only compares
// costs that differ in their last bits, and shrinks its trust region until
// a step falls below the parameter tolerance (up to ten such steps, each
// solving every race). The Gauss-Newton steps of Polish take it from there,
// on the gradient, which rounding does not hide.
class StopAtTheCostsRounding final : public ceres::IterationCallback {
 public:
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& it) override {
    if (it.iteration == 0 || it.step_is_successful) {
      cost_ = it.cost;
      return ceres::SOLVER_CONTINUE;
    }
    // relative_decrease is the actual gain over the model's.
    if (it.step_is_valid && it.relative_decrease != 0.0 && std::isfinite(it.relative_decrease)) {
      const double model_gain = it.cost_change / it.relative_decrease;
      if (std::abs(model_gain) <= kCostRounding * cost_ + kCostRoundingFloor) {
        stopped_ = true;
        return ceres::SOLVER_TERMINATE_SUCCESSFULLY;
      }
    }
    return ceres::SOLVER_CONTINUE;
  }
  bool stopped() const { return stopped_; }

 private:
  double cost_ = 0.0;
  bool stopped_ = false;
};

struct Attempt {
  std::array<double, 3> x{};
  double a = 0.0;
  double gain = 0.0;  // the turn gain (m per wall; 0 from rest)
  ceres::Solver::Summary summary;
  double cost = 0.0;                 // at x, after the polish
  bool stopped_at_rounding = false;  // by StopAtTheCostsRounding
  int polish_steps = 0;
};

// What the fit's report says of how it ended.
std::string Termination(const Attempt& at) {
  std::string text = at.stopped_at_rounding
                         ? fmt::format(
                               "Levenberg-Marquardt stopped where a step could gain no "
                               "more than {:g} of the cost (its rounding)",
                               kCostRounding)
                         : at.summary.message;
  if (at.polish_steps > 0) {
    text += fmt::format("; then {} Gauss-Newton step{}", at.polish_steps,
                        at.polish_steps == 1 ? "" : "s");
  }
  return text;
}

// What a fit holds and what it frees beyond b and E0.
struct Freed {
  bool sigma = false;
  std::optional<DragPrior> drag;  // a fitted with this prior
  bool turn_gain = false;
  bool turns_model = false;
};

// Gauss-Newton steps from where Levenberg-Marquardt stopped, with the exact
// Jacobian (the envelope theorem), on the parameters the fit frees. Near the
// minimum each step shrinks the distance to it by the ratio of the
// residuals' curvature to J^T J (1/300 on the world records), so two or
// three reach the residuals' rounding (about 1e-12 of E0), where
// Levenberg-Marquardt's own steps, accepted or rejected on the cost alone,
// can stop 2e-9 of E0 short of the minimum; after a step below
// kGaussNewtonLast of every parameter the next would be below rounding. A
// step is taken only while it is small (kGaussNewtonReach) and stays within
// the bounds, and the polished point only if its cost does not rise beyond
// rounding (kPolishedCostRise); else the point is left as
// Levenberg-Marquardt left it. Sets at->cost.
constexpr int kGaussNewtonSteps = 3;
constexpr double kGaussNewtonReach = 1e-6;  // of each parameter (or of 1 near 0)
constexpr double kGaussNewtonLast = 1e-10;
// A polished cost above Levenberg-Marquardt's by more than this share is
// not rounding (some 1e-13 at the minimum).
constexpr double kPolishedCostRise = 1e-11;

void Polish(const std::vector<std::unique_ptr<AerobicRecordResidual>>& residuals,
            const Freed& freed, Attempt* at) {
  at->cost = at->summary.final_cost;
  at->polish_steps = 0;
  const auto value = [&](int k) -> double& {
    return k < 3 ? at->x[static_cast<std::size_t>(k)] : k == 3 ? at->a : at->gain;
  };
  const Range bounds[] = {kForceRange, kEnergyRange, kSupplyRange, kDragRange, kTurnGainRange};
  // The columns: b, E0, then sigma, a and the gain when freed, each unless
  // it lies on a bound (where Ceres' projection leaves it exactly): the
  // bound is then active and the steps are taken in the others.
  std::vector<int> free;
  for (int k : {0, 1, 2, 3, 4}) {
    const bool freed_k = k < 2 || (k == 2 && freed.sigma) || (k == 3 && freed.drag.has_value()) ||
                         (k == 4 && freed.turn_gain);
    if (freed_k && value(k) > bounds[k].lo && value(k) < bounds[k].hi) free.push_back(k);
  }
  if (free.empty()) return;
  const Attempt left = *at;
  const auto n = static_cast<Eigen::Index>(residuals.size());
  const Eigen::Index m = n + (freed.drag ? 1 : 0);
  const auto columns = static_cast<Eigen::Index>(free.size());
  double cost = 0.0;
  for (int k = 0;; ++k) {
    const bool jacobian = k < kGaussNewtonSteps;
    Eigen::VectorXd r(m);
    Eigen::MatrixXd J = Eigen::MatrixXd::Zero(m, columns);
    const double* params[] = {at->x.data(), &at->a, &at->gain};
    for (Eigen::Index i = 0; i < n; ++i) {
      double row[5] = {0, 0, 0, 0, 0};
      double* jac[] = {row, freed.drag ? &row[3] : nullptr, freed.turn_gain ? &row[4] : nullptr};
      if (!residuals[static_cast<std::size_t>(i)]->Evaluate(params, &r[i],
                                                            jacobian ? jac : nullptr)) {
        *at = left;  // a race failed: keep Levenberg-Marquardt's point
        return;
      }
      for (Eigen::Index c = 0; c < columns; ++c) J(i, c) = row[free[static_cast<std::size_t>(c)]];
    }
    if (freed.drag) {
      r[n] = freed.drag->weight * (at->a - freed.drag->mean);
      const auto a_column = std::find(free.begin(), free.end(), 3);
      if (a_column != free.end()) J(n, a_column - free.begin()) = freed.drag->weight;
    }
    cost = 0.5 * r.squaredNorm();
    if (!jacobian) break;
    const Eigen::VectorXd step = J.colPivHouseholderQr().solve(-r);
    bool small = step.allFinite(), last = true;
    for (Eigen::Index c = 0; c < columns && small; ++c) {
      const int p = free[static_cast<std::size_t>(c)];
      const double x = value(p), next = x + step[c];
      small = std::abs(step[c]) <= kGaussNewtonReach * std::max(std::abs(x), 1.0) &&
              next >= bounds[p].lo && next <= bounds[p].hi;
      last = last && std::abs(step[c]) <= kGaussNewtonLast * std::max(std::abs(x), 1.0);
    }
    if (!small) break;
    for (Eigen::Index c = 0; c < columns; ++c) value(free[static_cast<std::size_t>(c)]) += step[c];
    ++at->polish_steps;
    // After a step this small the next would be below rounding: only the
    // cost at the new point is left to evaluate.
    if (last) k = kGaussNewtonSteps - 1;
  }
  if (!(cost <= left.cost + kPolishedCostRise * left.cost + kCostRoundingFloor)) {
    *at = left;
    return;
  }
  at->cost = cost;
}

// With continuation first (a third of the time). If the global solves at
// the end point give another cost, the continuation followed some race's
// lower local optimum on the way (its distance over the first arc can have
// two maxima): the fit resumes from that point with every race on its
// global optimum, and after kResumes such resumes it is redone with global
// solves throughout.
constexpr int kResumes = 3;

Attempt Solve(const std::vector<Record>& records, const std::vector<RaceGeometry>& geometries,
              const Attempt& start, const Freed& freed) {
  Attempt out;
  out.x = start.x;
  out.a = start.a;
  out.gain = start.gain;
  std::vector<std::unique_ptr<AerobicRecordResidual>> residuals;
  for (std::size_t i = 0; i < records.size(); ++i) {
    residuals.push_back(std::make_unique<AerobicRecordResidual>(
        geometries[i], records[i].distance_m, records[i].time_s, freed.turns_model));
  }
  // The problems of the passes borrow the cost functions, which live here.
  std::unique_ptr<DragPriorResidual> prior;
  if (freed.drag) prior = std::make_unique<DragPriorResidual>(*freed.drag);
  for (int pass = 0; pass <= kResumes + 1; ++pass) {
    const bool continuation = pass <= kResumes;
    if (!continuation) {
      out.x = start.x;
      out.a = start.a;
      out.gain = start.gain;
    }
    ceres::Problem::Options problem_options;
    problem_options.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
    ceres::Problem problem(problem_options);
    for (auto& residual : residuals) {
      residual->set_continuation(continuation);
      problem.AddResidualBlock(residual.get(), nullptr, out.x.data(), &out.a, &out.gain);
    }
    problem.SetParameterLowerBound(out.x.data(), 0, kForceRange.lo);
    problem.SetParameterUpperBound(out.x.data(), 0, kForceRange.hi);
    problem.SetParameterLowerBound(out.x.data(), 1, kEnergyRange.lo);
    problem.SetParameterUpperBound(out.x.data(), 1, kEnergyRange.hi);
    problem.SetParameterLowerBound(out.x.data(), 2, kSupplyRange.lo);
    problem.SetParameterUpperBound(out.x.data(), 2, kSupplyRange.hi);
    if (!freed.sigma) problem.SetManifold(out.x.data(), new ceres::SubsetManifold(3, {2}));
    if (freed.drag) {
      problem.AddResidualBlock(prior.get(), nullptr, &out.a);
      problem.SetParameterLowerBound(&out.a, 0, kDragRange.lo);
      problem.SetParameterUpperBound(&out.a, 0, kDragRange.hi);
    } else {
      problem.SetParameterBlockConstant(&out.a);
    }
    if (freed.turn_gain) {
      problem.SetParameterLowerBound(&out.gain, 0, kTurnGainRange.lo);
      problem.SetParameterUpperBound(&out.gain, 0, kTurnGainRange.hi);
    } else {
      problem.SetParameterBlockConstant(&out.gain);
    }
    ceres::Solver::Options solver_options = JointFitOptions();
    StopAtTheCostsRounding stop;
    solver_options.callbacks.push_back(&stop);
    ceres::Solve(solver_options, &problem, &out.summary);
    out.stopped_at_rounding = stop.stopped();
    if (out.summary.IsSolutionUsable()) Polish(residuals, freed, &out);
    if (!continuation || !out.summary.IsSolutionUsable()) break;
    double prior_cost = 0.0;
    if (freed.drag) {
      const double r = freed.drag->weight * (out.a - freed.drag->mean);
      prior_cost = 0.5 * r * r;
    }
    // The cost Ceres reports is that of the races as the continuation solved
    // them when it accepted x; it stands only if the global solves of every
    // race at x give the same cost. (Checking each race at x alone would not
    // do: the continuation's state is that of Ceres' last, possibly rejected,
    // trial point, not of x.)
    double global_cost = prior_cost;
    try {
      for (const auto& r : residuals) {
        const double g = r->GlobalResidual(out.x, out.a, out.gain);
        global_cost += 0.5 * g * g;
      }
    } catch (const std::exception&) {
      pass = kResumes;  // redo with global solves throughout
      continue;
    }
    if (std::abs(global_cost - out.cost) <= kSameCost * out.cost + kSameCostFloor) {
      break;
    }
  }
  return out;
}

// The Jacobian of the residuals at the fit `at`, one row per record, with
// the columns b, E0, sigma, a and the turn gain; `races` holds each record's
// optimum there (SolveRace in its geometry at the fit).
Eigen::MatrixXd Jacobian(const std::vector<Record>& records,
                         const std::vector<RaceGeometry>& geometries, const Attempt& at,
                         bool turns_model, const std::vector<AerobicSolution>& races) {
  Eigen::MatrixXd J(static_cast<Eigen::Index>(records.size()), 5);
  const double* params[] = {at.x.data(), &at.a, &at.gain};
  for (std::size_t i = 0; i < records.size(); ++i) {
    double residual = 0.0, row[3] = {0, 0, 0}, row_a = 0.0, row_gain = 0.0;
    double* jac[] = {row, &row_a, &row_gain};
    AerobicRecordResidual(geometries[i], records[i].distance_m, records[i].time_s, turns_model)
        .EvaluateAt(races[i], params, &residual, jac);
    for (int k = 0; k < 3; ++k) J(static_cast<Eigen::Index>(i), k) = row[k];
    J(static_cast<Eigen::Index>(i), 3) = row_a;
    J(static_cast<Eigen::Index>(i), 4) = row_gain;
  }
  return J;
}

}  // namespace

RaceGeometry RecordGeometry(const AerobicFitOptions& options, const Record& record,
                            const std::string& path) {
  if (!options.turn_gain) return options.geometry;
  const std::optional<double> length = PoolLengthMetres(record.pool);
  if (!length) {
    throw Error(ErrorKind::kRecords, path, record.line,
                "the turns model needs the pool of every record (a pool column with LCM, SCM "
                "or SCY)");
  }
  return TurnsGeometry(*length, *options.turn_gain, options.start);
}

namespace {

// The fit of b, E0 and sigma through the geometry of `options` (the start
// held).
AerobicFitResult FitRecords(const RecordSet& set, const AerobicFitOptions& options) {
  const std::vector<Record>& records = set.records;
  // Distinct distances (sorted; a distance may come once per pool).
  std::size_t distances = records.empty() ? 0 : 1;
  for (std::size_t i = 1; i < records.size(); ++i) {
    if (!SameDistance(records[i - 1].distance_m, records[i].distance_m)) ++distances;
  }
  if (distances < 2) {
    throw Error(ErrorKind::kRecords, set.path, 0,
                "the aerobic model needs records at two distances at least");
  }
  if (options.turn_gain) {
    const std::string reason = OutOfRange(kTurnGainRange, *options.turn_gain, "the turn gain");
    if (!reason.empty()) throw Error(ErrorKind::kUsage, "", 0, reason);
  }
  if (options.drag_prior_sd) {
    const std::string reason =
        OutOfRange(kDragPriorRange, *options.drag_prior_sd, kDragPriorRange.name);
    if (!reason.empty()) throw Error(ErrorKind::kUsage, "", 0, reason);
  }
  if (options.record_sd) {
    if (!options.drag_prior_sd) {
      throw Error(ErrorKind::kUsage, "", 0,
                  "the records' residual scale weighs the drag's prior: "
                  "it goes with a prior on the drag");
    }
    const std::string reason = OutOfRange(kRecordSdRange, *options.record_sd, kRecordSdRange.name);
    if (!reason.empty()) throw Error(ErrorKind::kUsage, "", 0, reason);
  }
  std::vector<RaceGeometry> geometries;
  for (const auto& r : records) geometries.push_back(RecordGeometry(options, r, set.path));
  for (std::size_t i = 0; i < records.size(); ++i) {
    const Record& r = records[i];
    try {
      const FreeSwim f = FreeSwimOf(geometries[i], r.distance_m);
      if (!(r.time_s > f.fixed_time)) {
        throw std::invalid_argument(
            fmt::format("the record's {:.2f} s do not cover the start and the turns ({:.2f} s)",
                        r.time_s, f.fixed_time));
      }
    } catch (const std::invalid_argument& e) {
      throw Error(ErrorKind::kRecords, set.path, r.line, e.what());
    }
  }
  AerobicFitResult out;
  out.ignored_columns = set.ignored_columns;
  const auto [shortest, longest] = std::minmax_element(
      records.begin(), records.end(),
      [](const Record& x, const Record& y) { return x.distance_m < y.distance_m; });

  // Which parameters the records can determine.
  const bool identifies_sigma = distances >= 3 && longest->distance_m >= kSupplyIdentifyingDistance;
  out.sigma_fitted = !options.sigma && identifies_sigma;
  const double sigma_held = options.sigma.value_or(0.0);
  if (!options.sigma && !identifies_sigma) {
    out.warnings.push_back(
        {"sigma-not-identified", "",
         fmt::format("the aerobic supply sigma cannot be told from the anaerobic store without a "
                     "record of {:g} m or more and records at three distances: sigma is held at "
                     "0 (the paper's model); give --sigma to hold it elsewhere",
                     kSupplyIdentifyingDistance)});
  }

  // Starts: b from the shortest record at full thrust; E0 and sigma from the
  // steady energy balance where it can be fitted, and around it.
  const double b0 = SprintForce(options.a, *shortest);
  double E0_start = 100.0, sigma_start = out.sigma_fitted ? 1.0 : sigma_held;
  if (out.sigma_fitted) {
    try {
      const EnergyBalanceFit balance = FitEnergyBalance(records, options.a);
      E0_start = std::clamp(balance.E0, 10.0, 1000.0);
      sigma_start = std::clamp(balance.sigma, 0.0, 10.0);
    } catch (const std::exception&) {
      // keep the defaults
    }
  }
  const bool turns_model = options.turn_gain.has_value();
  const double gain_start = options.turn_gain.value_or(0.0);
  Freed held;
  held.sigma = out.sigma_fitted;
  held.turns_model = turns_model;
  // The starts are independent fits, run as tasks of the caller's threads
  // (all cores from the command line, one inside a fit that is itself one
  // of many run in parallel); the best is taken in the starts' order, so the
  // fit is the same however they ran.
  constexpr double kEnergyScales[] = {1.0, 0.5, 2.0};
  constexpr double kForceScales[] = {1.0, 1.05};
  std::vector<Attempt> attempts(std::size(kEnergyScales) * std::size(kForceScales));
  ParallelForWithin(attempts.size(), [&](std::size_t k) {
    Attempt start;
    start.x = {b0 * kForceScales[k % 2], E0_start * kEnergyScales[k / 2], sigma_start};
    start.a = options.a;
    start.gain = gain_start;
    attempts[k] = Solve(records, geometries, start, held);
  });
  // Starts that end in one minimum end with costs a few 1e-14 of it apart
  // (on the world records, at points 1e-10 of the parameters apart along
  // the records' valley): the first start in order within kSameMinimum of
  // the least cost is taken, so that which of them is reported does not
  // turn on the cost's rounding.
  double least = std::numeric_limits<double>::infinity();
  for (const Attempt& attempt : attempts) {
    if (attempt.summary.IsSolutionUsable()) least = std::min(least, attempt.cost);
  }
  Attempt best;
  bool have = false;
  for (Attempt& attempt : attempts) {
    if (!attempt.summary.IsSolutionUsable()) continue;
    if (attempt.cost <= least + kSameMinimum * least + kCostRoundingFloor) {
      best = std::move(attempt);
      have = true;
      break;
    }
  }
  if (!have) {
    throw Error(ErrorKind::kSolver, set.path, 0,
                "the aerobic fit failed from every start (the first: " +
                    attempts.front().summary.message + ")");
  }
  const int n = static_cast<int>(records.size());
  Freed freed = held;
  if (options.fit_turn_gain) {
    bool any_wall = false;
    for (std::size_t i = 0; i < records.size(); ++i) {
      any_wall = any_wall || TurnCount(geometries[i], records[i].distance_m) > 0;
    }
    if (!any_wall) {
      throw Error(ErrorKind::kRecords, set.path, 0,
                  "fitting the turn gain needs a record with a turn (longer than one length of "
                  "its pool)");
    }
    // The gain from the fit with it held, a still held.
    freed.turn_gain = true;
    out.turn_gain_fitted = true;
    Attempt fitted = Solve(records, geometries, best, freed);
    if (!fitted.summary.IsSolutionUsable()) {
      throw Error(ErrorKind::kSolver, set.path, 0,
                  "the fit of the turn gain failed: " + fitted.summary.message);
    }
    best = std::move(fitted);
  }
  // Parameters fitted with a held: b, E0, and sigma and the gain when freed.
  const int p_held = (out.sigma_fitted ? 3 : 2) + (freed.turn_gain ? 1 : 0);
  if (options.drag_prior_sd) {
    // The drag fitted too, its prior weighed against the records' residual
    // scale of the fit with a held at the prior's mean (empirical Bayes):
    // that scale is what one record's residual is worth.
    if (options.record_sd) {
      out.record_sd = *options.record_sd;
      out.record_sd_given = true;
    } else {
      if (n <= p_held) {
        throw Error(ErrorKind::kRecords, set.path, 0,
                    fmt::format("fitting the drag with a prior needs more records ({}) than the "
                                "parameters fitted with it held ({}): their residual scale "
                                "weighs the prior (or give the records' residual scale)",
                                n, p_held));
      }
      out.record_sd = std::max(std::sqrt(2.0 * best.cost / (n - p_held)), 1e-12);
    }
    freed.drag = DragPrior{options.a, out.record_sd / *options.drag_prior_sd};
    out.drag_fitted = true;
    out.drag_prior_sd = options.drag_prior_sd;
    out.drag_prior_mean = options.a;
    Attempt fitted = Solve(records, geometries, best, freed);
    if (!fitted.summary.IsSolutionUsable()) {
      throw Error(ErrorKind::kSolver, set.path, 0,
                  "the fit of the drag failed: " + fitted.summary.message);
    }
    best = std::move(fitted);
  }
  out.model = {best.a, best.x[0], best.x[1], best.x[2]};
  out.cost = best.cost;
  out.iterations = static_cast<int>(best.summary.iterations.size());
  out.termination = Termination(best);

  if (turns_model && out.turn_gain_fitted) {
    for (RaceGeometry& g : geometries) g.turn_distance = best.gain;
  }
  out.turn_gain = turns_model ? std::optional<double>(best.gain) : std::nullopt;
  out.geometries = geometries;
  // Each record's race at the fit, its residual and the model's time for
  // it, found from that race; as tasks of the caller's threads, an error
  // reported for the first record in the file that has one.
  std::vector<AerobicSolution> races(records.size());
  out.records.resize(records.size());
  ParallelForWithinInOrder(records.size(), [&](std::size_t i) {
    const Record& r = records[i];
    const RaceGeometry& geometry = geometries[i];
    AerobicRecordFit& f = out.records[i];
    f.distance_m = r.distance_m;
    f.time_s = r.time_s;
    f.line = r.line;
    f.label = DistanceLabel(r);
    const AerobicSolution& s = races[i] = SolveRace(out.model, geometry, r.distance_m, r.time_s);
    f.structure = s.structure;
    f.distance_at_time = RaceDistance<double>(geometry, r.distance_m, s, out.model.a, out.model.b,
                                              out.model.E0, out.model.sigma, r.time_s);
    f.residual = (f.distance_at_time - r.distance_m) / r.distance_m;
    try {
      f.predicted_time = RaceMinimumTime(out.model, geometry, r.distance_m, s);
    } catch (const SlowerThanAnySwimmer& e) {
      throw Error(ErrorKind::kInfeasible, set.path, r.line,
                  std::string("the fitted model's race of this record: ") + e.what());
    }
    f.time_error = (f.predicted_time - r.time_s) / r.time_s;
  });
  double sum_sq = 0.0;
  for (const AerobicRecordFit& f : out.records) sum_sq += f.time_error * f.time_error;
  out.rms_time_error = std::sqrt(sum_sq / static_cast<double>(records.size()));

  // Standard errors and correlations from the Jacobian (Gauss-Newton): the
  // columns of the fitted parameters, with the drag's prior as one more row
  // and the records' scale out.record_sd as their noise when a is fitted.
  std::vector<int> fitted{0, 1};
  if (out.sigma_fitted) fitted.push_back(2);
  if (out.drag_fitted) fitted.push_back(3);
  if (out.turn_gain_fitted) fitted.push_back(4);
  const int p = static_cast<int>(fitted.size());
  const Eigen::MatrixXd J = Jacobian(records, geometries, best, turns_model, races);
  Eigen::MatrixXd Js(J.rows() + (out.drag_fitted ? 1 : 0), p);
  Js.setZero();
  int drag_column = -1, gain_column = -1;
  for (int k = 0; k < p; ++k) {
    const int c = fitted[static_cast<std::size_t>(k)];
    Js.col(k).head(J.rows()) = J.col(c);
    if (c == 3) drag_column = k;
    if (c == 4) gain_column = k;
  }
  if (out.drag_fitted) Js(J.rows(), drag_column) = out.record_sd / *out.drag_prior_sd;
  const Eigen::MatrixXd JtJ = Js.transpose() * Js;
  Eigen::FullPivLU<Eigen::MatrixXd> lu(JtJ);
  if ((out.drag_fitted || n > p) && lu.isInvertible()) {
    const double noise = out.drag_fitted ? out.record_sd * out.record_sd : 2.0 * out.cost / (n - p);
    const Eigen::MatrixXd cov = lu.inverse() * noise;
    const auto se_of = [&](int k) { return std::sqrt(std::max(0.0, cov(k, k))); };
    std::array<double, 3> se{0, 0, 0};
    for (int i = 0; i < (out.sigma_fitted ? 3 : 2); ++i) se[static_cast<std::size_t>(i)] = se_of(i);
    out.standard_errors = se;
    if (drag_column >= 0) out.drag_standard_error = se_of(drag_column);
    if (gain_column >= 0) out.turn_gain_standard_error = se_of(gain_column);
    const auto corr = [&](int i, int j) { return cov(i, j) / std::sqrt(cov(i, i) * cov(j, j)); };
    const char* names[] = {"b", "E0", "sigma", "the drag a", "the turn gain"};
    const char* keys[] = {"b", "E0", "sigma", "a", "turn_gain"};
    for (int i = 0; i < p; ++i) {
      for (int j = i + 1; j < p; ++j) {
        const double r = corr(i, j);
        out.pair_correlations.emplace_back(
            fmt::format("{}_{}", keys[fitted[static_cast<std::size_t>(i)]],
                        keys[fitted[static_cast<std::size_t>(j)]]),
            r);
        if (std::abs(r) > 0.995) {
          out.warnings.push_back(
              {"parameters-correlated", "",
               fmt::format("{} and {} are correlated at r = {:.4f}: the records trade one for "
                           "the other, and either alone means little",
                           names[fitted[static_cast<std::size_t>(i)]],
                           names[fitted[static_cast<std::size_t>(j)]], r)});
        }
      }
    }
  } else if (!lu.isInvertible()) {
    out.warnings.push_back({"parameters-not-determined", "",
                            "the records do not determine the fitted parameters (a singular "
                            "Jacobian): the values are one point of a family that fits as well"});
  }
  if (out.turn_gain_fitted) {
    // One pool's walls come at a fixed share of every race (d/L - 1), so
    // there the gain acts almost as a faster swimmer; both pools tell it
    // apart.
    bool lcm = false, short_course = false;
    for (const auto& g : geometries) (g.pool_length > 40.0 ? lcm : short_course) = true;
    if (!(lcm && short_course)) {
      out.warnings.push_back(
          {"turn-gain-one-pool", "",
           "every record is from one pool length: the turns come at the same share of each "
           "race, so the turn gain trades against the swimmer's speed; fit it from records in "
           "both a 50 m and a 25 m (or 25 yd) pool"});
    }
  }
  if (out.drag_fitted) {
    // Identifiability: a posterior hardly narrower than the prior means the
    // records say next to nothing about a, and the fitted value is the
    // prior's.
    if (out.drag_standard_error && *out.drag_standard_error > 0.9 * *options.drag_prior_sd) {
      out.warnings.push_back(
          {"drag-not-identified", "",
           fmt::format("the records hardly inform the drag: its standard error {:.4f} /m is "
                       "{:.0f} % of the prior's {:g} /m, so the fitted a = {:.4f} /m is the "
                       "prior's more than the records'",
                       *out.drag_standard_error,
                       100.0 * *out.drag_standard_error / *options.drag_prior_sd,
                       *options.drag_prior_sd, out.model.a)});
    }
    // A drag the records pull far from the measured one stands in for what
    // the model leaves out, not for the swimmer's drag.
    const double z = (out.model.a - options.a) / *options.drag_prior_sd;
    if (std::abs(z) > 2.0) {
      out.warnings.push_back(
          {"drag-far-from-prior", "",
           fmt::format("the records pull the drag to a = {:.4f} /m, {:.1f} prior standard "
                       "deviations from {:g} /m: the fitted a stands in for what the model "
                       "leaves out (the dive, the turns) more than it measures the swimmer's drag",
                       out.model.a, z, options.a)});
    }
  }
  for (FitWarning& w : SpeedOrderWarnings(set)) out.warnings.push_back(std::move(w));
  if (auto stroke = StrokeWarning(set, options.a)) out.warnings.push_back(*stroke);
  if (auto columns = IgnoredColumnsWarning(set)) out.warnings.push_back(*columns);
  // Where the model has not been validated: races beyond 1500 m, where a
  // constant aerobic supply is an assumption the world records do not test.
  for (const auto& f : out.records) {
    if (f.distance_m > kLongestValidatedRace * (1.0 + 1e-9)) {
      out.warnings.push_back(
          {"record-beyond-1500m", f.label,
           fmt::format("the {} record is longer than the races the model is validated on (50 to "
                       "{:g} m): its constant aerobic supply may not hold there",
                       f.label, kLongestValidatedRace),
           f.line});
    }
  }
  // Where the model cannot follow the records.
  for (const auto& f : out.records) {
    if (std::abs(f.time_error) > 0.05) {
      out.warnings.push_back(
          {"record-misfit", f.label,
           fmt::format("the model misses the {} record by {:+.1f} % ({:.2f} s against {:.2f} s)",
                       f.label, 100.0 * f.time_error, f.predicted_time, f.time_s),
           f.line});
    }
  }
  for (int k = 0; k < 5; ++k) {
    const Range& range = k == 0   ? kForceRange
                         : k == 1 ? kEnergyRange
                         : k == 2 ? kSupplyRange
                         : k == 3 ? kDragRange
                                  : kTurnGainRange;
    if (k == 2 && !out.sigma_fitted) continue;
    if (k == 3 && !out.drag_fitted) continue;
    if (k == 4 && !out.turn_gain_fitted) continue;
    const double v = k == 3 ? best.a : k == 4 ? best.gain : best.x[static_cast<std::size_t>(k)];
    if (v <= range.lo * (1.0 + 1e-9) || v >= range.hi * (1.0 - 1e-9)) {
      out.warnings.push_back({"parameter-on-bound", "",
                              fmt::format("{} = {:g} {} sits on the bound of its valid range: "
                                          "the records push it further than the model allows",
                                          range.name, v, range.unit)});
    }
  }
  return out;
}

// The cumulative split times of a record, the finish included, and the
// distances they fall at: evenly over the race (every 50 m for a split a
// length of a 50 m pool).
struct RecordLaps {
  std::vector<double> at, time;
};
RecordLaps LapsOf(const Record& r) {
  RecordLaps laps;
  laps.time = r.splits_s;
  if (std::abs(laps.time.back() - r.time_s) > 1e-9) laps.time.push_back(r.time_s);
  const double n = static_cast<double>(laps.time.size());
  for (std::size_t i = 0; i < laps.time.size(); ++i) {
    laps.at.push_back(r.distance_m * static_cast<double>(i + 1) / n);
  }
  return laps;
}

// Lap errors (s) of the model's optimal race to r.distance_m through g,
// rescaled to the record's time, against the record's laps. Throws
// std::invalid_argument as SolveRace.
void LapErrors(const AerobicParameters& p, const RaceGeometry& g, const Record& r,
               const RecordLaps& laps, double* errors) {
  const double T = RaceMinimumTime(p, g, r.distance_m);
  const AerobicSolution free = SolveRace(p, g, r.distance_m, T);
  const double scale = r.time_s / T;
  double previous_model = 0.0, previous_real = 0.0;
  for (std::size_t i = 0; i < laps.at.size(); ++i) {
    const double t =
        i + 1 == laps.at.size() ? T : RaceTimeAtDistance(p, g, r.distance_m, free, laps.at[i]);
    errors[i] = (t - previous_model) * scale - (laps.time[i] - previous_real);
    previous_model = t;
    previous_real = laps.time[i];
  }
}

// The lap errors of one record as a function of the start's time, its
// distance and speed held.
struct StartLapResidual {
  AerobicParameters model;
  double pool_length, turn_gain;
  RaceStart start;
  const Record* record;
  RecordLaps laps;
  bool operator()(const double* time, double* residuals) const {
    try {
      const RaceGeometry g =
          TurnsGeometry(pool_length, turn_gain, RaceStart{start.distance, time[0], start.speed});
      LapErrors(model, g, *record, laps, residuals);
      for (std::size_t i = 0; i < laps.at.size(); ++i) {
        if (!std::isfinite(residuals[i])) return false;
      }
      return true;
    } catch (const std::exception&) {
      return false;  // Ceres shortens the step
    }
  }
};

// The free swimming takes over at the start's speed, which full thrust can
// only hold below the terminal speed Ve = sqrt(b/a): a start at or above the
// Ve the records allow pins b at a*speed^2 (the fit cannot go lower).
bool StartPinsTheForce(const AerobicParameters& model, const RaceStart& start) {
  return !(start.speed < TerminalSpeed(model.a, model.b) * (1.0 - 1e-6));
}
FitWarning StartSpeedWarning(const AerobicParameters& model, const RaceStart& start) {
  return {"start-speed-at-terminal-speed", "",
          fmt::format("the start hands over at {:.3f} m/s, at the terminal speed Ve = {:.3f} m/s "
                      "of the fit: b is held where full thrust can just keep that speed, not "
                      "where the records put it; give a lower --start-speed",
                      start.speed, TerminalSpeed(model.a, model.b))};
}

// The start time that best fits the laps of `raced`, the model held. The
// laps fix one combination of the start's time and speed (a slower hand-over
// traded for a shorter dive), so the speed is held and only the time moves.
double FitStartTime(const AerobicParameters& model, double turn_gain,
                    const std::vector<const Record*>& raced, const RaceStart& start,
                    const std::string& path) {
  double time = start.time;
  ceres::Problem problem;
  double first_split = std::numeric_limits<double>::infinity();
  for (const Record* r : raced) {
    auto* functor =
        new StartLapResidual{model, *PoolLengthMetres(r->pool), turn_gain, start, r, LapsOf(*r)};
    const int n = static_cast<int>(functor->laps.at.size());
    first_split = std::min(first_split, functor->laps.time.front());
    problem.AddResidualBlock(
        new ceres::NumericDiffCostFunction<StartLapResidual, ceres::CENTRAL, ceres::DYNAMIC, 1>(
            functor, ceres::TAKE_OWNERSHIP, n),
        nullptr, &time);
  }
  problem.SetParameterLowerBound(&time, 0, kStartTimeRange.lo);
  problem.SetParameterUpperBound(&time, 0, std::min(kStartTimeRange.hi, first_split));
  ceres::Solver::Summary summary;
  ceres::Solve(LeastSquaresOptions(), &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw Error(ErrorKind::kSolver, path, 0, "the fit of the start failed: " + summary.message);
  }
  return time;
}

}  // namespace

RaceStart FirstStartGuess(const RecordSet& set) {
  const Record& shortest = set.records.front();
  return RaceStart{15.0, 15.0 / (shortest.distance_m / shortest.time_s),
                   0.9 * shortest.distance_m / shortest.time_s};
}

AerobicFitResult FitAerobic(const RecordSet& set, const AerobicFitOptions& options) {
  // The turns model swims each record in its own pool; from rest, a pool is
  // a pool.
  RequireOneStrokeAndPool(set, options.turn_gain.has_value());
  if ((options.start || options.fit_start) && !options.turn_gain) {
    throw Error(ErrorKind::kUsage, "", 0, "the start section goes with the turns model");
  }
  if (options.fit_turn_gain && !options.turn_gain) {
    throw Error(ErrorKind::kUsage, "", 0, "fitting the turn gain goes with the turns model");
  }
  if (options.start) {
    for (const auto& [range, v] : {std::pair{kStartTimeRange, options.start->time},
                                   std::pair{kStartSpeedRange, options.start->speed}}) {
      const std::string reason = OutOfRange(range, v, range.name);
      if (!reason.empty()) throw Error(ErrorKind::kUsage, "", 0, reason);
    }
  }
  if (!options.fit_start) {
    AerobicFitResult fit = FitRecords(set, options);
    fit.start = options.start;
    if (fit.start && StartPinsTheForce(fit.model, *fit.start)) {
      fit.warnings.push_back(StartSpeedWarning(fit.model, *fit.start));
    }
    return fit;
  }
  std::vector<const Record*> raced;
  int independent_laps = 0;
  for (const auto& r : set.records) {
    if (r.splits_s.empty()) continue;
    // The splits must fall at the walls of the record's pool (as official
    // splits do), and the start must end before the first.
    const RecordLaps laps = LapsOf(r);
    const double L = RecordGeometry(options, r, set.path).pool_length;
    for (double at : laps.at) {
      if (std::abs(at / L - std::round(at / L)) > 1e-9) {
        const bool finish_added = laps.at.size() > r.splits_s.size();
        throw Error(
            ErrorKind::kRecords, set.path, r.line,
            fmt::format("{} splits{} do not fall at the walls of the {:g} m race in a "
                        "{:g} m pool",
                        laps.at.size(),
                        finish_added ? fmt::format(" (the last, {:.2f} s, is not the final time "
                                                   "{:.2f} s, so the finish is one more)",
                                                   r.splits_s.back(), r.time_s)
                                     : std::string(),
                        r.distance_m, L));
      }
    }
    if (!(laps.at.front() > RaceStart{}.distance)) {
      throw Error(ErrorKind::kRecords, set.path, r.line,
                  fmt::format("the first split, at {:g} m, falls inside the start section",
                              laps.at.front()));
    }
    raced.push_back(&r);
    independent_laps += static_cast<int>(laps.at.size()) - 1;  // rescaled: they sum to zero
  }
  if (independent_laps < 2) {
    throw Error(ErrorKind::kRecords, set.path, 0,
                "fitting the start needs records with splits (a splits column), three laps in "
                "all at least");
  }
  RaceStart start = options.start.value_or(FirstStartGuess(set));
  AerobicFitOptions held = options;
  AerobicFitResult fit;
  constexpr int kMaxRounds = 30;
  // A dive too fast for the records lowers b with it, until the held speed
  // is out of the model's reach (V0 < Ve) or the laps cannot be evaluated:
  // begin again from a dive a quarter slower, at most three times.
  constexpr int kMaxSlowerStarts = 3;
  int slower = 0;
  const auto slow_down = [&] {
    if (++slower > kMaxSlowerStarts || start.time * 1.25 > kStartTimeRange.hi) return false;
    start.time *= 1.25;
    return true;
  };
  for (int round = 1; round <= kMaxRounds; ++round) {
    held.start = start;
    fit = FitRecords(set, held);
    // A fitted turn gain goes on from where this round left it.
    if (options.fit_turn_gain) held.turn_gain = fit.turn_gain;
    if (StartPinsTheForce(fit.model, start)) {
      if (slow_down()) continue;
      throw Error(ErrorKind::kUsage, "", 0,
                  fmt::format("the start speed {:.3f} m/s is not below the terminal speed the "
                              "records allow (Ve = {:.3f} m/s): the model cannot swim on from "
                              "it; give a lower --start-speed",
                              start.speed, TerminalSpeed(fit.model.a, fit.model.b)));
    }
    double time = 0.0;
    try {
      time = FitStartTime(fit.model, *fit.turn_gain, raced, start, set.path);
    } catch (const Error&) {
      if (slow_down()) continue;
      throw;
    }
    const bool settled = std::abs(time - start.time) < 1e-5;
    start.time = time;
    fit.start_rounds = round;
    if (settled || round == kMaxRounds) {
      held.start = start;
      const int rounds = fit.start_rounds;
      fit = FitRecords(set, held);
      fit.start_rounds = rounds;
      if (options.fit_turn_gain) held.turn_gain = fit.turn_gain;
      // The laps at the final start and model.
      double sum = 0.0;
      int laps = 0;
      for (const Record* r : raced) {
        const RecordLaps l = LapsOf(*r);
        std::vector<double> e(l.at.size());
        LapErrors(fit.model, RecordGeometry(held, *r, set.path), *r, l, e.data());
        for (double v : e) sum += v * v;
        laps += static_cast<int>(e.size());
      }
      fit.split_laps = laps;
      fit.split_rms = std::sqrt(sum / laps);
      if (!settled) {
        fit.warnings.push_back({"start-not-settled", "",
                                fmt::format("the alternating fit of the start had not settled "
                                            "after {} rounds",
                                            kMaxRounds)});
      }
      break;
    }
  }
  fit.start = start;
  fit.start_fitted = true;
  return fit;
}

}  // namespace swimfit
