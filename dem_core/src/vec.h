// Small vector types shared by every part of the engine.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

namespace dem {

using Vec3 = Eigen::Vector3d;
using Mat3 = Eigen::Matrix3d;
// Per-particle 3-vectors as columns: matches numpy's row-major (N, 3) buffers byte for byte.
using Vec3Array = Eigen::Matrix<double, 3, Eigen::Dynamic>;

constexpr double kPi = 3.14159265358979323846;

}  // namespace dem
