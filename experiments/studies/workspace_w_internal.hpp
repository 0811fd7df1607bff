// What pkmlab workspace-w computes (workspace_w.cpp) and writes (workspace_w_output.cpp).
#pragma once

#include <array>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "experiments/scenario.hpp"
#include "experiments/studies/workspace_w.hpp"
#include "experiments/studies/workspace_w_analysis.hpp"

namespace pkmlab::workspace_w {

// One trajectory of the set and the hold at its centre, with what the motion asks of the
// machine: the peaks of |x_dot|, |x_ddot| and, in joint space along the circle on the true
// prototype, of the inertial force f_in = J^-T (M x_ddot + h(x, x_dot) - h(x, 0)) and of
// gravity's f_g = J^-T h(x, 0) (max over time of the largest joint's |.|).
struct Circle {
  WorkspaceCircle at;
  std::unique_ptr<Scenario> circle, hold;
  double peak_speed = 0, peak_acceleration = 0;  // m/s, m/s^2
  double peak_inertial = 0, peak_gravity = 0;    // N or N m
};

// One controller model case on one circle.
struct Member {
  std::size_t case_index = 0, circle_index = 0;
  // The static error at the centre, e_s(w) = a + b w (mm): the holds at w = 0 and 1; the hold at
  // w = 1/2 against the midpoint (affinity), and the holds' Table-2 e_max at 0, 1/2, 1.
  Vec3 a_mm = Vec3::Zero(), b_mm = Vec3::Zero();
  double affinity_mm = 0;
  std::array<double, 3> hold_e_max_mm{};
  AffineMinimum static_min;  // over every real w
  // On the grid: the circle's e_max, the static part max_i |e_s,i(w)| and the dynamic part
  // max_{t >= t_s} max_i |e_i(t) - e_s,i(w)|.
  std::vector<double> e_mm, static_mm, dynamic_mm;
  double w_star = 0, e_star_mm = 0, static_star_mm = 0, dynamic_star_mm = 0;
  int evaluations = 0;
  OptimumClass place;
  std::string reason;
};

struct Robust {
  double w = 0, worst = 0, mean = 0, w_worst = 0, worst_min = 0;
  int worst_evaluations = 0, mean_evaluations = 0;
  double paper_w = 0, paper_worst = 0, paper_mean = 0;
};

struct Study {
  const WorkspaceWConfig* config = nullptr;
  MachinePtr machine;
  std::vector<ModelCase> cases;
  std::vector<Circle> circles;
  std::vector<Member> members;  // case-major: member k = case k / circles, circle k % circles
  std::vector<double> grid;
  Robust robust;
  nlohmann::json identification;  // the optional input's values (or its absence)
  std::string prototype_c_parameter;
  double prototype_c = 0;
  long runs = 0;
};

// The files and figures of the study under <results>/<folder>/ and <results>/figures/.
void write_outputs(const Study& s, const std::string& results, const TomlTable& root,
                   const std::string& config_file, const std::string& command_line);

}  // namespace pkmlab::workspace_w
