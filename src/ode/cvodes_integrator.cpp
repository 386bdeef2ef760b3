// CVODES integration of the swimming model under a piecewise-constant
// control; see include/swimfit/ode/cvodes_integrator.hpp.
//
// Design:
//  * One Session per public call owns every SUNDIALS object through RAII
//    handles (context, vector, matrix, linear solver, CVODES memory), so an
//    exception thrown half-way leaks nothing. Members are declared in
//    creation order, hence destroyed in the reverse order: the CVODES memory
//    first and the SUNContext last.
//  * Adams-Moulton (the problem is not stiff: the only non-zero eigenvalue of
//    the Jacobian is -2*a*V) with the Newton iteration and a dense linear
//    solver fed by the analytic Jacobian.
//  * Every piece starts with CVodeReInit at the switch time and runs in
//    CV_NORMAL mode with CVodeSetStopTime(t_end), so no step ever straddles a
//    discontinuity of u.
//  * The C callbacks only read plain numbers from a CallbackData struct; they
//    catch everything so that no exception can cross a C frame.
#include "swimfit/ode/cvodes_integrator.hpp"

#include <cvodes/cvodes.h>
#include <nvector/nvector_serial.h>
#include <sundials/sundials_context.h>
#include <sunlinsol/sunlinsol_dense.h>
#include <sunmatrix/sunmatrix_dense.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>

#include "swimfit/core/error.hpp"

namespace swimfit {
namespace {

constexpr int kNumStates = 3;  // y = (V, E, D)
constexpr sunindextype kIndexV = 0;
constexpr sunindextype kIndexE = 1;
constexpr sunindextype kIndexD = 2;

// Pieces (or sample offsets) shorter than this fraction of max(1, |t|) are
// below what CVODES can resolve (it reports CV_TOO_CLOSE); they are advanced
// by one explicit Euler step instead, whose error (~duration^2) is far below
// the integration tolerance.
constexpr double kTinyDurationFraction = 1e-12;

// What the C callbacks see through user_data. Plain data only.
struct CallbackData {
  double a = 0.0;
  double b = 0.0;
  double sigma = 0.0;  // aerobic supply (W/kg)
  double u = 0.0;
  bool hold_energy = false;  // u = sigma/(b*V) instead of u
  // The force b*u at speed v.
  double Force(double v) const { return hold_energy ? sigma / v : b * u; }
  double distance = 0.0;  // root function: g = D - distance
  // Event roots (EventIntegrator): g0 = D - next_distance, g1 = E (when
  // watch_energy), g2 = V - target_speed (when watch_speed); an unwatched
  // component is the constant 1 and never has a root.
  double next_distance = 0.0;
  bool watch_energy = false;
  bool watch_speed = false;
  double target_speed = 0.0;
  std::string last_message;  // the last error CVODES reported, if any
};

constexpr int kNumEventRoots = 3;

// ---------------------------------------------------------------------------
// C callbacks.
// ---------------------------------------------------------------------------
extern "C" {

static int SwimfitCvodesRhs(sunrealtype /*t*/, N_Vector y, N_Vector ydot, void* user_data) {
  try {
    const auto* data = static_cast<const CallbackData*>(user_data);
    const sunrealtype v = NV_Ith_S(y, kIndexV);
    if (!std::isfinite(v)) return -1;  // unrecoverable: CV_RHSFUNC_FAIL
    const double force = data->Force(v);
    NV_Ith_S(ydot, kIndexV) = force - data->a * v * v;
    NV_Ith_S(ydot, kIndexE) = data->sigma - force * v;
    NV_Ith_S(ydot, kIndexD) = v;
    return 0;
  } catch (...) {
    return -1;
  }
}

static int SwimfitCvodesJacobian(sunrealtype /*t*/, N_Vector y, N_Vector /*fy*/, SUNMatrix jac,
                                 void* user_data, N_Vector /*tmp1*/, N_Vector /*tmp2*/,
                                 N_Vector /*tmp3*/) {
  try {
    const auto* data = static_cast<const CallbackData*>(user_data);
    const sunrealtype v = NV_Ith_S(y, kIndexV);
    // d(f_V, f_E, f_D)/d(V, E, D); only the first column is non-zero.
    for (sunindextype i = 0; i < kNumStates; ++i) {
      for (sunindextype j = 0; j < kNumStates; ++j) SM_ELEMENT_D(jac, i, j) = 0.0;
    }
    if (data->hold_energy) {
      // f_V = sigma/V - a*V^2, f_E = 0.
      SM_ELEMENT_D(jac, kIndexV, kIndexV) = -data->sigma / (v * v) - 2.0 * data->a * v;
    } else {
      SM_ELEMENT_D(jac, kIndexV, kIndexV) = -2.0 * data->a * v;
      SM_ELEMENT_D(jac, kIndexE, kIndexV) = -data->b * data->u;
    }
    SM_ELEMENT_D(jac, kIndexD, kIndexV) = 1.0;
    return 0;
  } catch (...) {
    return -1;
  }
}

static int SwimfitCvodesDistanceRoot(sunrealtype /*t*/, N_Vector y, sunrealtype* gout,
                                     void* user_data) {
  try {
    const auto* data = static_cast<const CallbackData*>(user_data);
    gout[0] = NV_Ith_S(y, kIndexD) - data->distance;
    return 0;
  } catch (...) {
    return -1;
  }
}

static int SwimfitCvodesEventRoots(sunrealtype /*t*/, N_Vector y, sunrealtype* gout,
                                   void* user_data) {
  try {
    const auto* data = static_cast<const CallbackData*>(user_data);
    gout[0] = NV_Ith_S(y, kIndexD) - data->next_distance;
    gout[1] = data->watch_energy ? NV_Ith_S(y, kIndexE) : 1.0;
    gout[2] = data->watch_speed ? NV_Ith_S(y, kIndexV) - data->target_speed : 1.0;
    return 0;
  } catch (...) {
    return -1;
  }
}

// Keeps CVODES quiet (library code never prints) and remembers the last
// error message for the exception. Warnings (positive codes) are dropped.
static void SwimfitCvodesErrorHandler(int error_code, const char* /*module*/, const char* function,
                                      char* msg, void* eh_data) {
  try {
    if (error_code >= 0 || eh_data == nullptr) return;
    auto* data = static_cast<CallbackData*>(eh_data);
    data->last_message.clear();
    if (function != nullptr) {
      data->last_message += function;
      data->last_message += ": ";
    }
    if (msg != nullptr) data->last_message += msg;
  } catch (...) {
    // Nothing can be done without crossing the C frame; the flag name will
    // still be reported by the caller.
  }
}

}  // extern "C"

// ---------------------------------------------------------------------------
// RAII handles.
// ---------------------------------------------------------------------------
struct ContextDeleter {
  void operator()(SUNContext ctx) const { SUNContext_Free(&ctx); }
};
struct VectorDeleter {
  void operator()(N_Vector v) const { N_VDestroy(v); }
};
struct MatrixDeleter {
  void operator()(SUNMatrix m) const { SUNMatDestroy(m); }
};
struct LinearSolverDeleter {
  void operator()(SUNLinearSolver ls) const { SUNLinSolFree(ls); }
};
struct CvodeMemDeleter {
  void operator()(void* mem) const { CVodeFree(&mem); }
};
struct MallocDeleter {
  void operator()(char* p) const { std::free(p); }
};

using ContextHandle = std::unique_ptr<std::remove_pointer_t<SUNContext>, ContextDeleter>;
using VectorHandle = std::unique_ptr<std::remove_pointer_t<N_Vector>, VectorDeleter>;
using MatrixHandle = std::unique_ptr<std::remove_pointer_t<SUNMatrix>, MatrixDeleter>;
using LinearSolverHandle =
    std::unique_ptr<std::remove_pointer_t<SUNLinearSolver>, LinearSolverDeleter>;
using CvodeMemHandle = std::unique_ptr<void, CvodeMemDeleter>;

std::string FlagName(int flag) {
  const std::unique_ptr<char, MallocDeleter> name(CVodeGetReturnFlagName(flag));
  if (name == nullptr) return "flag " + std::to_string(flag);
  return std::string(name.get());
}

std::string FormatTime(double t) {
  std::ostringstream out;
  out.precision(17);
  out << t;
  return out.str();
}

[[noreturn]] void ThrowSetupFailure(const std::string& what) {
  throw Error(ErrorKind::kSolver, "", 0, "CVODES setup failed: " + what);
}

// ---------------------------------------------------------------------------
// Input validation.
// ---------------------------------------------------------------------------
void ValidateModel(double a, double b, double E0) {
  if (!(std::isfinite(a) && a > 0.0)) {
    throw std::invalid_argument("CvodesIntegrator: drag a must be finite and > 0, got " +
                                FormatTime(a));
  }
  if (!(std::isfinite(b) && b > 0.0)) {
    throw std::invalid_argument("CvodesIntegrator: force b must be finite and > 0, got " +
                                FormatTime(b));
  }
  if (!std::isfinite(E0)) {
    throw std::invalid_argument("CvodesIntegrator: initial energy E0 must be finite, got " +
                                FormatTime(E0));
  }
}

void ValidatePieces(const std::vector<ControlPiece>& pieces) {
  if (pieces.empty()) {
    throw std::invalid_argument("CvodesIntegrator: the control has no pieces");
  }
  double previous_end = 0.0;
  for (std::size_t i = 0; i < pieces.size(); ++i) {
    const ControlPiece& piece = pieces[i];
    if (!std::isfinite(piece.t_end)) {
      throw std::invalid_argument("CvodesIntegrator: piece " + std::to_string(i) +
                                  " has a non-finite t_end");
    }
    if (!(piece.t_end > previous_end)) {
      throw std::invalid_argument(
          "CvodesIntegrator: piece " + std::to_string(i) +
          " ends at t = " + FormatTime(piece.t_end) + ", not after " +
          (i == 0 ? std::string("the start t = 0")
                  : "the previous piece's end t = " + FormatTime(previous_end)) +
          " (t_end must be > 0 and strictly increasing)");
    }
    if (!(piece.u >= 0.0 && piece.u <= 1.0)) {
      throw std::invalid_argument("CvodesIntegrator: piece " + std::to_string(i) +
                                  " has u = " + FormatTime(piece.u) + ", outside [0, 1]");
    }
    previous_end = piece.t_end;
  }
}

void ValidateTimes(const std::vector<ControlPiece>& pieces, const std::vector<double>& times) {
  const double last_end = pieces.back().t_end;
  double previous = 0.0;
  for (std::size_t i = 0; i < times.size(); ++i) {
    const double t = times[i];
    if (!(t >= 0.0 && t <= last_end)) {
      throw std::invalid_argument("CvodesIntegrator: time " + FormatTime(t) + " is outside [0, " +
                                  FormatTime(last_end) + "] covered by the control pieces");
    }
    if (t < previous) {
      throw std::invalid_argument("CvodesIntegrator: sample times are not sorted (" +
                                  FormatTime(t) + " after " + FormatTime(previous) + ")");
    }
    previous = t;
  }
}

void ValidateOptions(const CvodesOptions& options) {
  if (!(std::isfinite(options.relative_tolerance) && options.relative_tolerance > 0.0)) {
    throw std::invalid_argument("CvodesOptions: relative_tolerance must be finite and > 0");
  }
  if (!(std::isfinite(options.absolute_tolerance) && options.absolute_tolerance > 0.0)) {
    throw std::invalid_argument("CvodesOptions: absolute_tolerance must be finite and > 0");
  }
  if (options.max_steps <= 0) {
    throw std::invalid_argument("CvodesOptions: max_steps must be > 0");
  }
}

bool IsTiny(double duration, double t) {
  return duration <= kTinyDurationFraction * std::max(1.0, std::abs(t));
}

// ---------------------------------------------------------------------------
// One integration run: owns the SUNDIALS objects and the current state.
// ---------------------------------------------------------------------------
class Session {
 public:
  Session(const CvodesOptions& options, double a, double b, double E0,
          std::optional<double> root_distance, bool event_roots = false, double sigma = 0.0) {
    data_.a = a;
    data_.b = b;
    data_.sigma = sigma;

    SUNContext ctx = nullptr;
    int flag = SUNContext_Create(nullptr, &ctx);
    context_.reset(ctx);
    if (flag != 0 || ctx == nullptr) {
      ThrowSetupFailure("SUNContext_Create returned " + std::to_string(flag));
    }

    y_.reset(N_VNew_Serial(kNumStates, context_.get()));
    if (y_ == nullptr) ThrowSetupFailure("N_VNew_Serial returned NULL");
    matrix_.reset(SUNDenseMatrix(kNumStates, kNumStates, context_.get()));
    if (matrix_ == nullptr) ThrowSetupFailure("SUNDenseMatrix returned NULL");
    solver_.reset(SUNLinSol_Dense(y_.get(), matrix_.get(), context_.get()));
    if (solver_ == nullptr) ThrowSetupFailure("SUNLinSol_Dense returned NULL");
    mem_.reset(CVodeCreate(CV_ADAMS, context_.get()));
    if (mem_ == nullptr) ThrowSetupFailure("CVodeCreate returned NULL");

    // The handler goes first so that later failures are recorded, not printed.
    Check(CVodeSetErrHandlerFn(mem_.get(), SwimfitCvodesErrorHandler, &data_),
          "CVodeSetErrHandlerFn");
    state_ = IntegratedState{0.0, 0.0, E0, 0.0};
    SetState(state_);
    Check(CVodeInit(mem_.get(), SwimfitCvodesRhs, 0.0, y_.get()), "CVodeInit");
    Check(CVodeSetUserData(mem_.get(), &data_), "CVodeSetUserData");
    Check(CVodeSStolerances(mem_.get(), options.relative_tolerance, options.absolute_tolerance),
          "CVodeSStolerances");
    Check(CVodeSetMaxNumSteps(mem_.get(), options.max_steps), "CVodeSetMaxNumSteps");
    Check(CVodeSetLinearSolver(mem_.get(), solver_.get(), matrix_.get()), "CVodeSetLinearSolver");
    Check(CVodeSetJacFn(mem_.get(), SwimfitCvodesJacobian), "CVodeSetJacFn");
    if (root_distance.has_value()) {
      data_.distance = *root_distance;
      Check(CVodeRootInit(mem_.get(), 1, SwimfitCvodesDistanceRoot), "CVodeRootInit");
      // D never decreases (V >= 0): only upward crossings matter.
      int direction = 1;
      Check(CVodeSetRootDirection(mem_.get(), &direction), "CVodeSetRootDirection");
      Check(CVodeSetNoInactiveRootWarn(mem_.get()), "CVodeSetNoInactiveRootWarn");
    } else if (event_roots) {
      Check(CVodeRootInit(mem_.get(), kNumEventRoots, SwimfitCvodesEventRoots), "CVodeRootInit");
      Check(CVodeSetNoInactiveRootWarn(mem_.get()), "CVodeSetNoInactiveRootWarn");
    }
  }

  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  const IntegratedState& state() const { return state_; }

  // Restarts the integrator at the current state with control u, never to
  // step past t_stop. Returns false when the piece is too short for CVODES;
  // Advance() then takes one explicit Euler step instead.
  bool StartPiece(double u, double t_stop, bool hold_energy = false) {
    data_.u = u;
    data_.hold_energy = hold_energy;
    t_stop_ = t_stop;
    t_start_ = state_.t;
    have_last_ = false;
    started_ = !IsTiny(t_stop - state_.t, t_stop);
    if (!started_) return false;
    SetState(state_);
    Check(CVodeReInit(mem_.get(), state_.t, y_.get()), "CVodeReInit");
    Check(CVodeSetStopTime(mem_.get(), t_stop), "CVodeSetStopTime");
    return true;
  }

  // State at t (t_start_ <= t <= t_stop_, non-decreasing between calls)
  // without moving the piece's starting state. Sets *root to true (and the
  // returned state to the root) when the distance root was hit first.
  IntegratedState Advance(double t, bool* root = nullptr) {
    if (root != nullptr) *root = false;
    if (!started_ || IsTiny(t - t_start_, t)) return EulerFrom(piece_start_state(), t);
    if (have_last_ && t == last_.t) return last_;
    sunrealtype t_returned = 0.0;
    data_.last_message.clear();
    const int flag = CVode(mem_.get(), t, y_.get(), &t_returned, CV_NORMAL);
    if (flag < 0) {
      std::string reason = "CVODES failed at t = " + FormatTime(t_returned) + ": " + FlagName(flag);
      if (!data_.last_message.empty()) reason += " (" + data_.last_message + ")";
      throw Error(ErrorKind::kSolver, "", 0, reason);
    }
    if (flag != CV_SUCCESS && flag != CV_TSTOP_RETURN && flag != CV_ROOT_RETURN) {
      throw Error(ErrorKind::kSolver, "", 0,
                  "CVODES failed at t = " + FormatTime(t_returned) + ": unexpected return " +
                      FlagName(flag));
    }
    last_ = GetState(flag == CV_TSTOP_RETURN ? t_stop_ : t_returned);
    have_last_ = flag != CV_ROOT_RETURN;
    if (root != nullptr) *root = flag == CV_ROOT_RETURN;
    return last_;
  }

  // Restarts at `start` with control u and the given events, never to step
  // past t_stop (a session made with event_roots).
  bool StartSegment(const IntegratedState& start, double u, double t_stop,
                    const SegmentEvents& events) {
    state_ = start;
    data_.next_distance = events.distance;
    data_.watch_energy = events.energy;
    data_.watch_speed = events.speed_direction != 0;
    data_.target_speed = events.speed;
    const bool started = StartPiece(u, t_stop);
    if (started) {
      // D rises, E falls; V crosses its target in the direction it moves.
      int directions[kNumEventRoots] = {1, -1, events.speed_direction};
      Check(CVodeSetRootDirection(mem_.get(), directions), "CVodeSetRootDirection");
    }
    return started;
  }

  // Which event roots were found by the last Advance() that hit a root.
  void EventRootsFound(int found[kNumEventRoots]) {
    Check(CVodeGetRootInfo(mem_.get(), found), "CVodeGetRootInfo");
  }

  // Moves the current state to the end of the piece.
  void FinishPiece() {
    state_ = Advance(t_stop_);
    state_.t = t_stop_;
    have_last_ = false;
  }

 private:
  void Check(int flag, const char* function) const {
    if (flag != 0) {
      std::string reason = std::string(function) + " returned " + FlagName(flag);
      if (!data_.last_message.empty()) reason += " (" + data_.last_message + ")";
      ThrowSetupFailure(reason);
    }
  }

  void SetState(const IntegratedState& s) {
    NV_Ith_S(y_.get(), kIndexV) = s.V;
    NV_Ith_S(y_.get(), kIndexE) = s.E;
    NV_Ith_S(y_.get(), kIndexD) = s.D;
  }

  IntegratedState GetState(double t) const {
    return IntegratedState{t, NV_Ith_S(y_.get(), kIndexV), NV_Ith_S(y_.get(), kIndexE),
                           NV_Ith_S(y_.get(), kIndexD)};
  }

  const IntegratedState& piece_start_state() const { return state_; }

  // One explicit Euler step from s to time t (only for tiny durations).
  IntegratedState EulerFrom(const IntegratedState& s, double t) const {
    const double h = t - s.t;
    IntegratedState out = s;
    out.t = t;
    const double force = data_.Force(s.V);
    out.V += h * (force - data_.a * s.V * s.V);
    out.E += h * (data_.sigma - force * s.V);
    out.D += h * s.V;
    return out;
  }

  CallbackData data_;
  // Creation order; destroyed in reverse (CVODES memory first, context last).
  ContextHandle context_;
  VectorHandle y_;
  MatrixHandle matrix_;
  LinearSolverHandle solver_;
  CvodeMemHandle mem_;

  IntegratedState state_;  // at the start of the current piece
  double t_start_ = 0.0;
  double t_stop_ = 0.0;
  bool started_ = false;
  IntegratedState last_;  // last state returned by CVode in this piece
  bool have_last_ = false;
};

}  // namespace

CvodesIntegrator::CvodesIntegrator(CvodesOptions options) : options_(options) {
  ValidateOptions(options_);
}

IntegratedState CvodesIntegrator::Integrate(double a, double b, double E0,
                                            const std::vector<ControlPiece>& pieces,
                                            double t_final) const {
  return Sample(a, b, E0, pieces, std::vector<double>{t_final}).front();
}

std::vector<IntegratedState> CvodesIntegrator::Sample(double a, double b, double E0,
                                                      const std::vector<ControlPiece>& pieces,
                                                      const std::vector<double>& times) const {
  return Sample(OdeModel{a, b, E0, 0.0}, pieces, times);
}

std::vector<IntegratedState> CvodesIntegrator::Sample(const OdeModel& model,
                                                      const std::vector<ControlPiece>& pieces,
                                                      const std::vector<double>& times) const {
  ValidateModel(model.a, model.b, model.E0);
  if (!(std::isfinite(model.sigma) && model.sigma >= 0.0)) {
    throw std::invalid_argument(
        "CvodesIntegrator: aerobic supply sigma must be finite and >= 0, got " +
        FormatTime(model.sigma));
  }
  ValidatePieces(pieces);
  ValidateTimes(pieces, times);

  std::vector<IntegratedState> out;
  out.reserve(times.size());
  if (times.empty()) return out;

  Session session(options_, model.a, model.b, model.E0, std::nullopt, false, model.sigma);
  std::size_t next = 0;
  for (const ControlPiece& piece : pieces) {
    session.StartPiece(piece.u, piece.t_end, piece.hold_energy);
    while (next < times.size() && times[next] <= piece.t_end) {
      out.push_back(session.Advance(times[next]));
      ++next;
    }
    if (next == times.size()) break;
    session.FinishPiece();
  }
  return out;
}

std::optional<double> CvodesIntegrator::TimeToDistance(double a, double b, double E0,
                                                       const std::vector<ControlPiece>& pieces,
                                                       double distance) const {
  ValidateModel(a, b, E0);
  ValidatePieces(pieces);
  if (!(std::isfinite(distance) && distance >= 0.0)) {
    throw std::invalid_argument("CvodesIntegrator: distance must be finite and >= 0, got " +
                                FormatTime(distance));
  }

  Session session(options_, a, b, E0, distance);
  for (const ControlPiece& piece : pieces) {
    // Also catches a crossing that rounding put exactly on a switch.
    if (session.state().D >= distance) return session.state().t;
    if (session.StartPiece(piece.u, piece.t_end)) {
      bool root = false;
      const IntegratedState s = session.Advance(piece.t_end, &root);
      if (root) return s.t;
    }
    session.FinishPiece();
  }
  if (session.state().D >= distance) return session.state().t;
  return std::nullopt;
}

struct EventIntegrator::Impl {
  Impl(const CvodesOptions& options, double a, double b, double E0)
      : session(options, a, b, E0, std::nullopt, /*event_roots=*/true) {}
  Session session;
};

EventIntegrator::EventIntegrator(const CvodesOptions& options, double a, double b, double E0) {
  ValidateOptions(options);
  ValidateModel(a, b, E0);
  impl_ = std::make_unique<Impl>(options, a, b, E0);
}

EventIntegrator::~EventIntegrator() = default;

void EventIntegrator::Start(const IntegratedState& start, double u, double t_stop,
                            const SegmentEvents& events) {
  impl_->session.StartSegment(start, u, t_stop, events);
}

SegmentStop EventIntegrator::Advance(double t_out) {
  SegmentStop stop;
  stop.state = impl_->session.Advance(t_out, &stop.at_event);
  if (stop.at_event) {
    int found[kNumEventRoots] = {0, 0, 0};
    impl_->session.EventRootsFound(found);
    stop.distance = found[0] != 0;
    stop.energy = found[1] != 0;
    stop.speed = found[2] != 0;
  }
  return stop;
}

}  // namespace swimfit
