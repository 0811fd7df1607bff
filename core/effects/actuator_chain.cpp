#include "core/effects/actuator_chain.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace pkmlab::effects {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// expm1(x) / x, 1 at 0.
double phi(double x) { return x == 0.0 ? 1.0 : std::expm1(x) / x; }

}  // namespace

HeldChain::HeldChain(const ChainParameters& p, double u, double r0, double a0) : p_(p), u_(u) {
  // The rate-limited command's pieces: [start, end), kind, r at the start.
  struct RPiece {
    double t0, t1;
    Kind kind;
    double r0;
  };
  std::array<RPiece, 2> rp{};
  int nr = 0;
  if (!(p.rate_limit > 0.0)) {
    rp[nr++] = {0.0, kInf, Kind::Const, u};
  } else {
    const double d = u - r0;
    sigma_ = d > 0.0 ? 1.0 : -1.0;
    const double band = p.rate_limit * p.rate_tau;  // |u - r| below which r' = (u - r) / tau
    if (d == 0.0) {
      rp[nr++] = {0.0, kInf, Kind::Const, u};
    } else if (std::abs(d) > band) {
      const double t1 = (std::abs(d) - band) / p.rate_limit;
      rp[nr++] = {0.0, t1, Kind::Ramp, r0};
      rp[nr++] = {t1, kInf, Kind::Exp, u - sigma_ * band};
    } else {
      rp[nr++] = {0.0, kInf, Kind::Exp, r0};
    }
  }
  // Split each piece where r crosses a limit; s = r between the limits, the limit beyond.
  const double L = p.force_limit;
  for (int i = 0; i < nr; ++i) {
    const RPiece& q = rp[static_cast<std::size_t>(i)];
    std::array<double, 4> cuts{};
    int nc = 0;
    cuts[static_cast<std::size_t>(nc++)] = q.t0;
    if (L > 0.0 && q.kind != Kind::Const) {
      std::array<double, 2> cross{};
      int nx = 0;
      for (const double c : {-L, L}) {
        double dt = -1.0;
        if (q.kind == Kind::Ramp) {
          dt = (c - q.r0) / (sigma_ * p.rate_limit);
        } else {
          const double ratio = (u - c) / (u - q.r0);
          if (ratio > 0.0 && ratio < 1.0) dt = -p.rate_tau * std::log(ratio);
        }
        if (dt > 0.0 && q.t0 + dt < q.t1) cross[static_cast<std::size_t>(nx++)] = q.t0 + dt;
      }
      if (nx == 2 && cross[0] > cross[1]) std::swap(cross[0], cross[1]);
      for (int k = 0; k < nx; ++k)
        cuts[static_cast<std::size_t>(nc++)] = cross[static_cast<std::size_t>(k)];
    }
    Piece whole;  // the rate piece unsplit: r at each crossing from its own formula
    whole.t0 = q.t0;
    whole.r_kind = q.kind;
    whole.r0 = q.r0;
    for (int k = 0; k < nc; ++k) {
      Piece pc = whole;
      pc.t0 = cuts[static_cast<std::size_t>(k)];
      if (k > 0) pc.r0 = r_of(whole, pc.t0 - q.t0);
      const double end = k + 1 < nc ? cuts[static_cast<std::size_t>(k + 1)] : q.t1;
      // Which side of the limits the piece lies on: r at a point inside it.
      const double probe =
          std::isfinite(end) ? 0.5 * (end - pc.t0) : (q.kind == Kind::Exp ? p.rate_tau : 1.0);
      const double r_in = r_of(pc, probe);
      if (L > 0.0 && std::abs(r_in) > L) {
        pc.clipped = true;
        pc.clip = r_in > 0.0 ? L : -L;
      }
      pieces_[static_cast<std::size_t>(n_++)] = pc;
    }
  }
  // The lag's value at each piece's start.
  pieces_[0].a0 = a0;
  for (int i = 1; i < n_; ++i) {
    const Piece& prev = pieces_[static_cast<std::size_t>(i - 1)];
    Piece& cur = pieces_[static_cast<std::size_t>(i)];
    cur.a0 = a_of(prev, cur.t0 - prev.t0);
  }
}

double HeldChain::r_of(const Piece& p, double dt) const {
  double r = 0, a = 0;
  eval(p, dt, r, a, false);
  return r;
}

double HeldChain::a_of(const Piece& p, double dt) const {
  double r = 0, a = 0;
  eval(p, dt, r, a, true);
  return a;
}

void HeldChain::eval(const Piece& p, double dt, double& r, double& a, bool lag) const {
  const double alpha = 1.0 / p_.rate_tau;
  const double ea = p.r_kind == Kind::Exp ? std::exp(-alpha * dt) : 1.0;  // e^{-dt/tau}
  switch (p.r_kind) {
    case Kind::Const:
      r = p.r0;
      break;
    case Kind::Ramp:
      r = p.r0 + sigma_ * p_.rate_limit * dt;
      break;
    case Kind::Exp:
      r = u_ - (u_ - p.r0) * ea;
      break;
  }
  if (!lag) return;
  const double w = p_.lag_rad_s;
  if (!(w > 0.0)) {  // no lag: the saturated rate-limited command
    a = p.clipped ? p.clip : r;
    return;
  }
  const double E = std::exp(-w * dt);
  if (p.clipped || p.r_kind == Kind::Const) {
    const double c = p.clipped ? p.clip : p.r0;
    a = c + (p.a0 - c) * E;
  } else if (p.r_kind == Kind::Ramp) {
    // s = r0 + b dt: a = r0 + (a0 - r0) E + b (dt - (1 - E) / w).
    const double b = sigma_ * p_.rate_limit;
    a = p.r0 + (p.a0 - p.r0) * E + b * (dt + std::expm1(-w * dt) / w);
  } else {
    // s = u - D e^{-alpha dt}: a = u + (a0 - u) E - D w g with
    // g = int_0^dt e^{-w (dt - s) - alpha s} ds = (e^{-alpha dt} - E) / (w - alpha), or
    // dt E phi((w - alpha) dt) where the difference would cancel.
    const double D = u_ - p.r0, delta = w - alpha;
    const double g = std::abs(delta * dt) > 1e-2 ? (ea - E) / delta : dt * E * phi(delta * dt);
    a = u_ + (p.a0 - u_) * E - D * w * g;
  }
}

void HeldChain::at(double tau, double& r, double& a) const {
  int i = n_ - 1;
  while (i > 0 && pieces_[static_cast<std::size_t>(i)].t0 > tau) --i;
  const Piece& p = pieces_[static_cast<std::size_t>(i)];
  eval(p, std::max(0.0, tau - p.t0), r, a, true);
}

}  // namespace pkmlab::effects
