#include "core/analysis/identification.hpp"

#include <Eigen/QR>
#include <Eigen/SVD>
#include <cmath>
#include <limits>
#include <utility>

#include "core/counter_rng.hpp"
#include "core/errors.hpp"

namespace pkmlab {

void stacked_regressor(const Machine& model, const std::vector<IdentificationSample>& data,
                       Eigen::MatrixXd& Phi, Eigen::VectorXd& y, RegressorKind kind) {
  const bool lumped = kind == RegressorKind::Lumped;
  const Eigen::Index p = lumped ? model.theta().size() : model.prototype_base_theta().size();
  const Eigen::Index n = static_cast<Eigen::Index>(data.size()), nq = model.nq();
  Phi.resize(nq * n, p);
  y.resize(nq * n);
  const auto s = model.create_state();
  Regressor Y;
  for (Eigen::Index k = 0; k < n; ++k) {
    const IdentificationSample& d = data[static_cast<std::size_t>(k)];
    model.kinematics(d.x, *s);
    if (lumped)
      model.regressor(*s, d.xdot, d.xddot, d.xdot, Y);
    else
      model.prototype_regressor(*s, d.xdot, d.xddot, Y);
    Phi.middleRows(nq * k, nq) = s->J_inv.transpose() * Y;
    y.segment(nq * k, nq) = d.f;
  }
}

double condition_number(const Eigen::MatrixXd& A) {
  if (A.size() == 0) return std::numeric_limits<double>::infinity();
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(A);
  const Eigen::VectorXd& sv = svd.singularValues();
  const double lo = sv(sv.size() - 1);
  return lo > 0 ? sv(0) / lo : std::numeric_limits<double>::infinity();
}

BaseParameters base_parameters(const Eigen::MatrixXd& Phi, double tol) {
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Phi);
  const Eigen::MatrixXd R = qr.matrixR().template triangularView<Eigen::Upper>();
  const Eigen::Index p = Phi.cols(), m = std::min(Phi.rows(), p);
  BaseParameters b;
  const double r11 = m > 0 ? std::abs(R(0, 0)) : 0.0;
  for (Eigen::Index k = 0; k < m; ++k) {
    b.abs_r_diagonal.push_back(std::abs(R(k, k)));
    if (r11 > 0 && std::abs(R(k, k)) > tol * r11) ++b.rank;
  }
  const auto& perm = qr.colsPermutation().indices();
  for (Eigen::Index k = 0; k < p; ++k)
    (k < b.rank ? b.independent : b.dependent).push_back(perm(k));
  const Eigen::Index r = b.rank;
  if (r > 0 && r < p) {
    b.beta = R.topLeftCorner(r, r).triangularView<Eigen::Upper>().solve(R.block(0, r, r, p - r));
  } else {
    b.beta = Eigen::MatrixXd::Zero(r, p - r);
  }
  return b;
}

LeastSquaresResult weighted_least_squares(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y,
                                          const Eigen::VectorXd& w, double rank_tol) {
  const Eigen::Index m = Phi.rows(), p = Phi.cols();
  if (y.size() != m || (w.size() != 0 && w.size() != m))
    throw Error("least squares: the regressor, the data and the weights differ in length");
  if (m < p) throw Error("least squares: fewer rows than parameters");
  Eigen::VectorXd sw = w.size() == 0 ? Eigen::VectorXd(Eigen::VectorXd::Ones(m)) : w;
  for (Eigen::Index i = 0; i < m; ++i) {
    if (!(sw(i) > 0.0) || !std::isfinite(sw(i)))
      throw Error("least squares: weight " + std::to_string(i) + " is not positive");
    sw(i) = std::sqrt(sw(i));
  }
  const Eigen::MatrixXd A = sw.asDiagonal() * Phi;
  const Eigen::VectorXd b = sw.asDiagonal() * y;
  LeastSquaresResult r;
  r.base = base_parameters(A, rank_tol);
  const int rank = r.base.rank;
  if (rank == 0) throw Error("least squares: the regressor is zero");
  Eigen::MatrixXd Ai(m, rank);
  for (int k = 0; k < rank; ++k) Ai.col(k) = A.col(r.base.independent[static_cast<std::size_t>(k)]);
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Ai);
  const Eigen::VectorXd tb = qr.solve(b);
  r.theta = Eigen::VectorXd::Zero(p);
  for (int k = 0; k < rank; ++k) r.theta(r.base.independent[static_cast<std::size_t>(k)]) = tb(k);
  const Eigen::VectorXd res_w = b - Ai * tb;
  r.sigma2 = m > rank ? res_w.squaredNorm() / static_cast<double>(m - rank) : 0.0;
  r.residual_rms = std::sqrt((y - Phi * r.theta).squaredNorm() / static_cast<double>(m));
  const Eigen::MatrixXd info = Ai.transpose() * Ai;
  const Eigen::MatrixXd cov_i = r.sigma2 * info.ldlt().solve(Eigen::MatrixXd::Identity(rank, rank));
  r.covariance = Eigen::MatrixXd::Zero(p, p);
  r.std_dev = Eigen::VectorXd::Zero(p);
  for (int a = 0; a < rank; ++a) {
    const int ia = r.base.independent[static_cast<std::size_t>(a)];
    for (int c = 0; c < rank; ++c)
      r.covariance(ia, r.base.independent[static_cast<std::size_t>(c)]) = cov_i(a, c);
    r.std_dev(ia) = std::sqrt(std::max(0.0, cov_i(a, a)));
  }
  r.condition = condition_number(A);
  Eigen::MatrixXd An = A;
  for (Eigen::Index j = 0; j < p; ++j) {
    const double nj = An.col(j).norm();
    if (nj > 0) An.col(j) /= nj;
  }
  r.condition_scaled = condition_number(An);
  return r;
}

Eigen::MatrixXd correlated_covariance(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& residual,
                                      const Eigen::VectorXd& w, int max_lag, int rows_per_sample) {
  const Eigen::Index m = Phi.rows(), p = Phi.cols(), r = rows_per_sample;
  if (residual.size() != m || (w.size() != 0 && w.size() != m) || r < 1 || m % r != 0 ||
      max_lag < 0)
    throw Error("correlated covariance: the regressor, residuals and weights differ in length");
  const Eigen::VectorXd sw =
      w.size() == 0 ? Eigen::VectorXd(Eigen::VectorXd::Ones(m)) : Eigen::VectorXd(w.cwiseSqrt());
  const Eigen::MatrixXd A = sw.asDiagonal() * Phi;
  const Eigen::VectorXd e = sw.cwiseProduct(residual);
  const Eigen::Index n = m / r;
  Eigen::MatrixXd G(n, p);  // the scores g_k^T
  for (Eigen::Index k = 0; k < n; ++k)
    G.row(k) = (A.middleRows(k * r, r).transpose() * e.segment(k * r, r)).transpose();
  Eigen::MatrixXd S = G.transpose() * G;
  for (Eigen::Index lag = 1; lag <= max_lag && lag < n; ++lag) {
    const double x = static_cast<double>(lag) / static_cast<double>(max_lag + 1);
    const double k = x <= 0.5 ? 1.0 - 6.0 * x * x + 6.0 * x * x * x : 2.0 * std::pow(1.0 - x, 3);
    const Eigen::MatrixXd C = G.topRows(n - lag).transpose() * G.bottomRows(n - lag);
    S += k * (C + C.transpose());
  }
  const Eigen::MatrixXd Binv = (A.transpose() * A).ldlt().solve(Eigen::MatrixXd::Identity(p, p));
  return Binv * S * Binv;
}

std::vector<ConsistencyCheck> base_consistency(const BaseParameterBounds& bounds,
                                               const std::vector<std::string>& names,
                                               const Eigen::VectorXd& theta,
                                               const Eigen::MatrixXd& covariance) {
  const Eigen::Index p = theta.size();
  const bool link = bounds.has_link();
  bool sizes = covariance.rows() == p && covariance.cols() == p &&
               static_cast<Eigen::Index>(names.size()) == p &&
               (!link || (bounds.fraction_gradient.size() == p && bounds.inertia_excess >= 0 &&
                          bounds.inertia_excess < p));
  for (int k : bounds.positive) sizes = sizes && k >= 0 && k < p;
  for (const BaseParameterBound& g : bounds.bounds)
    sizes = sizes && g.gradient.size() == p && (g.curvature.size() == 0 || g.curvature.size() == p);
  if (!sizes)
    throw Error("consistency checks: the parameters, names, bounds and covariance differ in size");
  std::vector<ConsistencyCheck> out;
  // A linear function a^T theta + a0 >= 0: its value, margin and margin in standard deviations.
  const auto check = [&](std::string name, double value, double bound,
                         const Eigen::VectorXd& gradient, bool upper) {
    ConsistencyCheck c;
    c.name = std::move(name);
    c.value = value;
    c.bound = bound;
    c.margin = upper ? bound - value : value - bound;
    const double sd = std::sqrt(std::max(0.0, gradient.dot(covariance * gradient)));
    c.margin_sd = sd > 0 ? c.margin / sd
                         : (c.margin >= 0 ? std::numeric_limits<double>::infinity()
                                          : -std::numeric_limits<double>::infinity());
    c.pass = c.margin >= 0;
    out.push_back(std::move(c));
  };
  for (int k : bounds.positive) {
    const Eigen::VectorXd e = Eigen::VectorXd::Unit(p, k);
    check(names[static_cast<std::size_t>(k)] + " > 0", theta(k), 0.0, e, false);
  }
  if (link) {
    const Eigen::VectorXd gc = bounds.fraction_gradient.head(p);
    const double c = gc.dot(theta) + bounds.fraction_offset;
    check(bounds.fraction_name + " >= 0", c, 0.0, gc, false);
    check(bounds.fraction_name + " <= 1", c, 1.0, gc, true);
    const int k = bounds.inertia_excess;
    const Eigen::VectorXd ek = Eigen::VectorXd::Unit(p, k);
    const std::string& dn = names[static_cast<std::size_t>(k)];
    check(dn + " <= 0", theta(k), 0.0, ek, true);
    // Delta I + c (1 - c) m L^2 >= 0, linearised in theta through c.
    const double mL2 = bounds.link_mass * bounds.link_length * bounds.link_length;
    check(dn + " >= -c (1 - c) m L^2", theta(k), -c * (1.0 - c) * mL2,
          Eigen::VectorXd(ek + (1.0 - 2.0 * c) * mL2 * gc), false);
  }
  // g^T theta + g0 + sum_j q_j theta_j^2 >= 0, linearised at the estimate for its deviation.
  for (const BaseParameterBound& g : bounds.bounds) {
    const Eigen::VectorXd gk = g.gradient.head(p);
    double value = gk.dot(theta) + g.offset;
    Eigen::VectorXd slope = gk;
    if (g.curvature.size() != 0) {
      const Eigen::VectorXd qk = g.curvature.head(p);
      value += qk.dot(theta.cwiseAbs2());
      slope += 2.0 * qk.cwiseProduct(theta);
    }
    check(g.name, value, 0.0, slope, false);
  }
  return out;
}

Eigen::VectorXd savitzky_golay_coefficients(int half, int order, int deriv) {
  const int n = 2 * half + 1;
  if (half < 1 || order < deriv || order >= n || deriv < 0 || deriv > 2)
    throw Error("Savitzky-Golay: need half >= 1, deriv in {0, 1, 2}, deriv <= order < 2 half + 1");
  // Least squares on the Vandermonde matrix V (n x (order + 1)) of j - half: the polynomial's
  // coefficients are (V^T V)^-1 V^T y, its deriv-th derivative at 0 is deriv! c_deriv.
  Eigen::MatrixXd V(n, order + 1);
  for (int i = 0; i < n; ++i) {
    const double u = static_cast<double>(i - half);
    double pw = 1;
    for (int k = 0; k <= order; ++k) {
      V(i, k) = pw;
      pw *= u;
    }
  }
  const Eigen::MatrixXd pinv = V.colPivHouseholderQr().solve(Eigen::MatrixXd::Identity(n, n));
  const double fact = deriv == 2 ? 2.0 : 1.0;
  return fact * pinv.row(deriv).transpose();
}

FilteredSignal savitzky_golay(const std::vector<double>& y, double dt, int half, int order) {
  const int n = static_cast<int>(y.size());
  if (n < 2 * half + 1) throw Error("Savitzky-Golay: fewer samples than the window");
  if (!(dt > 0.0)) throw Error("Savitzky-Golay: the sampling interval must be positive");
  const Eigen::VectorXd c0 = savitzky_golay_coefficients(half, order, 0);
  const Eigen::VectorXd c1 = savitzky_golay_coefficients(half, order, 1);
  const Eigen::VectorXd c2 = savitzky_golay_coefficients(half, order, 2);
  FilteredSignal out;
  const std::size_t m = static_cast<std::size_t>(n - 2 * half);
  out.y.resize(m);
  out.dy.resize(m);
  out.ddy.resize(m);
  for (int k = half; k < n - half; ++k) {
    double s0 = 0, s1 = 0, s2 = 0;
    for (int j = 0; j <= 2 * half; ++j) {
      const double v = y[static_cast<std::size_t>(k - half + j)];
      s0 += c0(j) * v;
      s1 += c1(j) * v;
      s2 += c2(j) * v;
    }
    const std::size_t i = static_cast<std::size_t>(k - half);
    out.y[i] = s0;
    out.dy[i] = s1 / dt;
    out.ddy[i] = s2 / (dt * dt);
  }
  return out;
}

namespace {

JointVector model_force(const Machine& m, KinematicState& s, const IdentificationSample& d) {
  m.kinematics(d.x, s);
  return m.simplified_inverse_dynamics(s, d.xdot, d.xddot);
}

}  // namespace

std::vector<IdentificationSample> measure_motion(const Machine& truth, const Trajectory& traj,
                                                 const MeasurementOptions& o) {
  if (!(o.rate_hz > 0) || !(o.t_to > o.t_from) || o.q_noise < 0 || o.q_quantum < 0 || o.f_noise < 0)
    throw Error("identification data: need a positive rate, t_to > t_from, non-negative noise");
  const long n = static_cast<long>(std::floor((o.t_to - o.t_from) * o.rate_hz + 1e-9)) + 1;
  const double dt = 1.0 / o.rate_hz;
  const auto s = truth.create_state();
  const int nq = truth.nq();
  std::vector<IdentificationSample> exact(static_cast<std::size_t>(n));
  std::vector<std::vector<double>> q(static_cast<std::size_t>(nq));
  for (long k = 0; k < n; ++k) {
    IdentificationSample& d = exact[static_cast<std::size_t>(k)];
    d.t = o.t_from + static_cast<double>(k) * dt;
    const TrajectoryPoint p = traj.sample(d.t);
    d.x = p.p;
    d.xdot = p.v;
    d.xddot = p.a;
    truth.kinematics(d.x, *s);
    d.f = o.forces == ForceSource::Prototype
              ? truth.prototype_inverse_dynamics(*s, d.xdot, d.xddot)
              : truth.simplified_inverse_dynamics(*s, d.xdot, d.xddot);
    const auto ku = static_cast<std::uint64_t>(k);
    if (o.f_noise > 0) {
      rng::CounterRng g(rng::derive_key(o.seed, kStreamForceNoise, ku));
      for (int i = 0; i < nq; ++i) d.f(i) += o.f_noise * g.normal();
    }
    JointVector qm = s->q;
    if (o.q_noise > 0) {
      rng::CounterRng g(rng::derive_key(o.seed, kStreamJointNoise, ku));
      for (int i = 0; i < nq; ++i) qm(i) += o.q_noise * g.normal();
    }
    if (o.q_quantum > 0)
      for (int i = 0; i < nq; ++i) qm(i) = o.q_quantum * std::round(qm(i) / o.q_quantum);
    for (int i = 0; i < nq; ++i) q[static_cast<std::size_t>(i)].push_back(qm(i));
  }
  if (o.exact_derivatives) return exact;

  std::vector<FilteredSignal> fq(static_cast<std::size_t>(nq)), ff(fq.size());
  for (std::size_t i = 0; i < fq.size(); ++i) {
    fq[i] = savitzky_golay(q[i], dt, o.sg_half, o.sg_order);
    std::vector<double> fi;
    for (const IdentificationSample& d : exact) fi.push_back(d.f(static_cast<Eigen::Index>(i)));
    ff[i] = savitzky_golay(fi, dt, o.sg_half, o.sg_order);
  }
  std::vector<IdentificationSample> out;
  TaskPose guess = exact[static_cast<std::size_t>(o.sg_half)].x;
  JointVector qk(nq), qd(nq), qdd(nq);
  for (std::size_t k = 0; k < fq[0].y.size(); ++k) {
    IdentificationSample d;
    d.t = exact[k + static_cast<std::size_t>(o.sg_half)].t;
    d.f.resize(nq);
    for (int i = 0; i < nq; ++i) {
      const auto ui = static_cast<std::size_t>(i);
      qk(i) = fq[ui].y[k];
      qd(i) = fq[ui].dy[k];
      qdd(i) = fq[ui].ddy[k];
      d.f(i) = ff[ui].y[k];
    }
    d.x = truth.forward_kinematics(qk, guess).p;
    guess = d.x;
    truth.kinematics(d.x, *s);
    d.xdot = mul(s->J_inv, qd);
    d.xddot = mul(s->J_inv, JointVector(qdd - truth.jdot_times_xdot(*s, d.xdot)));
    out.push_back(d);
  }
  return out;
}

WFamily w_family(const Machine& model, const Machine& truth,
                 const std::vector<IdentificationSample>& data) {
  require_same_type(model, truth, "the identification's w family");
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  stacked_regressor(model, data, Phi, y);
  const MachinePtr m0 = truth.with_parameter("model.mass_factor_w", 0.0);
  const MachinePtr m1 = truth.with_parameter("model.mass_factor_w", 1.0);
  const MachinePtr mh = truth.with_parameter("model.mass_factor_w", 0.5);
  const auto s = truth.create_state();
  const Eigen::Index n = static_cast<Eigen::Index>(data.size()), nq = truth.nq();
  Eigen::VectorXd f0(nq * n), f1(nq * n);
  double dev = 0, peak = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const IdentificationSample& d = data[static_cast<std::size_t>(k)];
    const JointVector a = model_force(*m0, *s, d), b = model_force(*m1, *s, d);
    const JointVector h = model_force(*mh, *s, d);
    f0.segment(nq * k, nq) = a;
    f1.segment(nq * k, nq) = b;
    dev = std::max(dev, (h - 0.5 * (a + b)).cwiseAbs().maxCoeff());
    peak = std::max(peak, std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(Phi);
  WFamily out;
  out.theta_at_0 = qr.solve(f0);
  out.theta_at_1 = qr.solve(f1);
  out.affinity_error = peak > 0 ? dev / peak : 0.0;
  return out;
}

double best_fit_w(const Machine& truth, const std::vector<IdentificationSample>& data,
                  const Eigen::VectorXd& w) {
  const Eigen::Index n = static_cast<Eigen::Index>(data.size()), nq = truth.nq();
  if (w.size() != 0 && w.size() != nq * n)
    throw Error("best-fit w: one weight per joint force is needed");
  const MachinePtr m0 = truth.with_parameter("model.mass_factor_w", 0.0);
  const MachinePtr m1 = truth.with_parameter("model.mass_factor_w", 1.0);
  const auto s = truth.create_state();
  double num = 0, den = 0;
  for (Eigen::Index k = 0; k < n; ++k) {
    const IdentificationSample& d = data[static_cast<std::size_t>(k)];
    const JointVector a = model_force(*m0, *s, d), b = model_force(*m1, *s, d);
    for (Eigen::Index i = 0; i < nq; ++i) {
      const double wk = w.size() == 0 ? 1.0 : w(nq * k + i);
      const double g = b(i) - a(i);
      num += wk * g * (d.f(i) - a(i));
      den += wk * g * g;
    }
  }
  if (!(den > 0)) throw Error("best-fit w: the forces do not depend on w along this motion");
  return num / den;
}

}  // namespace pkmlab
