#pragma once
/// Central finite-difference checks of the Model interface: the verification behind every
/// element and load term (tests, the demo program, and users checking their own materials).
#include <Eigen/Dense>
#include <random>
#include <sstream>
#include <string>

#include "para/fe/structural_model.hpp"
#include "para/model.hpp"

namespace para::verify {

// Dense O(n²) work: meant for small models.

enum class Wrt { U, V, A };

/// Dense central-difference ∂r/∂(u|v|a), step h·(1 + |x_j|) in column j.
inline MatX fd_jacobian(const Model& m, double t, const Vec& u, const Vec& v, const Vec& a, Wrt w, double h) {
  const int n = m.n_dofs();
  MatX J(n, n);
  Vec up = u, vp = v, ap = a, rp(n), rm(n);
  Vec& x = w == Wrt::U ? up : (w == Wrt::V ? vp : ap);
  const Vec& x0 = w == Wrt::U ? u : (w == Wrt::V ? v : a);
  for (int j = 0; j < n; ++j) {
    const double hj = h * (1.0 + std::abs(x0[j]));
    x[j] = x0[j] + hj;
    m.residual(t, up, vp, ap, rp);
    x[j] = x0[j] - hj;
    m.residual(t, up, vp, ap, rm);
    x[j] = x0[j];
    J.col(j) = (rp - rm) / (2 * hj);
  }
  return J;
}

struct FdReport {
  double rel_error = 0;   ///< max |J_fd − J| / max |J_fd|
  double scale = 0;       ///< max |J_fd|
  int missing_slots = 0;  ///< FD entries above tolerance with no slot in the pattern
  std::string worst;      ///< where the largest error is
};

/// Compares the analytic J for unit coefficient on `w` against finite differences.
inline FdReport check_jacobian(const Model& m, double t, const Vec& u, const Vec& v, const Vec& a, Wrt w,
                               double h = 1e-6, double slot_tol = 1e-9, bool load_stiffness = true) {
  JacobianCoeffs c{w == Wrt::U ? 1.0 : 0.0, w == Wrt::V ? 1.0 : 0.0, w == Wrt::A ? 1.0 : 0.0, load_stiffness};
  PatternMatrix J(m.pattern());
  m.jacobian(t, u, v, a, c, J);
  const MatX Ja = J.to_dense();
  const MatX Jf = fd_jacobian(m, t, u, v, a, w, h);
  FdReport rep;
  rep.scale = Jf.cwiseAbs().maxCoeff();
  Eigen::Index i = 0, j = 0;
  const double err = (Jf - Ja).cwiseAbs().maxCoeff(&i, &j);
  rep.rel_error = rep.scale > 0 ? err / rep.scale : err;
  std::ostringstream where;
  where << "(" << i << ", " << j << "): fd " << Jf(i, j) << " analytic " << Ja(i, j);
  rep.worst = where.str();
  for (int c2 = 0; c2 < Jf.cols(); ++c2)
    for (int r = 0; r < Jf.rows(); ++r)
      if (std::abs(Jf(r, c2)) > slot_tol * rep.scale && m.pattern().slot(r, c2) < 0) ++rep.missing_slots;
  return rep;
}

/// Random rotation (axis-angle) for large-rotation states.
inline Mat3 random_rotation(std::mt19937& gen, double angle) {
  std::normal_distribution<double> nd;
  const Vec3 axis = Vec3(nd(gen), nd(gen), nd(gen)).normalized();
  return Eigen::AngleAxisd(angle, axis).toRotationMatrix();
}

/// u for current positions x (3 × n_nodes) on the model's free DOFs.
inline Vec displacement_for(const StructuralModel& m, const Eigen::Matrix3Xd& x) {
  Eigen::Matrix3Xd D(3, x.cols());
  for (int N = 0; N < m.n_nodes(); ++N) D.col(N) = x.col(N) - m.scene().nodes[N];
  Vec u;
  m.dofs().gather(D, u);
  return u;
}

}  // namespace para::verify
