#include "experiments/studies/draw.hpp"

#include <fmt/core.h>

#include <cmath>
#include <filesystem>

#include "core/machines/registry.hpp"
#include "core/trajectory.hpp"
#include "experiments/io/files.hpp"
#include "experiments/io/guard.hpp"
#include "experiments/plots/draw.hpp"

namespace pkmlab {

namespace fs = std::filesystem;

namespace {

constexpr int kPathSamples = 400;

std::string vec_text(const Vec3& v) {
  return fmt::format("({:.4g}, {:.4g}, {:.4g})", v.x(), v.y(), v.z());
}

// The machine's parameters for run.json (and so for the report): name, value (a choice's word),
// unit, description, in the specs' order.
nlohmann::json parameters_json(const Machine& m) {
  nlohmann::json out = nlohmann::json::array();
  const ParameterSet& p = m.parameters();
  for (std::size_t i = 0; i < p.size(); ++i) {
    const ParameterSpec& s = p.specs()[i];
    nlohmann::json j = {{"name", s.name}, {"unit", s.unit}, {"description", s.description}};
    if (s.kind == ParameterKind::Choice)
      j["value"] = p.choice(s.name);
    else
      j["value"] = p.at(i);
    out.push_back(j);
  }
  return out;
}

}  // namespace

std::string pose_figure_name(const DrawRequest& r) {
  return r.machine.machine->type() + (r.point ? "_pose" : "_home");
}

std::string trajectory_figure_name(const DrawRequest& r) {
  return r.machine.machine->type() + "_trajectory";
}

std::vector<std::string> draw_machine(const DrawRequest& r, const std::string& command_line) {
  if (r.out_dir.empty()) throw Error("draw: no output folder given");
  const Machine& m = *r.machine.machine;
  if (r.frames < 2 || r.frames > 1000)
    throw Error(fmt::format("draw: {} frames; the animation takes 2 to 1000", r.frames));
  const std::string& description = machine_type(m.type()).description;
  const auto traj = m.default_trajectory();
  const auto s = m.create_state();
  // The pose and its state: the kinematics' own errors (unreachable, singular, joint range).
  const auto pose = [&](const TaskPose& p, DrawingScene& scene, const std::string& title) {
    m.kinematics(p, *s);
    m.check_joint_limits(*s);
    scene.frames.push_back(m.drawing(*s));
    scene.centres.push_back(p.head<3>());
    scene.titles.push_back(title);
  };

  DrawingScene still;
  still.gravity = m.gravity();
  // The pose: home, or the point at home's orientation (on a machine with orientation).
  TaskPose p = m.home();
  if (r.point) p.head<3>() = *r.point;
  if (!p.allFinite()) throw Error("draw --point: not a finite point");
  std::string where = fmt::format("p = {} m", vec_text(p.head<3>()));
  if (m.task_space().has_orientation()) {
    const TaskVector c = m.task_space().to_file(p);
    where += fmt::format(", angles = {} deg", vec_text(c.tail<3>()));
  }
  pose(p, still, fmt::format("{}: {} {}", description, r.point ? "pose" : "home", where));
  const JointVector q = s->q;  // the still pose's joints
  DrawingScene motion;
  if (r.trajectory) {
    motion.gravity = m.gravity();
    const double T = traj->duration();
    for (int k = 0; k < kPathSamples; ++k)
      motion.path.push_back(traj->sample(T * k / (kPathSamples - 1)).p.head<3>());
    for (int k = 0; k < r.frames; ++k) {
      const double t = T * k / (r.frames - 1);
      pose(traj->sample(t).p, motion,
           fmt::format("{}: {}, t = {:.2f} s", description, traj->label(), t));
    }
    still.path = motion.path;
  }

  const fs::path dir(r.out_dir);
  OutputSession session(r.out_dir, "draw", command_line);
  std::vector<std::string> files;
  const std::string still_base = (dir / pose_figure_name(r)).string();
  plot_mechanism(still, still_base);
  files = {still_base + ".png", still_base + ".pdf"};
  nlohmann::json figures = {pose_figure_name(r)};
  // Frames at the trajectory's own pace: T / (frames - 1) each, in 1/100 s.
  if (r.trajectory) {
    const std::string gif_base = (dir / trajectory_figure_name(r)).string();
    const int delay =
        std::max(1, static_cast<int>(std::lround(100.0 * traj->duration() / (r.frames - 1))));
    animate_mechanism(motion, gif_base, delay);
    files.push_back(gif_base + ".gif");
    figures.push_back(trajectory_figure_name(r));
  }
  RunInfo info{command_line, r.config_file, r.config_text, std::nullopt, r.config_files};
  nlohmann::json extra = {{"machine", m.type()},
                          {"description", description},
                          {"pose", r.point ? "point" : "home"},
                          {"point_m", {p(0), p(1), p(2)}},
                          {"joints", std::vector<double>(q.begin(), q.end())},
                          {"figures", figures},
                          {"parameters", parameters_json(m)}};
  extra["joint_unit"] = m.joints()[0].unit;
  if (r.trajectory)
    extra["trajectory"] = {{"name", traj->name()},
                           {"label", traj->label()},
                           {"duration_s", traj->duration()},
                           {"frames", r.frames}};
  write_run_info(r.out_dir, info, extra);
  files.push_back((dir / "run.json").string());
  session.commit();
  return files;
}

}  // namespace pkmlab
