#include "control/computed_torque.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace teleop::control {

double critically_damped_settling_factor(double band) {
  if (!(band > 0.0 && band < 1.0))
    throw std::invalid_argument("critically_damped_settling_factor: band must be in (0, 1), got " +
                                std::to_string(band));
  // f(x) = (1 + x) e^-x - band falls monotonically from 1 - band at x = 0 to -band: one root.
  auto f = [band](double x) { return (1.0 + x) * std::exp(-x) - band; };
  double lo = 0.0, hi = 1.0;
  while (f(hi) > 0.0) hi *= 2.0;
  double x = 0.5 * hi;
  for (int it = 0; it < 100; ++it) {
    const double fx = f(x);
    if (fx == 0.0) break;
    (fx > 0.0 ? lo : hi) = x;
    const double newton = x + fx / (x * std::exp(-x));  // f'(x) = -x e^-x < 0 for x > 0
    const double prev = x;
    x = newton > lo && newton < hi ? newton : 0.5 * (lo + hi);
    if (std::abs(x - prev) <= 1e-15 * x) break;
  }
  return x;
}

ComputedTorqueGains critically_damped_gains(int dof, double ts, double band) {
  if (dof < 1 || dof > kMaxJoints)
    throw std::invalid_argument("critically_damped_gains: dof must be in [1, " + std::to_string(kMaxJoints) +
                                "], got " + std::to_string(dof));
  if (!(ts > 0.0) || !std::isfinite(ts))
    throw std::invalid_argument("critically_damped_gains: ts must be > 0 s, got " + std::to_string(ts));
  const double w = critically_damped_settling_factor(band) / ts;
  return {JointVector::Constant(dof, w * w), JointVector::Constant(dof, 2.0 * w)};
}

}  // namespace teleop::control
