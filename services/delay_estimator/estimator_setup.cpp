#include "delay_estimator/estimator_setup.hpp"

namespace teleop::delay_estimator {

EstimatorSettings make_estimator_settings(const config::DelayEstimatorConfig& estimator) {
  EstimatorSettings s;
  s.window_s = estimator.window_s;
  s.probe_timeout_s = estimator.probe_timeout_s;
  s.validate();
  return s;
}

}  // namespace teleop::delay_estimator
