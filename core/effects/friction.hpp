// Friction laws of the plant's effects (docs/MODEL.md section 7.1): viscous plus Coulomb with a
// Stribeck term, smoothed near zero rate, or the LuGre model (Canudas de Wit, Olsson, Astrom and
// Lischinsky, "A new model for control of systems with friction", IEEE TAC 40 (1995) 419-425)
// with an internal bristle state per joint axis. Each law acts on a rate vector of one to three
// components (a prismatic or revolute joint: one; a ball joint's relative angular velocity:
// three) and opposes it isotropically, so that the friction power F . v is never negative
// (LuGre: F . v - d/dt(sigma_0 |z|^2 / 2) >= 0 under the passivity condition the configuration
// enforces). Units follow the joint: N, N s/m, m/s for a slide; N m, N m s/rad, rad/s for a turn.
#pragma once

#include <cmath>

namespace pkmlab::effects {

struct FrictionLaw {
  enum class Model { Stribeck, LuGre };
  Model model = Model::Stribeck;
  double viscous = 0.0;             // b
  double coulomb = 0.0;             // F_c
  double stiction = 0.0;            // F_s >= F_c (the break-away force; F_s = F_c: no Stribeck)
  double stribeck_velocity = 0.0;   // v_S (> 0 when F_s > F_c)
  double smoothing_velocity = 0.0;  // v_eps << v_S: tanh(|v| / v_eps) (Stribeck model only)
  double sigma0 = 0.0;              // LuGre bristle stiffness (N/m, N m/rad)
  double sigma1 = 0.0;              // LuGre bristle damping
  double damping_velocity = 0.0;    // v_d: sigma_1(v) = sigma_1 exp(-(v / v_d)^2); 0: constant

  bool enabled() const { return viscous > 0.0 || coulomb > 0.0 || stiction > 0.0; }
  bool lugre() const { return model == Model::LuGre && enabled(); }

  // g(v) = F_c + (F_s - F_c) exp(-(v / v_S)^2), the magnitude of the Stribeck curve at |v|.
  double stribeck(double speed) const {
    if (!(stiction > coulomb) || !(stribeck_velocity > 0.0)) return coulomb;
    const double r = speed / stribeck_velocity;
    return coulomb + (stiction - coulomb) * std::exp(-r * r);
  }
  // sigma_1(v) of LuGre.
  double bristle_damping(double speed) const {
    if (!(damping_velocity > 0.0)) return sigma1;
    const double r = speed / damping_velocity;
    return sigma1 * std::exp(-r * r);
  }
};

// |v| of n components.
inline double rate_norm(const double* v, int n) {
  double s = 0.0;
  for (int k = 0; k < n; ++k) s += v[k] * v[k];
  return std::sqrt(s);
}

// The Stribeck model: F = b v + g(|v|) tanh(|v| / v_eps) v / |v| (smoothed; F = b v + g v / v_eps
// as |v| -> 0). Writes F (n components).
inline void stribeck_friction(const FrictionLaw& law, const double* v, int n, double* F) {
  const double s = rate_norm(v, n);
  double coulomb_gain = 0.0;  // the Coulomb-Stribeck part divided by |v|
  const double g = law.stribeck(s);
  if (g > 0.0) {
    const double eps = law.smoothing_velocity;
    if (eps > 0.0) {
      const double u = s / eps;
      coulomb_gain = u > 1e-6 ? g * std::tanh(u) / s : g / eps * (1.0 - u * u / 3.0);
    } else {
      coulomb_gain = s > 0.0 ? g / s : 0.0;  // unsmoothed: sign(v), 0 at rest
    }
  }
  for (int k = 0; k < n; ++k) F[k] = (law.viscous + coulomb_gain) * v[k];
}

// LuGre: dz/dt = v - sigma_0 |v| z / g(|v|), F = sigma_0 z + sigma_1(|v|) dz/dt + b v. Writes F
// and dz/dt (n components each).
inline void lugre_friction(const FrictionLaw& law, const double* v, const double* z, int n,
                           double* F, double* zdot) {
  const double s = rate_norm(v, n);
  const double g = law.stribeck(s);
  const double rate = g > 0.0 ? law.sigma0 * s / g : 0.0;
  const double s1 = law.bristle_damping(s);
  for (int k = 0; k < n; ++k) {
    zdot[k] = v[k] - rate * z[k];
    F[k] = law.sigma0 * z[k] + s1 * zdot[k] + law.viscous * v[k];
  }
}

// LuGre's bristle state in steady sliding at v: z = g(|v|) v / (sigma_0 |v|) (0 at rest).
inline void lugre_steady_state(const FrictionLaw& law, const double* v, int n, double* z) {
  const double s = rate_norm(v, n);
  const double c = s > 0.0 && law.sigma0 > 0.0 ? law.stribeck(s) / (law.sigma0 * s) : 0.0;
  for (int k = 0; k < n; ++k) z[k] = c * v[k];
}

// The largest LuGre damping that keeps the law passive (docs/MODEL.md 7.1): with
// sigma_1(v) = sigma_1 exp(-(v/v_d)^2), sigma_1(v) |v| <= 4 g_min for every v holds when
// sigma_1 v_d / sqrt(2 e) <= 4 min(F_c, F_s). Returns the left side minus the right (<= 0: ok).
inline double lugre_passivity_margin(const FrictionLaw& law) {
  const double g_min = std::fmin(law.coulomb, law.stiction > 0.0 ? law.stiction : law.coulomb);
  if (!(law.sigma1 > 0.0)) return -4.0 * g_min;
  if (!(law.damping_velocity > 0.0)) return INFINITY;  // constant sigma_1: not for every v
  return law.sigma1 * law.damping_velocity / std::sqrt(2.0 * std::exp(1.0)) - 4.0 * g_min;
}

}  // namespace pkmlab::effects
