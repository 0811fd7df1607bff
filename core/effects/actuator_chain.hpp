// The actuator chain of one axis (docs/MODEL.md section 7.2) under a held command, in closed
// form: within a control period the command u is constant, so the rate-limited command r
// (r' = clamp((u - r) / tau, -R, R)), its saturation s = clamp(r, -L, L) and the lag
// a' = w (s - a) have an exact solution. r moves monotonically from r0 toward u: a ramp at R
// while |u - r| > R tau, then an exponential of time constant tau; s follows r between the
// limits and is constant beyond them. The switching instants (the ramp's end, each crossing of a
// limit) are found exactly, and on each piece the lag is the closed-form response to a constant,
// a ramp or an exponential. A sampled-data loop evaluates it instead of integrating the chain's
// stiff states (1/tau = 1e4 1/s, w = 3.1e3 1/s on the realistic machines).
#pragma once

#include <array>

namespace pkmlab::effects {

struct ChainParameters {
  double rate_limit = 0.0;   // R (1/s x force); 0: no rate state, r = u
  double rate_tau = 1e-4;    // tau (s)
  double force_limit = 0.0;  // L; 0: none
  double lag_rad_s = 0.0;    // w = 2 pi f_bw; 0: no lag state, a = s
};

// One axis' chain from (r0, a0) under the command u, as pieces in the time since the hold.
class HeldChain {
 public:
  HeldChain() = default;
  HeldChain(const ChainParameters& p, double u, double r0, double a0);
  // r and a at tau >= 0 after the hold began (r = u without a rate state, a = s without a lag).
  void at(double tau, double& r, double& a) const;

 private:
  enum class Kind { Const, Ramp, Exp };
  struct Piece {
    double t0 = 0;  // start (time since the hold)
    Kind r_kind = Kind::Const;
    double r0 = 0;         // r at t0
    bool clipped = false;  // s = clip (beyond a limit) instead of s = r
    double clip = 0;
    double a0 = 0;  // a at t0
  };
  double r_of(const Piece& p, double dt) const;
  double a_of(const Piece& p, double dt) const;
  // r and (with `lag`) a on piece p, dt after its start.
  void eval(const Piece& p, double dt, double& r, double& a, bool lag) const;
  ChainParameters p_;
  double u_ = 0, sigma_ = 0;  // the command, and the ramp's sign
  std::array<Piece, 6> pieces_{};
  int n_ = 0;
};

}  // namespace pkmlab::effects
