// Shared test fixtures: the paper's machine and reproducible random states near home.
#pragma once

#include <random>
#include <vector>

#include "core/machines/prc3/kinematics.hpp"
#include "core/machine.hpp"

namespace pkmlab::testing {

inline Geometry paper_geometry() { return Geometry::make(MachineParams{}); }

// Random platform positions within a box around home that the machine reaches (away from
// singularities), and random velocities of magnitude up to 0.3 m/s. Seeded: reproducible.
struct RandomStates {
  explicit RandomStates(unsigned seed) : rng(seed) {}
  Vec3 position(const Geometry& g) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return g.home() + Vec3(0.06 * u(rng), 0.04 * u(rng), 0.06 * u(rng));
  }
  Vec3 vector(double scale) {
    std::uniform_real_distribution<double> u(-1.0, 1.0);
    return scale * Vec3(u(rng), u(rng), u(rng));
  }
  std::mt19937_64 rng;
};

}  // namespace pkmlab::testing
