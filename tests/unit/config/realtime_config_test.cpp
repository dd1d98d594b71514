// The real-time options of a service (docs/scenario.md): realtime_priority, lock_memory,
// cpu_affinity, log_writer_cpu_affinity.
#include <gtest/gtest.h>

#include "base_scenario.hpp"
#include "config/scenario.hpp"
#include "temp_dir.hpp"

namespace teleop::config {
namespace {

using test_data::edited;

class RealtimeConfigTest : public ::testing::Test {
 protected:
  Scenario load(const std::string& text) { return load_scenario(dir_.write("scenario.yaml", text)); }
  std::string error_of(const std::string& text) {
    try {
      load(text);
    } catch (const ScenarioError& e) {
      return e.what();
    }
    return "";
  }
  static std::string plant_with(const std::string& lines) {
    return edited("    kind: plant\n", "    kind: plant\n" + lines);
  }
  test::TempDir dir_;
};

TEST_F(RealtimeConfigTest, MemoryIsLockedWithRealTimePriorityUnlessSaidOtherwise) {
  EXPECT_FALSE(load(test_data::kBase).service("plant").lock_memory);
  EXPECT_TRUE(load(plant_with("    realtime_priority: 30\n")).service("plant").lock_memory);
  EXPECT_FALSE(load(plant_with("    realtime_priority: 30\n    lock_memory: false\n")).service("plant").lock_memory);
  EXPECT_TRUE(load(plant_with("    lock_memory: true\n")).service("plant").lock_memory);
}

TEST_F(RealtimeConfigTest, CpuListsAreReadAndEmptyByDefault) {
  const Scenario s = load(plant_with("    cpu_affinity: [1]\n    log_writer_cpu_affinity: [0, 1]\n"));
  EXPECT_EQ(s.service("plant").cpu_affinity, std::vector<int>{1});
  EXPECT_EQ(s.service("plant").log_writer_cpu_affinity, (std::vector<int>{0, 1}));
  EXPECT_TRUE(s.service("controller").cpu_affinity.empty());
  EXPECT_TRUE(s.service("controller").log_writer_cpu_affinity.empty());
}

TEST_F(RealtimeConfigTest, BadCpuListsAreRefusedNamingFieldAndValue) {
  for (const auto& [lines, field, value] : std::vector<std::tuple<std::string, std::string, std::string>>{
           {"    cpu_affinity: [-1]\n", "services.plant.cpu_affinity", "-1"},
           {"    cpu_affinity: [0.5]\n", "services.plant.cpu_affinity", "0.5"},
           {"    cpu_affinity: [1024]\n", "services.plant.cpu_affinity", "1024"},
           {"    cpu_affinity: [1, 1]\n", "services.plant.cpu_affinity", "1"},
           {"    cpu_affinity: []\n", "services.plant.cpu_affinity", "[]"},
           {"    cpu_affinity: 1\n", "services.plant.cpu_affinity", "1"},
           {"    log_writer_cpu_affinity: [x]\n", "services.plant.log_writer_cpu_affinity", "x"},
           {"    lock_memory: maybe\n", "services.plant.lock_memory", "maybe"},
       }) {
    const std::string e = error_of(plant_with(lines));
    EXPECT_NE(e.find(field), std::string::npos) << lines << " -> " << e;
    EXPECT_NE(e.find(value), std::string::npos) << lines << " -> " << e;
  }
}

}  // namespace
}  // namespace teleop::config
