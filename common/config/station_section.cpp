// `kind: station`: task space (a simulated master device with its local law), joint space, or the
// replay of a recorded master.
#include "config/fields.hpp"
#include "config/sections.hpp"

namespace teleop::config {

/// A station: task space (a reference for the simulated master device and its local law) or joint
/// space (a setpoint for the joints of the robot it commands, no device).
namespace {

/// `replay:`: the recording must be a file; what it holds is checked when the station loads it.
StationConfig parse_replaying_station(Fields& f, const std::string& r, const Scenario& s) {
  StationConfig st;
  auto replay = f.map("replay");
  std::filesystem::path file = replay.string("file");
  if (file.is_relative()) file = s.file.parent_path() / file;
  std::error_code ec;
  require(std::filesystem::is_regular_file(file, ec), replay, "file", "file does not exist (or is no regular file)",
          file.string());
  st.replay = ReplayConfig{file};
  for (const char* key : {"reference", "control", "operator", "coupling", "feedback", "console", "measured_cf_topic",
                          "servo_cf_topic", "setpoint_js_topic"})
    require(!f.has(key), f, key, "a replaying station's master is the recording (replay.file): remove it",
            f.has(key) ? Fields::describe(f.raw(key)) : "");
  st.measured_js_topic = f.topic("measured_js_topic", r + "/measured_js");
  st.measured_cp_topic = f.topic("measured_cp_topic", r + "/measured_cp");
  st.setpoint_cp_topic = f.topic("setpoint_cp_topic", r + "/setpoint_cp");
  return st;
}

}  // namespace

StationConfig parse_station(Fields& f, const std::string& r, const Scenario& s, int dof, double sample_time_s) {
  if (f.has("replay")) return parse_replaying_station(f, r, s);
  StationConfig st;
  auto ref = f.map("reference");
  using Space = ControllerConfig::ReferenceSpace;
  const auto space = enum_field<Space>(ref, "space", "reference space", Space::task);
  if (space == Space::task) {
    st.reference = parse_reference(ref, false, s.robots.at(r), dof, s.file.parent_path());
    st.operator_model = parse_operator(f, s.robots.at(r), dof, sample_time_s);
    if (st.operator_model) {
      // The person moves the master: no local law; the master's torque is G(q) plus what it renders.
      if (f.has("feedback")) st.feedback = parse_feedback(f.map("feedback"), s.robots.at(r), dof, sample_time_s);
      else f.raw("feedback");
      st.console = parse_console(f, r);
      st.measured_cf_topic = f.topic("measured_cf_topic", r + "/measured_cf");
      if (st.feedback) st.servo_cf_topic = f.topic("servo_cf_topic", r + "/servo_cf");
    } else {
      st.local_control = parse_law(f.map("control"), s.robots.at(r), dof, sample_time_s, true);
    }
    if (f.has("coupling")) {
      require(!st.operator_model, f, "coupling", "couples a local law's target to the slave: not with an operator", "");
      st.coupling_in = parse_link(f, "coupling", "", true);
      require(!st.coupling_in->topic.empty(), f, "coupling", "needs topic: the slave's measured_js", "");
    } else {
      f.raw("coupling");
    }
    st.measured_js_topic = f.topic("measured_js_topic", r + "/measured_js");
    st.measured_cp_topic = f.topic("measured_cp_topic", r + "/measured_cp");
    st.setpoint_cp_topic = f.topic("setpoint_cp_topic", r + "/setpoint_cp");
    require(!f.has("setpoint_js_topic"), f, "setpoint_js_topic",
            "only a joint-space station (reference.space: joint) writes a joint setpoint",
            f.has("setpoint_js_topic") ? Fields::describe(f.raw("setpoint_js_topic")) : "");
  } else {
    st.joint_reference = parse_reference(ref, true, s.robots.at(r), dof, s.file.parent_path());
    // It simulates no master device: nothing for a local law to act on, no measured state.
    const std::string why = "a joint-space station (reference.space: joint) simulates no device";
    require(!f.has("control"), f, "control", why + ", so it has no local control law; remove the block",
            f.has("control") ? Fields::describe(f.raw("control")) : "");
    for (const char* key : {"measured_js_topic", "measured_cp_topic", "setpoint_cp_topic"})
      require(!f.has(key), f, key, why + " and writes only setpoint_js_topic; remove it",
              f.has(key) ? Fields::describe(f.raw(key)) : "");
    st.setpoint_js_topic = f.topic("setpoint_js_topic", r + "/setpoint_js");
  }
  return st;
}

}  // namespace teleop::config
