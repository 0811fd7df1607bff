#include "experiments/studies/crosscheck.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/machine.hpp"
#include "core/trajectory.hpp"
#include "experiments/io/files.hpp"
#include "experiments/plots/plot.hpp"
#include "solvers/simbody/crosscheck.hpp"

namespace pkmlab {

namespace {

template <class V>
nlohmann::json vec_json(const V& v) {
  nlohmann::json j = nlohmann::json::array();
  for (Eigen::Index k = 0; k < v.size(); ++k) j.push_back(double(v(k)));
  return j;
}

// max_i |f_i - ref_i| / |ref_i|.
double max_rel(const JointVector& f, const JointVector& ref) {
  return (f - ref).cwiseAbs().cwiseQuotient(ref.cwiseAbs()).maxCoeff();
}

// "eq21" for the paper's helix, else the trajectory's name: the key of the open-loop drift.
std::string path_key(const Trajectory& traj) {
  return traj.name() == "helix_eq21" ? "eq21" : traj.name();
}

// log10 of a non-negative difference, floored so that an exact zero can be drawn.
double log10_floor(double v, double floor) { return std::log10(std::max(v, floor)); }

// f<i>_rigid for every joint, then f<i>_simbody, then f<i>_simbody_solved.
void write_forces_csv(const std::string& path, const ForceCrosscheck& fc, int nq) {
  AtomicFile file(path);
  CsvWriter csv(file);
  std::vector<std::string> h{"t"};
  for (const char* run : {"rigid", "simbody", "simbody_solved"})
    for (int i = 0; i < nq; ++i) h.push_back(fmt::format("f{}_{}", i + 1, run));
  csv.header(h);
  for (std::size_t k = 0; k < fc.t.size(); ++k) {
    std::vector<double> row{fc.t[k]};
    for (const JointVector* f : {&fc.rigid[k], &fc.simbody[k], &fc.simbody_solved[k]})
      for (int i = 0; i < nq; ++i) row.push_back((*f)(i));
    csv.row(row);
  }
  file.commit();
}

// The loop state's columns: the pose's coordinates (a platform with orientation: x, y, z, then
// the quaternion qw, qx, qy, qz), then the velocity's (v + the coordinate; w + the axis for an
// angular velocity).
std::vector<std::string> loop_columns(const TaskSpace& space) {
  std::vector<std::string> c;
  for (const TaskCoordinate& tc : space.coordinates())
    if (!tc.rotation) c.push_back(tc.name);
  if (space.has_orientation())
    for (const char* q : {"qw", "qx", "qy", "qz"}) c.push_back(q);
  for (const TaskCoordinate& tc : space.coordinates())
    c.push_back(fmt::format("{}{}", tc.rotation ? "w" : "v",
                            tc.rotation ? tc.rate_name.substr(1) : tc.rate_name));
  return c;
}

void write_forward_csv(const std::string& path, const ForwardCrosscheck& fc,
                       const TaskSpace& space) {
  AtomicFile file(path);
  CsvWriter csv(file);
  std::vector<std::string> h{"t"};
  const std::vector<std::string> columns = loop_columns(space);
  for (const char* run : {"rigid_cvode", "simbody_cvode", "simbody_own"})
    for (const std::string& q : columns) h.push_back(fmt::format("{}_{}", q, run));
  h.push_back("simbody_constraint_error");
  csv.header(h);
  const int n = static_cast<int>(columns.size());
  for (std::size_t k = 0; k < fc.t.size(); ++k) {
    std::vector<double> row{fc.t[k]};
    for (const OpenLoopState* y : {&fc.rigid_cvode[k], &fc.simbody_cvode[k], &fc.simbody_own[k]})
      for (int j = 0; j < n; ++j) row.push_back((*y)(j));
    row.push_back(fc.simbody_constraint_error[k]);
    csv.row(row);
  }
  file.commit();
}

void write_energy_csv(const std::string& path, const EnergyCrosscheck& ec) {
  AtomicFile file(path);
  CsvWriter csv(file);
  csv.header({"t", "energy_simbody", "energy_rigid"});
  for (std::size_t k = 0; k < ec.t.size(); ++k)
    csv.row({ec.t[k], ec.energy_simbody[k], ec.energy_ours[k]});
  file.commit();
}

void plot_differences(const ForceCrosscheck& forces, const ForwardCrosscheck& fwd,
                      const TaskSpace& space, const std::string& path_label,
                      const std::string& dir) {
  Series pres{"prescribed motion", {}, {}};
  Series sol{"solved for f", {}, {}};
  for (std::size_t k = 0; k < forces.t.size(); ++k) {
    const JointVector& r = forces.rigid[k];
    const double dp = max_rel(forces.simbody[k], r);
    const double ds = max_rel(forces.simbody_solved[k], r);
    pres.x.push_back(forces.t[k]);
    pres.y.push_back(log10_floor(dp, 1e-17));
    sol.x.push_back(forces.t[k]);
    sol.y.push_back(log10_floor(ds, 1e-17));
  }
  LinesOptions lo;
  lo.yrange = std::make_pair(-17.0, -7.0);
  plot_lines({pres, sol}, "Time (s)", "log10 max_i |f_i - f_i,rigid| / |f_i,rigid| (floor 1e-17)",
             "Forces along " + path_label + ": Simbody against our prototype",
             dir + "/forces_difference", lo);

  Series same{"both on CVODE", {}, {}};
  Series own{"Simbody on RK-Merson", {}, {}};
  for (std::size_t k = 0; k < fwd.t.size(); ++k) {
    same.x.push_back(fwd.t[k]);
    same.y.push_back(log10_floor(
        loop_difference(space, fwd.simbody_cvode[k], fwd.rigid_cvode[k]).position, 1e-18));
    own.x.push_back(fwd.t[k]);
    own.y.push_back(log10_floor(
        loop_difference(space, fwd.simbody_own[k], fwd.rigid_cvode[k]).position, 1e-18));
  }
  LinesOptions lf;
  lf.yrange = std::make_pair(-18.0, -4.0);
  plot_lines({same, own}, "Time (s)", "log10 |x - x_rigid| (m) (floor 1e-18)",
             "Open loop from the same state, same forces: Simbody against ours",
             dir + "/forward_difference", lf);
}

}  // namespace

CrosscheckSummary run_crosscheck_study(const MachinePtr& machine_ptr, double rate_hz,
                                       double forward_duration_s, const std::string& out_dir,
                                       const RunInfo& info) {
  namespace fs = std::filesystem;
  const Machine& machine = *machine_ptr;
  const auto traj_ptr = machine.default_trajectory();
  const Trajectory& traj = *traj_ptr;
  const RigidBodyPlant rigid(machine_ptr);
  const SimbodyPlant simbody(machine_ptr);

  const ForceCrosscheck forces = crosscheck_forces(rigid, simbody, traj, traj.duration(), rate_hz);
  const StaticCrosscheck statics = crosscheck_static(rigid, simbody);
  ForwardCrosscheckOptions fo;
  fo.duration_s = forward_duration_s;
  fo.rate_hz = rate_hz;
  const ForwardCrosscheck fwd = crosscheck_forward(rigid, simbody, traj, fo);
  // Free motion: thrown upward from near home (away from the singularity the falling 3-PRC
  // reaches after about 0.4 s), as in the energy-conservation tests. A platform with orientation
  // is also turned and spun, and thrown harder for a shorter time: its free fall from home
  // reaches the base within 0.3 s.
  const Vec3 up = -machine.gravity().normalized();
  const Vec3 lateral_x = Vec3(0.01, 0.0, -0.01), lateral_v = Vec3(0.1, 0.0, -0.2);
  const TaskSpace& space = machine.task_space();
  TaskPose x0;
  TaskVector v0;
  double energy_duration = 0.35;
  if (!space.has_orientation()) {
    x0 = Vec3(machine.home() + (lateral_x - lateral_x.dot(up) * up));
    v0 = Vec3((lateral_v - lateral_v.dot(up) * up) + 0.6 * up);
  } else {
    TaskVector dx(6), v(6);
    dx << lateral_x - lateral_x.dot(up) * up, 0.02, -0.03, 0.04;
    v << (lateral_v - lateral_v.dot(up) * up) + 1.2 * up, 0.3, -0.2, 0.5;
    x0 = space.step(machine.home(), dx);
    v0 = v;
    energy_duration = 0.25;
  }
  const EnergyCrosscheck energy =
      crosscheck_energy(rigid, simbody, x0, v0, energy_duration, rate_hz, fo.simbody);

  const fs::path dir(out_dir);
  write_forces_csv((dir / "forces.csv").string(), forces, machine.nq());
  write_forward_csv((dir / "forward.csv").string(), fwd, space);
  write_energy_csv((dir / "energy.csv").string(), energy);
  const SimbodyAssemblyReport& a = simbody.model().assembly();
  const IntegratorOptions& cv = fo.cvode;
  // The prototype's parameters: the masses by name, the other prototype parameters by their
  // trials.csv column names (with units).
  nlohmann::json proto = {{"simbody_leg_radius_m", SimbodyModelOptions{}.leg_radius}};
  const ParameterSet& params = machine.parameters();
  for (std::size_t i = 0; i < params.size(); ++i) {
    const ParameterSpec& spec = params.specs()[i];
    const std::string key = spec.name.substr(spec.name.find('.') + 1);
    if (spec.kind == ParameterKind::Mass)
      proto["masses_kg"][key] = params.at(i);
    else if (spec.name.rfind("prototype.", 0) == 0)
      proto[spec.column.empty() ? key : spec.column] = params.at(i);
  }
  nlohmann::json j = {
      {"prototype", proto},
      {"assembly",
       {{"constraint_error_m", a.constraint_error},
        {"platform_error_m", a.platform_error},
        {"leg_angle_error_rad", a.leg_angle_error},
        {"start_offset_m", a.start_offset}}},
      {"inverse_dynamics",
       {{"rate_hz", rate_hz},
        {"samples", forces.t.size()},
        {"max_rel_diff_prescribed", forces.max_rel_diff},
        {"max_rel_diff_solved", forces.max_rel_diff_solved},
        {"max_abs_diff_N", forces.max_abs_diff_N},
        {"min_abs_force_N", forces.min_abs_force_N},
        {"max_platform_acceleration_residual_m_s2", forces.max_platform_acceleration_residual}}},
      {"static_home",
       {{"rigid_N", vec_json(statics.rigid)},
        {"simbody_N", vec_json(statics.simbody)},
        {"simbody_solved_N", vec_json(statics.simbody_solved)},
        {"max_rel_diff", statics.max_rel_diff}}},
      {"forward_dynamics",
       {{"duration_s", fo.duration_s},
        {"rate_hz", fo.rate_hz},
        {"forces",
         "rigid-body inverse dynamics along " + traj.label() + ", a function of time (open loop)"},
        {"cvode",
         {{"method", cv.method == OdeMethod::Adams ? "adams" : "bdf"},
          {"rtol", cv.rtol},
          {"atol", cv.atol}}},
        {"simbody_integrator",
         {{"name", "RungeKuttaMerson"},
          {"accuracy", fo.simbody.accuracy},
          {"constraint_tolerance", fo.simbody.constraint_tolerance}}},
        {"same_integrator_max_position_diff_m", fwd.same_integrator_position},
        {"same_integrator_max_velocity_diff_m_s", fwd.same_integrator_velocity},
        {"own_integrator_max_position_diff_m", fwd.own_integrator_position},
        {"own_integrator_max_velocity_diff_m_s", fwd.own_integrator_velocity},
        {"simbody_max_constraint_error_m", fwd.max_constraint_error},
        {"max_drift_from_" + path_key(traj) + "_m", fwd.max_drift_from_eq21},
        {"rhs_evals_rigid", fwd.rigid_stats.rhs_evals},
        {"rhs_evals_simbody", fwd.simbody_stats.rhs_evals},
        {"simbody_own_steps", fwd.simbody_own_steps}}},
      {"energy",
       {{"x0_m", vec_json(x0)},
        {"xdot0_m_s", vec_json(v0)},
        {"duration_s", energy_duration},
        {"simbody_accuracy", fo.simbody.accuracy},
        {"max_drift_J", energy.max_drift_J},
        {"max_kinetic_J", energy.max_kinetic_J},
        {"relative_drift", energy.max_drift_J / energy.max_kinetic_J},
        {"max_diff_simbody_vs_rigid_J", energy.max_model_diff_J},
        {"max_constraint_error_m", energy.max_constraint_error}}}};
  if (space.has_orientation()) {  // the rotational parts of the differences, apart
    nlohmann::json& f = j["forward_dynamics"];
    f["same_integrator_max_rotation_diff_rad"] = fwd.same_integrator_rotation;
    f["same_integrator_max_angular_velocity_diff_rad_s"] = fwd.same_integrator_angular_velocity;
    f["own_integrator_max_rotation_diff_rad"] = fwd.own_integrator_rotation;
    f["own_integrator_max_angular_velocity_diff_rad_s"] = fwd.own_integrator_angular_velocity;
  }
  if (const std::string d = simbody.model().description(); !d.empty()) j["simbody_model"] = d;
  write_json_atomic((dir / "crosscheck.json").string(), j);
  plot_differences(forces, fwd, space, traj.label(), dir.string());
  write_run_info(dir.string(), info,
                 {{"rate_hz", rate_hz}, {"forward_duration_s", forward_duration_s}});

  return {traj.label(),
          forces.max_rel_diff,
          forces.max_rel_diff_solved,
          statics.rigid(0),
          statics.simbody(0),
          fo.duration_s,
          fwd.same_integrator_position,
          fwd.own_integrator_position,
          energy.max_drift_J / energy.max_kinetic_J,
          space.has_orientation(),
          fwd.same_integrator_rotation,
          fwd.own_integrator_rotation};
}

}  // namespace pkmlab
