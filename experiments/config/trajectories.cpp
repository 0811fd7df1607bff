#include "experiments/config/trajectories.hpp"

#include <fmt/core.h>

#include <cmath>

#include "core/trajectories/circle.hpp"
#include "core/trajectories/fourier.hpp"
#include "core/trajectories/point_to_point.hpp"
#include "core/trajectories/workspace_check.hpp"

namespace pkmlab {

namespace {

Vec3 read_point(const TomlTable& sec, std::string_view key, const std::optional<Vec3>& def) {
  if (!sec.contains(key) && def) return *def;
  const std::vector<double> v = sec.number_list(key);  // throws when missing
  if (v.size() != 3) throw sec.error(key, "needs three numbers [x, y, z] (m)");
  return Vec3(v[0], v[1], v[2]);
}

std::unique_ptr<Trajectory> build(const TomlTable& sec, const Machine& machine, double t_end) {
  const std::string own = machine.default_trajectory()->name();
  const std::string type = sec.choice(
      "type", {"default", std::string_view(own), "point_to_point", "circle", "helix", "fourier"},
      "default");
  if (type == "default" || type == own) return machine.default_trajectory();
  // The library's trajectories move a point in R^3 (the pose of a translational machine).
  if (machine.task_space().has_orientation())
    throw sec.error("type", fmt::format("'{}' moves a point only; machine '{}' has orientation in "
                                        "its task space (its trajectory: '{}')",
                                        type, machine.type(), own));
  const Vec3 home = machine.home();
  try {
    if (type == "point_to_point") {
      const Vec3 a = read_point(sec, "from", home);
      const Vec3 b = read_point(sec, "to", std::nullopt);
      const double start = sec.number_in("start_s", 0.0, 1e4, 0.0);
      const std::string profile = sec.choice("profile", {"s_curve", "quintic"}, "s_curve");
      const double L = (b - a).norm();
      if (profile == "quintic") {
        const double T = sec.number_in("move_time_s", 1e-3, 1e4);
        return std::make_unique<PointToPointTrajectory>(a, b, MotionProfile::quintic(L, T), start,
                                                        t_end);
      }
      if (!(L > 0.0)) throw sec.error("to", "equals 'from': an s-curve needs a distance");
      const double v = sec.number_in("v_max", 1e-6, 100.0);
      const double acc = sec.number_in("a_max", 1e-6, 1e4);
      const double j = sec.number_in("j_max", 1e-6, 1e7);
      return std::make_unique<PointToPointTrajectory>(a, b, MotionProfile::s_curve(L, v, acc, j),
                                                      start, t_end);
    }
    if (type == "circle" || type == "helix") {
      const Vec3 c = read_point(sec, "centre", home);
      const double R = sec.number_in("radius_m", 1e-6, 10.0);
      const double v = sec.number_in("speed_m_s", 1e-6, 100.0);
      const Vec3 axis = read_point(sec, "axis", Vec3(-machine.gravity().normalized()));
      if (!(axis.norm() > 0)) throw sec.error("axis", "must be a non-zero vector");
      const double phase = sec.number_in("phase_deg", -360.0, 360.0, 0.0) * kPi / 180.0;
      const double travel = type == "helix" ? sec.number_in("travel_m", -10.0, 10.0) : 0.0;
      return std::make_unique<CircleTrajectory>(c, R, v, axis, t_end, travel, phase);
    }
    // fourier
    const Vec3 c = read_point(sec, "centre", home);
    const double f = sec.number_in("base_frequency_hz", 1e-3, 100.0);
    const char* keys[2][3] = {{"a_x", "a_y", "a_z"}, {"b_x", "b_y", "b_z"}};
    std::vector<double> rows[2][3];
    std::size_t L = 0;
    for (int ab = 0; ab < 2; ++ab)
      for (int i = 0; i < 3; ++i) {
        rows[ab][i] = sec.number_list(keys[ab][i]);
        if (L == 0) L = rows[ab][i].size();
        if (rows[ab][i].size() != L)
          throw sec.error(keys[ab][i], fmt::format("needs {} values, as a_x", L));
      }
    FourierTrajectory::Coefficients A(3, static_cast<Eigen::Index>(L)), B = A;
    for (int i = 0; i < 3; ++i)
      for (std::size_t l = 0; l < L; ++l) {
        A(i, static_cast<Eigen::Index>(l)) = rows[0][i][l];
        B(i, static_cast<Eigen::Index>(l)) = rows[1][i][l];
      }
    return std::make_unique<FourierTrajectory>(c, f, A, B, t_end);
  } catch (const ConfigError&) {
    throw;
  } catch (const Error& e) {
    throw sec.error("type", e.what());
  }
}

}  // namespace

TrajectoryWindow run_window(const SimulationConfig& cfg) {
  return TrajectoryWindow{-cfg.forced_lead_s, cfg.sim.t_end, 1e-3};
}

void require_inside_workspace(const Trajectory& trajectory, const Machine& machine,
                              const TrajectoryWindow& window, const std::string& what) {
  const auto exit = first_exit(machine, trajectory, window.t_from, window.t_to, window.dt);
  if (exit)
    throw Error(fmt::format("{} ({}) leaves the workspace {} (checked on [{}, {}] s every {} ms)",
                            what, trajectory.label(), exit->text(), window.t_from, window.t_to,
                            1e3 * window.dt));
}

std::unique_ptr<Trajectory> read_trajectory(const TomlTable& sec, const Machine& machine,
                                            double t_end, TrajectoryWindow window) {
  window.dt = 1e-3 * sec.number_in("check_ms", 1e-3, 1e3, 1e3 * window.dt);
  std::unique_ptr<Trajectory> t = build(sec, machine, t_end);
  try {
    require_inside_workspace(*t, machine, window, "the trajectory");
  } catch (const Error& e) {
    if (!sec.present()) throw;
    // A Fourier motion leaves the workspace through its coefficients: name the largest.
    if (sec.string("type", "default") == "fourier") {
      const char* largest = "a_x";
      double big = -1.0;
      for (const char* k : {"a_x", "a_y", "a_z", "b_x", "b_y", "b_z"})
        for (const double v : sec.number_list(k))
          if (std::abs(v) > big) big = std::abs(v), largest = k;
      throw sec.error(largest,
                      std::string(e.what()) + " (" + largest + " holds the largest coefficient)");
    }
    throw sec.error("type", e.what());
  }
  return t;
}

std::unique_ptr<Trajectory> configured_trajectory(const TomlTable& root,
                                                  const SimulationConfig& cfg) {
  return read_trajectory(root.sub("trajectory"), *cfg.machine.machine, cfg.sim.t_end,
                         run_window(cfg));
}

}  // namespace pkmlab
