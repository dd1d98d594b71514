// Seed 002 Appendix A's integral control over real processes: station (circle) -> controller
// (linearized_integral) -> plant (PHANToM Premium with its documented friction). The seed reports
// joint-space convergence in less than 1 s; the assertions read the controller's CSV by column name.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "analysis/csv_table.hpp"
#include "process.hpp"

namespace teleop::itest {
namespace {

TEST(Seed002AppendixA, IntegralControlConvergesInJointSpaceWithinOneSecond) {
  const auto run = launch_seed("seed002_appA_integral");
  ASSERT_EQ(run.launcher.exit_code, 0) << run.launcher.output;
  ASSERT_EQ(run.summary["run"]["status"], "completed") << run.summary["run"].dump(2);

  const auto loop = read_json(run.dir / "controller.loop.json");
  const auto& design = loop["design"];
  EXPECT_EQ(design["law"], "linearized_integral") << design.dump();
  EXPECT_EQ(design["rank_a14"], 9) << design.dump();  // n + p = 6 + 3
  for (const auto& pole : design["poles"]) EXPECT_LT(pole[0].get<double>(), 0.0) << design["poles"].dump();

  const auto csv = analysis::CsvTable::read(run.dir / "controller.csv");
  const auto& t_ns = csv.col_i64("t_ns");
  ASSERT_GT(csv.rows(), 5000u);
  const std::int64_t t0 = t_ns.front();
  double max_after_1s = 0, sum_sq = 0, max_before = 0;
  std::size_t after = 0;
  for (int j = 0; j < 3; ++j) {
    const auto& qd = csv.col("qd" + std::to_string(j));
    const auto& q = csv.col("q_used" + std::to_string(j));
    ASSERT_TRUE(csv.has("sigma" + std::to_string(j)));  // the law's own CSV extra
    for (std::size_t k = 0; k < csv.rows(); ++k) {
      const double e = std::abs(qd[k] - q[k]);
      if (static_cast<double>(t_ns[k] - t0) * 1e-9 < 1.0) {
        max_before = std::max(max_before, e);
      } else {
        max_after_1s = std::max(max_after_1s, e);
        sum_sq += e * e;
        ++after;
      }
    }
  }
  const double rms_after = std::sqrt(sum_sq / static_cast<double>(after));
  std::cout << "seed002_appA_integral joint error: max before 1 s " << max_before << " rad, after 1 s max "
            << max_after_1s << " rad, rms " << rms_after << " rad" << std::endl;
  std::cout << "tracking: " << run.summary["tracking"].dump() << std::endl;
  // The circle starts 0.02 m from the slave's tip: a real initial error, then convergence.
  EXPECT_GT(max_before, 0.02);
  // Bounds with margin for a loaded machine (one stalled tick shows in max, not in rms).
  EXPECT_LT(rms_after, 0.005);
  EXPECT_LT(max_after_1s, 0.03);
  EXPECT_EQ(loop["saturated_commands"], 0) << loop.dump();
}

}  // namespace
}  // namespace teleop::itest
