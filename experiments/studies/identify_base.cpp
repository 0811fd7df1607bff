#include "experiments/studies/identify_base.hpp"

#include <cmath>

#include "core/counter_rng.hpp"

namespace pkmlab {

nlohmann::json vec_json(const Eigen::VectorXd& v) {
  nlohmann::json a = nlohmann::json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i) a.push_back(v(i));
  return a;
}

Eigen::VectorXd joint_variance_weights(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& theta, int joints) {
  const Eigen::VectorXd res = y - Phi * theta;
  const Eigen::Index nq = joints, n = y.size() / nq;
  Eigen::VectorXd var = Eigen::VectorXd::Zero(nq);
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = 0; i < nq; ++i) var(i) += res(nq * k + i) * res(nq * k + i);
  var /= static_cast<double>(n);
  Eigen::VectorXd w(y.size());
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = 0; i < nq; ++i) w(nq * k + i) = 1.0 / std::max(var(i), 1e-300);
  return w;
}

nlohmann::json ls_json(const LeastSquaresResult& r, const std::vector<std::string>& names,
                       const Eigen::VectorXd& reference) {
  nlohmann::json j;
  j["theta"] = vec_json(r.theta);
  j["std_dev"] = vec_json(r.std_dev);
  nlohmann::json rel = nlohmann::json::array();
  for (Eigen::Index q = 0; q < r.theta.size(); ++q) rel.push_back(r.theta(q) / reference(q));
  j["theta_over_reference"] = rel;
  j["condition"] = r.condition;
  j["condition_scaled"] = r.condition_scaled;
  j["residual_rms"] = r.residual_rms;
  j["sigma"] = std::sqrt(r.sigma2);
  j["rank"] = r.base.rank;
  nlohmann::json ind = nlohmann::json::array(), dep = nlohmann::json::array();
  for (int k : r.base.independent) ind.push_back(names[static_cast<std::size_t>(k)]);
  for (int k : r.base.dependent) dep.push_back(names[static_cast<std::size_t>(k)]);
  j["base_parameters"] = ind;
  j["unidentifiable"] = dep;
  return j;
}

namespace {

// One estimator over the trials: the estimates and each trial's predicted standard deviations.
struct Spread {
  std::vector<Eigen::VectorXd> estimates, sd_white, sd_filter;
  nlohmann::json json(const Eigen::VectorXd& truth) const {
    const Eigen::Index p = truth.size();
    const double n = static_cast<double>(estimates.size());
    Eigen::VectorXd mean = Eigen::VectorXd::Zero(p), var = Eigen::VectorXd::Zero(p),
                    white = Eigen::VectorXd::Zero(p), filter = Eigen::VectorXd::Zero(p);
    for (std::size_t t = 0; t < estimates.size(); ++t) {
      mean += estimates[t] / n;
      white += sd_white[t] / n;
      filter += sd_filter[t] / n;
    }
    for (const Eigen::VectorXd& e : estimates) var += (e - mean).cwiseAbs2() / (n - 1.0);
    const Eigen::VectorXd sd = var.cwiseSqrt();
    nlohmann::json j;
    j["trial0"] = {{"theta", vec_json(estimates[0])},
                   {"std_dev_white", vec_json(sd_white[0])},
                   {"std_dev_filter_correlated", vec_json(sd_filter[0])}};
    j["mean"] = vec_json(mean);
    j["bias"] = vec_json(mean - truth);
    nlohmann::json bz = nlohmann::json::array();  // bias in standard deviations of the mean
    for (Eigen::Index q = 0; q < p; ++q)
      bz.push_back(sd(q) > 0 ? (mean(q) - truth(q)) / (sd(q) / std::sqrt(n)) : 0.0);
    j["bias_over_sd_of_mean"] = bz;
    j["empirical_std_dev"] = vec_json(sd);
    j["predicted_std_dev_white"] = vec_json(white);
    j["predicted_std_dev_filter_correlated"] = vec_json(filter);
    return j;
  }
};

}  // namespace

nlohmann::json identify_base_parameters(const Machine& truth, const Trajectory& traj,
                                        const MeasurementOptions& m, int trials,
                                        const std::vector<IdentificationSample>& exact,
                                        Eigen::VectorXd& theta_exact) {
  const std::vector<std::string> names = truth.prototype_base_names();
  const Eigen::VectorXd th = truth.prototype_base_theta();
  const auto fit = [&](const std::vector<IdentificationSample>& data, Eigen::MatrixXd& Phi,
                       Eigen::VectorXd& y) {
    stacked_regressor(truth, data, Phi, y, RegressorKind::Prototype);
    return weighted_least_squares(Phi, y);
  };
  nlohmann::json j;
  j["names"] = names;
  j["true"] = vec_json(th);
  Eigen::MatrixXd Phi;
  Eigen::VectorXd y;
  // (a) exact derivatives, no noise: the regressor and estimator, to round-off.
  const LeastSquaresResult ex = fit(exact, Phi, y);
  theta_exact = ex.theta;
  j["exact"] = {{"theta", vec_json(ex.theta)},
                {"error", vec_json(ex.theta - th)},
                {"condition", ex.condition},
                {"condition_scaled", ex.condition_scaled},
                {"rank", ex.base.rank}};
  // (b) the filter's derivatives, no noise: its bias.
  MeasurementOptions clean = m;
  clean.q_noise = clean.q_quantum = clean.f_noise = 0.0;
  const LeastSquaresResult fi = fit(measure_motion(truth, traj, clean), Phi, y);
  j["filtered"] = {{"theta", vec_json(fi.theta)}, {"bias", vec_json(fi.theta - th)}};
  // (c) the configured noise over the trials.
  Spread ols, wls;
  LeastSquaresResult wls0;
  Eigen::MatrixXd cov0;
  const int lag = kCovarianceLagFactor * m.sg_half, nq = truth.nq();
  for (int t = 0; t < trials; ++t) {
    MeasurementOptions mt = m;
    if (t > 0) mt.seed = rng::derive_key(m.seed, kStreamNoiseTrial, static_cast<std::uint64_t>(t));
    const LeastSquaresResult o = fit(measure_motion(truth, traj, mt), Phi, y);
    const Eigen::VectorXd w = joint_variance_weights(Phi, y, o.theta, nq);
    const LeastSquaresResult r = weighted_least_squares(Phi, y, w);
    const Eigen::MatrixXd co = correlated_covariance(Phi, y - Phi * o.theta, {}, lag, nq);
    const Eigen::MatrixXd cw = correlated_covariance(Phi, y - Phi * r.theta, w, lag, nq);
    ols.estimates.push_back(o.theta);
    ols.sd_white.push_back(o.std_dev);
    ols.sd_filter.push_back(co.diagonal().cwiseMax(0.0).cwiseSqrt());
    wls.estimates.push_back(r.theta);
    wls.sd_white.push_back(r.std_dev);
    wls.sd_filter.push_back(cw.diagonal().cwiseMax(0.0).cwiseSqrt());
    if (t == 0) {
      wls0 = r;
      cov0 = cw;
      j["condition"] = r.condition;
      j["condition_scaled"] = r.condition_scaled;
      j["rank"] = r.base.rank;
    }
  }
  j["trials"] = trials;
  j["covariance_lag_samples"] = lag;
  j["ols"] = ols.json(th);
  j["wls"] = wls.json(th);
  // Physical consistency of trial 0's WLS estimate, margins in its filter-correlated SDs.
  const BaseParameterBounds b = truth.prototype_base_bounds();
  nlohmann::json checks = nlohmann::json::array();
  for (const ConsistencyCheck& c : base_consistency(b, names, wls0.theta, cov0))
    checks.push_back({{"name", c.name},
                      {"value", c.value},
                      {"bound", c.bound},
                      {"margin", c.margin},
                      {"margin_sd", std::isfinite(c.margin_sd) ? nlohmann::json(c.margin_sd)
                                                               : nlohmann::json(nullptr)},
                      {"pass", c.pass}});
  j["consistency"] = checks;
  if (b.has_link()) {  // the single distal link's centre-of-mass fraction (none: the hexapod's)
    const Eigen::VectorXd gc = b.fraction_gradient.head(th.size());
    j["fraction_name"] = b.fraction_name;
    j["implied_w"] = gc.dot(wls0.theta) + b.fraction_offset;
    j["implied_w_std_dev"] = std::sqrt(std::max(0.0, gc.dot(cov0 * gc)));
    j["true_fraction"] = gc.dot(th) + b.fraction_offset;
  }
  return j;
}

}  // namespace pkmlab
