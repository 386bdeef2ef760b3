// The optimal-control layer (include/swimfit/control/optimal.hpp) against
// checks that do not share its search:
//  * a dense brute-force search over the switch fractions of every candidate
//    (the independent proof that each candidate's optimum is its true
//    constrained optimum);
//  * the Pontryagin facts for {1,uc,0}, solved again here from scratch in
//    long double (one scalar equation in Vc, bisection);
//  * critical time, collapses of the richer candidates into {1,uc,0}, the
//    inverse problem (minimum time) and long-race numerics.
#include <ceres/jet.h>
#include <glog/logging.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "swimfit/control/optimal.hpp"
#include "swimfit/control/structure.hpp"
#include "swimfit/control/trajectory.hpp"
#include "swimfit/model/arcs.hpp"

namespace swimfit {
namespace test_optimal {
namespace {

// b fitted to the 50 m record (full thrust covers 50 m in 21.98 s at a = 0.32).
constexpr double kPaperB = 1.8024826393679267;
const ModelParameters kPaper{0.32, kPaperB, 176.0};
const ModelParameters kSecond{0.32, 1.5, 120.0};
const ModelParameters kThird{0.4, 2.2, 250.0};

Structure S(const char* text) { return Structure::Parse(text); }

double Evaluate(const Structure& structure, const std::vector<double>& s, const ModelParameters& p,
                double tf) {
  return EvaluateStructure<double>(structure, s.data(), p.a, p.b, p.E0, tf);
}

// ---------------------------------------------------------------------------
// Brute force
// ---------------------------------------------------------------------------

// Zoom search around x: the best point of an n^k grid of half-width r
// centred on x (clamped to the box, so faces are reached exactly) becomes the
// new centre; the grid shrinks when the centre is already the best. Tracks
// narrow ridges and kinks (the optima of these problems are both) without
// derivatives.
double ZoomSearch(const Structure& structure, const ModelParameters& p, double tf,
                  std::vector<double> x, double fx, double r) {
  const std::size_t k = x.size();
  const int n = k == 1 ? 21 : k == 2 ? 9 : 5;
  std::size_t total = 1;
  for (std::size_t i = 0; i < k; ++i) total *= static_cast<std::size_t>(n);
  std::vector<double> y(k);
  for (int level = 0; level < 400 && r > 1e-12; ++level) {
    std::vector<double> best = x;
    double f_best = fx;
    for (std::size_t index = 0; index < total; ++index) {
      std::size_t rest = index;
      for (std::size_t i = 0; i < k; ++i) {
        const double offset = 2.0 * static_cast<double>(rest % n) / (n - 1) - 1.0;
        y[i] = std::clamp(x[i] + r * offset, 0.0, 1.0);
        rest /= n;
      }
      const double fy = Evaluate(structure, y, p, tf);
      if (fy > f_best) {
        f_best = fy;
        best = y;
      }
    }
    if (f_best > fx) {
      x = best;
      fx = f_best;
    } else {
      r *= 0.5;
    }
  }
  return fx;
}

// (1+1) random search with step-size adaptation; coordinates are clamped to
// the box and sometimes snapped onto its faces, where collapsed optima live.
double RandomSearch(const Structure& structure, const ModelParameters& p, double tf,
                    std::vector<double> x, double fx, double max_radius, std::mt19937_64& rng) {
  const std::size_t k = x.size();
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  std::uniform_int_distribution<std::size_t> pick(0, k - 1);
  auto perturb = [&](double xi, double radius, double snap) {
    const double u = unit(rng);
    if (u < 0.5 * snap) return 0.0;
    if (u < snap) return 1.0;
    return std::clamp(xi + radius * (2.0 * unit(rng) - 1.0), 0.0, 1.0);
  };
  double radius = max_radius;
  const int iterations = k == 1 ? 2000 : 6000;
  for (int it = 0; it < iterations; ++it) {
    std::vector<double> y = x;
    if (k == 1 || unit(rng) < 0.5) {
      const std::size_t i = pick(rng);  // one coordinate: moves along faces
      y[i] = perturb(x[i], radius, 0.1);
    } else {
      for (std::size_t i = 0; i < k; ++i) y[i] = perturb(x[i], radius, 0.05);
    }
    const double fy = Evaluate(structure, y, p, tf);
    if (fy > fx) {
      x = y;
      fx = fy;
      radius = std::min(max_radius, radius * 2.0);
    } else {
      radius = std::max(1e-13, radius * 0.99);
    }
  }
  return fx;
}

// Nelder-Mead on the fractions clamped to the box: the simplex stretches
// along the narrow curved ridges these problems have (a glide of a few ms at
// the start traded against a slightly later end of full thrust).
double NelderMead(const Structure& structure, const ModelParameters& p, double tf,
                  std::vector<double>* x0, double step, int max_evals) {
  const std::size_t k = x0->size();
  auto f = [&](const std::vector<double>& x) {
    std::vector<double> y(k);
    for (std::size_t i = 0; i < k; ++i) y[i] = std::clamp(x[i], 0.0, 1.0);
    return Evaluate(structure, y, p, tf);
  };
  std::vector<std::vector<double>> x(k + 1, *x0);
  for (std::size_t i = 0; i < k; ++i) x[i + 1][i] += (*x0)[i] + step > 1.0 ? -step : step;
  std::vector<double> fx(k + 1);
  for (std::size_t i = 0; i <= k; ++i) fx[i] = f(x[i]);
  int evals = static_cast<int>(k + 1);
  std::vector<std::size_t> order(k + 1);
  auto along = [&](const std::vector<double>& c, const std::vector<double>& w, double t) {
    std::vector<double> y(k);
    for (std::size_t i = 0; i < k; ++i) y[i] = c[i] + t * (w[i] - c[i]);
    return y;
  };
  while (evals < max_evals) {
    for (std::size_t i = 0; i <= k; ++i) order[i] = i;
    std::sort(order.begin(), order.end(),
              [&](std::size_t i, std::size_t j) { return fx[i] > fx[j]; });
    const std::size_t b = order.front(), w = order.back(), sw = order[k - 1];
    double size = 0.0;
    for (std::size_t i = 0; i <= k; ++i) {
      for (std::size_t j = 0; j < k; ++j) size = std::max(size, std::fabs(x[i][j] - x[b][j]));
    }
    if (size < 1e-14) break;
    std::vector<double> c(k, 0.0);
    for (std::size_t i = 0; i <= k; ++i) {
      if (i == w) continue;
      for (std::size_t j = 0; j < k; ++j) c[j] += x[i][j] / static_cast<double>(k);
    }
    const std::vector<double> xr = along(c, x[w], -1.0);
    const double fr = f(xr);
    ++evals;
    if (fr > fx[b]) {
      const std::vector<double> xe = along(c, x[w], -2.0);
      const double fe = f(xe);
      ++evals;
      if (fe > fr) {
        x[w] = xe;
        fx[w] = fe;
      } else {
        x[w] = xr;
        fx[w] = fr;
      }
    } else if (fr > fx[sw]) {
      x[w] = xr;
      fx[w] = fr;
    } else {
      const std::vector<double> xc = fr > fx[w] ? along(c, xr, 0.5) : along(c, x[w], 0.5);
      const double fc = f(xc);
      ++evals;
      if (fc > std::max(fr, fx[w])) {
        x[w] = xc;
        fx[w] = fc;
      } else {
        for (std::size_t i = 0; i <= k; ++i) {
          if (i == b) continue;
          x[i] = along(x[b], x[i], 0.5);
          fx[i] = f(x[i]);
          ++evals;
        }
      }
    }
  }
  const auto b = static_cast<std::size_t>(std::max_element(fx.begin(), fx.end()) - fx.begin());
  for (std::size_t i = 0; i < k; ++i) (*x0)[i] = std::clamp(x[b][i], 0.0, 1.0);
  return fx[b];
}

// Brute force over the free fractions of `structure`: a uniform grid over
// [0, 1]^k (endpoints included), then a zoom search, a random search (fixed
// seed: deterministic) and Nelder-Mead from each of the best grid points.
// Shares nothing with SolveCandidate but EvaluateStructure.
double BruteForce(const Structure& structure, const ModelParameters& p, double tf) {
  const std::size_t k = structure.free_arcs();
  if (k == 0) return Evaluate(structure, {}, p, tf);
  const int g = k == 1 ? 401 : k == 2 ? 61 : k == 3 ? 26 : 13;
  std::size_t total = 1;
  for (std::size_t i = 0; i < k; ++i) total *= static_cast<std::size_t>(g);
  constexpr std::size_t kKeep = 12;
  std::vector<std::pair<double, std::vector<double>>> best;
  std::vector<double> s(k);
  for (std::size_t index = 0; index < total; ++index) {
    std::size_t rest = index;
    for (std::size_t i = 0; i < k; ++i) {
      s[i] = static_cast<double>(rest % g) / (g - 1);
      rest /= g;
    }
    const double d = Evaluate(structure, s, p, tf);
    if (best.size() < kKeep || d > best.back().first) {
      best.emplace_back(d, s);
      std::sort(best.begin(), best.end(),
                [](const auto& x, const auto& y) { return x.first > y.first; });
      if (best.size() > kKeep) best.pop_back();
    }
  }
  std::mt19937_64 rng(20060101);
  double overall = best.front().first;
  const double spacing = 1.0 / (g - 1);
  for (const auto& [d0, s0] : best) {
    overall = std::max(overall, ZoomSearch(structure, p, tf, s0, d0, 2.0 * spacing));
    overall = std::max(overall, RandomSearch(structure, p, tf, s0, d0, 2.0 * spacing, rng));
    // Nelder-Mead restarts with shrinking simplices.
    std::vector<double> x = s0;
    for (double step : {2.0 * spacing, 1e-3, 1e-4, 1e-5, 1e-6, 1e-4, 1e-6}) {
      const int evals = 600 * static_cast<int>(k);
      overall = std::max(overall, NelderMead(structure, p, tf, &x, step, evals));
    }
  }
  return overall;
}

void CheckAgainstBruteForce(const ModelParameters& p, double tf) {
  for (const Structure& structure : PaperCandidates()) {
    SCOPED_TRACE(structure.ToPaperString() + " at b = " + std::to_string(p.b) +
                 ", E0 = " + std::to_string(p.E0) + ", tf = " + std::to_string(tf));
    const CandidateSolution sol = SolveCandidate(structure, p, tf);
    const double brute = BruteForce(structure, p, tf);
    ASSERT_TRUE(std::isfinite(sol.distance));
    // The solver's optimum is no worse than anything the brute force found...
    EXPECT_GE(sol.distance, brute - 1e-7);
    // ...and the brute force is dense enough to get close to it.
    EXPECT_LE(sol.distance, brute + 1e-3);
    // The solver's fractions do give its distance, inside the box.
    ASSERT_EQ(sol.fractions.size(), structure.free_arcs());
    for (double f : sol.fractions) {
      EXPECT_GE(f, 0.0);
      EXPECT_LE(f, 1.0);
    }
    EXPECT_DOUBLE_EQ(Evaluate(structure, sol.fractions, p, tf), sol.distance);
    EXPECT_GE(sol.energy_left, -1e-9);
  }
}

TEST(OptimalBruteForce, PaperAt100mRecord) { CheckAgainstBruteForce(kPaper, 48.30); }
TEST(OptimalBruteForce, PaperAt200mRecord) { CheckAgainstBruteForce(kPaper, 105.35); }
TEST(OptimalBruteForce, PaperJustAboveCriticalTime) {
  CheckAgainstBruteForce(kPaper, CriticalTime(kPaper) + 0.4);
}
TEST(OptimalBruteForce, PaperBelowCriticalTime) { CheckAgainstBruteForce(kPaper, 30.0); }
TEST(OptimalBruteForce, SecondParametersShort) { CheckAgainstBruteForce(kSecond, 60.0); }
TEST(OptimalBruteForce, SecondParametersLong) { CheckAgainstBruteForce(kSecond, 150.0); }

// ---------------------------------------------------------------------------
// Pontryagin for {1,uc,0}
// ---------------------------------------------------------------------------

// The {1,uc,0} plan from Pontryagin's conditions, solved independently in
// long double: full thrust from rest to Vc (t1 = atanh(Vc/Ve)/k, distance
// -ln(1 - (Vc/Ve)^2)/(2a)), cruise to t2 = tf - 1/(2 a Vc), and the energy
// balance b*D1 + a Vc^3 (t2 - t1) = E0, which fixes Vc (bisection).
struct ReferencePlan {
  long double vc, t1, t2, distance;
};
ReferencePlan PontryaginPlan(const ModelParameters& p, double tf) {
  const long double a = p.a, b = p.b, ve = std::sqrt(b / a), k = std::sqrt(a * b);
  auto plan = [&](long double vc) {
    const long double z = vc / ve;
    ReferencePlan out;
    out.vc = vc;
    out.t1 = std::atanh(z) / k;
    out.t2 = tf - 1.0L / (2.0L * a * vc);
    const long double d1 = -std::log1p(-z * z) / (2.0L * a);
    out.distance = d1 + vc * (out.t2 - out.t1) + std::log(1.5L) / a;
    return std::pair(out, b * d1 + a * vc * vc * vc * (out.t2 - out.t1) - p.E0);
  };
  long double lo = 1e-3L * ve, hi = ve * (1.0L - 1e-15L);
  EXPECT_LT(plan(lo).second, 0.0L);
  EXPECT_GT(plan(hi).second, 0.0L);
  for (int i = 0; i < 200; ++i) {
    const long double mid = 0.5L * (lo + hi);
    (plan(mid).second < 0.0L ? lo : hi) = mid;
  }
  return plan(0.5L * (lo + hi)).first;
}

void CheckPontryagin(const ModelParameters& p, double tf) {
  SCOPED_TRACE("b = " + std::to_string(p.b) + ", E0 = " + std::to_string(p.E0) +
               ", tf = " + std::to_string(tf));
  const Structure cg = S("1,uc,0");
  const CandidateSolution sol = SolveCandidate(cg, p, tf);
  ASSERT_EQ(sol.effective, cg);
  ASSERT_EQ(sol.arcs.size(), 3u);
  const auto& full = sol.arcs[0];
  const auto& cruise_arc = sol.arcs[1];
  const auto& glide_arc = sol.arcs[2];
  const double vc = sol.CruiseSpeed();
  ASSERT_GT(vc, 0.0);
  // Full thrust ends when V reaches Vc, and the cruise holds Vc.
  EXPECT_NEAR(full.V_end, vc, 1e-14 * vc);
  EXPECT_NEAR(cruise_arc.V_end, vc, 1e-14 * vc);
  EXPECT_NEAR(full.t_end, FullThrustDurationToSpeed(p.a, p.b, 0.0, vc), 1e-10);
  EXPECT_NEAR(sol.CruiseForce(), p.a * vc * vc / p.b, 1e-14);
  // The glide lasts 1/(2 a Vc) and ends at 2 Vc / 3.
  EXPECT_NEAR(glide_arc.t_end - glide_arc.t_start, 1.0 / (2.0 * p.a * vc), 1e-9);
  EXPECT_NEAR(glide_arc.t_end, tf, 1e-12 * tf);
  EXPECT_NEAR(glide_arc.V_end, 2.0 * vc / 3.0, 1e-9);
  EXPECT_NEAR(glide_arc.D_end - glide_arc.D_start, std::log(1.5) / p.a, 1e-8);
  // The energy is gone when the glide starts: E(t2) = 0.
  EXPECT_NEAR(cruise_arc.E_end, 0.0, 1e-10 * p.E0);
  EXPECT_NEAR(sol.energy_left, 0.0, 1e-10 * p.E0);
  // The plan matches the independent long-double solve.
  const ReferencePlan ref = PontryaginPlan(p, tf);
  EXPECT_NEAR(vc, static_cast<double>(ref.vc), 1e-11);
  EXPECT_NEAR(full.t_end, static_cast<double>(ref.t1), 1e-9);
  EXPECT_NEAR(cruise_arc.t_end, static_cast<double>(ref.t2), 1e-9);
  EXPECT_NEAR(sol.distance, static_cast<double>(ref.distance), 1e-9);
  const std::vector<double> switches = sol.SwitchTimes();
  ASSERT_EQ(switches.size(), 2u);
  EXPECT_NEAR(switches[0], static_cast<double>(ref.t1), 1e-9);
  EXPECT_NEAR(switches[1], static_cast<double>(ref.t2), 1e-9);

  // Sensitivities: finite differences of the solved optimum...
  ModelParameters up = p, down = p;
  const double h_e = 1e-3 * p.E0;
  up.E0 += h_e;
  down.E0 -= h_e;
  const double dd_de0 =
      (SolveCandidate(cg, up, tf).distance - SolveCandidate(cg, down, tf).distance) / (2 * h_e);
  const double beta = 1.0 / (3.0 * p.a * vc * vc);
  EXPECT_NEAR(dd_de0, beta, 1e-5 * beta);
  const double h_t = 1e-3 * tf;
  const double dd_dtf =
      (SolveCandidate(cg, p, tf + h_t).distance - SolveCandidate(cg, p, tf - h_t).distance) /
      (2 * h_t);
  EXPECT_NEAR(dd_dtf, 2.0 * vc / 3.0, 1e-5 * vc);
  ModelParameters bu = p, bd = p;
  const double h_b = 1e-4 * p.b;
  bu.b += h_b;
  bd.b -= h_b;
  const double dd_db =
      (SolveCandidate(cg, bu, tf).distance - SolveCandidate(cg, bd, tf).distance) / (2 * h_b);
  // ...and the envelope-theorem Jets at the optimal fractions.
  using Jet3 = ceres::Jet<double, 3>;
  const Jet3 d = OptimalDistance(sol, p.a, Jet3(p.b, 0), Jet3(p.E0, 1), Jet3(tf, 2));
  EXPECT_NEAR(d.a, sol.distance, 1e-12 * sol.distance);
  EXPECT_NEAR(d.v[1], beta, 1e-8 * beta);
  EXPECT_NEAR(d.v[1], dd_de0, 1e-5 * beta);
  EXPECT_NEAR(d.v[2], 2.0 * vc / 3.0, 1e-9 * vc);
  EXPECT_NEAR(d.v[0], dd_db, 1e-5 * std::fabs(dd_db));
  // The optimum is stationary in the free fraction (t1 / Tc).
  using Jet1 = ceres::Jet<double, 1>;
  const Jet1 s1(sol.fractions[0], 0);
  const Jet1 d_s = EvaluateStructure<Jet1>(cg, &s1, p.a, Jet1(p.b), Jet1(p.E0), Jet1(tf));
  EXPECT_NEAR(d_s.v[0], 0.0, 1e-7);
  for (double delta : {-1e-3, 1e-3}) {
    EXPECT_LT(Evaluate(cg, {sol.fractions[0] + delta}, p, tf), sol.distance);
  }
}

TEST(OptimalPontryagin, PaperAt100mRecord) { CheckPontryagin(kPaper, 48.30); }
TEST(OptimalPontryagin, PaperAt200mRecord) { CheckPontryagin(kPaper, 105.35); }
TEST(OptimalPontryagin, SecondParameters) { CheckPontryagin(kSecond, 60.0); }
TEST(OptimalPontryagin, ThirdParametersLongRace) { CheckPontryagin(kThird, 400.0); }

TEST(OptimalPontryagin, PaperPlanAtPrintedPrecision) {
  // Printed at tf = 48.30 s: switches at 2.54 s and 47.61 s, Vc = 2.27 m/s,
  // uc = 0.92. With b fitted exactly (1.80248) t1 is 2.51 s; the printed
  // 2.54 s comes from the rounded Ve = 2.37 m/s, i.e. b = 0.32 * 2.37^2 =
  // 1.7974 (which also gives the printed Tc = 42.23 s).
  const double half_digit = 0.005 + 1e-12;
  const CandidateSolution sol = SolveCandidate(S("1,uc,0"), kPaper, 48.30);
  const std::vector<double> t = sol.SwitchTimes();
  ASSERT_EQ(t.size(), 2u);
  EXPECT_NEAR(sol.CruiseSpeed(), 2.27, half_digit);
  EXPECT_NEAR(sol.CruiseForce(), 0.92, half_digit);
  EXPECT_NEAR(t[0], 2.51, half_digit);
  EXPECT_NEAR(t[1], 47.61, half_digit);
  EXPECT_NEAR(sol.distance, 107.55, half_digit);  // Table 1

  const ModelParameters rounded{0.32, 0.32 * 2.37 * 2.37, 176.0};
  const CandidateSolution sol_r = SolveCandidate(S("1,uc,0"), rounded, 48.30);
  const std::vector<double> t_r = sol_r.SwitchTimes();
  ASSERT_EQ(t_r.size(), 2u);
  EXPECT_NEAR(t_r[0], 2.54, half_digit);
  EXPECT_NEAR(t_r[1], 47.61, half_digit);
  EXPECT_NEAR(sol_r.CruiseSpeed(), 2.27, half_digit);
  EXPECT_NEAR(sol_r.CruiseForce(), 0.92, half_digit);
  EXPECT_NEAR(CriticalTime(rounded), 42.23, half_digit);
}

// ---------------------------------------------------------------------------
// Critical time
// ---------------------------------------------------------------------------

TEST(OptimalCriticalTime, ClosedForms) {
  for (const ModelParameters& p : {kPaper, kSecond, kThird}) {
    const double tc = CriticalTime(p);
    const ArcEnd<double> end = FullThrust(p.a, p.b, 0.0, tc);
    EXPECT_NEAR(end.E, p.E0, 1e-12 * p.E0);
    EXPECT_NEAR(CriticalDistance(p), end.D, 1e-12 * end.D);
    EXPECT_NEAR(CriticalDistance(p), p.E0 / p.b, 1e-12 * end.D);
  }
  // Paper: Tc = 42.23 s, Dmax = 98.32 m with the rounded b = 0.32 * 2.37^2.
  const ModelParameters rounded{0.32, 0.32 * 2.37 * 2.37, 176.0};
  EXPECT_NEAR(CriticalTime(rounded), 42.23, 0.005);
  EXPECT_NEAR(CriticalDistance(rounded), 97.92, 0.005);  // 176 / 1.7974
  // The printed Dmax = 98.32 m is E0/b with the printed b = 1.79.
  EXPECT_NEAR(CriticalDistance({0.32, 1.79, 176.0}), 98.32, 0.005);
  EXPECT_NEAR(CriticalTime(kPaper), 42.05, 0.005);
}

TEST(OptimalCriticalTime, FullThrustBelowCriticalTime) {
  const Structure one = S("1");
  for (const ModelParameters& p : {kPaper, kSecond}) {
    const double tc = CriticalTime(p);
    for (double tf : {0.5, 10.0, 0.5 * tc, 0.99 * tc, tc}) {
      SCOPED_TRACE("b = " + std::to_string(p.b) + ", tf = " + std::to_string(tf));
      const double full = FullThrust(p.a, p.b, 0.0, tf).D;
      const OptimalSolution opt = SolveOptimal(PaperCandidates(), p, tf);
      for (const CandidateSolution& c : opt.candidates) {
        EXPECT_NEAR(c.distance, full, 1e-9) << c.structure.ToPaperString();
        // Close to Tc the speed is Ve to rounding, so a "cruise" there has
        // uc = 1 and is full thrust under another name (effective() may then
        // read {1,uc}); anything with a real length is full thrust.
        for (const auto& arc : c.arcs) {
          if (arc.t_end - arc.t_start < c.collapse_tolerance) continue;
          if (arc.t_start < tf) {
            EXPECT_GE(arc.u, 1.0 - 1e-9)
                << c.structure.ToPaperString() << " is " << c.effective.ToPaperString();
          }
        }
        if (tf <= 0.5 * tc) {
          EXPECT_EQ(c.effective, one)
              << c.structure.ToPaperString() << " is " << c.effective.ToPaperString();
        }
      }
      EXPECT_EQ(opt.best, 0u);
      EXPECT_EQ(opt.winner().effective, one);
      EXPECT_NEAR(opt.winner().distance, full, 1e-9);
    }
  }
}

// Counts Ceres' warnings while it lives (glog at WARNING, output kept off).
class WarningCounter : public google::LogSink {
 public:
  WarningCounter()
      : level_(FLAGS_minloglevel),
        to_stderr_(FLAGS_logtostderr),
        threshold_(FLAGS_stderrthreshold) {
    FLAGS_minloglevel = google::GLOG_WARNING;
    FLAGS_logtostderr = false;
    FLAGS_stderrthreshold = google::GLOG_FATAL;
    google::AddLogSink(this);
  }
  ~WarningCounter() override {
    google::RemoveLogSink(this);
    FLAGS_minloglevel = level_;
    FLAGS_logtostderr = to_stderr_;
    FLAGS_stderrthreshold = threshold_;
  }
  void send(google::LogSeverity severity, const char*, const char*, int, const struct ::tm*,
            const char* message, size_t length) override {
    if (severity == google::GLOG_WARNING) {
      ++count;
      last.assign(message, length);
    }
  }
  int count = 0;
  std::string last;

 private:
  int level_;
  bool to_stderr_;
  int threshold_;
};

// At the upper bound of the paper's E0 interval the 100 m record's time is
// Tc: full thrust lasts the race. From a continuation start whose first arc
// lasts it to 1.6e-8 (the others no longer move D) nothing is left to gain
// within the polish's function tolerance, and it does not iterate there:
// BFGS on the gradient's rounding made Ceres' line search fit constant
// polynomials ("Trying to extract roots from a constant polynomial").
TEST(OptimalCriticalTime, NoPolishFromFullThrustThroughout) {
  const ModelParameters p{0.32, kPaperB, kPaperB * FullThrust(0.32, kPaperB, 0.0, 48.30).D};
  const Structure s = S("1,0,1,0,1,0");
  const double farthest = FullThrust(0.32, kPaperB, 0.0, 48.30).D;
  for (const std::vector<double>& start :
       {std::vector<double>{0.99999998401323353, 0.55373846295164086, 0.72720914394433389, 1.0},
        std::vector<double>{0.99999998401323353, 0.0, 0.0, 0.0},
        std::vector<double>{0.99999998401323353, 0.55373846295164086, 0.72720914394433389, 0.0}}) {
    WarningCounter warnings;
    const CandidateSolution refined = RefineCandidate(s, p, 48.30, start);
    EXPECT_EQ(warnings.count, 0) << warnings.last;
    EXPECT_NEAR(refined.distance, farthest, 1e-14 * farthest);
    EXPECT_EQ(refined.effective, S("1"));
  }
  // A start with room to gain is polished to full thrust throughout.
  const CandidateSolution polished = RefineCandidate(s, p, 48.30, {0.9, 0.5, 0.5, 0.5});
  EXPECT_NEAR(polished.distance, farthest, 1e-9 * farthest);
}

TEST(OptimalCriticalTime, CruiseGlideCollapsesJustAboveCriticalTime) {
  const Structure cg = S("1,uc,0");
  for (const ModelParameters& p : {kPaper, kSecond}) {
    const double tc = CriticalTime(p);
    const ArcEnd<double> at_tc = FullThrust(p.a, p.b, 0.0, tc);
    const double t_singular = tc + 1.0 / (2.0 * p.a * at_tc.V);
    auto collapsed = [&](double tf) { return at_tc.D + Glide(p.a, at_tc.V, tf - tc).D; };
    for (double w : {0.01, 0.5, 0.99}) {
      const double tf = tc + w * (t_singular - tc);
      const CandidateSolution sol = SolveCandidate(cg, p, tf);
      EXPECT_EQ(sol.effective, S("1,0")) << "tf = " << tf;
      EXPECT_NEAR(sol.distance, collapsed(tf), 1e-10) << "tf = " << tf;
      EXPECT_NEAR(sol.energy_left, 0.0, 1e-9);
      EXPECT_EQ(sol.CruiseSpeed(), 0.0);
      // No candidate does better than {1,0} here.
      const OptimalSolution opt = SolveOptimal(PaperCandidates(), p, tf);
      EXPECT_EQ(opt.winner().effective, S("1,0")) << "tf = " << tf;
      EXPECT_NEAR(opt.winner().distance, collapsed(tf), 1e-9) << "tf = " << tf;
    }
    for (double extra : {0.1, 1.0, 30.0}) {
      const double tf = t_singular + extra;
      const CandidateSolution sol = SolveCandidate(cg, p, tf);
      EXPECT_EQ(sol.effective, cg) << "tf = " << tf;
      ASSERT_EQ(sol.arcs.size(), 3u);
      EXPECT_GT(sol.arcs[1].t_end - sol.arcs[1].t_start, 1e-3);
      // The real singular solution beats the collapsed {1,0}.
      EXPECT_GT(sol.distance, collapsed(tf) + 1e-9) << "tf = " << tf;
    }
    // D* is continuous across Tc and across Tc + 1/(2 a V(Tc)): a jump would
    // show as more than (top speed) * (the step).
    for (double boundary : {tc, t_singular}) {
      for (double eps : {1e-4, 1e-7}) {
        const double lo = SolveCandidate(cg, p, boundary - eps).distance;
        const double hi = SolveCandidate(cg, p, boundary + eps).distance;
        EXPECT_GE(hi, lo) << "boundary = " << boundary;
        EXPECT_LE(hi - lo, 2.0 * eps * p.Ve() + 1e-10) << "boundary = " << boundary;
        const double best_lo = SolveOptimal(PaperCandidates(), p, boundary - eps).winner().distance;
        const double best_hi = SolveOptimal(PaperCandidates(), p, boundary + eps).winner().distance;
        EXPECT_GE(best_hi, best_lo - 1e-9) << "boundary = " << boundary;
        EXPECT_LE(best_hi - best_lo, 2.0 * eps * p.Ve() + 1e-8) << "boundary = " << boundary;
      }
    }
  }
}

// ---------------------------------------------------------------------------
// Collapses into {1,uc,0}
// ---------------------------------------------------------------------------

TEST(OptimalCollapses, RicherCandidatesCollapseIntoCruiseGlide) {
  const Structure cg = S("1,uc,0");
  for (double tf : {48.30, 105.35}) {
    const CandidateSolution reference = SolveCandidate(cg, kPaper, tf);
    for (const char* text : {"1,uc,1,0", "1,0,uc,0", "1,0,uc,1,0", "1,0,1,uc,0", "1,uc,0,1,uc,0"}) {
      SCOPED_TRACE(std::string(text) + " at tf = " + std::to_string(tf));
      const CandidateSolution sol = SolveCandidate(S(text), kPaper, tf);
      EXPECT_TRUE(sol.collapsed());
      EXPECT_EQ(sol.effective, cg) << sol.effective.ToPaperString();
      EXPECT_NEAR(sol.distance, reference.distance, 1e-7);
      EXPECT_NEAR(sol.CruiseSpeed(), reference.CruiseSpeed(), 1e-4);
    }
    const OptimalSolution opt = SolveOptimal(PaperCandidates(), kPaper, tf);
    EXPECT_EQ(opt.winner().structure, cg) << opt.winner().structure.ToPaperString();
    EXPECT_EQ(opt.winner().effective, cg);
    EXPECT_EQ(opt.best, 4u);
    EXPECT_NEAR(opt.winner().distance, reference.distance, 1e-12);
    // The bang-bang candidates fall short of the singular arc.
    for (std::size_t i = 0; i < 4; ++i) {
      EXPECT_LT(opt.candidates[i].distance, reference.distance - 1e-6)
          << opt.candidates[i].structure.ToPaperString();
    }
  }
  // Table 1: 107.55 m at 48.30 s and 182.01 m at 105.35 s.
  EXPECT_NEAR(SolveOptimal(PaperCandidates(), kPaper, 48.30).winner().distance, 107.55, 0.005);
  EXPECT_NEAR(SolveOptimal(PaperCandidates(), kPaper, 105.35).winner().distance, 182.01, 0.005);
}

// ---------------------------------------------------------------------------
// Global optimality of the Pontryagin solution (docs/optimality.md)
// ---------------------------------------------------------------------------

// A control piecewise constant in time: u[k] on [t[k], t[k+1]).
struct PiecewiseControl {
  std::vector<double> t;  // t.front() = 0, t.back() = tf
  std::vector<double> u;
};

// What the bound of docs/optimality.md needs of a control: its distance, the
// energy it spends and its finish speed, by classic Runge-Kutta on V, D and
// the energy (nothing shared with the closed forms). From the step where the
// store runs out the swimmer glides.
struct Swum {
  double D = 0.0, spent = 0.0, V_end = 0.0, cubes = 0.0;  // cubes: the integral of V^3
};
Swum Swim(const PiecewiseControl& c, const ModelParameters& p) {
  double V = 0.0, D = 0.0, E = p.E0, cubes = 0.0;
  for (std::size_t k = 0; k + 1 < c.t.size(); ++k) {
    const double length = c.t[k + 1] - c.t[k];
    const int steps = std::max(1, static_cast<int>(std::ceil(length / 5e-3)));
    const double h = length / steps;
    for (int i = 0; i < steps; ++i) {
      const double u = E > 0.0 ? c.u[k] : 0.0;
      // y = (V, D, E, cubes)
      const auto f = [&](double v) {
        return std::array<double, 4>{p.b * u - p.a * v * v, v, -p.b * u * v, v * v * v};
      };
      const auto k1 = f(V);
      const auto k2 = f(V + 0.5 * h * k1[0]);
      const auto k3 = f(V + 0.5 * h * k2[0]);
      const auto k4 = f(V + h * k3[0]);
      const auto step = [&](int j) { return h * (k1[j] + 2 * k2[j] + 2 * k3[j] + k4[j]) / 6.0; };
      V += step(0);
      D += step(1);
      E += step(2);
      cubes += step(3);
    }
  }
  return {D, p.E0 - E, V, cubes};
}

// J(V) = integral of (V - mu*a*V^3) - mu*V(tf)^2/2, the store ignored.
double Lagrangian(const Swum& s, const ModelParameters& p, double mu) {
  return s.D - mu * p.a * s.cubes - 0.5 * mu * s.V_end * s.V_end;
}

// The optimum's own control as pieces: full thrust to t1, the cruise's force
// (or full thrust, then a glide, for {1,0}), the glide.
PiecewiseControl OptimumControl(const ModelParameters& p, double tf, const CruiseGlideValue& v) {
  if (v.singular) {
    return {{0.0, v.t1, v.t1 + v.cruise, tf}, {1.0, p.a * v.Vc * v.Vc / p.b, 0.0}};
  }
  return {{0.0, v.t1, tf}, {1.0, 0.0}};
}

TEST(OptimalBound, NoControlBeatsTheLagrangiansMaximiser) {
  std::mt19937_64 rng(2006);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (const ModelParameters& p : {kPaper, kSecond, kThird}) {
    const double Tc = CriticalTime(p);
    const double band = 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc).V);
    for (double tf : {Tc + 0.3 * band, Tc + 0.9 * band, 48.30, 105.35, 400.0}) {
      if (tf <= Tc) continue;
      SCOPED_TRACE("b = " + std::to_string(p.b) + ", E0 = " + std::to_string(p.E0) +
                   ", tf = " + std::to_string(tf));
      const CruiseGlideValue W = CruiseGlideOptimum(p, tf);
      // The price of a joule: 1/(3*a*Vc^2) on the singular solution; in the
      // {1,0} band the mu that puts J's best switch at Tc. Either way it is
      // dD*/dE0, as duality says.
      const double V1 = W.Vc, T0 = tf - W.t1;
      const double mu =
          W.singular ? 1.0 / (3.0 * p.a * W.Vc * W.Vc) : T0 / (V1 * (1.0 + p.a * V1 * T0));
      EXPECT_NEAR(mu, W.dD_dE0, 1e-9 * mu);
      // The bound is tight at the optimum: its own control, integrated
      // here, spends E0 and swims D*.
      const Swum own = Swim(OptimumControl(p, tf, W), p);
      EXPECT_NEAR(own.D, W.distance, 1e-7);
      EXPECT_NEAR(own.spent, p.E0, 1e-6);
      const double J_W = W.distance - mu * p.E0;
      EXPECT_NEAR(Lagrangian(own, p, mu), J_W, 1e-7);
      int exhausted = 0;
      for (int trial = 0; trial < 300; ++trial) {
        PiecewiseControl c;
        if (trial < 100) {
          // Near the optimum: its switches and cruise force moved a little.
          const double scale = trial < 50 ? 1e-2 : 1e-1;
          PiecewiseControl o = OptimumControl(p, tf, W);
          for (std::size_t k = 1; k + 1 < o.t.size(); ++k) {
            o.t[k] = std::clamp(o.t[k] * (1.0 + scale * (unit(rng) - 0.5)), o.t[k - 1], tf);
          }
          for (double& u : o.u) u = std::clamp(u + scale * (unit(rng) - 0.5), 0.0, 1.0);
          c = o;
        } else if (trial < 200) {
          // The optimum with one to three short pulses of another force
          // inserted: near it, but of other structures.
          PiecewiseControl o = OptimumControl(p, tf, W);
          const int pulses = 1 + static_cast<int>(unit(rng) * 3);
          for (int k = 0; k < pulses; ++k) {
            const double start = unit(rng) * tf * 0.99;
            const double end = std::min(tf, start + 0.01 * tf * unit(rng));
            PiecewiseControl next;
            for (std::size_t j = 0; j + 1 < o.t.size(); ++j) {
              // The piece [o.t[j], o.t[j+1]) with [start, end) cut out of it.
              const double a0 = o.t[j], a1 = o.t[j + 1];
              if (a0 < start) {
                next.t.push_back(a0);
                next.u.push_back(o.u[j]);
              }
              if (a0 < end && start < a1 && (next.t.empty() || next.t.back() < start)) {
                next.t.push_back(std::max(start, a0));
                next.u.push_back(unit(rng) < 0.5 ? unit(rng) : std::round(unit(rng)));
              }
              if (end < a1) {
                next.t.push_back(std::max(end, a0));
                next.u.push_back(o.u[j]);
              }
            }
            next.t.push_back(tf);
            o = next;
          }
          c = o;
        } else {
          // Anything: up to 12 pieces, each full, glide or any force.
          const int pieces = 1 + static_cast<int>(unit(rng) * 12);
          std::vector<double> cuts{0.0, tf};
          for (int k = 1; k < pieces; ++k) cuts.push_back(unit(rng) * tf);
          std::sort(cuts.begin(), cuts.end());
          c.t = cuts;
          for (int k = 0; k < pieces; ++k) {
            const double r = unit(rng);
            c.u.push_back(r < 0.3 ? 1.0 : r < 0.5 ? 0.0 : unit(rng));
          }
        }
        ASSERT_EQ(c.t.size(), c.u.size() + 1);
        ASSERT_EQ(c.t.front(), 0.0);
        ASSERT_EQ(c.t.back(), tf);
        for (std::size_t k = 0; k + 1 < c.t.size(); ++k) ASSERT_LE(c.t[k], c.t[k + 1]);
        const Swum s = Swim(c, p);
        // J's maximiser over every speed the bounds allow is the optimum...
        EXPECT_LE(Lagrangian(s, p, mu), J_W + 1e-7);
        // ...so no control that keeps to the store swims farther. Swim()
        // stops the thrust at the step where the store runs out, which can
        // overspend by that step's share: that is worth at most mu per J/kg.
        EXPECT_LE(s.D, W.distance + mu * std::max(0.0, s.spent - p.E0) + 1e-7);
        if (s.spent > p.E0 - 1e-2) ++exhausted;
      }
      // The store binds on many of them: the bound is tested where it matters.
      EXPECT_GT(exhausted, 20);
    }
  }
}

// Every structure the parser takes with up to six arcs (63 of the 1092
// sequences of 1, uc and 0).
std::vector<Structure> ParsableStructures() {
  std::vector<Structure> structures;
  for (int n = 1; n <= 6; ++n) {
    int total = 1;
    for (int i = 0; i < n; ++i) total *= 3;
    for (int code = 0; code < total; ++code) {
      std::string text;
      for (int i = 0, c = code; i < n; ++i, c /= 3) {
        text += std::string(i ? "," : "") + (c % 3 == 0 ? "1" : c % 3 == 1 ? "uc" : "0");
      }
      try {
        structures.push_back(S(text.c_str()));
      } catch (const std::invalid_argument&) {
      }
    }
  }
  return structures;
}

// Every structure that can swim the Pontryagin solution is solved there
// (method "pontryagin"), and the search of every structure, the independent
// check, never swims farther, over {1} (tf < Tc), the {1,0} band and the
// singular solution from short races to long ones.
TEST(OptimalCertificate, TheSearchNeverBeatsThePlacedOptimum) {
  SolverOptions search;
  search.search_every_structure = true;
  int placed = 0, searched = 0;
  for (const ModelParameters& p : {kPaper, kSecond, kThird}) {
    const double Tc = CriticalTime(p);
    const double band = 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc).V);
    for (double tf : {0.5 * Tc, Tc, Tc + 0.5 * band, Tc + band + 0.2, 48.30, 150.0, 600.0}) {
      const CandidateSolution optimum = SolveCruiseGlide(p, tf);
      const bool cruises = optimum.effective == CruiseGlide();
      for (const Structure& structure : PaperCandidates()) {
        if (structure.free_arcs() == 0 || structure == CruiseGlide()) continue;
        SCOPED_TRACE(structure.ToPaperString() + " at b = " + std::to_string(p.b) +
                     ", E0 = " + std::to_string(p.E0) + ", tf = " + std::to_string(tf));
        bool has_cruise = false;
        for (ArcKind k : structure.arcs()) has_cruise = has_cruise || k == ArcKind::kCruise;
        const CandidateSolution solved = SolveCandidate(structure, p, tf);
        const CandidateSolution brute = SolveCandidate(structure, p, tf, search);
        EXPECT_EQ(brute.method, "grid + BFGS");
        if (has_cruise || !cruises) {
          ++placed;
          EXPECT_EQ(solved.method, "pontryagin");
          EXPECT_EQ(solved.effective, optimum.effective) << solved.effective.ToPaperString();
          EXPECT_NEAR(solved.distance, optimum.distance, 1e-12 * optimum.distance);
          EXPECT_DOUBLE_EQ(Evaluate(structure, solved.fractions, p, tf), solved.distance);
          EXPECT_LE(brute.distance, solved.distance + 1e-9);
          EXPECT_GE(brute.distance, solved.distance - 1e-6);
          // The derivatives at the placed fractions are the optimum's
          // (envelope theorem).
          using Jet2 = ceres::Jet<double, 2>;
          const Jet2 D = OptimalDistance(solved, p.a, Jet2(p.b), Jet2(p.E0, 0), Jet2(tf, 1));
          const Jet2 D_opt = OptimalDistance(optimum, p.a, Jet2(p.b), Jet2(p.E0, 0), Jet2(tf, 1));
          EXPECT_NEAR(D.v[0], D_opt.v[0], 1e-9 * std::max(1.0, std::abs(D_opt.v[0])));
          EXPECT_NEAR(D.v[1], D_opt.v[1], 1e-9 * std::max(1.0, std::abs(D_opt.v[1])));
        } else {
          // A bang-bang structure cannot cruise: it is solved at its
          // family's Lagrange point, which the search never beats (it
          // stops up to 1e-4 of the distance short, just above the band).
          ++searched;
          EXPECT_FALSE(GlobalOptimumFractions(structure, p, tf).has_value());
          EXPECT_EQ(solved.method, "bang-bang optimum");
          EXPECT_LE(brute.distance, solved.distance + 1e-12 * solved.distance);
          EXPECT_GE(brute.distance, solved.distance - 2e-4 * solved.distance);
          EXPECT_LT(solved.distance, optimum.distance - 1e-6);
        }
      }
    }
  }
  EXPECT_GT(placed, 100);
  EXPECT_GT(searched, 10);
}

// Every structure the parser takes, up to six arcs (not only the paper's
// ten): it holds the optimum exactly when it has a cruise; where the optimum
// does not cruise every structure can swim it. Where it is placed, its
// distance is the optimum's and its derivatives are the optimum's (the
// envelope theorem): dD/dE0 and dD/dtf as CruiseGlideOptimum gives them, and
// dD/db as a central difference of the optimum in b. The times include
// Tc itself and an E0 whose Tc is the record's time, where the energy arc's
// two limits tie.
TEST(OptimalCertificate, EveryStructurePlacesTheOptimumWithItsDerivatives) {
  const std::vector<Structure> structures = ParsableStructures();
  ASSERT_GT(structures.size(), 50u);
  int placed = 0, ties = 0;
  for (ModelParameters p : {kPaper, kSecond, kThird}) {
    for (int variant = 0; variant < 2; ++variant) {
      const double Tc0 = CriticalTime(p);
      std::vector<double> times;
      if (variant == 0) {
        const double band = 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc0).V);
        times = {1e-3 * Tc0, 0.5 * Tc0,         Tc0, Tc0 + 0.5 * band, Tc0 + band + 1e-6,
                 48.30,      Tc0 + band + 30.0, 1e4};
      } else {
        // The store whose Tc is 30 s: full thrust spends it by then.
        p.E0 = p.b * FullThrust(p.a, p.b, 0.0, 30.0).D;
        times = {30.0};
        if (CriticalTime(p) == 30.0) ++ties;
      }
      for (double tf : times) {
        const CruiseGlideValue optimum = CruiseGlideOptimum(p, tf);
        // A small step: at tf = Tc the second derivative in b jumps (the
        // glide's share, a*V^2*(dTc/db)^2), which a central difference
        // feels at h times the jump; its rounding is some eps*D/h.
        const double h = 1e-8 * p.b;
        const double dD_db = (SolveCruiseGlide({p.a, p.b + h, p.E0}, tf).distance -
                              SolveCruiseGlide({p.a, p.b - h, p.E0}, tf).distance) /
                             (2.0 * h);
        for (const Structure& structure : structures) {
          SCOPED_TRACE(structure.ToPaperString() + " at b = " + std::to_string(p.b) +
                       ", E0 = " + std::to_string(p.E0) + ", tf = " + std::to_string(tf));
          bool cruise = false;
          for (ArcKind k : structure.arcs()) cruise = cruise || k == ArcKind::kCruise;
          EXPECT_EQ(SwimsTheGlobalOptimum(structure), cruise);
          if (structure.free_arcs() == 0 || structure == CruiseGlide()) continue;
          const auto fractions = GlobalOptimumFractions(structure, p, tf);
          ASSERT_EQ(fractions.has_value(), cruise || !optimum.singular);
          if (!fractions) continue;
          ++placed;
          using Jet3 = ceres::Jet<double, 3>;
          std::vector<Jet3> s(fractions->begin(), fractions->end());
          const Jet3 D =
              EvaluateStructure(structure, s.data(), p.a, Jet3(p.b, 0), Jet3(p.E0, 1), Jet3(tf, 2));
          EXPECT_NEAR(D.a, optimum.distance, 1e-12 * optimum.distance);
          EXPECT_NEAR(D.v[1], optimum.dD_dE0, 1e-9 * std::max(1.0, optimum.dD_dE0));
          EXPECT_NEAR(D.v[2], optimum.dD_dtf, 1e-9 * std::max(1.0, optimum.dD_dtf));
          EXPECT_NEAR(D.v[0], dD_db, 1e-6 * std::max(1.0, std::abs(dD_db)) + 1e-15 * D.a / h);
        }
      }
    }
  }
  EXPECT_GT(placed, 1000);
  EXPECT_GT(ties, 0);  // the tie of the energy arc's limits was met
}

// The bang-bang structures with a free arc, {1,0,1} to {1,0,1,0,1,0,1,0}.
std::vector<Structure> BangBangStructures() {
  std::vector<Structure> out;
  std::string text = "1,0";
  for (int n = 3; n <= 8; ++n) {
    text += n % 2 ? ",1" : ",0";
    out.push_back(S(text.c_str()));
  }
  return out;
}

// Races above the band, where the optimum cruises and a bang-bang structure
// is solved at its family's Lagrange point: just above the band's edge,
// the paper's records and long races.
std::vector<double> TimesAboveTheBand(const ModelParameters& p) {
  const double Tc = CriticalTime(p);
  const double edge = Tc + 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc).V);
  std::vector<double> times{edge + 1e-3, edge + 0.2};
  for (double tf : {48.30, 105.35, 600.0, 2000.0}) {
    if (tf > edge + 0.2) times.push_back(tf);
  }
  return times;
}

// A fourth model whose full thrust stays well below Ve: a small store.
const ModelParameters kSmallStore{0.32, 1.8, 40.0};

// The point docs/optimality.md derives: every full-thrust arc ends at one
// speed w, every glide but the last at one speed u, and the race ends at
// V(tf) = g(u) = g(w), g(V) = V - mu*a*V^3, with mu the price of a joule.
// mu is taken here from the Jet dD/dE0 at the solution (envelope theorem),
// not from the formula the solver uses, so the test ties the arcs, the
// multiplier and the derivatives together; dD/dtf is V(tf). The derivatives
// match central differences of the re-solved optimum, and a structure with
// more full-thrust arcs swims no less (its family holds the smaller one's).
TEST(OptimalBangBang, TheLagrangePointHasItsFirstOrderConditions) {
  int points = 0, saturated = 0;
  for (const ModelParameters& p : {kPaper, kSecond, kThird, kSmallStore}) {
    for (double tf : TimesAboveTheBand(p)) {
      double previous = SolveCandidate(S("1,0"), p, tf).distance;
      for (const Structure& structure : BangBangStructures()) {
        SCOPED_TRACE(structure.ToPaperString() + " at b = " + std::to_string(p.b) +
                     ", E0 = " + std::to_string(p.E0) + ", tf = " + std::to_string(tf));
        const CandidateSolution sol = SolveCandidate(structure, p, tf);
        ASSERT_EQ(sol.method, "bang-bang optimum");
        EXPECT_DOUBLE_EQ(Evaluate(structure, sol.fractions, p, tf), sol.distance);
        EXPECT_GE(sol.distance, previous - 1e-12 * previous);
        previous = sol.distance;
        EXPECT_NEAR(sol.energy_left, 0.0, 1e-9 * p.E0);
        using Jet3 = ceres::Jet<double, 3>;
        const Jet3 D = OptimalDistance(sol, p.a, Jet3(p.b, 0), Jet3(p.E0, 1), Jet3(tf, 2));
        const double mu = D.v[1];
        // The end speeds of the arcs of positive length, neighbours of one
        // kind merged (as `effective` merges them).
        std::vector<double> thrust_ends, glide_ends;
        std::optional<ArcKind> last;
        for (const auto& arc : sol.arcs) {
          if (arc.t_end - arc.t_start < 1e-9) continue;
          auto& ends = arc.kind == ArcKind::kFull ? thrust_ends : glide_ends;
          if (last == arc.kind) {
            ends.back() = arc.V_end;
          } else {
            ends.push_back(arc.V_end);
          }
          last = arc.kind;
        }
        const double Vf = sol.arcs.back().V_end;
        const auto g = [&](double V) { return V - mu * p.a * V * V * V; };
        EXPECT_NEAR(D.v[2], Vf, 1e-9 * Vf);
        if (sol.effective == S("1,0")) continue;  // {1,0} itself won
        ++points;
        ASSERT_GE(thrust_ends.size(), 2u);
        ASSERT_EQ(glide_ends.size(), thrust_ends.size());
        const double w = thrust_ends.front(), u = glide_ends.front();
        if (1.0 - w / p.Ve() < 1e-12) ++saturated;
        for (double x : thrust_ends) EXPECT_NEAR(x, w, 1e-9 * w);
        for (std::size_t i = 0; i + 1 < glide_ends.size(); ++i) {
          EXPECT_NEAR(glide_ends[i], u, 1e-9 * u);
        }
        EXPECT_NEAR(g(w), Vf, 1e-8 * Vf);
        EXPECT_NEAR(g(u), Vf, 1e-8 * Vf);
        EXPECT_LT(Vf, u);
        // Central differences of the optimum itself.
        const auto solved = [&](ModelParameters q, double t) {
          return SolveCandidate(structure, q, t).distance;
        };
        const double hb = 1e-6 * p.b, hE = 1e-6 * p.E0, ht = 1e-6 * tf;
        const double dD_db =
            (solved({p.a, p.b + hb, p.E0}, tf) - solved({p.a, p.b - hb, p.E0}, tf)) / (2.0 * hb);
        const double dD_dE0 =
            (solved({p.a, p.b, p.E0 + hE}, tf) - solved({p.a, p.b, p.E0 - hE}, tf)) / (2.0 * hE);
        const double dD_dtf = (solved(p, tf + ht) - solved(p, tf - ht)) / (2.0 * ht);
        EXPECT_NEAR(D.v[0], dD_db, 1e-5 * std::max(1.0, std::abs(dD_db)));
        EXPECT_NEAR(D.v[1], dD_dE0, 1e-5 * std::max(1.0, std::abs(dD_dE0)));
        EXPECT_NEAR(D.v[2], dD_dtf, 1e-5 * std::max(1.0, std::abs(dD_dtf)));
      }
    }
  }
  EXPECT_GT(points, 100);
  EXPECT_GT(saturated, 10);  // the paper's races thrust to Ve to rounding
}

// What a residual takes of a solve: SolveCandidate's fractions to the bit
// wherever it takes no search, for every structure the parser takes up to
// six arcs, over {1}, the band, the singular solution and long races; with
// every structure searched, only {1,uc,0} and the structures without a free
// arc.
TEST(OptimalBangBang, FractionsWithoutSearchAreSolveCandidates) {
  const std::vector<Structure> structures = ParsableStructures();
  SolverOptions search;
  search.search_every_structure = true;
  int compared = 0;
  for (const ModelParameters& p : {kPaper, kSecond, kSmallStore}) {
    const double Tc = CriticalTime(p);
    const double band = 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc).V);
    for (double tf : {0.5 * Tc, Tc + 0.5 * band, Tc + band + 1e-3, 48.30, 600.0}) {
      for (const Structure& structure : structures) {
        SCOPED_TRACE(structure.ToPaperString() + " at tf = " + std::to_string(tf));
        const std::optional<std::vector<double>> fractions =
            FractionsWithoutSearch(structure, p, tf);
        ASSERT_TRUE(fractions.has_value());
        EXPECT_EQ(*fractions, SolveCandidate(structure, p, tf).fractions);
        const bool exact = structure == CruiseGlide() || structure.free_arcs() == 0;
        EXPECT_EQ(FractionsWithoutSearch(structure, p, tf, search).has_value(), exact);
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 900);
  EXPECT_THROW(FractionsWithoutSearch(CruiseGlide(), kPaper, -1.0), std::invalid_argument);
}

// Distances and derivatives of the families' optima computed at high
// precision (mpmath) by tests/data/bang_bang_reference.py, which shares
// nothing with the solver: the paper's records, long races, a store so
// large that full thrust saturates at Ve (a*E0/b = 533), and a race 1e-7 s
// above the band's edge, where the Lagrange point swims farther than {1,0}
// by less than rounding but has other derivatives.
TEST(OptimalBangBang, MatchesTheHighPrecisionReference) {
  struct Case {
    int k;
    double a, b, E0, tf, D;
  };
  const Case cases[] = {
      {2, 0.32, 1.802483, 176.3212, 48.3, 104.96746072773983392},
      {3, 0.32, 1.802483, 176.3212, 48.3, 105.79726905029227067},
      {3, 0.32, 1.802483, 176.3212, 105.35, 124.14909019784140077},
      {4, 0.32, 1.5, 120, 150, 117.39926903375484791},
      {2, 0.4, 2.2, 250, 600, 141.42062850750782337},
      {3, 0.32, 1.8, 40, 2000, 80.51606670519332188},
      {2, 0.32, 1.8, 3000, 800, 1689.2739865594293239},
  };
  for (const Case& c : cases) {
    for (bool ends_with_glide : {true, false}) {
      std::string text = "1";
      for (int i = 1; i < c.k; ++i) text += ",0,1";
      if (ends_with_glide) text += ",0";
      SCOPED_TRACE(text + " at tf = " + std::to_string(c.tf));
      const CandidateSolution sol = SolveCandidate(S(text.c_str()), {c.a, c.b, c.E0}, c.tf);
      EXPECT_EQ(sol.method, "bang-bang optimum");
      EXPECT_NEAR(sol.distance, c.D, 2e-15 * c.D);
    }
  }
  struct Slopes {
    int k;
    double tf, dD_db, dD_dE0, dD_dtf;
  };
  const Slopes near_edge[] = {
      {2, 42.78768257481367, 0.68952664386383225, 0.1849300906498091, 1.5822289741403289},
      {3, 42.78768257481367, 0.68952701488873014, 0.18493008815294273, 1.5822289848217018},
  };
  for (const Slopes& c : near_edge) {
    const Structure structure = S(c.k == 2 ? "1,0,1,0" : "1,0,1,0,1,0");
    SCOPED_TRACE(structure.ToPaperString() + " just above the band");
    const CandidateSolution sol = SolveCandidate(structure, {0.32, 1.802483, 176.3212}, c.tf);
    using Jet3 = ceres::Jet<double, 3>;
    const Jet3 D = OptimalDistance(sol, 0.32, Jet3(1.802483, 0), Jet3(176.3212, 1), Jet3(c.tf, 2));
    EXPECT_NEAR(D.v[0], c.dD_db, 1e-9 * c.dD_db);
    EXPECT_NEAR(D.v[1], c.dD_dE0, 1e-9 * c.dD_dE0);
    EXPECT_NEAR(D.v[2], c.dD_dtf, 1e-9 * c.dD_dtf);
  }
}

// No control of the family swims farther: the solution's own switches
// moved, its arcs' fractions moved one at a time, and random controls of the
// family (full thrust and glides in turn, as many switches as the structure
// has, anywhere in the race), integrated by Runge-Kutta (nothing shared with
// the closed forms) with the thrust stopped where the store runs out.
TEST(OptimalBangBang, NoControlOfTheFamilySwimsFarther) {
  std::mt19937_64 rng(1973);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  int compared = 0;
  for (const ModelParameters& p : {kPaper, kSecond, kThird, kSmallStore}) {
    for (double tf : TimesAboveTheBand(p)) {
      if (tf > 200.0) continue;  // the Runge-Kutta step is 5 ms
      for (const Structure& structure : {S("1,0,1,0"), S("1,0,1,0,1,0"), S("1,0,1,0,1,0,1,0")}) {
        SCOPED_TRACE(structure.ToPaperString() + " at b = " + std::to_string(p.b) +
                     ", E0 = " + std::to_string(p.E0) + ", tf = " + std::to_string(tf));
        const CandidateSolution sol = SolveCandidate(structure, p, tf);
        ASSERT_EQ(sol.method, "bang-bang optimum");
        // Fractions moved one at a time, inside the box.
        for (std::size_t i = 0; i < sol.fractions.size(); ++i) {
          for (double h : {-1e-3, -1e-6, 1e-6, 1e-3}) {
            std::vector<double> s = sol.fractions;
            s[i] = std::clamp(s[i] + h, 0.0, 1.0);
            EXPECT_LE(Evaluate(structure, s, p, tf), sol.distance + 1e-12 * sol.distance);
          }
        }
        std::vector<double> switches;  // of the solution, merged
        for (double t : sol.SwitchTimes()) switches.push_back(t);
        const std::size_t n = structure.size();
        const double mu = OptimalDistance(sol, p.a, ceres::Jet<double, 1>(p.b),
                                          ceres::Jet<double, 1>(p.E0, 0), ceres::Jet<double, 1>(tf))
                              .v[0];
        for (int trial = 0; trial < 100; ++trial) {
          PiecewiseControl c;
          std::vector<double> cuts{0.0, tf};
          if (trial < 60 && switches.size() + 1 <= n) {
            // The solution's switches, each moved by up to 1 % (or 0.01 %).
            const double scale = trial < 30 ? 1e-2 : 1e-4;
            for (double t : switches)
              cuts.push_back(std::clamp(t * (1.0 + scale * (unit(rng) - 0.5)), 0.0, tf));
          } else {
            for (std::size_t k = 1; k < n; ++k) cuts.push_back(unit(rng) * tf);
          }
          std::sort(cuts.begin(), cuts.end());
          c.t = cuts;
          for (std::size_t k = 0; k + 1 < cuts.size(); ++k) c.u.push_back(k % 2 ? 0.0 : 1.0);
          const Swum swum = Swim(c, p);
          ++compared;
          EXPECT_LE(swum.D, sol.distance + mu * std::max(0.0, swum.spent - p.E0) + 1e-7);
        }
      }
    }
  }
  EXPECT_GT(compared, 2000);
}

// The winner alone is SolveOptimal's winner to the bit, for the paper's
// candidates, a list without the singular ones (searched: the fallback) and
// one where {1,uc,0} comes last, and with every structure searched.
TEST(OptimalWinner, IsSolveOptimalsWinnerWithoutTheSearchesItSkips) {
  const std::vector<Structure> bang_bang{S("1,0,1,0"), S("1,0,1,0,1,0")};
  const std::vector<Structure> last{S("1,0,1,0"), S("1,uc,1,0"), S("1,uc,0")};
  SolverOptions search;
  search.search_every_structure = true;
  for (const ModelParameters& p : {kPaper, kSecond}) {
    const double Tc = CriticalTime(p);
    const double band = 1.0 / (2.0 * p.a * FullThrust(p.a, p.b, 0.0, Tc).V);
    for (double tf : {0.5 * Tc, Tc + 0.5 * band, 48.30, 150.0}) {
      for (const auto* list : {&PaperCandidates(), &bang_bang, &last}) {
        for (const SolverOptions& options : {SolverOptions{}, search}) {
          SCOPED_TRACE("tf = " + std::to_string(tf) + ", " + (*list)[0].ToString() + " first, " +
                       std::to_string(list->size()) + " candidates" +
                       (options.search_every_structure ? ", searched" : ""));
          const CandidateSolution all = SolveOptimal(*list, p, tf, options).winner();
          const CandidateSolution alone = SolveOptimalWinner(*list, p, tf, options);
          EXPECT_EQ(alone.structure, all.structure);
          EXPECT_EQ(alone.fractions, all.fractions);
          EXPECT_EQ(alone.distance, all.distance);
          EXPECT_EQ(alone.method, all.method);
        }
      }
    }
  }
}

// Just past the band where the optimum starts to cruise, {1,0} and the
// bang-bang candidates come within 1e-9 m of it without being it: the
// optimum wins, though later in the list.
TEST(OptimalWinner, TheOptimumWinsOverAControlWithinTheTieTolerance) {
  const double Tc = CriticalTime(kPaper);
  const double V1 = FullThrust(kPaper.a, kPaper.b, 0.0, Tc).V;
  const double tf = Tc + 1.0 / (2.0 * kPaper.a * V1) + 5e-5;
  const OptimalSolution all = SolveOptimal(PaperCandidates(), kPaper, tf);
  const CandidateSolution& optimum = all.candidates[4];
  ASSERT_EQ(optimum.structure, CruiseGlide());
  ASSERT_EQ(optimum.effective, CruiseGlide());  // it cruises, for some 5e-5 s
  // {1} (a full glide from Tc) is within the tie tolerance: the old rule
  // would have kept it, the earliest.
  EXPECT_LT(all.candidates[0].distance, optimum.distance);
  EXPECT_GT(all.candidates[0].distance, optimum.distance - 1e-9);
  EXPECT_EQ(all.best, 4u);
  EXPECT_EQ(SolveOptimalWinner(PaperCandidates(), kPaper, tf).structure, CruiseGlide());
}

// ---------------------------------------------------------------------------
// Inverse problem
// ---------------------------------------------------------------------------

TEST(OptimalMinimumTime, InvertsDistance) {
  const Structure cg = S("1,uc,0");
  for (const ModelParameters& p : {kPaper, kSecond, kThird}) {
    SCOPED_TRACE("a = " + std::to_string(p.a) + ", b = " + std::to_string(p.b) +
                 ", E0 = " + std::to_string(p.E0));
    for (double tf : {10.0, 21.98, 48.30, 105.35, 300.0, 800.0, 2000.0}) {
      const double d = SolveCandidate(cg, p, tf).distance;
      EXPECT_NEAR(MinimumTime(cg, p, d), tf, 1e-9 * tf) << "tf = " << tf;
    }
    for (double d : {25.0, 50.0, 100.0, 200.0, 400.0, 800.0, 1500.0}) {
      CandidateSolution at;
      const double t = MinimumTime(cg, p, d, {}, &at);
      ASSERT_TRUE(std::isfinite(t) && t > 0.0) << "d = " << d;
      EXPECT_NEAR(at.distance, d, 1e-9 * d) << "d = " << d;
      EXPECT_NEAR(at.tf, t, 0.0);
      EXPECT_NEAR(SolveCandidate(cg, p, t).distance, d, 1e-9 * d) << "d = " << d;
      // Monotone: a little less time swims less far.
      EXPECT_LT(SolveCandidate(cg, p, t * (1.0 - 1e-6)).distance, d) << "d = " << d;
    }
  }
  // The 50 m record inverts to 21.98 s by construction of b.
  EXPECT_NEAR(MinimumTime(cg, kPaper, 50.0), 21.98, 1e-9);
}

// ---------------------------------------------------------------------------
// Numerics
// ---------------------------------------------------------------------------

TEST(OptimalNumerics, LongRaceAllCandidatesFinite) {
  const double tf = 2000.0;
  const auto start = std::chrono::steady_clock::now();
  const OptimalSolution opt = SolveOptimal(PaperCandidates(), kPaper, tf);
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_LT(seconds, 20.0);
  const CandidateSolution& cg = opt.candidates[4];
  ASSERT_EQ(cg.structure, S("1,uc,0"));
  const double one_zero = opt.candidates[1].distance;
  for (const CandidateSolution& c : opt.candidates) {
    SCOPED_TRACE(c.structure.ToPaperString());
    ASSERT_TRUE(std::isfinite(c.distance));
    EXPECT_GT(c.distance, 0.0);
    EXPECT_GE(c.energy_left, -1e-9);
    for (double f : c.fractions) EXPECT_TRUE(f >= 0.0 && f <= 1.0);
    for (const auto& arc : c.arcs) {
      EXPECT_TRUE(std::isfinite(arc.V_end) && std::isfinite(arc.D_end) && std::isfinite(arc.E_end));
    }
    // Nothing beats the Pontryagin optimum; every candidate but {1} contains
    // {1,0} as a special case.
    EXPECT_LE(c.distance, cg.distance + 1e-7);
    if (c.structure != S("1")) {
      EXPECT_GE(c.distance, one_zero - 1e-7);
    }
  }
  // A 2000 s race at E0 = 176: cruising at ~(E0 / (a tf))^(1/3).
  const double vc = cg.CruiseSpeed();
  EXPECT_NEAR(vc, std::cbrt(kPaper.E0 / (kPaper.a * tf)), 0.02);
  EXPECT_GT(cg.distance, 1000.0);
  EXPECT_LT(cg.distance, 1500.0);
  EXPECT_EQ(opt.winner().effective, S("1,uc,0"));
  // And the long race agrees with the independent Pontryagin solve.
  EXPECT_NEAR(cg.distance, static_cast<double>(PontryaginPlan(kPaper, tf).distance), 1e-8);
}

TEST(OptimalNumerics, EvaluateStructureWithJetFractions) {
  using Jet4 = ceres::Jet<double, 4>;
  const Structure structure = S("1,uc,0,1,uc,0");
  ASSERT_EQ(structure.free_arcs(), 4u);
  const std::vector<double> s = {0.3, 0.4, 0.5, 0.6};
  const double tf = 105.35;
  std::vector<Jet4> js;
  for (int i = 0; i < 4; ++i) js.emplace_back(s[i], i);
  std::vector<TrajectoryArc<Jet4>> arcs;
  const Jet4 d = EvaluateStructure<Jet4>(structure, js.data(), kPaper.a, Jet4(kPaper.b),
                                         Jet4(kPaper.E0), Jet4(tf), &arcs);
  EXPECT_DOUBLE_EQ(d.a, Evaluate(structure, s, kPaper, tf));
  EXPECT_EQ(arcs.size(), structure.size());
  EXPECT_NEAR(arcs.back().t_end.a, tf, 1e-12 * tf);
  for (int i = 0; i < 4; ++i) {
    const double h = 1e-6;
    std::vector<double> up = s, down = s;
    up[i] += h;
    down[i] -= h;
    const double fd =
        (Evaluate(structure, up, kPaper, tf) - Evaluate(structure, down, kPaper, tf)) / (2 * h);
    ASSERT_TRUE(std::isfinite(d.v[i]));
    EXPECT_NEAR(d.v[i], fd, 1e-6 * std::max(1.0, std::fabs(fd))) << "fraction " << i;
  }
  // At least one fraction matters at this interior point.
  EXPECT_GT(std::fabs(d.v[0]) + std::fabs(d.v[1]) + std::fabs(d.v[2]) + std::fabs(d.v[3]), 1e-3);
}

TEST(OptimalNumerics, RejectsBadTime) {
  EXPECT_THROW(SolveCandidate(S("1,uc,0"), kPaper, 0.0), std::invalid_argument);
  EXPECT_THROW(SolveCandidate(S("1,0,1,0"), kPaper, -1.0), std::invalid_argument);
  EXPECT_THROW(MinimumTime(S("1,uc,0"), kPaper, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace test_optimal
}  // namespace swimfit
