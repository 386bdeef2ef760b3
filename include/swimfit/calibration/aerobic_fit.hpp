// The joint calibration of the aerobic model (control/aerobic.hpp): b, E0
// and sigma at once, by Ceres least squares over every record from 50 m to
// 1500 m, a fixed (or fitted with a prior, drag_prior_sd).
//
// Each record (d, T) gives the relative distance residual of the paper's
// stage 2, (D*(T) - d)/d, where D* is the optimum of {1,uc,B} (or its
// degenerate forms) at T. The inner optimum is solved in doubles and
// re-evaluated with Jets (AerobicOptimalDistance): exact derivatives in b,
// E0 and sigma by the envelope theorem, as in the paper's pipeline.
//
// Identifiability. A record set identifies sigma only when it holds a race
// long enough for the supply to matter against the store: 50-200 m alone
// leaves sigma and E0 traded against each other (the fit can swap E0 for
// sigma*T at almost no cost). Without a record of at least
// kSupplyIdentifyingDistance metres, or with fewer than three distinct
// distances, sigma is not fitted: it is held at the value given (0 by
// default, the paper's model) and the result carries the warning
// "sigma-not-identified". After the fit the correlation of the estimates
// is checked too ("parameters-correlated" beyond |r| = 0.995).
#ifndef SWIMFIT_CALIBRATION_AEROBIC_FIT_HPP_
#define SWIMFIT_CALIBRATION_AEROBIC_FIT_HPP_

#include <array>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "swimfit/calibration/fit_warning.hpp"
#include "swimfit/control/aerobic.hpp"
#include "swimfit/control/race.hpp"
#include "swimfit/io/records.hpp"

namespace swimfit {

// The shortest race that lets a fit tell the aerobic supply from the store.
inline constexpr double kSupplyIdentifyingDistance = 400.0;
// The longest race the model is validated on (the world records, 50-1500 m):
// a longer record gets the warning "record-beyond-1500m".
inline constexpr double kLongestValidatedRace = 1500.0;

struct AerobicFitOptions {
  double a = 0.32;  // drag coefficient (1/m): held, or the prior's mean
  // Fit a too, with a Gaussian prior of mean `a` and this standard
  // deviation (1/m). The prior is weighed against the records' residual
  // scale: record_sd when given (how far, as a fraction of the distance, the
  // records are trusted), else that of the fit with a held at its mean,
  // sqrt(2*cost/(n - p)) (an empirical-Bayes plug-in, which needs n > p).
  // The records' residuals and the prior's (a - mean)/sd then count in the
  // same units. With the plug-in the misfit is the noise, so the records
  // can pull a only so far: for residuals linear in a, at most
  // sqrt(n - p)/2 prior deviations (0.87 for six records and three
  // parameters), whatever the truth. A record_sd lets them go further.
  std::optional<double> drag_prior_sd;
  std::optional<double> record_sd;
  // Hold sigma at this value (W/kg) instead of fitting it. Without it sigma
  // is fitted when the records identify it, else held at 0.
  std::optional<double> sigma;
  // The start and the turns (control/race.hpp) of every record; the default
  // is the model's race from rest in one straight length.
  RaceGeometry geometry;
  // The turns model instead ("aerobic-turns"): each record's pool (LCM, SCM,
  // SCY) sets its walls, and each wall gains this many metres
  // (TurnsGeometry). A record without a pool is then an error.
  std::optional<double> turn_gain;
  // With the turns model: the start section (the dive to 15 m), given, or
  // with fit_start fitted to the splits of the records that have them.
  std::optional<RaceStart> start;
  bool fit_start = false;
  // With the turns model: fit the turn gain too (turn_gain is its start),
  // by least squares with the other parameters. Its derivative is exact:
  // each wall adds the gain to the race's distance.
  bool fit_turn_gain = false;
};

// The geometry of one record's race under `options`. Throws
// Error(kRecords, path, line) for the turns model and a record without a pool.
RaceGeometry RecordGeometry(const AerobicFitOptions& options, const Record& record,
                            const std::string& path);

struct AerobicRecordFit {
  double distance_m = 0.0;
  double time_s = 0.0;
  int line = 0;                   // in the record file
  std::string label;              // "100 m", "50 yd": DistanceLabel of the record
  std::string structure;          // of the optimum at time_s
  double distance_at_time = 0.0;  // D*(time_s) (m)
  double residual = 0.0;          // (D* - d)/d
  double predicted_time = 0.0;    // T*(d) (s)
  double time_error = 0.0;        // (T* - time)/time
};

struct AerobicFitResult {
  AerobicParameters model;
  std::optional<double> turn_gain;  // m per wall: the turns model (given or fitted)
  bool turn_gain_fitted = false;
  std::optional<double> turn_gain_standard_error;
  std::optional<RaceStart> start;  // the start section, given or fitted
  bool start_fitted = false;
  // With fit_start: the laps of the records' splits, their RMS error (s)
  // after the model's optimal race is rescaled to the record's time, and
  // the rounds of the alternating fit.
  int split_laps = 0;
  double split_rms = 0.0;
  int start_rounds = 0;
  std::vector<RaceGeometry> geometries;  // of each record, in file order
  bool sigma_fitted = false;
  // With drag_prior_sd: a was fitted (model.a), with that prior, weighed by
  // the records' residual scale record_sd (given, or the plug-in's:
  // record_sd_given says which); its standard error from the posterior's
  // curvature at that scale.
  bool drag_fitted = false;
  std::optional<double> drag_prior_sd;
  double drag_prior_mean = 0.0;
  double record_sd = 0.0;
  bool record_sd_given = false;
  std::optional<double> drag_standard_error;
  std::vector<AerobicRecordFit> records;     // in file order
  std::vector<std::string> ignored_columns;  // of the record file (RecordSet)
  double cost = 0.0;            // 1/2 sum of squared residuals (with the drag's prior, when fitted)
  double rms_time_error = 0.0;  // over the records
  int iterations = 0;
  std::string termination;  // Ceres' message
  // Standard errors of (b, E0, sigma) from sigma_r^2 (J^T J)^-1, with
  // sigma_r^2 = 2*cost/(n - p): only when n > p (0 for a fixed sigma). With
  // the drag fitted, J has its column and the prior's row, and sigma_r is
  // record_sd.
  std::optional<std::array<double, 3>> standard_errors;
  // The correlation of every fitted pair, named by the JSON's keys: the two
  // names in the order b, E0, sigma, a, turn_gain ("b_E0", "b_sigma", ...,
  // "a_turn_gain"), the pairs by their first name, then their second; empty
  // when there are no standard errors.
  std::vector<std::pair<std::string, double>> pair_correlations;
  std::vector<FitWarning> warnings;
};

// The start the fit of the start begins from (`fit_start` without a given
// start): 15 m at the shortest record's mean speed, the free swimming from
// nine tenths of it. `records` must not be empty.
RaceStart FirstStartGuess(const RecordSet& records);

// Fits the model to `records` (one set; a distance may come once per pool).
// Throws Error(kRecords, path) for records at fewer than two distances,
// kSolver when Ceres fails.
//
// With fit_start the start section is fitted too, by alternating two least-
// squares problems until the start time moves less than 10 microseconds:
// b, E0 and sigma to the records through the current start, then the
// start's time and speed (at 15 m) to the lap times of every record with
// splits, the model held, its optimal race rescaled to the record's time so
// that the laps measure the race's shape and the records its level. It
// needs records with splits at the walls of their pools (Error(kRecords)
// otherwise), and a start speed below the terminal speed the records allow
// (Error(kUsage) otherwise). A given start at that speed gets the warning
// "start-speed-at-terminal-speed".
AerobicFitResult FitAerobic(const RecordSet& records, const AerobicFitOptions& options = {});

}  // namespace swimfit

#endif  // SWIMFIT_CALIBRATION_AEROBIC_FIT_HPP_
