# Test scenario: only the plant is started, with the default command timeout (30 ms); the test
# itself writes its command topic over DDS: valid commands at 1 kHz, then none, or NaN at 5 kHz.
scenario: watchdog
duration_s: 6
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
analysis:
  settle_s: 0
