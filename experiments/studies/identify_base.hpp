// The identification of the prototype's own base parameters along one motion (docs/MODEL.md
// section 8.2; part of `pkmlab identify`): bias and variance apart.
//   - noise-free with exact derivatives: recovery to round-off (the estimator and regressor);
//   - noise-free with the Savitzky-Golay derivatives: the filter's bias;
//   - with the configured noise over `trials` seeds (trial 0 the configured seed, trial t its
//     counter-based key (seed, kStreamNoiseTrial, t)): OLS and two-step WLS, the empirical mean and
//     standard deviation over the trials against each trial's predicted standard deviation, white
//     (sigma^2 (A^T A)^-1) and with the filter's correlation (correlated_covariance, lag 2
//     sg_half);
//   - the physical-consistency checks of trial 0's WLS estimate and the c it implies.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/analysis/identification.hpp"
#include "core/random_streams.hpp"

namespace pkmlab {

inline constexpr std::uint64_t kStreamNoiseTrial = random_stream("identification.noise_trial");
// The Parzen window of the filter-correlated covariance, in lags: 8 sg_half, four times the
// filter's correlation length 2 sg_half (the kernel's weight is still 0.72 at lag 2 sg_half).
inline constexpr int kCovarianceLagFactor = 8;

nlohmann::json vec_json(const Eigen::VectorXd& v);

// Per-joint weights 1 / sigma_i^2 from the residuals of a first, unweighted fit (the textbook
// two-step weighted least squares); `joints` rows per sample (the machine's nq).
Eigen::VectorXd joint_variance_weights(const Eigen::MatrixXd& Phi, const Eigen::VectorXd& y,
                                       const Eigen::VectorXd& theta, int joints = 3);

// The estimate's summary against a reference (the truth, or the lumped model's projection).
nlohmann::json ls_json(const LeastSquaresResult& r, const std::vector<std::string>& names,
                       const Eigen::VectorXd& reference);

// The base-parameter identification along `traj` with the measurement `m` (t_to set), given the
// noise-free exact samples `exact`. Writes the JSON object of identification.json's
// cases.<key>.base, and the exact-data estimate to `theta_exact`.
nlohmann::json identify_base_parameters(const Machine& truth, const Trajectory& traj,
                                        const MeasurementOptions& m, int trials,
                                        const std::vector<IdentificationSample>& exact,
                                        Eigen::VectorXd& theta_exact);

}  // namespace pkmlab
