// `kind: plant`: its command link, published topics, command timeout and safe stop.
#include "config/fields.hpp"
#include "config/sections.hpp"
#include "robots/model_registry.hpp"

namespace teleop::config {

PlantConfig parse_plant(Fields& f, const RobotConfig& robot, int dof, double sample_time_s) {
  PlantConfig p;
  const std::string& r = robot.name;
  p.command_in = parse_link(f, "command", r + "/servo_jf", false);
  const std::string format = f.string("command_format", "teleop");
  require(format == "teleop" || format == "ros2", f, "command_format", "must be teleop or ros2", format);
  p.commands_from_ros2 = format == "ros2";
  require(!p.commands_from_ros2 || !p.command_in.latency, f, "command", 
          "with command_format: ros2 the commands come from outside the run: no latency can be injected on them", "");
  p.measured_js_topic = f.topic("measured_js_topic", r + "/measured_js");
  p.measured_cp_topic = f.topic("measured_cp_topic", r + "/measured_cp");
  p.environment = parse_environment(f, robot, dof, sample_time_s);
  if (p.environment) {
    p.measured_cf_topic = f.topic("measured_cf_topic", r + "/measured_cf");
    p.measured_jf_topic = f.topic("measured_jf_topic", r + "/measured_jf");
  }
  p.command_timeout_s = f.number("command_timeout_s", p.command_timeout_s);
  require(p.command_timeout_s > 0 && p.command_timeout_s <= 1, f, "command_timeout_s", "must be in (0, 1] s",
          fmt_num(p.command_timeout_s));
  if (f.has("safe_stop")) {
    auto ss = f.map("safe_stop");
    p.safe_stop_damping_nms_per_rad = per_joint(ss, "damping", dof, 0.0, false);
    p.safe_stop_stiffness_nm_per_rad = per_joint(ss, "stiffness", dof, 0.0, false);
    const auto* device = robots::device_entry_of(robot.model);
    if (device != nullptr && device->commanded_by_joint_rates) {
      // The safe stop of a device driven by joint rates is u = K (q_stop - q) [rad/s]: no damping
      // term (the rates are the input, not a state), and K Ts <= 0.5 for a decay without ringing.
      for (double d : p.safe_stop_damping_nms_per_rad)
        require(d == 0, ss, "damping", "must be 0 for the " + robot.model + ", driven by joint rates", fmt_num(d));
      for (double k : p.safe_stop_stiffness_nm_per_rad)
        require(k <= 0.5 / sample_time_s, ss, "stiffness",
                "is a gain [1/s] for the " + robot.model + " (driven by joint rates): at most 0.5 rate_hz = " +
                    fmt_num(0.5 / sample_time_s),
                fmt_num(k));
    }
    ss.finish();
  } else {
    f.raw("safe_stop");
  }
  return p;
}

}  // namespace teleop::config
