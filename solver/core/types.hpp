#pragma once
// Scalar and vector types used throughout the solver. Double precision everywhere: the
// harness promises round-off-level agreement with closed forms, which single precision cannot.
#include <array>

#include <Eigen/Core>
#include <Eigen/Geometry>  // cross products

namespace sphfdem {
using Real = double;
using Vec3 = Eigen::Vector3d;
// Three numbers or flags as a scene states them (a box corner, periodic axes).
using Real3 = std::array<double, 3>;
using Bool3 = std::array<bool, 3>;
}  // namespace sphfdem
