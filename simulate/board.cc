#include "simulate/board.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <numbers>

#include "core/error.h"

namespace divelab::simulate {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

size_t Bracket(const std::vector<double>& grid, double v) {
  // Index i with grid[i] <= v < grid[i+1], clamped to the end cells.
  size_t i = 0;
  while (i + 2 < grid.size() && v > grid[i + 1]) ++i;
  return i;
}

}  // namespace

void LumpedBoard::Check(const std::string& prefix) const {
  if (!(stiffness_n_per_m > 0)) {
    throw Error(fmt::format("must be > 0 N/m, got {}", stiffness_n_per_m),
                {.key = prefix + ".stiffness_n_per_m"}, "a board pushes back: give its stiffness");
  }
  if (!(effective_mass_kg > 0)) {
    throw Error(fmt::format("must be > 0 kg, got {}", effective_mass_kg),
                {.key = prefix + ".effective_mass_kg"});
  }
  if (!(damping_n_s_per_m >= 0)) {
    throw Error(fmt::format("must be >= 0 N s/m, got {}", damping_n_s_per_m),
                {.key = prefix + ".damping_n_s_per_m"});
  }
}

double LumpedBoard::PeriodS() const {
  const double w2 = stiffness_n_per_m / effective_mass_kg -
                    std::pow(damping_n_s_per_m / (2 * effective_mass_kg), 2);
  return kTwoPi / std::sqrt(w2);
}

BoardDefinition ReadBoardDefinition(const ConfigSection& root, const std::string& source) {
  BoardDefinition b;
  b.source = source;
  b.name = root.GetString("name", "");
  if (b.name.empty()) throw Error("a board needs a name", {.key = "name"});
  b.length_m = root.GetDouble("length_m", 0);
  b.width_m = root.GetDouble("width_m", 0);
  b.nominal_mass_kg = root.GetDouble("nominal_mass_kg", 0);
  if (!(b.length_m > 0)) throw Error("must be > 0", {.key = "length_m"});
  const ConfigSection settings = root.Section("fulcrum_settings_m");
  for (const char* s : {"ahead", "centered", "back"}) {
    if (settings.Has(s)) b.fulcrum_settings_m[s] = settings.GetDouble(s, 0);
  }
  const ConfigSection beam = root.Section("beam");
  b.youngs_modulus_pa = beam.GetDouble("youngs_modulus_pa", 0);
  b.density_kg_per_m3 = beam.GetDouble("density_kg_per_m3", 0);
  // Elements: a list of [x_start, x_end, I, A] rows.
  const std::vector<double> none;
  int i = 0;
  for (const auto& row : beam.GetRows("elements", 4)) {
    BeamElement e{row[0], row[1], row[2], row[3]};
    if (!(e.x_end_m > e.x_start_m) || !(e.second_moment_m4 > 0) || !(e.area_m2 > 0)) {
      throw Error(fmt::format("element {} needs x_start < x_end and positive I and A", i + 1),
                  {.key = "beam.elements"});
    }
    if (i > 0 && std::abs(e.x_start_m - b.elements.back().x_end_m) > 1e-9) {
      throw Error(fmt::format("element {} does not start where element {} ends", i + 1, i),
                  {.key = "beam.elements"});
    }
    b.elements.push_back(e);
    ++i;
  }
  const ConfigSection meas = root.Section("measurements");
  for (const auto& m : meas.GetMaps("static")) {
    StaticTest t;
    t.fulcrum_m = m.GetDouble("fulcrum_m", 0);
    t.x_m = m.GetDouble("x_m", -1);
    t.loads_n = m.GetDoubleList("loads_n", {});
    t.deflections_m = m.GetDoubleList("deflections_m", {});
    if (t.loads_n.size() != t.deflections_m.size() || t.loads_n.size() < 2) {
      throw Error("loads_n and deflections_m need the same number (>= 2) of values",
                  {.key = m.Path("loads_n")});
    }
    b.static_tests.push_back(t);
  }
  for (const auto& m : meas.GetMaps("vibration")) {
    VibrationTest t;
    t.fulcrum_m = m.GetDouble("fulcrum_m", 0);
    t.x_m = m.GetDouble("x_m", -1);
    t.period_s = m.GetDouble("period_s", 0);
    t.decay_slope_per_s = m.GetDouble("decay_slope_per_s", 0);
    t.stiffness_n_per_m = m.GetDouble("stiffness_n_per_m", 0);
    if (!(t.period_s > 0)) throw Error("must be > 0", {.key = m.Path("period_s")});
    b.vibration_tests.push_back(t);
  }
  return b;
}

BoardDefinition LoadBoardDefinition(const std::string& path) {
  auto config = Config::Load(path);
  return ReadOptions(*config,
                     [&](const ConfigSection& root) { return ReadBoardDefinition(root, path); });
}

double FulcrumSetting(const BoardDefinition& board, const std::string& setting,
                      const std::string& key) {
  const auto it = board.fulcrum_settings_m.find(setting);
  if (it != board.fulcrum_settings_m.end()) return it->second;
  try {
    size_t used = 0;
    const double v = std::stod(setting, &used);
    if (used == setting.size() && v > 0 && v < board.length_m) return v;
  } catch (const std::exception&) {
  }
  throw Error(fmt::format("'{}' is neither a named setting of board '{}' nor a distance from "
                          "the free end in metres (0..{})",
                          setting, board.name, board.length_m),
              {.key = key});
}

double RegressionStiffness(const StaticTest& t) {
  double pp = 0, pd = 0;
  for (size_t i = 0; i < t.loads_n.size(); ++i) {
    pp += t.loads_n[i] * t.loads_n[i];
    pd += t.loads_n[i] * t.deflections_m[i];
  }
  if (!(pd > 0)) throw Error("load-deflection data show no deflection");
  return pp / pd;  // 1 / (slope of deflection on load)
}

LumpedBoard FromVibration(double k, double period_s, double slope) {
  const double decay = -slope;  // b / 2m, 1/s
  const double wd = kTwoPi / period_s;
  LumpedBoard b;
  b.stiffness_n_per_m = k;
  b.effective_mass_kg = k / (wd * wd + decay * decay);
  b.damping_n_s_per_m = 2.0 * b.effective_mass_kg * decay;
  return b;
}

// --- TabulatedBoard -------------------------------------------------------------

TabulatedBoard::TabulatedBoard(const BoardDefinition& board, bool extrapolate)
    : name_(board.name), extrapolate_(extrapolate) {
  for (const auto& t : board.static_tests) {
    fulcrums_.push_back(t.fulcrum_m);
    positions_.push_back(t.x_m);
  }
  auto unique = [](std::vector<double>& v) {
    std::sort(v.begin(), v.end());
    v.erase(
        std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) < 1e-9; }),
        v.end());
  };
  unique(fulcrums_);
  unique(positions_);
  if (fulcrums_.size() < 2 || positions_.size() < 2) {
    throw Error(fmt::format("board '{}' needs static tests at >= 2 fulcrum settings and >= 2 "
                            "positions for the table model",
                            board.name),
                {.file = board.source, .key = "measurements.static"});
  }
  const auto nf = static_cast<Eigen::Index>(fulcrums_.size());
  const auto nx = static_cast<Eigen::Index>(positions_.size());
  const double nan = std::nan("");
  static_k_ = Eigen::MatrixXd::Constant(nf, nx, nan);
  dynamic_k_ = mass_ = damping_ = period_ = static_k_;
  auto cell = [&](double f, double x) {
    const auto fi = std::find_if(fulcrums_.begin(), fulcrums_.end(),
                                 [&](double v) { return std::abs(v - f) < 1e-9; });
    const auto xi = std::find_if(positions_.begin(), positions_.end(),
                                 [&](double v) { return std::abs(v - x) < 1e-9; });
    if (fi == fulcrums_.end() || xi == positions_.end())
      return std::pair<Eigen::Index, Eigen::Index>{-1, -1};
    return std::pair<Eigen::Index, Eigen::Index>{fi - fulcrums_.begin(), xi - positions_.begin()};
  };
  for (const auto& t : board.static_tests) {
    const auto [i, j] = cell(t.fulcrum_m, t.x_m);
    static_k_(i, j) = RegressionStiffness(t);
  }
  for (const auto& t : board.vibration_tests) {
    const auto [i, j] = cell(t.fulcrum_m, t.x_m);
    if (i < 0) {
      throw Error(fmt::format("vibration test at fulcrum {} m, x {} m has no static test there",
                              t.fulcrum_m, t.x_m),
                  {.file = board.source, .key = "measurements.vibration"});
    }
    const double k = t.stiffness_n_per_m > 0 ? t.stiffness_n_per_m : static_k_(i, j);
    const LumpedBoard lb = FromVibration(k, t.period_s, t.decay_slope_per_s);
    dynamic_k_(i, j) = lb.stiffness_n_per_m;
    mass_(i, j) = lb.effective_mass_kg;
    damping_(i, j) = lb.damping_n_s_per_m;
    period_(i, j) = t.period_s;
  }
  for (Eigen::Index i = 0; i < nf; ++i) {
    for (Eigen::Index j = 0; j < nx; ++j) {
      if (std::isnan(static_k_(i, j)) || std::isnan(mass_(i, j))) {
        throw Error(fmt::format("board '{}' lacks a static or vibration test at fulcrum {} m, "
                                "x {} m: the table must be complete",
                                board.name, fulcrums_[i], positions_[j]),
                    {.file = board.source, .key = "measurements"});
      }
    }
  }
}

double TabulatedBoard::Interpolate(const Eigen::MatrixXd& table, double f, double x) const {
  // Written so that NaN is outside too.
  const auto outside = [&](double v, const std::vector<double>& g) {
    return !(v >= g.front() - 1e-9 && v <= g.back() + 1e-9);
  };
  if (!std::isfinite(f) || !std::isfinite(x))
    throw Error(fmt::format("fulcrum {} m, contact {} m: both must be numbers", f, x),
                {.key = "board.contact_m"});
  if (!extrapolate_ && (outside(f, fulcrums_) || outside(x, positions_))) {
    throw Error(fmt::format("fulcrum {:.3f} m, contact {:.3f} m from the free end is outside the "
                            "measured range of board '{}' (fulcrum {:.2f}..{:.2f} m, contact "
                            "{:.2f}..{:.2f} m)",
                            f, x, name_, fulcrums_.front(), fulcrums_.back(), positions_.front(),
                            positions_.back()),
                {.key = "board.contact_m"},
                "choose a point inside the measurements or set board.extrapolate: true");
  }
  // Bilinear, continued linearly outside when extrapolating.
  const size_t i = Bracket(fulcrums_, f), j = Bracket(positions_, x);
  const double u = (f - fulcrums_[i]) / (fulcrums_[i + 1] - fulcrums_[i]);
  const double v = (x - positions_[j]) / (positions_[j + 1] - positions_[j]);
  return (1 - u) * (1 - v) * table(i, j) + u * (1 - v) * table(i + 1, j) +
         (1 - u) * v * table(i, j + 1) + u * v * table(i + 1, j + 1);
}

LumpedBoard TabulatedBoard::At(double f, double x) const {
  LumpedBoard b;
  b.stiffness_n_per_m = Interpolate(dynamic_k_, f, x);
  b.effective_mass_kg = Interpolate(mass_, f, x);
  b.damping_n_s_per_m = std::max(0.0, Interpolate(damping_, f, x));
  b.Check();
  return b;
}

double TabulatedBoard::StaticStiffness(double f, double x) const {
  return Interpolate(static_k_, f, x);
}
double TabulatedBoard::Period(double f, double x) const { return Interpolate(period_, f, x); }

// --- BeamBoard ------------------------------------------------------------------

void BeamOptions::Check() const {
  RequireRange(subdivisions, 1, 200, "board.beam.subdivisions");
  if (total_mass_kg < 0) {
    throw Error("must be >= 0 (0: from density and areas)", {.key = "board.beam.total_mass_kg"});
  }
}

struct BeamBoard::Mesh {
  std::vector<double> node_x;             // from the free end
  std::vector<double> length, ei, rho_a;  // per element
  int fulcrum_node = -1;
  std::vector<int> free_dofs;           // dofs left after the supports (w at fulcrum and hinge)
  Eigen::MatrixXd k, m, m_lumped_diag;  // full matrices (2 dofs per node)
  int NodeAt(double x) const {
    for (size_t i = 0; i < node_x.size(); ++i) {
      if (std::abs(node_x[i] - x) < 1e-9) return static_cast<int>(i);
    }
    return -1;
  }
};

BeamBoard::BeamBoard(const BoardDefinition& board, BeamOptions options)
    : board_(board), options_(options) {
  options_.Check();
  if (board_.elements.empty() || !(board_.youngs_modulus_pa > 0) ||
      !(board_.density_kg_per_m3 > 0)) {
    throw Error(fmt::format("board '{}' has no beam geometry (beam.elements, youngs_modulus_pa, "
                            "density_kg_per_m3)",
                            board_.name),
                {.file = board_.source, .key = "beam"});
  }
  double mass = 0;
  for (const auto& e : board_.elements) {
    mass += board_.density_kg_per_m3 * e.area_m2 * (e.x_end_m - e.x_start_m);
  }
  // The dense eigen-solution grows as the cube of the elements: 416 (13
  // geometry elements x 32) take 6 s, twice that a minute; the static
  // stiffness is exact from one element, and the first modes converge by 8.
  constexpr std::size_t kMaxElements = 420;
  if (board_.elements.size() * static_cast<std::size_t>(options_.subdivisions) > kMaxElements) {
    throw Error(fmt::format("{} subdivisions of the {} elements of board '{}' make {} finite "
                            "elements; at most {} are solved",
                            options_.subdivisions, board_.elements.size(), board_.name,
                            board_.elements.size() * options_.subdivisions, kMaxElements),
                {.key = "board.beam.subdivisions"},
                "8 subdivisions converge the first modes to 0.2 %");
  }
  mass_scale_ = options_.total_mass_kg > 0 ? options_.total_mass_kg / mass : 1.0;
  total_mass_kg_ = mass * mass_scale_;
}

BeamBoard::Mesh BeamBoard::Build(double fulcrum_m, const std::vector<double>& points) const {
  const double length = board_.elements.back().x_end_m;
  if (!(fulcrum_m > 0 && fulcrum_m < length)) {
    throw Error(fmt::format("fulcrum {} m must lie between the free end and the hinge ({} m)",
                            fulcrum_m, length),
                {.key = "board.fulcrum"});
  }
  for (double p : points) {
    if (!(p >= 0 && p <= length)) {
      throw Error(fmt::format("point {} m is not on the board (0..{} m)", p, length),
                  {.key = "board.contact_m"});
    }
  }
  // Breakpoints: element ends, fulcrum, load points; then subdivide.
  std::vector<double> breaks = {0.0};
  for (const auto& e : board_.elements) breaks.push_back(e.x_end_m);
  breaks.push_back(fulcrum_m);
  breaks.insert(breaks.end(), points.begin(), points.end());
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end(),
                           [](double a, double b) { return std::abs(a - b) < 1e-9; }),
               breaks.end());
  Mesh mesh;
  mesh.node_x.push_back(0.0);
  for (size_t i = 0; i + 1 < breaks.size(); ++i) {
    const double a = breaks[i], b = breaks[i + 1];
    const double mid = 0.5 * (a + b);
    const BeamElement* src = &board_.elements.back();
    for (const auto& e : board_.elements) {
      if (mid >= e.x_start_m && mid <= e.x_end_m) {
        src = &e;
        break;
      }
    }
    for (int s = 1; s <= options_.subdivisions; ++s) {
      const double x = a + (b - a) * s / options_.subdivisions;
      mesh.length.push_back(x - mesh.node_x.back());
      mesh.ei.push_back(board_.youngs_modulus_pa * src->second_moment_m4);
      mesh.rho_a.push_back(board_.density_kg_per_m3 * src->area_m2 * mass_scale_);
      mesh.node_x.push_back(x);
    }
  }
  const int nodes = static_cast<int>(mesh.node_x.size());
  const int n = 2 * nodes;  // dofs (w, theta) per node
  mesh.k = Eigen::MatrixXd::Zero(n, n);
  mesh.m = Eigen::MatrixXd::Zero(n, n);
  mesh.m_lumped_diag = Eigen::MatrixXd::Zero(n, 1);
  for (size_t e = 0; e < mesh.length.size(); ++e) {
    const double l = mesh.length[e], ei = mesh.ei[e], ra = mesh.rho_a[e];
    Eigen::Matrix4d ke, me;
    ke << 12, 6 * l, -12, 6 * l, 6 * l, 4 * l * l, -6 * l, 2 * l * l, -12, -6 * l, 12, -6 * l,
        6 * l, 2 * l * l, -6 * l, 4 * l * l;
    ke *= ei / (l * l * l);
    me << 156, 22 * l, 54, -13 * l, 22 * l, 4 * l * l, 13 * l, -3 * l * l, 54, 13 * l, 156, -22 * l,
        -13 * l, -3 * l * l, -22 * l, 4 * l * l;
    me *= ra * l / 420.0;
    const int d = 2 * static_cast<int>(e);
    mesh.k.block<4, 4>(d, d) += ke;
    mesh.m.block<4, 4>(d, d) += me;
    mesh.m_lumped_diag(d, 0) += ra * l / 2;
    mesh.m_lumped_diag(d + 2, 0) += ra * l / 2;
  }
  mesh.fulcrum_node = mesh.NodeAt(fulcrum_m);
  const int hinge = nodes - 1;
  for (int dof = 0; dof < n; ++dof) {
    if (dof == 2 * mesh.fulcrum_node || dof == 2 * hinge) continue;  // w = 0 at the supports
    mesh.free_dofs.push_back(dof);
  }
  return mesh;
}

namespace {

Eigen::MatrixXd Restrict(const Eigen::MatrixXd& a, const std::vector<int>& dofs) {
  const auto n = static_cast<Eigen::Index>(dofs.size());
  Eigen::MatrixXd r(n, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    for (Eigen::Index j = 0; j < n; ++j) r(i, j) = a(dofs[i], dofs[j]);
  }
  return r;
}

Eigen::Index FreeIndex(const std::vector<int>& dofs, int dof) {
  const auto it = std::find(dofs.begin(), dofs.end(), dof);
  return it == dofs.end() ? -1 : it - dofs.begin();
}

}  // namespace

double BeamBoard::StaticStiffness(double fulcrum_m, double x_m) const {
  // The mesh is the geometry's (and the fulcrum's); the load point is not made
  // a node. A node a hair's breadth from another gave elements microns long,
  // whose stiffness terms (EI / l^3) swamped the rest and broke the solve
  // (the stiffness jumped by 25 % between 0.2 and 0.2001 m). Instead the unit
  // load enters through the element's Hermite shape functions, the deflection
  // under it is interpolated with the same functions, and the element's own
  // bending between its ends under the load (a clamped-clamped span: a^3 b^3 /
  // (3 EI l^3)) is added. With EI constant in each element that is the exact
  // Euler-Bernoulli deflection at any point, so k(x) is continuous.
  const Mesh mesh = Build(fulcrum_m, {});
  if (!(x_m >= 0 && x_m <= mesh.node_x.back())) {
    throw Error(fmt::format("point {} m is not on the board (0..{} m)", x_m, mesh.node_x.back()),
                {.key = "board.contact_m"});
  }
  size_t e = 0;
  while (e + 1 < mesh.length.size() && x_m > mesh.node_x[e + 1]) ++e;
  const double l = mesh.length[e];
  const double a = std::clamp(x_m - mesh.node_x[e], 0.0, l), b = l - a;
  const double xi = a / l;
  const Eigen::Vector4d shape(1 - 3 * xi * xi + 2 * xi * xi * xi,
                              l * (xi - 2 * xi * xi + xi * xi * xi), 3 * xi * xi - 2 * xi * xi * xi,
                              l * (-xi * xi + xi * xi * xi));
  Eigen::VectorXd f_full = Eigen::VectorXd::Zero(mesh.k.rows());
  f_full.segment<4>(2 * static_cast<Eigen::Index>(e)) = shape;
  const Eigen::MatrixXd k = Restrict(mesh.k, mesh.free_dofs);
  Eigen::VectorXd f(k.rows());
  for (Eigen::Index i = 0; i < f.size(); ++i) f(i) = f_full(mesh.free_dofs[static_cast<size_t>(i)]);
  const Eigen::VectorXd u = k.ldlt().solve(f);
  Eigen::VectorXd u_full = Eigen::VectorXd::Zero(mesh.k.rows());
  for (Eigen::Index i = 0; i < u.size(); ++i) u_full(mesh.free_dofs[static_cast<size_t>(i)]) = u(i);
  const double deflection = shape.dot(u_full.segment<4>(2 * static_cast<Eigen::Index>(e))) +
                            a * a * a * b * b * b / (3 * mesh.ei[e] * l * l * l);
  if (!(deflection > 0)) {
    throw Error(
        fmt::format("the load point {} m is a support: the stiffness there is infinite", x_m),
        {.key = "board.contact_m"});
  }
  return 1.0 / deflection;
}

std::vector<double> BeamBoard::NaturalFrequencies(double fulcrum_m, int count) const {
  const Mesh mesh = Build(fulcrum_m, {});
  Eigen::VectorXd omega2;
  if (options_.mass_matrix == MassMatrix::kConsistent) {
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
        Restrict(mesh.k, mesh.free_dofs), Restrict(mesh.m, mesh.free_dofs));
    omega2 = es.eigenvalues();
  } else {
    // Lumped: masses on the translations only; the rotations carry no inertia
    // and are condensed out statically.
    std::vector<int> t, r;
    for (int dof : mesh.free_dofs) (dof % 2 == 0 ? t : r).push_back(dof);
    const Eigen::MatrixXd ktt = Restrict(mesh.k, t);
    Eigen::MatrixXd ktr(t.size(), r.size());
    for (size_t i = 0; i < t.size(); ++i) {
      for (size_t j = 0; j < r.size(); ++j) ktr(i, j) = mesh.k(t[i], r[j]);
    }
    const Eigen::MatrixXd krr = Restrict(mesh.k, r);
    const Eigen::MatrixXd kc = ktt - ktr * krr.ldlt().solve(ktr.transpose());
    Eigen::VectorXd md(t.size());
    for (size_t i = 0; i < t.size(); ++i) md(i) = mesh.m_lumped_diag(t[i], 0);
    const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(
        0.5 * (kc + kc.transpose()), Eigen::MatrixXd(md.asDiagonal()));
    omega2 = es.eigenvalues();
  }
  std::vector<double> f;
  for (Eigen::Index i = 0; i < omega2.size() && static_cast<int>(f.size()) < count; ++i) {
    f.push_back(std::sqrt(std::max(omega2(i), 0.0)) / kTwoPi);
  }
  return f;
}

double BeamBoard::EffectiveMass(double fulcrum_m, double x_m) const {
  const double f1 = NaturalFrequencies(fulcrum_m, 1).at(0);
  return StaticStiffness(fulcrum_m, x_m) / std::pow(kTwoPi * f1, 2);
}

LumpedBoard BeamBoard::At(double fulcrum_m, double x_m) const {
  LumpedBoard b;
  b.stiffness_n_per_m = StaticStiffness(fulcrum_m, x_m);
  b.effective_mass_kg = EffectiveMass(fulcrum_m, x_m);
  b.damping_n_s_per_m = 0.0;
  return b;
}

BeamBoard::Participation BeamBoard::ParticipatingMassRatio(double fulcrum_m, double x_m,
                                                           int samples) const {
  const Mesh mesh = Build(fulcrum_m, {x_m});
  const Eigen::MatrixXd k = Restrict(mesh.k, mesh.free_dofs);
  const Eigen::MatrixXd m = Restrict(mesh.m, mesh.free_dofs);
  const Eigen::GeneralizedSelfAdjointEigenSolver<Eigen::MatrixXd> es(k, m);
  const Eigen::MatrixXd phi = es.eigenvectors();  // M-orthonormal
  const Eigen::VectorXd w = es.eigenvalues().cwiseMax(0).cwiseSqrt();
  const Eigen::Index load = FreeIndex(mesh.free_dofs, 2 * mesh.NodeAt(x_m));
  // A unit impulse at the load point: initial velocity M^-1 e, modal amplitudes phi' e.
  const Eigen::VectorXd q = phi.row(load).transpose();
  // Nodal (tributary) masses on the translational dofs.
  Eigen::VectorXd nodal = Eigen::VectorXd::Zero(k.rows());
  for (Eigen::Index i = 0; i < nodal.size(); ++i) {
    if (mesh.free_dofs[i] % 2 == 0) nodal(i) = mesh.m_lumped_diag(mesh.free_dofs[i], 0);
  }
  Participation p;
  const double period = kTwoPi / w(0);
  double num = 0, den = 0;
  for (int s = 1; s <= samples; ++s) {
    const double t = period * s / samples;
    Eigen::VectorXd u = Eigen::VectorXd::Zero(k.rows());
    for (Eigen::Index j = 0; j < w.size(); ++j) {
      if (w(j) > 0) u += phi.col(j) * (q(j) * std::sin(w(j) * t) / w(j));
    }
    const double yx = u(load);
    const double r = nodal.dot(u) / (total_mass_kg_ * yx);
    p.time_s.push_back(t);
    p.ratio.push_back(r);
    // Average weighted by |y_x| so the zero crossings of y_x do not dominate.
    num += std::abs(yx) * r;
    den += std::abs(yx);
  }
  p.mean_ratio = num / den;
  return p;
}

}  // namespace divelab::simulate
