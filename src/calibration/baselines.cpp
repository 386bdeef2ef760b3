#include "swimfit/calibration/baselines.hpp"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "swimfit/calibration/residuals.hpp"
#include "swimfit/core/error.hpp"

namespace swimfit {
namespace {

void RequireDistinctDistances(const std::vector<Record>& records, std::size_t at_least,
                              const char* rule) {
  std::vector<double> d;
  for (const auto& r : records) d.push_back(r.distance_m);
  std::sort(d.begin(), d.end());
  d.erase(std::unique(d.begin(), d.end()), d.end());
  if (d.size() < at_least) {
    throw std::invalid_argument(std::string(rule) + " needs records at " +
                                std::to_string(at_least) + " distinct distances, not " +
                                std::to_string(d.size()));
  }
}

// Least squares y = p0 + p1*x.
Eigen::Vector2d FitLine(const std::vector<double>& x, const std::vector<double>& y) {
  Eigen::MatrixXd A(static_cast<Eigen::Index>(x.size()), 2);
  Eigen::VectorXd b(static_cast<Eigen::Index>(x.size()));
  for (std::size_t i = 0; i < x.size(); ++i) {
    const auto row = static_cast<Eigen::Index>(i);
    A(row, 0) = 1.0;
    A(row, 1) = x[i];
    b(row) = y[i];
  }
  return A.colPivHouseholderQr().solve(b);
}

// (T(d) - t)/t of the energy balance, parameters (sigma, E0, t0).
struct EnergyBalanceResidual {
  double a, d, t;
  template <typename T>
  bool operator()(const T* const sigma, const T* const E0, const T* const t0, T* r) const {
    const T v = SteadyCruiseSpeed(a, sigma[0], E0[0], d);
    r[0] = (t0[0] + d / v - t) / t;
    return true;
  }
};

}  // namespace

double RiegelFit::Predict(double distance_m) const { return c * std::pow(distance_m, k); }

double CriticalSpeedFit::Predict(double distance_m) const {
  return (distance_m - d_prime) / critical_speed;
}

double EnergyBalanceFit::CruiseSpeed(double distance_m) const {
  return SteadyCruiseSpeed(a, sigma, E0, distance_m);
}

double EnergyBalanceFit::Predict(double distance_m) const {
  return t0 + distance_m / CruiseSpeed(distance_m);
}

RiegelFit FitRiegel(const std::vector<Record>& records) {
  RequireDistinctDistances(records, 2, "Riegel's power law");
  std::vector<double> x, y;
  for (const auto& r : records) {
    x.push_back(std::log(r.distance_m));
    y.push_back(std::log(r.time_s));
  }
  const Eigen::Vector2d p = FitLine(x, y);
  return RiegelFit{std::exp(p(0)), p(1)};
}

CriticalSpeedFit FitCriticalSpeed(const std::vector<Record>& records) {
  RequireDistinctDistances(records, 2, "the critical-speed line");
  std::vector<double> t, d;
  for (const auto& r : records) {
    t.push_back(r.time_s);
    d.push_back(r.distance_m);
  }
  const Eigen::Vector2d p = FitLine(t, d);  // D = D' + CS*T
  return CriticalSpeedFit{p(1), p(0)};
}

EnergyBalanceFit FitEnergyBalance(const std::vector<Record>& records, double a) {
  RequireDistinctDistances(records, 3, "the energy balance");
  // Start: sigma from the longest race swum at its mean speed, no store.
  const Record& longest = *std::max_element(
      records.begin(), records.end(),
      [](const Record& x, const Record& y) { return x.distance_m < y.distance_m; });
  const double v = longest.distance_m / longest.time_s;
  double sigma = a * v * v * v, E0 = 100.0, t0 = 0.0;
  ceres::Problem problem;
  for (const auto& r : records) {
    problem.AddResidualBlock(new ceres::AutoDiffCostFunction<EnergyBalanceResidual, 1, 1, 1, 1>(
                                 new EnergyBalanceResidual{a, r.distance_m, r.time_s}),
                             nullptr, &sigma, &E0, &t0);
  }
  problem.SetParameterLowerBound(&sigma, 0, 0.0);
  problem.SetParameterLowerBound(&E0, 0, 0.0);
  ceres::Solver::Summary summary;
  ceres::Solve(LeastSquaresOptions(), &problem, &summary);
  if (!summary.IsSolutionUsable()) {
    throw Error(ErrorKind::kSolver, "", 0, "the energy-balance fit failed: " + summary.message);
  }
  return EnergyBalanceFit{a, sigma, E0, t0};
}

}  // namespace swimfit
