#pragma once
/// The kinds of a state-feedback design, named once for the scenario (`design:`, `poles:`), the
/// design code (state_feedback_design.hpp), logs and loop.json. Header-only and Eigen-free so the
/// configuration can hold them without the design code.
#include <array>

#include "core/enum_names.hpp"

namespace teleop::control {

/// How K is obtained.
enum class DesignMethod {
  pole_placement,  ///< place_poles_integral with one PoleSetKind block per joint
  lqr,             ///< continuous lqr() on the integral-augmented plant
  given,           ///< K given in the scenario, only checked
};

/// Seed 000's 3-pole sets (state_space.hpp), one block per joint.
enum class PoleSetKind {
  critically_damped,  ///< critically_damped_poles(ts): (s + sigma)^2 (s + 12 sigma), sigma = 4.73 / ts
  underdamped,        ///< underdamped_poles(ts, Mp): the seed's ts = pi / sigma, Mp = exp(-pi / tan theta) rule
  exact_settling,     ///< exact_settling_poles(ts, band): the critically damped pattern scaled to settle at ts
  exact_underdamped,  ///< exact_underdamped_poles(ts, Mp, band): block overshoot Mp and settling ts exactly
};

constexpr auto enum_names(DesignMethod) {
  using D = DesignMethod;
  return std::array{EnumName{D::pole_placement, "pole_placement"}, EnumName{D::lqr, "lqr"},
                    EnumName{D::given, "given"}};
}

constexpr auto enum_names(PoleSetKind) {
  using P = PoleSetKind;
  return std::array{EnumName{P::critically_damped, "critically_damped"}, EnumName{P::underdamped, "underdamped"},
                    EnumName{P::exact_settling, "exact_settling"},
                    EnumName{P::exact_underdamped, "exact_underdamped"}};
}

}  // namespace teleop::control
