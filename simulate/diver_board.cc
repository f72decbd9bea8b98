#include "simulate/diver_board.h"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "core/error.h"
#include "kinematics/smoothing.h"
#include "simulate/cvode.h"

namespace divelab::simulate {
namespace {

constexpr double kG = 9.81;

enum class Phase { kAirborneBeforeContact, kContact, kFlight };

// Root functions (fixed set; inactive ones return a constant).
enum Root { kTouchdownRoot, kZeroForceRoot, kBoardRestRoot, kMaxDepressionRoot, kRootCount };

// A movement pattern as a quintic spline through its samples (the kinematics
// stage's own quintic smoother at negligible smoothing), stored per interval
// as Taylor coefficients, so a shift can be any fraction of a frame. The
// smoothness matters: the integrator's step is limited by the smoothness of
// the forcing (with a C1 cubic the optimiser needed 3x more steps). The
// evaluation is written here, not through Eigen's spline module, because it is
// the innermost call of the optimiser and Eigen's allocates; the cursor makes
// the usual call (time moving forward) O(1).
struct Curve {
  std::vector<double> t;
  std::vector<std::array<double, 6>> c;  // per interval: value and derivatives / k!
  mutable size_t cursor = 0;
  void Init(const std::vector<double>& time, const std::vector<double>& values) {
    t = time;
    kinematics::SplineOptions interpolate;
    interpolate.criterion = kinematics::SplineCriterion::kFixed;
    interpolate.lambda_s5 = 1e-22;
    const kinematics::SplineSmoother smoother(time, values, std::vector<double>(time.size(), 1.0));
    const kinematics::QuinticSpline spline = smoother.Fit(interpolate).spline;
    c.resize(time.size() - 1);
    const double factorial[6] = {1, 1, 2, 6, 24, 120};
    for (size_t k = 0; k + 1 < time.size(); ++k) {
      // Just inside the interval, so each derivative is this piece's.
      const double h = time[k + 1] - time[k];
      for (int d = 0; d < 6; ++d) {
        c[k][d] = spline.Evaluate(time[k] + 1e-9 * h, d) / factorial[d];
      }
      // Shift the expansion point back to time[k] exactly (first order is plenty at 1e-9 h).
      for (int d = 0; d < 5; ++d) c[k][d] -= (d + 1) * c[k][d + 1] * 1e-9 * h;
    }
  }
  double operator()(double x) const {
    const size_t last = t.size() - 2;
    size_t k = std::min(cursor, last);
    if (x < t[k] || x > t[k + 1]) {
      if (k < last && x > t[k + 1] && x <= t[k + 2]) {
        ++k;
      } else {
        const auto it = std::upper_bound(t.begin(), t.end(), x);
        k = it == t.begin() ? 0 : std::min(static_cast<size_t>(it - t.begin()) - 1, last);
      }
      cursor = k;
    }
    const double u = x - t[k];
    const auto& a = c[k];
    return a[0] + u * (a[1] + u * (a[2] + u * (a[3] + u * (a[4] + u * a[5]))));
  }
};

}  // namespace

void DiverBoardOptions::Check() const {
  board.Check("board");
  if (!(contact_mass_fraction >= 0 && contact_mass_fraction <= 1)) {
    throw Error(fmt::format("must be in [0, 1], got {}", contact_mass_fraction),
                {.key = "simulate.contact_mass_fraction"});
  }
  if (!depart_on_zero_force && !depart_at_board_rest) {
    throw Error("at least one take-off criterion must be on",
                {.key = "simulate.depart_on_zero_force"});
  }
  // The bounds keep a run finite: finer than 0.1 ms a simulation.csv of a
  // few seconds grows without use (the solver's own steps are adaptive).
  RequireRange(output_step_s, 1e-4, 0.1, "simulate.output_step_s", "s");
  RequireRange(flight_after_takeoff_s, 0, 5, "simulate.flight_after_takeoff_s", "s");
  RequireRange(relative_tolerance, 1e-12, 1e-2, "simulate.relative_tolerance");
  RequireRange(absolute_tolerance, 1e-15, 1e-2, "simulate.absolute_tolerance");
  RequireRange(max_duration_s, 0.01, 10, "simulate.max_duration_s", "s");
}

struct DiverBoardSimulator::Impl {
  DiverBoardOptions options;
  Performance perf;
  int n = 0;     // segments
  int size = 0;  // state: y[n], v[n], board y, board v
  double mass = 0;
  std::vector<Curve> curves;
  bool feet_move = false;  // feet over toes measured (else the thesis's constant height)
  Curve feet_h, feet_v, feet_a;
  // Per run:
  Phase phase = Phase::kAirborneBeforeContact;
  std::vector<double> shifts;
  std::vector<double> d;     // relative offsets d_i (work space)
  std::vector<double> work;  // accelerations (work space)
  std::vector<double> pos_work, vel_work, dy_work, dv_work, state;  // per-run work space
  bool outside = false;
  double outside_time = 0;
  int outside_pattern = 0;
  std::unique_ptr<Cvode> cvode;

  // d_i(t) = sum_{j >= i} r_j(t - s_j), d_n = 0; returns sum m_i d_i.
  double Offsets(double t) {
    double weighted = 0;
    double acc = 0;
    d[n - 1] = 0;
    for (int j = n - 2; j >= 0; --j) {
      const double tau = t - shifts[j];
      double r = 0;
      if (tau < perf.time_s.front() || tau > perf.time_s.back()) {
        if (!outside) {
          outside = true;
          outside_time = tau;
          outside_pattern = j;
        }
      } else {
        r = curves[j](tau);
      }
      acc += r;
      d[j] = acc;
    }
    for (int i = 0; i < n; ++i) weighted += perf.masses_kg[i] * d[i];
    return weighted;
  }

  // The feet move over the toes with the ankle pattern's shift, held at the
  // ends of the recording.
  double FeetTime(double t) const {
    return std::clamp(t - shifts[n - 2], perf.time_s.front(), perf.time_s.back());
  }

  // Feet centre of mass above the toes (position, velocity, acceleration).
  void FeetOverToes(double t, double* h, double* hv, double* ha) const {
    if (!feet_move) {
      *h = perf.feet_height_m;
      *hv = *ha = 0;
      return;
    }
    const double tau = FeetTime(t);
    *h = feet_h(tau);
    *hv = feet_v(tau);
    *ha = feet_a(tau);
  }

  // Accelerations for the current phase; returns the contact force on the diver.
  double Accelerations(double t, const double* y, double* a, double* board_a) {
    const double weighted = Offsets(t);
    const double ha = feet_move ? feet_a(FeetTime(t)) : 0.0;  // only the acceleration is needed
    const double yb = y[2 * n], vb = y[2 * n + 1];
    const LumpedBoard& b = options.board;
    const double spring = -b.stiffness_n_per_m * yb - b.damping_n_s_per_m * vb;
    double feet_a = 0, force = 0;
    if (phase == Phase::kContact && options.rigid_floor) {
      // The toes stand on the floor; the feet move over them by h(t).
      *board_a = 0;
      feet_a = ha;
      force = mass * (feet_a + kG) + weighted;
    } else if (phase == Phase::kContact) {
      // The toes ride the board; the feet move over them by h(t).
      *board_a = (-mass * kG + spring - weighted - mass * ha) / (mass + b.effective_mass_kg);
      feet_a = *board_a + ha;
      force = mass * (feet_a + kG) + weighted;
    } else {
      *board_a = options.rigid_floor ? 0.0 : spring / b.effective_mass_kg;
      feet_a = -kG - weighted / mass;
    }
    for (int i = 0; i < n; ++i) a[i] = feet_a + d[i];
    return force;
  }

  static int Rhs(double t, const double* y, double* ydot, void* user) {
    auto* self = static_cast<Impl*>(user);
    const int n = self->n;
    double board_a = 0;
    self->Accelerations(t, y, ydot + n, &board_a);
    for (int i = 0; i < n; ++i) ydot[i] = y[n + i];
    ydot[2 * n] = y[2 * n + 1];
    ydot[2 * n + 1] = board_a;
    return 0;
  }

  static int Roots(double t, const double* y, double* g, void* user) {
    auto* self = static_cast<Impl*>(user);
    const int n = self->n;
    for (int r = 0; r < kRootCount; ++r) g[r] = 1.0;
    if (self->phase == Phase::kAirborneBeforeContact) {
      double h, hv, ha;
      self->FeetOverToes(t, &h, &hv, &ha);
      g[kTouchdownRoot] = y[n - 1] - h - y[2 * n];
    } else if (self->phase == Phase::kContact) {
      double board_a = 0;
      const double force = self->Accelerations(t, y, self->work.data(), &board_a);
      if (self->options.rigid_floor) {
        // The floor only pushes; the dip's bottom is where the CG turns up.
        g[kZeroForceRoot] = force;
        g[kMaxDepressionRoot] = self->Cg(y, n);
      } else {
        if (self->options.depart_on_zero_force) g[kZeroForceRoot] = force;
        if (self->options.depart_at_board_rest) g[kBoardRestRoot] = y[2 * n];
        g[kMaxDepressionRoot] = y[2 * n + 1];
      }
    }
    return 0;
  }

  double Cg(const double* y, int offset) const {
    double s = 0;
    for (int i = 0; i < n; ++i) s += perf.masses_kg[i] * y[offset + i];
    return s / mass;
  }

  void Sample(double t, const double* y, Trajectory* tr) {
    std::vector<double> a(n);
    double board_a = 0;
    const double force = Accelerations(t, y, a.data(), &board_a);
    tr->time_s.push_back(t);
    double kinetic = 0, cg_a = 0;
    for (int i = 0; i < n; ++i) {
      tr->y_m[i].push_back(y[i]);
      tr->vy_m_per_s[i].push_back(y[n + i]);
      tr->ay_m_per_s2[i].push_back(a[i]);
      kinetic += 0.5 * perf.masses_kg[i] * y[n + i] * y[n + i];
      cg_a += perf.masses_kg[i] * a[i] / mass;
    }
    const LumpedBoard& b = options.board;
    tr->board_y_m.push_back(y[2 * n]);
    tr->board_vy_m_per_s.push_back(y[2 * n + 1]);
    tr->board_ay_m_per_s2.push_back(board_a);
    tr->cg_y_m.push_back(Cg(y, 0));
    tr->cg_vy_m_per_s.push_back(Cg(y, n));
    tr->cg_ay_m_per_s2.push_back(cg_a);
    tr->contact_force_n.push_back(phase == Phase::kContact ? force : 0.0);
    tr->phase.push_back(phase == Phase::kAirborneBeforeContact ? "hurdle"
                        : phase == Phase::kContact             ? "contact"
                                                               : "flight");
    tr->energy_j.push_back(kinetic + mass * kG * Cg(y, 0) +
                           0.5 * b.effective_mass_kg * y[2 * n + 1] * y[2 * n + 1] +
                           0.5 * b.stiffness_n_per_m * y[2 * n] * y[2 * n]);
  }
};

DiverBoardSimulator::DiverBoardSimulator(const DiverBoardOptions& options,
                                         const Performance& performance)
    : impl_(std::make_unique<Impl>()) {
  options.Check();
  performance.Check();
  Impl& s = *impl_;
  s.options = options;
  s.perf = performance;
  s.n = static_cast<int>(performance.segments());
  s.size = 2 * s.n + 2;
  s.mass = performance.total_mass_kg();
  s.curves.resize(s.n - 1);
  for (int j = 0; j < s.n - 1; ++j) s.curves[j].Init(s.perf.time_s, s.perf.patterns[j]);
  s.feet_move = !s.perf.feet_over_toes_m.empty();
  if (s.feet_move) {
    s.feet_h.Init(s.perf.time_s, s.perf.feet_over_toes_m);
    s.feet_v.Init(s.perf.time_s, s.perf.feet_over_toes_vy_m_per_s);
    s.feet_a.Init(s.perf.time_s, s.perf.feet_over_toes_ay_m_per_s2);
  }
  s.d.resize(s.n);
  s.work.resize(s.n);
  s.pos_work.resize(s.n);
  s.vel_work.resize(s.n);
  s.dy_work.resize(s.n);
  s.dv_work.resize(s.n);
  s.state.resize(s.size);
  s.cvode = std::make_unique<Cvode>(s.size, kRootCount, &Impl::Rhs, &Impl::Roots, &s,
                                    options.relative_tolerance, options.absolute_tolerance);
}

DiverBoardSimulator::~DiverBoardSimulator() = default;

const Performance& DiverBoardSimulator::performance() const { return impl_->perf; }
const DiverBoardOptions& DiverBoardSimulator::options() const { return impl_->options; }

namespace {

// The board under a standing diver at the start of the press: as tracked, or
// the static deflection M g / k below rest.
double StandingBoardY(const DiverBoardSimulator::Impl& s) {
  if (s.options.rigid_floor) return 0.0;
  if (std::isfinite(s.perf.board_y_at_start_m)) return s.perf.board_y_at_start_m;
  return -s.mass * kG / s.options.board.stiffness_n_per_m;
}

}  // namespace

TakeoffState DiverBoardSimulator::Run(SimulationStart start, const std::vector<double>& shifts_s,
                                      Trajectory* record) {
  Impl& s = *impl_;
  const int n = s.n;
  if (static_cast<int>(shifts_s.size()) != n - 1) {
    throw Error(fmt::format("{} shifts given for {} movement patterns", shifts_s.size(), n - 1));
  }
  s.shifts = shifts_s;
  s.outside = false;
  if (record != nullptr) {
    *record = Trajectory{};
    record->y_m.resize(n);
    record->vy_m_per_s.resize(n);
    record->ay_m_per_s2.resize(n);
  }

  if (start == SimulationStart::kHurdle && s.perf.standing) {
    throw Error("a standing take-off has no hurdle flight to start from", {.key = "optimise.mode"},
                "simulate from the board contact (optimise.mode: contact; no --hurdle)");
  }
  const double t0 =
      start == SimulationStart::kTouchdown ? s.perf.touchdown_s : s.perf.hurdle_start_s;
  // Initial state. Executing a movement earlier or later means that at the
  // start the body is correspondingly further along in it: each adjacent
  // pair's relative position and velocity are the observed ones at t0 - s_j.
  // (Keeping the observed relative velocities while shifting their derivative
  // would leave a relative-velocity offset that never decays and feeds straight
  // into the CG.) The CG keeps its observed velocity; in board-contact mode the
  // toes start on the board at rest, in hurdle mode the CG keeps its observed height.
  std::vector<double>& y = s.state;
  std::fill(y.begin(), y.end(), 0.0);
  {
    std::vector<double>& pos = s.pos_work;
    std::vector<double>& vel = s.vel_work;
    s.perf.StateAt(t0, pos.data(), vel.data());
    double cg_y = 0, cg_v = 0;
    for (int i = 0; i < n; ++i) {
      cg_y += s.perf.masses_kg[i] * pos[i] / s.mass;
      cg_v += s.perf.masses_kg[i] * vel[i] / s.mass;
    }
    std::vector<double>& dy = s.dy_work;  // segment i minus the lowest segment
    std::vector<double>& dv = s.dv_work;
    dy[n - 1] = dv[n - 1] = 0.0;
    for (int j = n - 2; j >= 0; --j) {
      s.perf.StateAt(t0 - shifts_s[j], pos.data(), vel.data());
      dy[j] = dy[j + 1] + pos[j] - pos[j + 1];
      dv[j] = dv[j + 1] + vel[j] - vel[j + 1];
    }
    double my = 0, mv = 0;
    for (int i = 0; i < n; ++i) {
      my += s.perf.masses_kg[i] * dy[i] / s.mass;
      mv += s.perf.masses_kg[i] * dv[i] / s.mass;
    }
    double lowest = cg_y - my;
    if (start == SimulationStart::kTouchdown) {
      double h, hv, ha;
      s.FeetOverToes(t0, &h, &hv, &ha);
      lowest = h;  // toes at the board's rest position (y = 0)
      if (s.perf.standing) lowest += StandingBoardY(s);  // ... or on the loaded board
    }
    const double lowest_v = cg_v - mv;
    for (int i = 0; i < n; ++i) {
      y[i] = lowest + dy[i];
      y[n + i] = lowest_v + dv[i];
    }
  }
  TakeoffState out;
  if (s.options.rigid_floor) out.max_depression_s = t0;  // a squat jump starts at its bottom
  const double t_end = t0 + s.options.max_duration_s;
  const LumpedBoard& board = s.options.board;

  auto touchdown = [&](double t) {
    // The toes stand on the board from now on, and the feet exchange momentum
    // with a reduced board mass: the board takes the toes' velocity.
    const double mc = s.options.contact_mass_fraction * board.effective_mass_kg;
    const double mf = s.perf.masses_kg[n - 1];
    double h, hv, ha;
    s.FeetOverToes(t, &h, &hv, &ha);
    out.touchdown_s = t;
    out.touchdown_momentum_kg_m_per_s = mf * y[2 * n - 1] + mc * y[2 * n + 1];
    const double vb = (out.touchdown_momentum_kg_m_per_s - mf * hv) / (mf + mc);
    y[2 * n - 1] = vb + hv;
    y[2 * n + 1] = vb;
    y[2 * n] = y[n - 1] - h;
    out.touchdown_momentum_after_kg_m_per_s = mf * y[2 * n - 1] + mc * y[2 * n + 1];
    s.phase = Phase::kContact;
    s.cvode->Restart(t, y.data());
  };

  double t = t0;
  if (start == SimulationStart::kTouchdown && s.perf.standing) {
    // A standing press: the feet are on the loaded board from the start and
    // move with it; no impact.
    double h, hv, ha;
    s.FeetOverToes(t, &h, &hv, &ha);
    y[2 * n] = StandingBoardY(s);
    y[2 * n + 1] = y[2 * n - 1] - hv;
    if (s.options.rigid_floor) {
      // The toes stand still on the floor: every segment's velocity is its
      // relative one over the feet, the feet's the motion over the toes.
      const double shift = hv - y[2 * n - 1];
      for (int i = 0; i < n; ++i) y[n + i] += shift;
      y[2 * n + 1] = 0;
    }
    out.touchdown_s = t;
    s.phase = Phase::kContact;
    s.cvode->Restart(t, y.data());
    if (record != nullptr) s.Sample(t, y.data(), record);
  } else if (start == SimulationStart::kTouchdown) {
    if (record != nullptr) {
      s.phase = Phase::kAirborneBeforeContact;
      s.Sample(t, y.data(), record);
    }
    touchdown(t);
  } else {
    s.phase = Phase::kAirborneBeforeContact;
    s.cvode->Restart(t, y.data());
  }
  s.cvode->SetRootDirections({-1, -1, +1, +1});
  s.cvode->SetStopTime(t_end);

  double next_out =
      t0 + (record != nullptr && start == SimulationStart::kHurdle ? 0.0 : s.options.output_step_s);
  double flight_end = t_end;
  bool max_depression_seen = false, departed = false;
  while (t < t_end) {
    const double target = record != nullptr ? std::min(next_out, flight_end) : t_end;
    if (record != nullptr && next_out <= t + 1e-12) {
      s.Sample(t, y.data(), record);
      next_out += s.options.output_step_s;
      continue;
    }
    const bool root = s.cvode->Advance(target, &t, y.data());
    if (!root) {
      if (record != nullptr && std::abs(t - next_out) < 1e-9) {
        s.Sample(t, y.data(), record);
        next_out += s.options.output_step_s;
      }
      if (t >= flight_end - 1e-12) break;
      continue;
    }
    const auto found = s.cvode->RootsFound();
    if (s.phase == Phase::kAirborneBeforeContact && found[kTouchdownRoot] != 0) {
      touchdown(t);
      continue;
    }
    if (s.phase == Phase::kContact) {
      if (found[kMaxDepressionRoot] != 0 && !max_depression_seen) {
        max_depression_seen = true;
        out.max_depression_s = t;
        out.max_depression_m = y[2 * n];  // on the floor, 0
      }
      // Departure only in the recoil: a contact force brushing zero while the
      // board still goes down (the legs flexing fast just after touchdown) is
      // a momentary unloading the lumped model cannot separate on, not a
      // take-off 10 ms after landing.
      // On the floor, a push that vanishes with the CG going up (a squat
      // jump has no dip whose bottom would be seen).
      const bool recoil = max_depression_seen || (s.options.rigid_floor && s.Cg(y.data(), n) > 0);
      const bool depart = recoil && (found[kZeroForceRoot] != 0 || found[kBoardRestRoot] != 0);
      if (depart) {
        departed = true;
        out.takeoff_s = t;
        out.cg_y_m = s.Cg(y.data(), 0);
        out.cg_vy_m_per_s = s.Cg(y.data(), n);
        out.height_m = out.cg_y_m + out.cg_vy_m_per_s * out.cg_vy_m_per_s / (2 * kG);
        if (record == nullptr) break;
        s.phase = Phase::kFlight;
        s.cvode->Restart(t, y.data());
        flight_end = std::min(t_end, t + s.options.flight_after_takeoff_s);
        s.cvode->SetStopTime(flight_end);
      }
    }
  }
  out.steps = s.cvode->Steps();
  if (record != nullptr) out.solver_statistics = s.cvode->Statistics();
  if (!departed) {
    throw Error(fmt::format("no take-off within {} s of the start (t = {:.3f} s)",
                            s.options.max_duration_s, t0),
                {.key = "simulate.max_duration_s"},
                "check the board stiffness and the movement patterns");
  }
  if (s.outside && s.options.outside_data == OutsideData::kError) {
    const double shift = s.shifts[s.outside_pattern];
    const std::string& name = s.perf.pattern_names.at(s.outside_pattern);
    const std::string range = fmt::format("outside the recording ({:.3f}..{:.3f} s)",
                                          s.perf.time_s.front(), s.perf.time_s.back());
    // Only a shifted pattern is the optimisation's doing; an unshifted one
    // means the simulation itself runs past the recorded movement.
    if (shift != 0) {
      throw Error(
          fmt::format("movement pattern '{}' shifted by {:+.3f} s needs data at {:.3f} s, {}", name,
                      shift, s.outside_time, range),
          {.key = "optimise.shift_range_s"},
          "narrow the shift range, record longer, or set simulate.outside_data: zero "
          "(no relative acceleration outside the recording)");
    }
    throw Error(fmt::format("the simulation needs movement pattern '{}' at {:.3f} s, {}: the "
                            "board contact lasts longer than the recorded movement",
                            name, s.outside_time, range),
                {.key = "simulate.outside_data"},
                "record the whole board contact, or set simulate.outside_data: zero (no "
                "relative acceleration outside the recording)");
  }
  return out;
}

}  // namespace divelab::simulate
