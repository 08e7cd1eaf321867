// liedyn/quad/riccati.hpp — the continuous-time algebraic Riccati equation
//   A^T P + P A - P B R^-1 B^T P + Q = 0
// by the matrix sign function of the Hamiltonian (Roberts 1980, "Linear model
// reduction and solution of the algebraic Riccati equation by use of the sign
// function"; Byers 1987, "Solving the algebraic Riccati equation with the
// matrix sign function", Linear Algebra Appl. 85, with determinant scaling).
// The stabilising P is the one whose closed loop A - B K, K = R^-1 B^T P, is
// Hurwitz; the solver checks both the residual and the closed-loop spectrum.
#pragma once

#include <Eigen/Core>

namespace liedyn::quad {

struct RiccatiSolution {
  Eigen::MatrixXd P;       ///< stabilising solution, symmetric positive semidefinite
  Eigen::MatrixXd K;       ///< LQR gain R^-1 B^T P
  double residual = 0;     ///< max |A^T P + P A - P B R^-1 B^T P + Q|
  int iterations = 0;      ///< Newton iterations of the sign function
};

/// Throws liedyn::InvalidArgument for mismatched sizes, non-symmetric Q or R,
/// R not positive definite; liedyn::IntegrationError if the iteration fails
/// (an eigenvalue of the Hamiltonian on the imaginary axis: (A, B) not
/// stabilisable or (A, Q) not detectable) or the closed loop is not stable.
RiccatiSolution solveCare(const Eigen::MatrixXd& A, const Eigen::MatrixXd& B,
                          const Eigen::MatrixXd& Q, const Eigen::MatrixXd& R);

}  // namespace liedyn::quad
