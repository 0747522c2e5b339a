// Cholesky factorisation of a 6x6 symmetric matrix (the IK's J J^T), bit for bit Eigen's
// LLT<Matrix6d>::compute() but on fixed-size loops: Eigen runs its unblocked algorithm on
// dynamic-size blocks of the 6x6 (a dynamic matrix-vector product per column), which costs
// several times the arithmetic. The same operations in the same order (docs in llt6.cpp),
// so the same doubles, and the solve is Eigen's own.
#pragma once

#include <Eigen/Cholesky>

#include "remedi/controller/types.hpp"

namespace remedi {

class Llt6 : public Eigen::LLT<Matrix6d> {
 public:
  /// Factors A (its lower triangle) as compute(A) would: matrixL(), info() and solve() as
  /// Eigen's. rcond() is not available (the L1 norm is not computed: NaN).
  Llt6& factor(const Matrix6d& A);
};

}  // namespace remedi
