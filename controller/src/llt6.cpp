#include "remedi/controller/llt6.hpp"

#include <cmath>
#include <limits>

namespace remedi {

// Eigen 3.4's llt_inplace<double, Lower>::unblocked(), which LLT::compute() runs for any
// size below 32, column k at a time on the lower triangle:
//   x = A(k,k) - A10.squaredNorm()        A10 = row k left of the diagonal: a strided row,
//                                          summed in order from its first square
//   x <= 0: stop, NumericalIssue            (a NaN goes on, as in Eigen)
//   A(k,k) = sqrt(x)
//   A21 -= A20 * A10^T                      a GEMV: per row, c = ((0 + a_0 b_0) + a_1 b_1) ..
//                                          then A21_i = c * -1 + A21_i; with one row left
//                                          Eigen takes a dot product instead: c = a_0 b_0 +
//                                          ..., A21_i += -1 * c
//   A21 /= A(k,k)                           a division per element
// The strict upper triangle keeps A's values, as Eigen's copy does. SSE2 lanes and scalar
// code round alike (no FMA in this build), so the order above is the whole contract; the
// tests compare bits against Eigen::LLT on random, near-singular and indefinite matrices.
Llt6& Llt6::factor(const Matrix6d& A) {
  m_matrix = A;
  double* a = m_matrix.data();  // column-major: a[i + 6 j] = (i, j)
  constexpr int n = 6;
  bool ok = true;
  // Unrolled, the inner loops have fixed bounds: about half the instructions.
#pragma GCC unroll 6
  for (int k = 0; k < n; ++k) {
    double x = a[k + n * k];
    if (k > 0) {
      double s = a[k] * a[k];
      for (int j = 1; j < k; ++j) s = s + a[k + n * j] * a[k + n * j];
      x -= s;
    }
    if (x <= 0.0) {
      ok = false;
      break;
    }
    a[k + n * k] = x = std::sqrt(x);
    const int rs = n - k - 1;
    if (k > 0 && rs == 1) {
      const int i = n - 1;
      double c = a[i] * a[k];
      for (int j = 1; j < k; ++j) c = c + a[i + n * j] * a[k + n * j];
      a[i + n * k] += -1.0 * c;
    } else if (k > 0 && rs > 1) {
      for (int i = k + 1; i < n; ++i) {
        double c = 0.0;
        for (int j = 0; j < k; ++j) c = a[i + n * j] * a[k + n * j] + c;
        a[i + n * k] = c * -1.0 + a[i + n * k];
      }
    }
    for (int i = k + 1; i < n; ++i) a[i + n * k] /= x;
  }
  m_l1_norm = std::numeric_limits<double>::quiet_NaN();
  m_isInitialized = true;
  m_info = ok ? Eigen::Success : Eigen::NumericalIssue;
  return *this;
}

}  // namespace remedi
