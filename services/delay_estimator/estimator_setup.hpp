#pragma once
/// The DDS-free part of a delay estimator's start-up: its per-link estimator settings from the
/// scenario, validated. EstimatorNode builds its links on them, and `teleop_launch --check` runs it
/// for every estimator.
#include "config/scenario.hpp"
#include "delay_estimator/estimator_core.hpp"

namespace teleop::delay_estimator {

/// The settings of every link of `estimator`. Throws std::invalid_argument naming the field and
/// value that cannot run.
EstimatorSettings make_estimator_settings(const config::DelayEstimatorConfig& estimator);

}  // namespace teleop::delay_estimator
