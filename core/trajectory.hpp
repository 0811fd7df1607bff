// Desired platform trajectories. A new trajectory is one class implementing Trajectory
// (core/trajectories/).
#pragma once

#include <atomic>
#include <cstdint>
#include <string>
#include <utility>

#include "core/task_space.hpp"

namespace pkmlab {

struct TrajectoryPoint {
  // Provided, so that a point made in place (emplace_back()) is not first zero-filled as a
  // value-initialised aggregate would be.
  TrajectoryPoint() noexcept {}
  TrajectoryPoint(TaskPose p_, TaskVector v_, TaskVector a_)
      : p(std::move(p_)), v(std::move(v_)), a(std::move(a_)) {}
  TaskPose p;    // pose (m; R^3 x SO(3): p, then the unit quaternion)
  TaskVector v;  // velocity (m/s; the twist)
  TaskVector a;  // acceleration (m/s^2; the twist's rate)
};

// dst = src by assign()'s fixed-size moves (the hot path copies one per evaluation).
inline void assign(TrajectoryPoint& dst, const TrajectoryPoint& src) {
  assign(dst.p, src.p);
  assign(dst.v, src.v);
  assign(dst.a, src.a);
}

// A trajectory is immutable: sample(t) is a function of t alone for the object's life. The
// closed-loop simulator relies on it to keep the samples of its output grid between runs
// (keyed by instance_id(): a new object, a copy or an assigned-to one gets a new id).
class Trajectory {
 public:
  virtual ~Trajectory() = default;
  // Defined for every real t (drivers may start before 0 for the forced response).
  virtual TrajectoryPoint sample(double t) const = 0;
  virtual double duration() const = 0;
  virtual std::string name() const = 0;  // an identifier: "helix_eq21"
  // How reports and figures name it: "Eq. 21".
  virtual std::string label() const { return name(); }
  // How reports describe it in full, its label first: "D1, p(t) = [...] m".
  virtual std::string description() const { return label(); }
  // Unique in the process (never reused), whatever the object's address.
  std::uint64_t instance_id() const { return id_; }

 protected:
  Trajectory() : id_(next_id()) {}
  Trajectory(const Trajectory&) : id_(next_id()) {}
  Trajectory& operator=(const Trajectory&) {
    id_ = next_id();
    return *this;
  }

 private:
  static std::uint64_t next_id() {
    static std::atomic<std::uint64_t> counter{0};
    return ++counter;
  }
  std::uint64_t id_;
};

}  // namespace pkmlab
