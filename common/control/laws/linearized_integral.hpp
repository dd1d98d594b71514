#pragma once
/// Seed 002 Appendix A: integral control via linearisation. The plant x' = f(x, u), y = C x = q is
/// augmented with sigma' = y - r and stabilised by u = -k1 x - k2 sigma, with kappa = [k1 k2]
/// designed on the linearisation at an operating point so that [A 0; C 0] - [B; 0] kappa is Hurwitz;
/// that design exists when (A, B) is controllable and rank [A B; C 0] = n + p (eq. A.14).
/// Scenario name `linearized_integral`; docs/scenario.md and docs/state_space.md.
#include <string>

#include "control/laws/builtin_laws.hpp"
#include "control/state_space.hpp"
#include "core/enum_names.hpp"

namespace teleop::control::laws {

/// What G(q) is left to.
enum class GravityHandling {
  feedforward,      ///< u = G(q) + (the linear law), designed on the gravity-compensated linearisation
  operating_point,  ///< u = G(q0) + (the linear law), designed on the linearisation with gravity at q0:
                    ///< the integrator absorbs G(q) - G(q0)
};
constexpr auto enum_names(GravityHandling) {
  return std::array{EnumName{GravityHandling::feedforward, "feedforward"},
                    EnumName{GravityHandling::operating_point, "operating_point"}};
}

/// The `control` section of `law: linearized_integral`.
struct LinearizedIntegralSettings : config::LawSettings {
  /// Operating point and design of kappa (pole placement, LQR, or `gains` = [k1 k2], dof rows of
  /// 3 dof entries [N m/rad, N m s/rad, N m/(rad s)]), read as for state_feedback_integral.
  StateFeedbackDesignConfig design;
  GravityHandling gravity = GravityHandling::feedforward;
  int rank_a14 = 0;  ///< rank [A B; C 0] at the operating point (= n + p, checked at load)
};

/// rank [A B; C 0] (eq. A.14), by a rank-revealing QR with tolerance `tol` relative to the largest
/// pivot. A is n x n, B n x p, C p x n.
/// @throws std::invalid_argument on inconsistent sizes
int rank_condition_a14(const MatrixXd& A, const MatrixXd& B, const MatrixXd& C, double tol = 1e-9);

/// The linearisation the design uses: x = [q - q0; dq], u = tau - G(q) (feedforward) or tau - G(q0).
LinearModel integral_design_plant(const robots::RobotModel& model, const JointVector& q0, GravityHandling gravity);

}  // namespace teleop::control::laws
