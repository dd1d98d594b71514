// EstimatorSettings: validation names the field and the value.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "delay_estimator/estimator_core.hpp"
#include "estimator_test_util.hpp"

namespace teleop::delay_estimator {
namespace {

using namespace teleop::delay_estimator::test;

TEST(EstimatorSettingsTest, ValidationNamesTheFieldAndTheValue) {
  EXPECT_NO_THROW(EstimatorSettings{}.validate());
  struct Case {
    const char* field;
    std::function<void(EstimatorSettings&)> spoil;
    const char* value;
  };
  const Case cases[] = {
      {"window_s", [](EstimatorSettings& s) { s.window_s = -0.5; }, "-0.5"},
      {"window_s", [](EstimatorSettings& s) { s.window_s = std::nan(""); }, "nan"},
      {"max_window_samples", [](EstimatorSettings& s) { s.max_window_samples = 0; }, "0"},
      {"clock_filter_size", [](EstimatorSettings& s) { s.clock_filter_size = 0; }, "0"},
      {"probe_timeout_s", [](EstimatorSettings& s) { s.probe_timeout_s = 0; }, "0"},
      {"probe_timeout_s", [](EstimatorSettings& s) { s.probe_timeout_s = 1e7; }, "10000000"},
      {"max_outstanding", [](EstimatorSettings& s) { s.max_outstanding = 0; }, "0"},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.field);
    EstimatorSettings s;
    c.spoil(s);
    try {
      LinkDelayEstimator est{s};
      ADD_FAILURE() << "constructor accepted a bad " << c.field;
    } catch (const std::invalid_argument& e) {
      const std::string message = e.what();
      EXPECT_NE(message.find(std::string("EstimatorSettings.") + c.field), std::string::npos) << message;
      EXPECT_NE(message.find(c.value), std::string::npos) << message;
    }
  }
}

}  // namespace
}  // namespace teleop::delay_estimator
