// Fixed-size Eigen types used throughout: no allocation in the hot path.
#pragma once

#include <Eigen/Dense>

namespace pkmlab {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
using Vec6 = Eigen::Matrix<double, 6, 1>;
using Mat6 = Eigen::Matrix<double, 6, 6>;

inline constexpr double kPi = 3.14159265358979323846;

}  // namespace pkmlab
