#include "simulate/optimise.h"

#include <fmt/format.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <thread>

#include "core/error.h"
#include "core/numeric.h"
#include "kinematics/flight.h"

namespace divelab::simulate {
namespace {

// The simulator starts at a given time: a copy of the performance whose
// hurdle start is moved (touchdown mode ignores it).
Performance WithStart(const Performance& p, SimulationStart mode, double start) {
  Performance q = p;
  if (mode == SimulationStart::kHurdle) q.hurdle_start_s = start;
  return q;
}

ShiftRow MakeRow(std::string name, std::vector<double> shifts, const TakeoffState& s,
                 const TakeoffState& executed) {
  ShiftRow r;
  r.name = std::move(name);
  r.shifts_s = std::move(shifts);
  r.state = s;
  r.y_ratio = s.cg_y_m / executed.cg_y_m;
  r.vy_ratio = s.cg_vy_m_per_s / executed.cg_vy_m_per_s;
  r.height_ratio = s.height_m / executed.height_m;
  return r;
}

// The relative displacement of each adjacent pair of segments over the
// recorded contact, integrated from the start state with each pattern
// shifted (positive = later; outside the recording the pattern is zero);
// its recorded range, widened by a margin, is what the body can do.
class BodyRange {
 public:
  BodyRange(const Performance& p, double start_s, double margin_m) : p_(p), margin_m_(margin_m) {
    for (size_t k = 0; k < p.time_s.size(); ++k) {
      if (p.time_s[k] >= start_s && p.time_s[k] <= p.takeoff_s) samples_.push_back(k);
    }
    lo_.assign(p.patterns.size(), 0.0);
    hi_.assign(p.patterns.size(), 0.0);
    for (size_t j = 0; j < p.patterns.size(); ++j) {
      const std::vector<double> d = Displacement(j, 0.0);
      if (d.empty()) continue;
      lo_[j] = *std::min_element(d.begin(), d.end()) - margin_m;
      hi_[j] = *std::max_element(d.begin(), d.end()) + margin_m;
    }
  }

  bool Feasible(const std::vector<double>& shifts) const {
    if (margin_m_ < 0 || samples_.size() < 3) return true;
    for (size_t j = 0; j < shifts.size(); ++j) {
      if (shifts[j] == 0) continue;
      for (double v : Displacement(j, shifts[j])) {
        if (v < lo_[j] || v > hi_[j]) return false;
      }
    }
    return true;
  }

 private:
  double PatternAt(size_t j, double t) const {
    const auto& ts = p_.time_s;
    if (t < ts.front() || t > ts.back()) return 0.0;
    const double a = kinematics::InterpolateAt(ts, p_.patterns[j], t);
    return std::isfinite(a) ? a : 0.0;
  }

  // Trapezoidal double integration on the recording's samples.
  std::vector<double> Displacement(size_t j, double shift) const {
    std::vector<double> d;
    if (samples_.empty()) return d;
    const size_t k0 = samples_.front();
    double y = p_.y_m[j][k0] - p_.y_m[j + 1][k0];
    double v = p_.vy_m_per_s[j][k0] - p_.vy_m_per_s[j + 1][k0];
    if (!std::isfinite(y) || !std::isfinite(v)) return d;
    d.push_back(y);
    double a_prev = PatternAt(j, p_.time_s[k0] - shift);
    for (size_t i = 1; i < samples_.size(); ++i) {
      const double t0 = p_.time_s[samples_[i - 1]], t1 = p_.time_s[samples_[i]];
      const double h = t1 - t0, a = PatternAt(j, t1 - shift);
      const double v_next = v + 0.5 * h * (a_prev + a);
      y += 0.5 * h * (v + v_next);
      v = v_next;
      a_prev = a;
      d.push_back(y);
    }
    return d;
  }

  const Performance& p_;
  double margin_m_;
  std::vector<size_t> samples_;
  std::vector<double> lo_, hi_;
};

// A grid point by its index: digit j (base grid_size, the last pattern
// fastest) is pattern j's shift, in steps from -steps_each_way.
using Candidate = std::pair<double, long>;  // screened height (m), grid index

bool Better(const Candidate& a, const Candidate& b) {
  return a.first > b.first || (a.first == b.first && a.second < b.second);
}

// Keeps the `keep` best feasible candidates in `best`, best first.
void KeepBest(std::vector<Candidate>& best, const Candidate& c, int keep) {
  if (!std::isfinite(c.first)) return;
  if (static_cast<int>(best.size()) >= keep && !Better(c, best.back())) return;
  best.insert(std::upper_bound(best.begin(), best.end(), c, Better), c);
  if (static_cast<int>(best.size()) > keep) best.pop_back();
}

// Screens grid points: their take-off heights at the screening tolerance,
// on several threads (each its own simulator, kept from call to call), -inf
// where the body could not move so.
class GridScreen {
 public:
  GridScreen(const DiverBoardOptions& screening, const Performance& started, SimulationStart mode,
             const BodyRange& body, int n_patterns, int grid_size, double step_s, int threads)
      : mode_(mode), body_(body), n_(n_patterns), size_(grid_size), step_s_(step_s) {
    for (int i = 0; i < std::max(1, threads); ++i)
      sims_.push_back(std::make_unique<DiverBoardSimulator>(screening, started));
  }

  int threads() const { return static_cast<int>(sims_.size()); }
  int patterns() const { return n_; }
  int size() const { return size_; }
  long looked_at() const { return looked_at_; }
  long simulated() const { return simulated_; }
  long infeasible() const { return infeasible_; }

  int Digit(long index, int j) const {
    for (int k = n_ - 1; k > j; --k) index /= size_;
    return static_cast<int>(index % size_);
  }
  std::vector<double> Shifts(long index) const {
    std::vector<double> s(static_cast<size_t>(n_));
    for (int j = n_ - 1; j >= 0; --j) {
      s[static_cast<size_t>(j)] = (index % size_ - (size_ - 1) / 2) * step_s_;
      index /= size_;
    }
    return s;
  }
  long Index(const std::vector<double>& shifts) const {
    long index = 0;
    for (double v : shifts) {
      const long d = std::lround(v / step_s_) + (size_ - 1) / 2;
      index = index * size_ + std::clamp<long>(d, 0, size_ - 1);
    }
    return index;
  }

  std::vector<double> Heights(const std::vector<long>& indices) {
    std::vector<double> h(indices.size(), -std::numeric_limits<double>::infinity());
    const size_t n = indices.size();
    const size_t chunk = std::clamp<size_t>(n / (4 * sims_.size()), 1, 64);
    std::atomic<size_t> next{0};
    std::atomic<long> simulated{0}, infeasible{0};
    std::mutex mutex;
    std::exception_ptr failure;
    auto worker = [&](DiverBoardSimulator& sim) {
      try {
        for (size_t start = next.fetch_add(chunk); start < n; start = next.fetch_add(chunk)) {
          for (size_t i = start; i < std::min(n, start + chunk); ++i) {
            const std::vector<double> shifts = Shifts(indices[i]);
            if (!body_.Feasible(shifts)) {
              ++infeasible;
              continue;
            }
            h[i] = sim.Run(mode_, shifts).height_m;
            ++simulated;
          }
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mutex);
        if (!failure) failure = std::current_exception();
        next = n;
      }
    };
    const size_t used = std::min(sims_.size(), (n + chunk - 1) / chunk);
    std::vector<std::thread> pool;
    for (size_t t = 1; t < used; ++t) pool.emplace_back(worker, std::ref(*sims_[t]));
    worker(*sims_[0]);
    for (auto& th : pool) th.join();
    if (failure) std::rethrow_exception(failure);
    looked_at_ += static_cast<long>(n);
    simulated_ += simulated;
    infeasible_ += infeasible;
    return h;
  }

 private:
  SimulationStart mode_;
  const BodyRange& body_;
  int n_, size_;
  double step_s_;
  std::vector<std::unique_ptr<DiverBoardSimulator>> sims_;
  long looked_at_ = 0, simulated_ = 0, infeasible_ = 0;
};

// Coarse to fine: the grid at a stride of the largest power of two that fits
// twice into the steps each way (+-10 steps: every fourth, 5^4 = 625 points),
// then hill climbs over the 3^n - 1 neighbours at that stride, repeated
// while one is higher and the stride halved down to one step, from the
// coarse grid's `coarse_starts` best points and from `starts` (the
// coordinate searches' answers). The take-off height is a smooth function of
// the shifts at the scale of a few frames (the patterns are a body's), so
// the climbs end where the exhaustive grid's optimum is; a test checks it
// on every shipped scene. Returns the `confirm_best` best points screened.
std::vector<Candidate> CoarseToFine(GridScreen& screen, const OptimiseOptions& o,
                                    const std::vector<std::vector<double>>& starts) {
  const int n = screen.patterns(), size = screen.size(), steps = (size - 1) / 2;
  std::map<long, double> known;
  auto heights_of = [&](const std::vector<long>& points) {
    std::vector<long> fresh;
    for (long p : points)
      if (!known.count(p)) fresh.push_back(p);
    std::sort(fresh.begin(), fresh.end());
    fresh.erase(std::unique(fresh.begin(), fresh.end()), fresh.end());
    const std::vector<double> h = screen.Heights(fresh);
    for (size_t i = 0; i < fresh.size(); ++i) known[fresh[i]] = h[i];
  };
  int stride = 1;
  while (4 * stride <= steps) stride *= 2;
  // The coarse grid: each digit on steps + k * stride.
  std::vector<int> digits;
  for (int d = steps % stride; d < size; d += stride) digits.push_back(d);
  std::vector<long> coarse{0};
  for (int j = 0; j < n; ++j) {
    std::vector<long> next;
    for (long c : coarse)
      for (int d : digits) next.push_back(c * size + d);
    coarse.swap(next);
  }
  heights_of(coarse);
  std::vector<Candidate> seeds;
  for (long c : coarse) KeepBest(seeds, {known[c], c}, o.coarse_starts);
  std::vector<long> from;
  for (const auto& s : seeds) from.push_back(s.second);
  for (const auto& s : starts) from.push_back(screen.Index(s));
  heights_of(from);
  long neighbourhood = 1;
  for (int j = 0; j < n; ++j) neighbourhood *= 3;
  std::set<long> climbed;
  for (long x : from) {
    if (!climbed.insert(x).second) continue;
    double hx = known[x];
    for (int s = stride; s >= 1; s /= 2) {
      while (true) {
        std::vector<long> around;
        for (long m = 0; m < neighbourhood; ++m) {
          long index = 0, code = m;
          bool inside = true, moved = false;
          for (int j = 0; j < n; ++j) {
            const int step = static_cast<int>(code % 3) - 1;
            code /= 3;
            const int d = screen.Digit(x, j) + s * step;
            inside = inside && d >= 0 && d < size;
            moved = moved || step != 0;
            index = index * size + d;
          }
          if (inside && moved) around.push_back(index);
        }
        heights_of(around);
        Candidate best{hx, x};
        for (long p : around)
          if (Better({known[p], p}, best)) best = {known[p], p};
        if (!(best.first > hx + 1e-12)) break;
        x = best.second;
        hx = best.first;
      }
    }
  }
  std::vector<Candidate> best;
  for (const auto& [index, h] : known) KeepBest(best, {h, index}, o.confirm_best);
  return best;
}

}  // namespace

void OptimiseOptions::Check() const {
  if (!(shift_range_s >= 0 && shift_range_s <= 0.5)) {
    throw Error(fmt::format("must be in [0, 0.5] s, got {}", shift_range_s),
                {.key = "optimise.shift_range_s"});
  }
  if (step_s != 0) RequireRange(step_s, 1e-4, 0.5, "optimise.step_s", "s (or 0: one frame)");
  RequireRange(threads, 0, 256, "optimise.threads");
  RequireRange(max_sweeps, 1, 1000, "optimise.max_sweeps");
  if (!(grid_relative_tolerance > 0 && grid_relative_tolerance < 1e-2)) {
    throw Error("must be in (0, 0.01)", {.key = "optimise.grid_relative_tolerance"});
  }
  RequireRange(confirm_best, 1, 10000, "optimise.confirm_best");
  RequireRange(coarse_starts, 1, 1000, "optimise.coarse_starts");
  if (!(max_refinement_gain_m >= 0 && max_refinement_gain_m <= 0.5)) {
    throw Error(fmt::format("must be in [0, 0.5] m, got {}", max_refinement_gain_m),
                {.key = "optimise.max_refinement_gain_m"});
  }
  if (!std::isfinite(body_margin_m) || body_margin_m > 1.0) {
    throw Error(fmt::format("must be at most 1 m (negative: no check), got {}", body_margin_m),
                {.key = "optimise.body_margin_m"});
  }
}

double OptimisationStart(const OptimiseOptions& o, const Performance& p) {
  if (o.mode == SimulationStart::kTouchdown) return p.touchdown_s;
  return std::max(p.hurdle_start_s, p.time_s.front() + o.shift_range_s);
}

double HeightGain(const OptimiseOptions& o, const DiverBoardOptions& sim_options,
                  const Performance& perf, const std::vector<double>& shifts_s) {
  DiverBoardSimulator sim(sim_options, WithStart(perf, o.mode, OptimisationStart(o, perf)));
  const std::vector<double> zero(shifts_s.size(), 0.0);
  return sim.Run(o.mode, shifts_s).height_m - sim.Run(o.mode, zero).height_m;
}

double JackknifeGainSd(const OptimiseOptions& o, const DiverBoardOptions& sim_options,
                       const std::vector<Performance>& replicates,
                       const std::vector<double>& shifts_s, int* used) {
  std::vector<double> gains;
  for (const auto& p : replicates) {
    try {
      gains.push_back(HeightGain(o, sim_options, p, shifts_s));
    } catch (const Error&) {
      // A refit whose patterns do not simulate adds nothing.
    }
  }
  if (used != nullptr) *used = static_cast<int>(gains.size());
  return JackknifeSd(gains);
}

OptimisationResult OptimiseTiming(const OptimiseOptions& o, const DiverBoardOptions& sim_options,
                                  const Performance& perf) {
  o.Check();
  OptimisationResult out;
  out.mode = o.mode == SimulationStart::kTouchdown ? "contact" : "hurdle";
  out.start_s = OptimisationStart(o, perf);
  const double frame = (perf.time_s.back() - perf.time_s.front()) / (perf.time_s.size() - 1);
  // One frame by default, but no more than kMaxAutoSteps each way: a
  // high-speed recording would otherwise make the joint grid explode
  // (41^4 points at 200 fps); the sub-frame refinement finds the optimum
  // between grid points anyway.
  constexpr int kMaxAutoSteps = 10, kMaxExhaustiveSteps = 20, kMaxSteps = 5000;
  // Every shift must find its movement patterns inside the recording: a
  // recording that starts late or ends early narrows the range (with a note),
  // unless simulate.outside_data says what lies beyond it.
  double range_s = o.shift_range_s;
  if (sim_options.outside_data == OutsideData::kError) {
    const double room =
        std::min(out.start_s - perf.time_s.front(), perf.time_s.back() - (perf.takeoff_s + 0.05));
    if (room < range_s - 1e-9) {
      if (room < frame - 1e-9) {
        throw Error(fmt::format("shifts need movement patterns before {:.3f} s and after {:.3f} s, "
                                "but the recording covers {:.3f}..{:.3f} s",
                                out.start_s, perf.takeoff_s + 0.05, perf.time_s.front(),
                                perf.time_s.back()),
                    {.key = "simulate.outside_data"},
                    "record more before the touchdown and after the take-off, or set "
                    "simulate.outside_data: zero");
      }
      out.narrowed = fmt::format(
          "the shift range is narrowed from +-{:.3f} s to +-{:.3f} s: the recording covers "
          "{:.3f}..{:.3f} s (optimise.shift_range_s, simulate.outside_data)",
          o.shift_range_s, room, perf.time_s.front(), perf.time_s.back());
      range_s = room;
    }
  }
  out.step_s = o.step_s > 0 ? o.step_s : frame;
  if (o.step_s == 0 && std::floor(range_s / frame + 1e-9) > kMaxAutoSteps) {
    out.step_s = range_s / kMaxAutoSteps;
  }
  out.steps_each_way = static_cast<int>(std::floor(range_s / out.step_s + 1e-9));
  if (out.steps_each_way >
      (o.search != JointSearch::kCoordinate ? kMaxExhaustiveSteps : kMaxSteps)) {
    throw Error(
        fmt::format(
            "a step of {} s over +-{} s makes {} grid steps each way; at most {} "
            "are searched{}",
            out.step_s, range_s, out.steps_each_way,
            o.search != JointSearch::kCoordinate ? kMaxExhaustiveSteps : kMaxSteps,
            o.search != JointSearch::kCoordinate ? " with a joint search (optimise.search)" : ""),
        {.key = "optimise.step_s"},
        "use a coarser step (the refinement goes below it), or 0 for the default");
  }
  const int n_patterns = static_cast<int>(perf.segments()) - 1;
  const int grid_size = 2 * out.steps_each_way + 1;

  const Performance started = WithStart(perf, o.mode, out.start_s);
  DiverBoardSimulator sim(sim_options, started);
  const BodyRange body(perf, out.start_s, o.body_margin_m);
  std::atomic<long> infeasible{0};
  // A shift combination the body cannot perform never wins.
  auto unreachable = [] {
    TakeoffState s;
    s.height_m = -std::numeric_limits<double>::infinity();
    return s;
  };
  auto run = [&](const std::vector<double>& shifts) {
    if (!body.Feasible(shifts)) {
      ++infeasible;
      return unreachable();
    }
    ++out.simulations;
    return sim.Run(o.mode, shifts);
  };
  auto shift_of = [&](int index) { return (index - out.steps_each_way) * out.step_s; };
  const std::vector<double> zero(n_patterns, 0.0);
  const TakeoffState executed = run(zero);
  out.executed = MakeRow("as executed", zero, executed, executed);

  // Jacobi: each pattern alone; then the whole sequence.
  std::vector<double> jacobi_best(n_patterns, 0.0);
  for (int j = 0; j <= n_patterns; ++j) {
    TakeoffState best = executed;
    double best_shift = 0;
    for (int i = 0; i < grid_size; ++i) {
      std::vector<double> shifts = zero;
      if (j < n_patterns) {
        shifts[j] = shift_of(i);
      } else {
        shifts.assign(n_patterns, shift_of(i));
      }
      const TakeoffState s = run(shifts);
      if (s.height_m > best.height_m + 1e-12) {
        best = s;
        best_shift = shift_of(i);
      }
    }
    std::vector<double> shifts = zero;
    if (j < n_patterns) {
      shifts[j] = best_shift;
      jacobi_best[j] = best_shift;
    } else {
      shifts.assign(n_patterns, best_shift);
    }
    out.jacobi.push_back(
        MakeRow(j < n_patterns ? perf.pattern_names[j] : "whole sequence", shifts, best, executed));
  }
  out.jacobi_combined =
      MakeRow("optimised coordination (Jacobi)", jacobi_best, run(jacobi_best), executed);

  // Gauss-Seidel: coordinate ascent until a sweep changes nothing.
  std::vector<double> gs = zero;
  TakeoffState gs_state = executed;
  for (int sweep = 0; sweep < o.max_sweeps; ++sweep) {
    bool changed = false;
    for (int j = 0; j < n_patterns; ++j) {
      for (int i = 0; i < grid_size; ++i) {
        std::vector<double> shifts = gs;
        shifts[j] = shift_of(i);
        if (std::abs(shifts[j] - gs[j]) < 1e-12) continue;
        const TakeoffState s = run(shifts);
        if (s.height_m > gs_state.height_m + 1e-12) {
          gs_state = s;
          gs = shifts;
          changed = true;
        }
      }
    }
    out.gauss_seidel_sweeps = sweep + 1;
    if (!changed) break;
  }
  out.gauss_seidel = MakeRow("optimised coordination (Gauss-Seidel)", gs, gs_state, executed);

  // The joint search. Grid points are screened in parallel at the screening
  // tolerance, each worker with its own simulator; the best `confirm_best`
  // are re-simulated at the model's. The best is the highest h, ties to the
  // lowest grid index: the answer does not depend on the scheduling.
  ShiftRow best_row = out.gauss_seidel;
  out.search = o.search == JointSearch::kGrid           ? "grid"
               : o.search == JointSearch::kCoarseToFine ? "coarse_to_fine"
                                                        : "coordinate";
  if (o.search != JointSearch::kCoordinate) {
    long total = 1;
    for (int j = 0; j < n_patterns; ++j) total *= grid_size;
    DiverBoardOptions screening = sim_options;
    screening.relative_tolerance =
        std::max(sim_options.relative_tolerance, o.grid_relative_tolerance);
    screening.absolute_tolerance = 1e-2 * screening.relative_tolerance;
    GridScreen screen(
        screening, started, o.mode, body, n_patterns, grid_size, out.step_s,
        o.threads > 0 ? o.threads : static_cast<int>(std::thread::hardware_concurrency()));
    out.threads = screen.threads();
    const auto t0 = std::chrono::steady_clock::now();
    // The best few points screened (highest h first; ties to the lowest index).
    std::vector<Candidate> best;
    if (o.search == JointSearch::kGrid) {
      // In slices, so that memory stays that of one slice's heights.
      constexpr long kSlice = 1L << 16;
      std::vector<long> slice;
      for (long start = 0; start < total; start += kSlice) {
        slice.clear();
        for (long i = start; i < std::min(total, start + kSlice); ++i) slice.push_back(i);
        const std::vector<double> h = screen.Heights(slice);
        for (size_t i = 0; i < slice.size(); ++i) KeepBest(best, {h[i], slice[i]}, o.confirm_best);
      }
    } else {
      best = CoarseToFine(screen, o, {zero, jacobi_best, gs});
    }
    out.grid_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.grid_simulations = screen.looked_at();
    out.simulations += screen.simulated();
    infeasible += screen.infeasible();
    // Confirm the candidates at the model's tolerance and keep the best.
    std::vector<double> best_shifts;
    TakeoffState best_state;
    best_state.height_m = -1e300;
    for (const auto& c : best) {
      if (!std::isfinite(c.first)) continue;  // infeasible
      const std::vector<double> shifts = screen.Shifts(c.second);
      const TakeoffState st = run(shifts);
      if (st.height_m > best_state.height_m) {
        best_state = st;
        best_shifts = shifts;
      }
    }
    if (best_shifts.empty()) {  // nothing feasible screened: no shift at all stands
      best_shifts = zero;
      best_state = executed;
    }
    out.grid = MakeRow(o.search == JointSearch::kGrid ? "joint optimum (exhaustive grid)"
                                                      : "joint optimum (coarse to fine)",
                       best_shifts, best_state, executed);
    best_row = out.grid;
    // A coordinate search "missed" when the joint optimum is higher by more
    // than a micrometre of flight height.
    out.jacobi_missed_joint_optimum =
        out.grid.state.height_m > out.jacobi_combined.state.height_m + 1e-6;
    out.gauss_seidel_missed_joint_optimum =
        out.grid.state.height_m > out.gauss_seidel.state.height_m + 1e-6;
  }

  // Sub-frame refinement: golden-section on each pattern within one grid step.
  out.refined = best_row;
  out.refined.name = "refined (sub-frame)";
  if (o.refine) {
    std::vector<double> x = best_row.shifts_s;
    TakeoffState xs = best_row.state;
    const double golden = 0.5 * (std::sqrt(5.0) - 1.0);
    for (int sweep = 0; sweep < 3; ++sweep) {
      for (int j = 0; j < n_patterns; ++j) {
        double a = std::max(-range_s, x[j] - out.step_s);
        double b = std::min(range_s, x[j] + out.step_s);
        auto h_at = [&](double v, TakeoffState* st) {
          std::vector<double> s = x;
          s[j] = v;
          *st = run(s);
          return st->height_m;
        };
        TakeoffState sc, sd;
        double c = b - golden * (b - a), d = a + golden * (b - a);
        double fc = h_at(c, &sc), fd = h_at(d, &sd);
        for (int it = 0; it < 12; ++it) {
          if (fc > fd) {
            b = d;
            d = c;
            fd = fc;
            sd = sc;
            c = b - golden * (b - a);
            fc = h_at(c, &sc);
          } else {
            a = c;
            c = d;
            fc = fd;
            sc = sd;
            d = a + golden * (b - a);
            fd = h_at(d, &sd);
          }
        }
        const bool c_better = fc > fd;
        const double cand = c_better ? c : d;
        const TakeoffState& cs = c_better ? sc : sd;
        if (cs.height_m > xs.height_m) {
          x[j] = cand;
          xs = cs;
        }
      }
    }
    const double over_grid_m = xs.height_m - best_row.state.height_m;
    if (over_grid_m > o.max_refinement_gain_m) {
      out.refinement_rejected = fmt::format(
          "the sub-frame refinement found {:+.1f} cm more than the best timing on the recorded "
          "frames (optimise.max_refinement_gain_m {:.1f} cm): between frames the patterns are "
          "interpolated, so the frames' answer ({:+.1f} cm) is the one given",
          100 * over_grid_m, 100 * o.max_refinement_gain_m,
          100 * (best_row.state.height_m - executed.height_m));
      out.refined.name = "best on the recorded frames (refinement put aside)";
    } else {
      out.refined = MakeRow("refined (sub-frame)", x, xs, executed);
    }
  }
  out.infeasible = infeasible;
  return out;
}

}  // namespace divelab::simulate
