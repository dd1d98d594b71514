// The station-input registries: each built-in input built from its settings, and a lab's own input
// (a sine about a point) registered as a plugin would be: read by the stock loader, checked by its
// schema, built and sampled, its name refused a second time naming both origins.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <string>

#include "base_scenario.hpp"  // tests/unit/config
#include "config/fields.hpp"
#include "config/schema.hpp"
#include "control/inputs/builtin_inputs.hpp"
#include "control/inputs/input_registry.hpp"
#include "robots/robot_model.hpp"
#include "temp_dir.hpp"  // tests/unit/common

namespace teleop {
namespace {

using control::inputs::CircleSettings;
using control::inputs::CsvSettings;
using control::inputs::JointStepSettings;
using control::inputs::TaskStepSettings;

template <class S>
config::InputConfig input(std::string type, S settings) {
  return {std::move(type), std::make_shared<S>(std::move(settings)), {}};
}

JointVector joints(double a, double b, double c) {
  JointVector q(3);
  q << a, b, c;
  return q;
}

TEST(TaskInputs, EachBuiltInBuildsItsGenerator) {
  test::TempDir dir;
  CircleSettings circle;
  circle.center_m = Vector3(0, 0.01, 0);
  circle.radius_m = 0.02;
  circle.period_s = 2.0;
  circle.plane = "xy";
  EXPECT_TRUE(control::build_task_input(input("circle", circle))->sample(0.5).position.isApprox(Vector3(0, 0.03, 0), 1e-12));
  TaskStepSettings step;
  step.start_m = Vector3(1, 2, 3);
  step.target_m = Vector3(4, 5, 6);
  step.time_s = 1.0;
  const auto s = control::build_task_input(input("step", step));
  EXPECT_EQ(s->sample(0.9).position, Vector3(1, 2, 3));
  EXPECT_EQ(s->sample(1.1).position, Vector3(4, 5, 6));
  CsvSettings csv;
  csv.file = dir.write("r.csv", "t_s,x,y,z\n0,0,0,0\n2,0.02,0,0\n");
  EXPECT_NEAR(control::build_task_input(input("csv", csv))->sample(1.0).position.x(), 0.01, 1e-15);
  const auto names = control::task_input_registry().names();  // the built-ins first, then the toy below
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 3), (std::vector<std::string>{"circle", "step", "csv"}));
}

TEST(JointInputs, EachBuiltInBuildsItsGeneratorForTheModel) {
  test::TempDir dir;
  const auto model = robots::make_robot_model("phantom_omni");
  JointStepSettings step;
  step.start_rad = {0, 0, 0};
  step.target_rad = {0.1, 0.1, -0.1};
  step.time_s = 1.0;
  const auto s = control::build_joint_input(input("step", step), *model);
  EXPECT_EQ(s->sample(0.9).q, joints(0, 0, 0));
  EXPECT_EQ(s->sample(1.0).q, joints(0.1, 0.1, -0.1));
  step.duration_s = 2.0;
  const auto ramp = control::build_joint_input(input("ramp", step), *model);
  EXPECT_TRUE(ramp->sample(2.0).q.isApprox(joints(0.05, 0.05, -0.05), 1e-14));
  EXPECT_TRUE(ramp->sample(2.0).dq.isApprox(joints(0.05, 0.05, -0.05), 1e-14));
  CsvSettings csv;
  csv.file = dir.write("q.csv", "t_s,q0,q1,q2\n0,0,0,0\n2,0.2,0,0\n");
  EXPECT_NEAR(control::build_joint_input(input("csv", csv), *model)->sample(1.0).q(0), 0.1, 1e-15);
  // The model's joint count: a 2-joint start cannot command the 3-joint Omni.
  step.start_rad = {0, 0};
  EXPECT_THROW(control::build_joint_input(input("step", step), *model), std::invalid_argument);
  EXPECT_EQ(control::joint_input_registry().names(), (std::vector<std::string>{"step", "ramp", "csv", "lemniscate", "line"}));
}

// ------------------------------------------------------------ a lab's own input

constexpr const char* kOrigin = "toy_lab (tests/unit/inputs/input_registry_test.cpp)";

struct SineSettings : config::InputSettings {
  double amplitude_m = 0.01;
  double frequency_hz = 1.0;
};

/// p(t) = (A sin(2 pi f t), 0, 0), v = dp/dt.
class SineReference final : public control::ReferenceGenerator {
 public:
  explicit SineReference(SineSettings s) : s_(s) {}
  control::TaskTarget sample(double t_s) const override {
    const double w = 2 * M_PI * s_.frequency_hz;
    return {Vector3(s_.amplitude_m * std::sin(w * t_s), 0, 0), Vector3(s_.amplitude_m * w * std::cos(w * t_s), 0, 0)};
  }

 private:
  SineSettings s_;
};

control::TaskInputEntry sine_entry() {
  using config::schema::Type;
  return {.name = "toy_sine",
          .schema = [] {
            return std::vector<config::schema::Node>{
                {.key = "amplitude_m", .type = Type::number, .required = true, .unit = "m", .range = "(0, 0.1]",
                 .meaning = "the sine's amplitude along x"},
                {.key = "frequency_hz", .type = Type::number, .fallback = 1.0, .unit = "Hz", .range = "(0, 20]",
                 .meaning = "its frequency"}};
          },
          .parse = [](config::Fields& f, const control::InputSectionContext&) {
            auto s = std::make_shared<SineSettings>();
            s->amplitude_m = f.number("amplitude_m");
            s->frequency_hz = f.number("frequency_hz", s->frequency_hz);
            return std::shared_ptr<const config::InputSettings>(s);
          },
          .build = [](const config::InputSettings& s) -> std::unique_ptr<control::ReferenceGenerator> {
            return std::make_unique<SineReference>(dynamic_cast<const SineSettings&>(s));
          }};
}

// Registered before anything reads a scenario, as a plugin's registration would.
const bool kRegistered = (control::task_input_registry().add(sine_entry(), kOrigin), true);

std::string with_sine(const std::string& keys) {
  return config::test_data::edited(
      "    reference:\n      type: circle\n      center_m: [0, 0, 0]\n      radius_m: 0.035\n      period_s: 6\n      plane: xz\n",
      "    reference:\n      type: toy_sine\n" + keys);
}

TEST(TaskInputs, ALabsInputIsLoadedCheckedBuiltAndInTheSchema) {
  ASSERT_TRUE(kRegistered);
  const auto s = config::load_scenario_text(with_sine("      amplitude_m: 0.02\n"), "/tmp/toy_lab.yaml");
  const auto& ref = *s.service("station").station().reference;
  EXPECT_EQ(ref.type, "toy_sine");
  const auto generator = control::build_task_input(ref);
  EXPECT_NEAR(generator->sample(0.25).position.x(), 0.02, 1e-15);
  // Its schema's range, enforced by the reader; its keys only under its type.
  try {
    config::load_scenario_text(with_sine("      amplitude_m: 0.5\n"), "/tmp/toy_lab.yaml");
    FAIL() << "loaded";
  } catch (const config::ScenarioError& e) {
    EXPECT_NE(std::string(e.what()).find("services.station.reference.amplitude_m"), std::string::npos) << e.what();
  }
  EXPECT_THROW(config::load_scenario_text(with_sine("      amplitude_m: 0.02\n      radius_m: 0.1\n"), "/tmp/x.yaml"),
               config::ScenarioError);
  const auto* services = config::schema::child(config::schema::scenario(), "services");
  bool found = false;
  for (const auto& c : services->children.front().children)
    if (c.key == "reference")
      for (const auto& k : c.children)
        if (k.key == "amplitude_m") {
          found = true;
          ASSERT_EQ(k.when.size(), 2u);
          EXPECT_EQ(k.when[1].key, "type");
          EXPECT_EQ(k.when[1].values, std::vector<std::string>{"toy_sine"});
        }
  EXPECT_TRUE(found) << "the lab's key is not in the schema";
}

TEST(TaskInputs, ATakenNameIsRefusedNamingBothOrigins) {
  auto again = sine_entry();
  try {
    control::task_input_registry().add(std::move(again), "another lab");
    FAIL() << "added twice";
  } catch (const core::RegistryError& e) {
    EXPECT_NE(std::string(e.what()).find("task-space station input 'toy_sine' of another lab: the name is already "
                                         "registered by " + std::string(kOrigin)),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace teleop
