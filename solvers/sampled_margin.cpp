#include "solvers/sampled_margin.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <complex>
#include <unsupported/Eigen/MatrixFunctions>

#include "core/errors.hpp"
#include "solvers/control_path.hpp"

namespace pkmlab {

namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

// The loop linearised at one point: the sensing-and-control path at the instant and the plant's
// right-hand side under a held command.
class Linearisation {
 public:
  Linearisation(const Plant& plant, const Controller& controller, const Trajectory& trajectory,
                const SimulationOptions& opt, const MarginOptions& mo)
      : plant_(plant),
        sensor_(plant.machine(), sensing(opt)),
        path_(plant, controller, trajectory, sensor_),
        period_(1.0 / opt.control_rate_hz),
        step_(mo.relative_step),
        operating_point_(mo.operating_point),
        np_(plant.state_size()),
        nc_(controller.state_size()),
        npose_(path_.npose),
        nv_(path_.nv),
        nx_(path_.mechanical_size()),
        nq_(plant.machine().nq()),
        n_(nx_ + np_),
        nl_(2 * nv_ + np_),
        space_(plant.machine().task_space()),
        rot_(space_.rotations_from()) {
    path_.joint_limits = false;  // a linearisation, not a run
    const effects::SampledSensing& s = sensor_.options().sampled;
    // What the sensing reads of its past (core/effects/sensing.hpp): the positions up to
    // delay + 1 instants back, the exact rates (Exact) or the filter's state (Filter). What it
    // never reads is left out: the unused filter state would be an eigenvalue 1 of the map.
    memory_ = s.on ? s.delay_periods + 1 : 0;
    rates_ = s.on && s.velocity == effects::SampledSensing::Velocity::Exact;
    filter_ = s.on && s.velocity == effects::SampledSensing::Velocity::Filter;
    h_ = nq_ * memory_ * (rates_ ? 2 : 1) + (filter_ ? nq_ : 0);
    z_ = VectorXd::Zero(std::max(nc_, 1));
    zdot_ = VectorXd::Zero(std::max(nc_, 1));
    controller_ = &controller;
  }

  int dimension() const { return nl_ + h_; }

  // The one-period map at t.
  MatrixXd map(double t) {
    SensingHistory h0;
    if (h_ > 0) {
      // The memory the loop has at t: the straight line through the reading one period
      // before, as the sensing primes it (core/effects/sensing.hpp).
      path_.sensor_data->history.primed = false;
      (void)control(t - period_, nominal_state(t - period_), nullptr);
      h0 = path_.sensor_data->history;
    }
    const VectorXd y = nominal_state(t);  // after the memory's: the controller's states at t
    const VectorXd m0 = pack(h0);
    // The state in local coordinates about y (a chart frozen at y's pose: xi = (dx, v, plant's),
    // the pose y's (+) dx; on a vector task space the pose's coordinates themselves, less y's).
    // The sensing-and-control path: u = f (3), and the memory after the instant.
    MatrixXd Fy(nq_, nl_), Fm(nq_, h_), My(h_, nl_), Mm(h_, h_);
    VectorXd xi = VectorXd::Zero(nl_), mp = m0;
    for (int j = 0; j < nl_ + h_; ++j) {
      const bool in_y = j < nl_;
      double& v = in_y ? xi(j) : mp(j - nl_);
      const double base = v, d = step_ * std::max(1.0, std::abs(in_y ? at(y, j) : base));
      v = base + d;
      const JointVector fp = control(t, in_y ? global(y, xi) : y, memory(h0, mp));
      const VectorXd mpl = pack(path_.sensor_data->history);
      v = base - d;
      const JointVector fm = control(t, in_y ? global(y, xi) : y, memory(h0, mp));
      const VectorXd mmi = pack(path_.sensor_data->history);
      v = base;
      const JointVector df = (fp - fm) / (2.0 * d);
      if (in_y) {
        Fy.col(j) = df;
        if (h_ > 0) My.col(j) = (mpl - mmi) / (2.0 * d);
      } else {
        Fm.col(j - nl_) = df;
        Mm.col(j - nl_) = (mpl - mmi) / (2.0 * d);
      }
    }
    const JointVector f0 = control(t, y, memory(h0, m0));
    // The plant under the held command: xi_dot = a(xi, f), linearised; then over one period
    // exp([A B; 0 0] T) = [Ad Bd; 0 I].
    MatrixXd aug = MatrixXd::Zero(nl_ + nq_, nl_ + nq_);
    JointVector fu = f0;
    for (int j = 0; j < nl_ + nq_; ++j) {
      const bool in_y = j < nl_;
      double& v = in_y ? xi(j) : fu(j - nl_);
      const double base = v, d = step_ * std::max(1.0, std::abs(in_y ? at(y, j) : base));
      v = base + d;
      const VectorXd ap = local_rate(t, y, xi, fu);
      v = base - d;
      const VectorXd am = local_rate(t, y, xi, fu);
      v = base;
      aug.col(j).head(nl_) = (ap - am) / (2.0 * d);
    }
    const MatrixXd E = (aug * period_).exp();
    const MatrixXd Ad = E.topLeftCorner(nl_, nl_), Bd = E.topRightCorner(nl_, nq_);
    MatrixXd Phi(nl_ + h_, nl_ + h_);
    Phi.topLeftCorner(nl_, nl_) = Ad + Bd * Fy;
    if (h_ > 0) {
      Phi.topRightCorner(nl_, h_) = Bd * Fm;
      Phi.bottomLeftCorner(h_, nl_) = My;
      Phi.bottomRightCorner(h_, h_) = Mm;
    }
    return Phi;
  }

 private:
  using SensingHistory = effects::SensingHistory;

  static SensorOptions sensing(const SimulationOptions& opt) {
    SensorOptions s = opt.sensor;
    s.sampled.period_s = 1.0 / opt.control_rate_hz;
    s.sampled.resolution = 0.0;  // not differentiable: the margin is the loop's without it
    s.noise.sigma = 0.0;
    return s;
  }

  // On the desired motion at t, the plant's states in equilibrium with the true machine's
  // inverse dynamics there (as a run starts).
  VectorXd nominal_state(double t) {
    const TrajectoryPoint d = path_.trajectory->sample(t);
    VectorXd y = VectorXd::Zero(n_);
    y.head(npose_) = d.p;
    y.segment(npose_, nv_) = d.v;
    if (nc_ > 0) controller_->initial_state(z_.data());
    if (operating_point_) {
      const MarginOptions::OperatingPoint op = operating_point_(t);
      if (op.e.size() == nv_) y.head(npose_) = space_.step(y.head(npose_), -op.e);
      if (op.edot.size() == nv_) y.segment(npose_, nv_) -= op.edot;
      if (nc_ > 0 && static_cast<int>(op.z.size()) == nc_)
        for (int k = 0; k < nc_; ++k) z_(k) = op.z[static_cast<std::size_t>(k)];
    }
    if (np_ > 0) {
      path_.true_kinematics(y.head(npose_));
      const JointVector f0 =
          plant_.machine().prototype_inverse_dynamics(*path_.s_true, y.segment(npose_, nv_), d.a);
      plant_.initial_state(*path_.s_true, d.v, f0, y.data() + nx_);
    }
    return y;
  }

  // The value at local coordinate j that sets the finite-difference step's scale: the pose's
  // coordinate itself (as y holds it), 0 for a rotation's, else y's.
  double at(const VectorXd& y, int j) const {
    if (j < nv_) return rot_ < 0 || j < rot_ ? y(j) : 0.0;
    return y(j + npose_ - nv_);
  }
  // The state y (+) xi: the pose stepped by xi's first nv values, the rest added (only where xi
  // is not zero, so that the other coordinates keep their bits, the sign of a zero included).
  const VectorXd& global(const VectorXd& y, const VectorXd& xi) {
    g_ = y;
    const int pose_from = rot_ < 0 ? 0 : nv_;
    if (rot_ >= 0) g_.head(npose_) = space_.step(y.head(npose_), xi.head(nv_));
    for (int k = pose_from; k < nl_; ++k)
      if (xi(k) != 0.0) g_(k + (k < nv_ ? 0 : npose_ - nv_)) += xi(k);
    return g_;
  }
  // xi_dot at y (+) xi under the held command f: the chart's rate of the pose (on SO(3) frozen at
  // y's rotation, R = exp([phi]) R_y: phi_dot = J_l(phi)^-1 omega = omega - phi x omega / 2 +
  // phi x (phi x omega) / 12 + O(phi^3)), then the plant's rates.
  VectorXd local_rate(double t, const VectorXd& y, const VectorXd& xi, const JointVector& f) {
    VectorXd r = rate(t, global(y, xi), f);
    if (rot_ >= 0) {
      const Vec3 phi = xi.segment<3>(rot_), w = r.segment<3>(rot_);
      r.segment<3>(rot_) = w - 0.5 * phi.cross(w) + phi.cross(phi.cross(w)) / 12.0;
    }
    return r;
  }

  // The command at the instant t from the plant's state y and the sensing memory `h` (nullptr:
  // keep the path's own); the memory after the instant is left in the path's sensor data.
  JointVector control(double t, const VectorXd& y, const SensingHistory* h) {
    if (h != nullptr) path_.sensor_data->history = *h;
    full_.resize(n_ + std::max(nc_, 1));
    full_.head(n_) = y;
    if (nc_ > 0) full_.segment(n_, nc_) = z_.head(nc_);
    return path_.forces(t, full_.data(), nc_ > 0 ? zdot_.data() : nullptr);
  }

  // The plant's rates (v, x_ddot, internal) at the state y under the held command f, in the
  // local coordinates' layout (nv + nv + np; on a vector task space v = x_dot).
  VectorXd rate(double t, const VectorXd& y, const JointVector& f) {
    path_.true_kinematics(y.head(npose_));
    VectorXd r = VectorXd::Zero(nl_);
    const TaskVector xdot = y.segment(npose_, nv_);
    const TaskVector xddot =
        plant_.dynamics(t, *path_.s_true, xdot, f, y.data() + nx_, r.data() + 2 * nv_);
    r.head(nv_) = xdot;
    r.segment(nv_, nv_) = xddot;
    return r;
  }

  // The sensing memory as a vector: the positions of the last delay + 1 readings (newest
  // first), then their exact rates (Exact) or the velocity filter's state (Filter).
  VectorXd pack(const SensingHistory& h) const {
    VectorXd m(h_);
    for (int k = 0; k < memory_; ++k) {
      m.segment(nq_ * k, nq_) = h.q_ago(k);
      if (rates_) m.segment(nq_ * memory_ + nq_ * k, nq_) = h.qdot_ago(k);
    }
    if (filter_) m.tail(nq_) = h.filtered;
    return m;
  }
  // `base` with the memory m in place (nullptr without sampled sensing: no memory).
  const SensingHistory* memory(const SensingHistory& base, const VectorXd& m) {
    if (h_ == 0) return nullptr;
    SensingHistory& out = scratch_;
    out = base;
    constexpr int kSize = SensingHistory::kSize;
    for (int k = 0; k < memory_; ++k) {
      const auto at = static_cast<std::size_t>((out.head - k + kSize) % kSize);
      out.q[at] = m.segment(nq_ * k, nq_);
      if (rates_) out.qdot[at] = m.segment(nq_ * memory_ + nq_ * k, nq_);
    }
    if (filter_) out.filtered = m.tail(nq_);
    return &out;
  }

  const Plant& plant_;
  JointSensor sensor_;
  ControlPath path_;
  double period_, step_;
  std::function<MarginOptions::OperatingPoint(double)> operating_point_;
  const Controller* controller_ = nullptr;
  int np_, nc_, npose_, nv_, nx_, nq_, n_, nl_, memory_ = 0, h_ = 0;
  const TaskSpace& space_;
  const int rot_;  // the first rotational coordinate of a TaskVector; -1 for none
  bool rates_ = false, filter_ = false;
  VectorXd z_, zdot_, full_, g_;
  SensingHistory scratch_;
};

}  // namespace

double margin_radius_limit(double control_rate_hz, double duration_s) {
  const double T = 1.0 / control_rate_hz;
  return std::pow(10.0, T / std::max(duration_s, T));
}

MatrixXd one_period_map(const Plant& plant, const Controller& controller,
                        const Trajectory& trajectory, const SimulationOptions& options, double t,
                        const MarginOptions& margin) {
  if (options.mode != ControlMode::Sampled || !(options.control_rate_hz > 0))
    throw Error("margin: the one-period map needs sampled-data control at a positive rate");
  if (!(margin.relative_step > 0.0 && margin.relative_step < 1e-2))
    throw Error("margin: relative_step must lie in (0, 0.01)");
  if (options.sensor.sampled.on &&
      (options.sensor.sampled.delay_periods < 0 ||
       options.sensor.sampled.delay_periods > effects::kMaxDelayPeriods))
    throw Error("margin: a measurement delay outside [0, " +
                std::to_string(effects::kMaxDelayPeriods) + "] periods");
  Linearisation lin(plant, controller, trajectory, options, margin);
  return lin.map(t);
}

SampledMargin sampled_margin(const Plant& plant, const Controller& controller,
                             const Trajectory& trajectory, const SimulationOptions& options,
                             const MarginOptions& margin) {
  SampledMargin out;
  if (options.mode != ControlMode::Sampled) {
    out.note = "continuous control: no sampled-data margin";
    return out;
  }
  if (margin.points <= 0) {
    out.note = "no points";
    return out;
  }
  const double T = 1.0 / options.control_rate_hz;
  if (!(margin.t_from >= 0.0 && margin.t_from < options.t_end))
    throw Error("margin: t_from must lie in [0, t_end)");
  out.t_from_s = margin.t_from;
  out.radius_limit = margin_radius_limit(options.control_rate_hz, options.t_end - options.t_start);
  std::string skipped;
  const auto skip = [&](double t, const std::string& why) {
    if (!skipped.empty()) skipped += "; ";
    skipped += "t = ";
    skipped += ParameterError::format_value(t);
    skipped += " s: ";
    skipped += why;
  };
  for (int k = 0; k < margin.points; ++k) {
    const double t = margin.t_from + (options.t_end - margin.t_from) * (k + 0.5) / margin.points;
    MatrixXd Phi;
    try {
      Phi = one_period_map(plant, controller, trajectory, options, t, margin);
    } catch (const KinematicsError& e) {
      skip(t, e.what());
      continue;
    }
    if (!Phi.allFinite()) {
      skip(t, "a non-finite linearisation");
      continue;
    }
    const Eigen::EigenSolver<MatrixXd> es(Phi, false);
    const auto& ev = es.eigenvalues();
    Eigen::Index at = 0;
    const double r = ev.cwiseAbs().maxCoeff(&at);
    out.radius_at.push_back(r);
    if (!out.computed || r > out.spectral_radius) {
      const std::complex<double> lam = ev(at);
      const std::complex<double> ln = std::log(lam);
      out.spectral_radius = r;
      out.frequency_hz = std::abs(ln.imag()) / (2.0 * kPi * T);
      out.damping_ratio = std::abs(ln) > 0.0 ? -ln.real() / std::abs(ln) : 0.0;
      out.t_s = t;
      out.dimension = static_cast<int>(Phi.rows());
    }
    out.computed = true;
  }
  out.note = skipped;
  if (!out.computed && out.note.empty()) out.note = "no point could be linearised";
  return out;
}

}  // namespace pkmlab
