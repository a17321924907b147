#include "linalg.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/SVD>

#include <algorithm>
#include <cmath>

namespace lcp {

double smallest_singular_value(const Mat &jac) {
  const Mat gram =
      jac.rows() <= jac.cols() ? Mat(jac * jac.transpose()) : Mat(jac.transpose() * jac);
  Eigen::SelfAdjointEigenSolver<Mat> eig(gram, Eigen::EigenvaluesOnly);
  return std::sqrt(std::max(eig.eigenvalues()[0], 0.0));
}

namespace {

// |det J| and x = J⁻¹ w by the LU of a square J, with partial pivoting: of fixed size N (the
// arithmetic of the dynamic-size LU, without its size bookkeeping), or of any size (N = -1).
template <int N, typename LU>
double lu_solve(const Mat &jac, const Vec &w, LU &lu, Vec &x) {
  if constexpr (N > 0)
    lu.compute(Eigen::Matrix<double, N, N>(jac));
  else
    lu.compute(jac);
  double det = 1.0;
  for (Eigen::Index k = 0; k < jac.rows(); ++k) det *= lu.matrixLU()(k, k);
  det = std::abs(det);
  if (det > 0.0) {
    if constexpr (N > 0)
      x = lu.solve(Eigen::Matrix<double, N, 1>(w));
    else
      x = lu.solve(w);
  }
  return det;
}

}  // namespace

bool damped_solve(const Mat &jac, const Vec &w, double damping, double threshold,
                  SolveWorkspace &ws, Vec &x) {
  const Eigen::Index n = jac.rows();
  if (n == jac.cols()) {
    Eigen::PartialPivLU<Eigen::Matrix3d> lu3;
    const double det = n == 3 ? lu_solve<3>(jac, w, lu3, x) : lu_solve<-1>(jac, w, ws.lu, x);
    if (det > 0.0) {
      const double frobenius_sq = jac.squaredNorm();
      const double scale = n == 3 ? frobenius_sq : std::pow(frobenius_sq, 0.5 * (n - 1));
      if (det >= threshold * scale || smallest_singular_value(jac) >= threshold) return false;
    }
  }
  ws.gram.noalias() = jac * jac.transpose();
  double smin;
  if (jac.rows() == 3 && jac.cols() >= 3) {  // three task axes: the closed form of a 3 × 3
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eigen;
    eigen.computeDirect(Eigen::Matrix3d(ws.gram), Eigen::EigenvaluesOnly);
    smin = std::sqrt(std::max(eigen.eigenvalues()[0], 0.0));
  } else if (jac.rows() <= jac.cols()) {
    ws.eigen.compute(ws.gram, Eigen::EigenvaluesOnly);
    smin = std::sqrt(std::max(ws.eigen.eigenvalues()[0], 0.0));
  } else {
    smin = smallest_singular_value(jac);
  }
  const double delta = std::max(damping, 1e-12);
  ws.gram.diagonal().array() += delta * delta;
  ws.gram_lu.compute(ws.gram);
  ws.y = ws.gram_lu.solve(w);
  x.noalias() = jac.transpose() * ws.y;
  return smin < threshold;
}

Mat pseudo_inverse(const Mat &jac) {
  Eigen::JacobiSVD<Mat> svd(jac, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const Vec &s = svd.singularValues();
  const double cutoff = 1e-15 * (s.size() ? s.maxCoeff() : 0.0);
  Vec inv = s;
  for (Eigen::Index k = 0; k < s.size(); ++k) inv[k] = s[k] > cutoff ? 1.0 / s[k] : 0.0;
  return svd.matrixV() * inv.asDiagonal() * svd.matrixU().transpose();
}

double spectral_norm(const Mat &m) {
  if (m.size() == 0) return 0.0;
  return Eigen::JacobiSVD<Mat>(m).singularValues()(0);
}

Mat inverse_or_pseudo_inverse(const Mat &m) {
  if (m.rows() == m.cols()) {
    Eigen::PartialPivLU<Mat> lu(m);
    Mat inv = lu.inverse();
    if (lu.determinant() != 0.0 && inv.allFinite()) return inv;
  }
  return pseudo_inverse(m);
}

}  // namespace lcp
