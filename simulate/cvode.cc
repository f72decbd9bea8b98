#include "simulate/cvode.h"

#include <cvode/cvode.h>
#include <fmt/format.h>
#include <nvector/nvector_serial.h>
#include <sunnonlinsol/sunnonlinsol_fixedpoint.h>

#include <algorithm>

#include "core/error.h"

namespace divelab::simulate {
namespace {

struct Callbacks {
  Cvode::Rhs rhs;
  Cvode::Roots roots;
  void* user;
};

// CVODE's C callbacks, forwarding to the plain function pointers.
int RhsThunk(sunrealtype t, N_Vector y, N_Vector ydot, void* data) {
  auto* cb = static_cast<Callbacks*>(data);
  return cb->rhs(t, N_VGetArrayPointer(y), N_VGetArrayPointer(ydot), cb->user);
}
int RootThunk(sunrealtype t, N_Vector y, sunrealtype* g, void* data) {
  auto* cb = static_cast<Callbacks*>(data);
  return cb->roots(t, N_VGetArrayPointer(y), g, cb->user);
}

}  // namespace

Cvode::Cvode(int size, int roots, Rhs rhs, Roots root_fn, void* user, double rtol, double atol)
    : size_(size), roots_(roots) {
  if (SUNContext_Create(nullptr, &context_) != 0) throw Error("SUNDIALS: cannot create a context");
  y_ = N_VNew_Serial(size, context_);
  N_VConst(0.0, y_);
  memory_ = CVodeCreate(CV_ADAMS, context_);
  if (y_ == nullptr || memory_ == nullptr) throw Error("SUNDIALS: out of memory");
  int flag = CVodeInit(memory_, RhsThunk, 0.0, y_);
  if (flag != CV_SUCCESS) Fail("CVodeInit", flag, 0.0);
  auto* cb = new Callbacks{rhs, root_fn, user};
  CVodeSetUserData(memory_, cb);
  CVodeSStolerances(memory_, rtol, atol);
  nonlinear_ = SUNNonlinSol_FixedPoint(y_, 0, context_);
  CVodeSetNonlinearSolver(memory_, nonlinear_);
  CVodeSetMaxNumSteps(memory_, 100000);
  // Measured on the optimiser's simulations: most of a run is CVODE's own
  // per-step work, whose Nordsieck predictor grows with the square of the
  // order; order 5 and two corrector iterations are ~10 % cheaper than the
  // defaults (12, 3) for the same take-off state to 1e-6 m.
  CVodeSetMaxOrd(memory_, 5);
  CVodeSetMaxNonlinIters(memory_, 2);
  // Failures are turned into divelab::Error below; CVODE should not print.
  CVodeSetErrHandlerFn(
      memory_, [](int, const char*, const char*, char*, void*) {}, nullptr);
  if (roots > 0) CVodeRootInit(memory_, roots, RootThunk);
  CVodeSetNoInactiveRootWarn(memory_);
}

Cvode::~Cvode() {
  if (memory_ != nullptr) {
    void* data = nullptr;
    CVodeGetUserData(memory_, &data);
    delete static_cast<Callbacks*>(data);
    CVodeFree(&memory_);
  }
  if (nonlinear_ != nullptr) SUNNonlinSolFree(nonlinear_);
  if (y_ != nullptr) N_VDestroy(y_);
  if (context_ != nullptr) SUNContext_Free(&context_);
}

void Cvode::Restart(double t0, const double* y0) {
  std::copy(y0, y0 + size_, N_VGetArrayPointer(y_));
  const int flag = CVodeReInit(memory_, t0, y_);
  if (flag != CV_SUCCESS) Fail("CVodeReInit", flag, t0);
}

void Cvode::SetRootDirections(const std::vector<int>& directions) {
  directions_ = directions;
  CVodeSetRootDirection(memory_, directions_.data());
}

void Cvode::SetStopTime(double t) { CVodeSetStopTime(memory_, t); }

bool Cvode::Advance(double tout, double* t, double* y) {
  const int flag = CVode(memory_, tout, y_, t, CV_NORMAL);
  std::copy(N_VGetArrayPointer(y_), N_VGetArrayPointer(y_) + size_, y);
  if (flag < 0) Fail("CVode", flag, *t);
  return flag == CV_ROOT_RETURN;
}

const std::vector<int>& Cvode::RootsFound() {
  found_.assign(roots_, 0);
  CVodeGetRootInfo(memory_, found_.data());
  return found_;
}

long Cvode::Steps() const {
  long steps = 0;
  CVodeGetNumSteps(memory_, &steps);
  return steps;
}

std::vector<long> Cvode::Statistics() const {
  long rhs = 0, etf = 0, ncf = 0, roots = 0;
  CVodeGetNumRhsEvals(memory_, &rhs);
  CVodeGetNumErrTestFails(memory_, &etf);
  CVodeGetNumNonlinSolvConvFails(memory_, &ncf);
  CVodeGetNumGEvals(memory_, &roots);
  return {rhs, etf, ncf, roots};
}

void Cvode::Fail(const char* what, int flag, double t) const {
  std::string state;
  if (y_ != nullptr) {
    const double* y = N_VGetArrayPointer(y_);
    for (int i = 0; i < size_; ++i) state += fmt::format("{}{:.6g}", i ? ", " : "", y[i]);
  }
  throw Error(fmt::format("the ODE solver failed in {} ({}) at t = {:.6f} s, state [{}]", what,
                          CVodeGetReturnFlagName(flag), t, state),
              {}, "check the board and movement-pattern inputs for non-physical values");
}

}  // namespace divelab::simulate
