#pragma once
/// Closed-form dynamics of the two PHANToM models, which share one structure:
///   H = [h11 h12 0; h12 h22 h23; 0 h23 h33],  h11 = a0 + a2 cos 2q2 + a3 cos 2q3 + a4 cos q2 sin q3,
///   h12 = a5 sin q2,  h23 = -a4/2 sin(q2 - q3),  h22, h33 constant,
///   G = (0, g2 cos q2 + k2 (q2 - pi/2), g3 sin q3).
/// The devices' mass_matrix / coriolis_matrix / gravity stay the reference; this evaluates the same
/// H ddq + C dq + G = tau without forming C or calling a general solver: four sines and cosines,
/// C dq = dH/dt dq - 1/2 (dq^T dH/dq_k dq)_k (the Christoffel form contracted with dq once), and the
/// LDL^T of the tridiagonal H written out. The identity tests hold it to the LDLT of H against C
/// and G on random states (tests/unit/robots/model_identities_test.cpp).
#include <cmath>
#include <numbers>

#include "core/types.hpp"

namespace teleop::robots::detail {

/// Coefficients of the shared PHANToM structure above.
struct PhantomDynamicsCoefficients {
  double a0, a2, a3, a4, a5;  ///< h11, h12, h23 coefficients [kg m^2]
  double h22, h33;            ///< constant diagonal entries [kg m^2]
  double g2;                  ///< G2 cos q2 coefficient [N m]
  double k2;                  ///< G2 spring-like (q2 - pi/2) coefficient [N m/rad]
  double g3;                  ///< G3 sin q3 coefficient [N m]
};

/// H (its five distinct entries), C dq and G at one state.
struct PhantomTerms {
  double h11, h12, h22, h23, h33;  ///< [kg m^2]
  double n1, n2, n3;               ///< C(q, dq) dq [N m]
  double g2, g3;                   ///< G2, G3 (G1 = 0) [N m]
};

/// The terms at q, dq (size 3, checked by the caller). Does not allocate.
inline PhantomTerms phantom_terms(const PhantomDynamicsCoefficients& k, const JointVector& q, const JointVector& dq) {
  const double s2 = std::sin(q(1)), c2 = std::cos(q(1));
  const double s3 = std::sin(q(2)), c3 = std::cos(q(2));
  const double s23 = s2 * c3 - c2 * s3;  // sin(q2 - q3)
  const double c23 = c2 * c3 + s2 * s3;  // cos(q2 - q3)
  PhantomTerms t;
  t.h11 = k.a0 + k.a2 * (1.0 - 2.0 * s2 * s2) + k.a3 * (1.0 - 2.0 * s3 * s3) + k.a4 * c2 * s3;
  t.h12 = k.a5 * s2;
  t.h22 = k.h22;
  t.h23 = -0.5 * k.a4 * s23;
  t.h33 = k.h33;
  // Non-zero entries of dH/dq2 and dH/dq3 (H does not depend on q1).
  const double d11_2 = -4.0 * k.a2 * s2 * c2 - k.a4 * s2 * s3;
  const double d12_2 = k.a5 * c2;
  const double d23_2 = -0.5 * k.a4 * c23;
  const double d11_3 = -4.0 * k.a3 * s3 * c3 + k.a4 * c2 * c3;
  const double d23_3 = -d23_2;
  const double v1 = dq(0), v2 = dq(1), v3 = dq(2);
  const double hd11 = d11_2 * v2 + d11_3 * v3, hd12 = d12_2 * v2, hd23 = d23_2 * v2 + d23_3 * v3;  // dH/dt
  t.n1 = hd11 * v1 + hd12 * v2;
  t.n2 = hd12 * v1 + hd23 * v3 - 0.5 * (d11_2 * v1 * v1 + 2.0 * (d12_2 * v1 * v2 + d23_2 * v2 * v3));
  t.n3 = hd23 * v2 - 0.5 * (d11_3 * v1 * v1 + 2.0 * d23_3 * v2 * v3);
  t.g2 = k.g2 * c2 + k.k2 * (q(1) - 0.5 * std::numbers::pi);
  t.g3 = k.g3 * s3;
  return t;
}

/// ddq = H^-1 (tau - C dq - G) [rad/s^2] (sizes 3, checked by the caller). Does not allocate.
inline JointVector phantom_forward_dynamics(const PhantomDynamicsCoefficients& k, const JointVector& q,
                                            const JointVector& dq, const JointVector& tau) {
  const PhantomTerms t = phantom_terms(k, q, dq);
  const double r1 = tau(0) - t.n1, r2 = tau(1) - t.n2 - t.g2, r3 = tau(2) - t.n3 - t.g3;
  // LDL^T of the tridiagonal H, forward and back substitution.
  const double l21 = t.h12 / t.h11;
  const double d2 = t.h22 - l21 * t.h12;
  const double l32 = t.h23 / d2;
  const double d3 = t.h33 - l32 * t.h23;
  const double y2 = r2 - l21 * r1;
  const double y3 = r3 - l32 * y2;
  JointVector ddq(3);
  ddq(2) = y3 / d3;
  ddq(1) = y2 / d2 - l32 * ddq(2);
  ddq(0) = r1 / t.h11 - l21 * ddq(1);
  return ddq;
}

/// tau = H ddq + C dq + G [N m] (sizes 3, checked by the caller). Does not allocate.
inline JointVector phantom_inverse_dynamics(const PhantomDynamicsCoefficients& k, const JointVector& q,
                                            const JointVector& dq, const JointVector& ddq) {
  const PhantomTerms t = phantom_terms(k, q, dq);
  JointVector tau(3);
  tau(0) = t.h11 * ddq(0) + t.h12 * ddq(1) + t.n1;
  tau(1) = t.h12 * ddq(0) + t.h22 * ddq(1) + t.h23 * ddq(2) + t.n2 + t.g2;
  tau(2) = t.h23 * ddq(1) + t.h33 * ddq(2) + t.n3 + t.g3;
  return tau;
}

}  // namespace teleop::robots::detail
