// The small linear algebra of the laws: one damped least-squares solver, the singularity test
// of eq. (9), the pseudo-inverse and the inverse that eq. (8) uses.
#pragma once

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "types.hpp"

namespace lcp {

// σ_min(J), from the eigenvalues of the smaller Gram matrix.
double smallest_singular_value(const Mat &jac);

// x with J x ≈ w. A square J whose smallest singular value is ≥ threshold is inverted exactly
// (LU, as eq. (9) writes Ĵ⁻¹); a certificate σ_min ≥ |det J| / ‖J‖_F^{n−1} settles most calls.
// Otherwise the damped inverse Jᵀ (J Jᵀ + δ² I)⁻¹ w: minimum-norm for a redundant arm, the
// least-squares fit of the reachable axes for one with fewer joints than task axes.
// `workspace` is the caller's, reused between calls without allocating. Returns whether
// σ_min(J) < threshold.
struct SolveWorkspace {
  Eigen::PartialPivLU<Mat> lu, gram_lu;      // of a square J; of J Jᵀ + δ² I
  Eigen::SelfAdjointEigenSolver<Mat> eigen;  // of J Jᵀ, for σ_min
  Mat gram;
  Vec y;  // (J Jᵀ + δ² I)⁻¹ w
};
bool damped_solve(const Mat &jac, const Vec &w, double damping, double threshold,
                  SolveWorkspace &workspace, Vec &x);

// Moore–Penrose pseudo-inverse by SVD, singular values below 1e-15 σ_max dropped (NumPy's rule).
Mat pseudo_inverse(const Mat &jac);

// The largest singular value (the induced 2-norm), by SVD.
double spectral_norm(const Mat &m);

// The inverse of a square, invertible matrix by LU; the pseudo-inverse otherwise.
Mat inverse_or_pseudo_inverse(const Mat &m);

}  // namespace lcp
