#include "experiments/studies/excitation.hpp"

#include <algorithm>
#include <cmath>

#include "core/analysis/identification.hpp"
#include "core/errors.hpp"
#include "core/trajectories/workspace_check.hpp"

namespace pkmlab {

std::unique_ptr<FourierTrajectory> excitation_trajectory(const ExcitationOptions& o,
                                                         const std::vector<double>& x,
                                                         double duration) {
  const int L = o.harmonics;
  if (static_cast<int>(x.size()) != 6 * L) throw Error("excitation: 6 L coefficients expected");
  FourierTrajectory::Coefficients a(3, L), b(3, L);
  for (int i = 0; i < 3; ++i)
    for (int l = 0; l < L; ++l) {
      a(i, l) = x[static_cast<std::size_t>(i * 2 * L + l)];
      b(i, l) = x[static_cast<std::size_t>(i * 2 * L + L + l)];
    }
  return std::make_unique<FourierTrajectory>(o.centre, o.base_frequency_hz, a, b, duration);
}

OptValues excitation_values(const Machine& machine, const ExcitationOptions& o,
                            const std::vector<double>& x, double* peak_force) {
  const double period = 1.0 / o.base_frequency_hz;
  const auto traj = excitation_trajectory(o, x, period);
  const double dt = 1.0 / (4 * o.sample_rate_hz);
  if (first_exit(machine, *traj, 0.0, period, dt)) return OptValues{o.penalty, {1.0, 1.0, 1.0}};
  // The excursion and the actuated joints' use of their ranges on the same grid.
  double excursion = 0, joint_use = 0;
  const auto& joints = machine.joints();
  const long steps = static_cast<long>(std::ceil(period / dt));
  for (long k = 0; k <= steps; ++k) {
    const Vec3 p = traj->sample(std::min(period, static_cast<double>(k) * dt)).p;
    excursion = std::max(excursion, (p - o.centre).cwiseAbs().maxCoeff());
    const Vec3 q = machine.inverse_kinematics(p);
    for (std::size_t i = 0; i < 3; ++i) {
      const double mid = 0.5 * (joints[i].lower + joints[i].upper);
      const double half = 0.5 * (joints[i].upper - joints[i].lower);
      joint_use = std::max(joint_use, std::abs(q(static_cast<Eigen::Index>(i)) - mid) / half);
    }
  }
  MeasurementOptions m;
  m.rate_hz = o.sample_rate_hz;
  m.t_to = period;
  m.exact_derivatives = true;
  const std::vector<IdentificationSample> data = measure_motion(machine, *traj, m);
  double peak = 0;
  for (const IdentificationSample& d : data) peak = std::max(peak, d.f.cwiseAbs().maxCoeff());
  if (peak_force) *peak_force = peak;
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(machine, data, Phi, y, RegressorKind::Prototype);
  if (o.scaled)
    for (Eigen::Index j = 0; j < Phi.cols(); ++j) Phi.col(j) /= Phi.col(j).norm();
  const double c = condition_number(Phi);
  return OptValues{std::isfinite(c) ? std::log10(c) : o.penalty,
                   {peak / o.force_limit - 1.0, excursion / o.amplitude_m - 1.0, joint_use - 1.0}};
}

ExcitationResult optimise_excitation(const Machine& machine, const ExcitationOptions& o) {
  const int L = o.harmonics;
  const double bound = o.amplitude_m;
  const double start_scale = o.amplitude_m / (2.0 * L);  // inside the excursion limit
  OptProblem p;
  std::vector<double> start;
  const char* axes = "xyz";
  for (int i = 0; i < 3; ++i)
    for (int ab = 0; ab < 2; ++ab)
      for (int l = 0; l < L; ++l) {
        p.parameters.push_back(
            {std::string(ab == 0 ? "a_" : "b_") + axes[i] + std::to_string(l + 1), -bound, bound});
        // A deterministic start inside the box: harmonics of decreasing size, phases by axis.
        const double phase = 2.0 * kPi * (i + 1) * (l + 1) / 7.0;
        start.push_back(0.5 * start_scale * (ab == 0 ? std::cos(phase) : std::sin(phase)));
      }
  p.constraint_names = excitation_constraint_names();
  p.evaluate = [&](const std::vector<double>& x) { return excitation_values(machine, o, x); };
  const OptValues s0 = excitation_values(machine, o, start);
  for (std::size_t j = 0; j < s0.constraints.size(); ++j)
    if (!(s0.constraints[j] <= 0.0) || s0.objective >= o.penalty)
      throw Error("excitation: the start point leaves the workspace or violates " +
                  p.constraint_names[j] + "; reduce amplitude_m or base_frequency_hz");
  std::vector<OptStage> stages = o.stages;
  for (OptStage& st : stages)
    if (!algorithm_is_global(st.algorithm) && !st.x0) st.x0 = start;
  ExcitationResult r;
  r.opt = optimise(p, stages, o.seed);
  r.start_condition = std::pow(10.0, s0.objective);
  double peak = 0;
  const OptValues best = excitation_values(machine, o, r.opt.x, &peak);
  r.condition = std::pow(10.0, best.objective);
  r.peak_force = peak;
  r.constraints = best.constraints;
  for (double v : r.opt.x)
    if (std::abs(v) >= bound * (1.0 - 1e-6)) ++r.coefficients_at_bound;
  r.trajectory = excitation_trajectory(o, r.opt.x, 1.0 / o.base_frequency_hz);
  return r;
}

}  // namespace pkmlab
