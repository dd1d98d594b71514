// analysis::non_finite_figures: every NaN or infinite number of a summary is named by its JSON
// pointer, the scenario's own copy is not a figure, and a finite summary names none.
#include "analysis/non_finite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace teleop::analysis {
namespace {

using nlohmann::json;

TEST(NonFiniteFigures, NamesEachByItsPointer) {
  const double inf = std::numeric_limits<double>::infinity();
  json s = {{"tracking", {{"slave", {{"rms_mm", inf}, {"p99_mm", 1.0}, {"max_mm", std::nan("")}}}}},
            {"loops", {{"plant", {{"rejected", {{"slave/servo_jf", -inf}}}}}}},
            {"gaps", json::array({1.0, inf})},
            {"scenario", {{"duration_s", inf}}}};
  EXPECT_EQ(non_finite_figures(s), (std::vector<std::string>{"/gaps/1", "/loops/plant/rejected/slave~1servo_jf",
                                                             "/tracking/slave/max_mm", "/tracking/slave/rms_mm"}));
}

TEST(NonFiniteFigures, AFiniteSummaryHasNone) {
  const json s = {{"tracking", {{"slave", {{"rms_mm", 0.23}, {"samples", 7000}}}}}, {"run", {{"status", "completed"}}}};
  EXPECT_TRUE(non_finite_figures(s).empty());
}

}  // namespace
}  // namespace teleop::analysis
