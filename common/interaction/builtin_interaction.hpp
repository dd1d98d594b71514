#pragma once
/// The settings of the built-in interaction components (wall.cpp, hand.cpp, bilateral_ports.cpp), as
/// their parsers make them and their builders read them back (interaction::settings_of<S>), for the
/// services that report them and for tests. docs/bilateral.md describes each.
#include <array>

#include "config/scenario.hpp"
#include "core/enum_names.hpp"
#include "core/types.hpp"

namespace teleop::interaction {

/// What a wall's `point_m` is relative to.
enum class WallOrigin {
  home,  ///< the tip at the robot's initial posture, FK(initial_q)
  base,  ///< the robot's base frame
};
constexpr auto enum_names(WallOrigin) {
  return std::array{EnumName{WallOrigin::home, "home"}, EnumName{WallOrigin::base, "base"}};
}

/// `environment: {type: wall}`: the half-space {x : (point - x).n <= 0} is free space, its
/// complement is the wall. With d = (point - x).n the penetration (> 0 inside), the force on the tip
/// is F = n max(0, k d - b v.n) for d > 0 and 0 outside (Kelvin-Voigt, clamped: it never pulls).
struct WallSettings : config::ComponentSettings {
  WallOrigin origin = WallOrigin::home;    ///< what point_m is relative to
  Vector3 point_m = Vector3::Zero();       ///< a point on the wall's surface [m] (relative to origin)
  Vector3 normal = Vector3(0.0, 0.0, 1.0);  ///< out of the wall into free space [-], any length > 0
  double stiffness_n_per_m = 1000.0;       ///< k [N/m], (0, 1e6]
  double damping_n_s_per_m = 0.0;          ///< b [N s/m], [0, 1e4]
};

/// `operator: {model: hand}`: the hand as a body of mass m_h, pulled towards the intended point
/// (x_d, v_d) by the arm's spring-damper (K_a, B_a) and coupled to the handle (x, v) by the grip's
/// (K_g, B_g): m_h a_h = K_a (x_d - x_h) + B_a (v_d - v_h) - F, F = K_g (x_h - x) + B_g (v_h - v) the
/// grip force on the handle. The defaults are a relaxed pen grip (docs/bilateral.md, "Operator
/// model", gives the literature's ranges they were chosen in).
struct HandSettings : config::ComponentSettings {
  double mass_kg = 0.5;                  ///< m_h [kg]
  double arm_stiffness_n_per_m = 200.0;  ///< K_a [N/m]
  double arm_damping_n_s_per_m = 10.0;   ///< B_a [N s/m]
  double grip_stiffness_n_per_m = 300.0;  ///< K_g [N/m]
  double grip_damping_n_s_per_m = 2.0;   ///< B_g [N s/m]
};

/// `feedback: {law: position_position}`: F = K (x_s - x_m) + B (v_s - v_m) on the master's handle,
/// the slave's tip state mapped into the master's frame (RemoteSlave); 0 without a fresh state.
struct PositionPositionSettings : config::ComponentSettings {
  double stiffness_n_per_m = 100.0;  ///< K [N/m], (0, 1e5]
  double damping_n_s_per_m = 0.0;    ///< B [N s/m], [0, 1e4]
};

/// `feedback: {law: position_force}`: F = scale f_e on the master's handle, f_e the environment's
/// force on the slave's tip (it pushes the master the way the environment pushes the slave); 0
/// without a fresh force.
struct PositionForceSettings : config::ComponentSettings {
  double force_scale = 1.0;  ///< scale [-], (0, 100]
};

/// `feedback: {law: wave_variables}`: Niemeyer & Slotine's wave transforms at both ends
/// (wave_variables.hpp): the master renders -F_m = sqrt(2b) v_m - b xdot_m and sends u_m; the slave's
/// controller commands xdot_sd = (sqrt(2b) u_s - F_s) / b, integrated into its target, and sends v_s.
struct WaveVariablesSettings : config::ComponentSettings {
  double impedance_n_s_per_m = 1.0;  ///< b [N s/m], (0, 100]
};

}  // namespace teleop::interaction
