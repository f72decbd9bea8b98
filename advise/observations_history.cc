// Observations of the diver's own history: this dive against the athlete's earlier ones.
#include "advise/observation_builder.h"

namespace divelab::advise {

// "Usual" is the diver's own: the median (robust to one bad dive) of the
// flight rise, and the mean and spread of the hurdle drop, over the earlier
// dives of the same dive on the same board (Sanders & Wilson 1988: height
// depends on the dive, so like is compared with like).
void ObservationBuilder::History() {
  if (history_ == nullptr) return;
  const auto& h = *history_;
  const std::string whose = fmt::format(
      "{}'s earlier {} on {}", h.athlete,
      h.dive_code.empty() ? "dives of unknown code" : "dives of " + h.dive_code, h.board);
  auto finite = [](const std::vector<double>& v) {
    std::vector<double> out;
    for (double x : v)
      if (std::isfinite(x)) out.push_back(x);
    return out;
  };
  const std::vector<double> rises = finite(h.flight_rise_m);
  const std::vector<double> drops = finite(h.hurdle_drop_m);
  if (out_.not_measured_.count("lacks_flight_height") == 0 && takeoff_ >= 0 && k_.flight.valid) {
    if (static_cast<int>(rises.size()) < h.min_dives) {
      Skip("lacks_flight_height",
           fmt::format("{} of {} known; {} needed to say what is usual (history.min_dives)",
                       rises.size(), whose, h.min_dives));
    } else {
      const auto& f = k_.flight;
      const double rise = f.apex_height_m - f.y0_m;
      const double usual = Median(rises);
      const double threshold = h.flight_fraction_of_usual * usual;
      // The rise's sd: the apex's and the take-off height's, independent fits of one parabola
      // (an upper bound), and at least 1 cm.
      const double sd = std::max(0.01, std::hypot(f.apex_height_sd_m, f.y0_sd_m));
      Emit("lacks_flight_height",
           Compare(false, "CG rise from take-off to the apex (m)", rise, threshold, sd,
                   f.apex_time_s, -1),
           kHigh, Confidence(takeoff_ + 1, flight_end_),
           fmt::format("against {}: median rise {:.3f} m over {} dives ({}), threshold {:.0f}%",
                       whose, usual, rises.size(), Join(rises, 3),
                       100 * h.flight_fraction_of_usual));
    }
  }
  if (!hurdle_ || !k_.hurdle.valid) {
    Skip("hurdle_height_usual", k_.phases.approach == kinematics::Approach::kStanding
                                    ? "a standing take-off has no hurdle"
                                    : "the hurdle flight is not in the recording");
  } else if (static_cast<int>(drops.size()) < h.min_dives) {
    Skip("hurdle_height_usual",
         fmt::format("{} hurdles of {} known; {} needed to say what is usual (history.min_dives)",
                     drops.size(), whose, h.min_dives));
  } else {
    const double vy = k_.hurdle.vy0_m_per_s;
    const double drop = vy * vy / (2 * kinematics::kGravity_m_per_s2);
    double mean = 0;
    for (double d : drops) mean += d;
    mean /= static_cast<double>(drops.size());
    double var = 0;
    for (double d : drops) var += (d - mean) * (d - mean);
    const double spread = drops.size() > 1 ? std::sqrt(var / (drops.size() - 1.0)) : 0.0;
    const double threshold = mean - std::max(spread, h.hurdle_tolerance_m);
    // dh = v dv / g from the touchdown velocity's sd.
    const double sd =
        std::max(0.005, std::abs(vy) * k_.hurdle.vy0_sd_m_per_s / kinematics::kGravity_m_per_s2);
    Emit("hurdle_height_usual",
         Compare(true, "hurdle drop to touchdown, v^2/2g (m)", drop, threshold, sd,
                 t(k_.phases.touchdown.index), frame(k_.phases.touchdown.index)),
         kHigh, Confidence(k_.phases.touchdown.index),
         fmt::format("against {}: mean drop {:.3f} m, sd {:.3f} m over {} hurdles ({})", whose,
                     mean, spread, drops.size(), Join(drops, 3)));
  }
}

}  // namespace divelab::advise
