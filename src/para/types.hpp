#pragma once
/// Basic linear-algebra types shared by every parabench library (SI units throughout).
#include <Eigen/Dense>

namespace para {

using Vec = Eigen::VectorXd;  ///< free-DOF vectors (u, v, a, r)
using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;
using Mat2 = Eigen::Matrix2d;
using Mat3 = Eigen::Matrix3d;
using MatX = Eigen::MatrixXd;

/// Every one of the n values finite: x·0 is 0 for a finite x and NaN for ±∞ and NaN, so their
/// sum is 0 exactly when all are; one vectorised pass (allFinite() branches per entry).
inline bool all_finite(const double* x, Eigen::Index n) {
  return (Eigen::Map<const Eigen::ArrayXd>(x, n) * 0.0).sum() == 0.0;
}

/// Skew matrix [w]x with [w]x b = w x b.
inline Mat3 skew(const Vec3& w) {
  Mat3 s;
  s << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  return s;
}

}  // namespace para
