#pragma once
/// Coriolis matrix from the partial derivatives of the inertia matrix (Christoffel symbols).
#include <array>

#include <Eigen/Core>

#include "core/types.hpp"

namespace teleop::robots::detail {

/// C_kj = sum_i Gamma_kji dq_i with Gamma_kji = 0.5 (dH_kj/dq_i + dH_ki/dq_j - dH_ij/dq_k).
///
/// This choice makes dH/dt - 2C skew symmetric for any symmetric H(q), which passivity-based
/// controllers rely on. @param dH dH/dq_i for i = 0..N-1 [kg m^2/rad]; @param dq [rad/s].
template <int N>
JointMatrix christoffel_coriolis(const std::array<Eigen::Matrix<double, N, N>, N>& dH,
                                 const JointVector& dq) {
  JointMatrix C = JointMatrix::Zero(N, N);
  for (int k = 0; k < N; ++k) {
    for (int j = 0; j < N; ++j) {
      double c = 0.0;
      for (int i = 0; i < N; ++i) {
        c += 0.5 * (dH[i](k, j) + dH[j](k, i) - dH[k](i, j)) * dq(i);
      }
      C(k, j) = c;
    }
  }
  return C;
}

}  // namespace teleop::robots::detail
