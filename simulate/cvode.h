// A small RAII wrapper around SUNDIALS CVODE (Adams method, fixed-point
// iteration: the diver-board system is not stiff) with root finding. Return
// codes become divelab::Error with the time and state.
#pragma once

#include <sundials/sundials_context.h>
#include <sundials/sundials_nonlinearsolver.h>
#include <sundials/sundials_nvector.h>

#include <vector>

namespace divelab::simulate {

class Cvode {
 public:
  /// ydot = f(t, y); return 0 on success. g: `roots` functions of (t, y).
  using Rhs = int (*)(double t, const double* y, double* ydot, void* user);
  using Roots = int (*)(double t, const double* y, double* g, void* user);

  Cvode(int size, int roots, Rhs rhs, Roots root_fn, void* user, double relative_tolerance,
        double absolute_tolerance);
  ~Cvode();
  Cvode(const Cvode&) = delete;
  Cvode& operator=(const Cvode&) = delete;

  /// Restarts the integration at t0 from y0 (after a discontinuity).
  void Restart(double t0, const double* y0);
  /// +1: only rising zero crossings count, -1: falling, 0: both.
  void SetRootDirections(const std::vector<int>& directions);
  /// Never step past this time (the integrator would otherwise overshoot tout).
  void SetStopTime(double t);

  /// Advances to `tout`, or to the first root before it. Writes the state
  /// into y and the time reached into *t. Returns true when a root stopped it.
  bool Advance(double tout, double* t, double* y);
  /// After Advance returned true: which roots fired (1 = rising, -1 = falling, 0).
  const std::vector<int>& RootsFound();
  long Steps() const;
  /// rhs evaluations, error-test failures, nonlinear convergence failures, root evaluations.
  std::vector<long> Statistics() const;

 private:
  [[noreturn]] void Fail(const char* what, int flag, double t) const;
  int size_, roots_;
  std::vector<int> found_, directions_;
  SUNContext context_ = nullptr;
  N_Vector y_ = nullptr;
  void* memory_ = nullptr;
  SUNNonlinearSolver nonlinear_ = nullptr;
};

}  // namespace divelab::simulate
