// The robot-model and simulated-device registries (robots/model_registry.hpp), used as a lab's component
// would: a model of its own registered beside the built-ins, simulated by a built-in device or its own.
// Its own executable: registering changes the process's registries, which the other robot tests list.
#include "robots/model_registry.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

#include "robots/simulated_device.hpp"
#include "robots/simulated_robot.hpp"

namespace teleop::robots {
namespace {

/// A point mass m [kg] on a massless rod l [m], one joint about the y axis; q = 0 hangs down.
class Pendulum final : public RobotModel {
 public:
  static constexpr double m = 0.2, l = 0.3, g = 9.81;
  explicit Pendulum(std::string name) : name_(std::move(name)) {}
  std::string_view name() const override { return name_; }
  int dof() const override { return 1; }
  Vector3 forward_kinematics(const JointVector& q) const override {
    return {l * std::sin(q(0)), 0.0, -l * std::cos(q(0))};
  }
  TaskJacobian jacobian(const JointVector& q) const override {
    TaskJacobian J(3, 1);
    J << l * std::cos(q(0)), 0.0, l * std::sin(q(0));
    return J;
  }
  std::optional<JointVector> inverse_kinematics(const Vector3& x) const override {
    if (std::abs(x.norm() - l) > 1e-9 || std::abs(x.y()) > 1e-9) return std::nullopt;
    return JointVector::Constant(1, std::atan2(x.x(), -x.z()));
  }
  JointMatrix mass_matrix(const JointVector&) const override { return JointMatrix::Constant(1, 1, m * l * l); }
  JointMatrix coriolis_matrix(const JointVector&, const JointVector&) const override { return JointMatrix::Zero(1, 1); }
  JointVector gravity(const JointVector& q) const override { return JointVector::Constant(1, m * g * l * std::sin(q(0))); }
  double potential_energy(const JointVector& q) const override { return -m * g * l * std::cos(q(0)); }
  const JointLimits& limits() const override {
    static const JointLimits limits{JointVector::Constant(1, -std::numbers::pi / 2),
                                    JointVector::Constant(1, std::numbers::pi / 2), JointVector::Constant(1, 5.0)};
    return limits;
  }

 private:
  std::string name_;
};

/// A pendulum model named `name` (each test its own: the registries are the process's).
RobotModelEntry pendulum_entry(const std::string& name, std::string device = "serial_rigid_body") {
  return {.name = name,
          .summary = "a point mass on a rod (a test's own model)",
          .make = [name] { return std::unique_ptr<RobotModel>(std::make_unique<Pendulum>(name)); },
          .device = std::move(device)};
}

TEST(ModelRegistry, TheBuiltInsAreRegisteredWithTheirDevices) {
  const auto models = robot_model_registry().names(), devices = simulated_device_registry().names();
  ASSERT_GE(models.size(), 3u);
  EXPECT_EQ(std::vector<std::string>(models.begin(), models.begin() + 3),
            (std::vector<std::string>{"phantom_premium", "phantom_omni", "spm4b"}));
  ASSERT_GE(devices.size(), 2u);
  EXPECT_EQ(std::vector<std::string>(devices.begin(), devices.begin() + 2),
            (std::vector<std::string>{"serial_rigid_body", "spm4b_closed_chain"}));
  EXPECT_EQ(robot_model_registry().find("spm4b")->device, "spm4b_closed_chain");
  EXPECT_EQ(robot_model_registry().find("phantom_omni")->device, "serial_rigid_body");
  for (const char* name : {"phantom_premium", "phantom_omni", "spm4b"})
    EXPECT_EQ(robot_model_registry().origin(name), "built-in");
}

TEST(ModelRegistry, ALabsModelIsBuiltByNameAndSimulatedByTheSerialDeviceConservingEnergy) {
  robot_model_registry().add(pendulum_entry("toy_pendulum"), "liblab.so");
  const auto known = known_robot_models();
  EXPECT_NE(std::find(known.begin(), known.end(), "toy_pendulum"), known.end());
  EXPECT_TRUE(std::is_sorted(known.begin(), known.end()));
  const auto model = make_robot_model("toy_pendulum");
  ASSERT_EQ(model->dof(), 1);
  auto device = make_simulated_device(*model, {});
  device->set_state(JointVector::Constant(1, 0.5), JointVector::Zero(1));
  const double e0 = model->total_energy(device->q(), device->dq());
  for (int k = 0; k < 1000; ++k) device->step(JointVector::Zero(1), 1e-3);
  EXPECT_LT(device->q()(0), 0.5 - 0.1) << "the released pendulum did not swing";
  EXPECT_NEAR(model->total_energy(device->q(), device->dq()), e0, 1e-6 * std::abs(e0));
}

TEST(ModelRegistry, ALabsDeviceSimulatesTheModelThatNamesIt) {
  static int made = 0;
  simulated_device_registry().add(
      {.name = "toy_free_device",
       .summary = "a serial robot without end stops (a test's own device)",
       .make = [](const RobotModel& model, const JointFriction& friction,
                  const SimulatedDeviceOptions&) -> std::unique_ptr<SimulatedDevice> {
         ++made;
         return std::make_unique<SimulatedRobot>(model, friction);
       }},
      "liblab.so");
  robot_model_registry().add(pendulum_entry("toy_pendulum_free", "toy_free_device"), "liblab.so");
  const auto model = make_robot_model("toy_pendulum_free");
  const auto device = make_simulated_device(*model, {});
  EXPECT_EQ(made, 1);
  EXPECT_EQ(&device->model(), model.get());
}

TEST(ModelRegistry, ATakenNameIsRefusedNamingBothOrigins) {
  try {
    robot_model_registry().add({.name = "phantom_omni", .summary = "", .make = [] { return make_robot_model("spm4b"); }},
                               "/opt/other/libother.so");
    FAIL() << "a second phantom_omni was accepted";
  } catch (const core::RegistryError& e) {
    EXPECT_STREQ(e.what(), "robot model 'phantom_omni' of /opt/other/libother.so: the name is already registered by built-in");
  }
  EXPECT_EQ(make_robot_model("phantom_omni")->name(), "phantom_omni");
}

TEST(ModelRegistry, AModelNamingAnUnknownDeviceOrBuildingAnotherNameIsRefusedNamingIt) {
  robot_model_registry().add(pendulum_entry("toy_pendulum_lost", "no_such_device"), "liblab.so");
  const auto model = make_robot_model("toy_pendulum_lost");
  try {
    (void)make_simulated_device(*model, {});
    FAIL() << "an unknown device was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "robot model 'toy_pendulum_lost' (liblab.so) names simulated device 'no_such_device', which is "
                           "not registered");
  }
  robot_model_registry().add({.name = "misnamed", .summary = "", .make = [] { return make_robot_model("phantom_omni"); }},
                             "liblab.so");
  EXPECT_THROW((void)make_robot_model("misnamed"), std::logic_error);
}

TEST(ModelRegistry, TheSpm4bDeviceRefusesAnotherModel) {
  const auto omni = make_robot_model("phantom_omni");
  EXPECT_THROW((void)simulated_device_registry().find("spm4b_closed_chain")->make(*omni, {}, {}), std::invalid_argument);
}

}  // namespace
}  // namespace teleop::robots
