# Test scenario: only the plant is started; the test itself writes its command topic over DDS.
# The command link is reliable with a deep history (telemetry) so every bad sample is counted.
scenario: plant_bad_input
duration_s: 2.5
robots:
  slave:
    model: phantom_omni
services:
  controller:   # defined for validation only (it writes slave/servo_jf); the test replaces it
    kind: controller
    robot: slave
    publish_qos: telemetry
    control: {law: pd_gravity_tracking, kp: [1, 1, 1], kd: [0.01, 0.01, 0.01]}
    reference: {topic: slave/measured_cp}
  plant:
    kind: plant
    robot: slave
    command: {topic: slave/servo_jf, qos: telemetry}
    command_timeout_s: 0.05
analysis:
  settle_s: 0
