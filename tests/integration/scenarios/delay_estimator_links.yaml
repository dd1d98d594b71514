# Test scenario for the delay estimator over real processes: three links with known injected
# one-way delays, probed at 100 Hz.
#   command    controller -> plant   5 ms, and the plant's clock runs 30 ms ahead
#   state      plant -> controller   500 ms
#   reference  station -> controller 50 ms, stepping to 200 ms 4 s after the link's first sample
# The control itself is not under test (with 500 ms on its state the slave oscillates against
# its end stops); the gains are low so it does so gently.
scenario: delay_estimator_links
duration_s: 8
robots:
  master:
    model: phantom_premium
  slave:
    model: phantom_omni
services:
  station:
    kind: station
    robot: master
    phase_s: 0.0006
    reference: {type: circle, center_m: [0, 0, 0], radius_m: 0.035, period_s: 6, plane: xz}
    control: {law: pd_gravity_tracking, kp: [2, 2, 2], kd: [0.03, 0.03, 0.03]}
  controller:
    kind: controller
    robot: slave
    phase_s: 0.0003
    control: {law: pd_gravity_tracking, kp: [0.5, 0.5, 0.5], kd: [0.05, 0.05, 0.05]}
    reference:
      topic: master/measured_cp
      offset_m: home
      latency:
        delay_s: 0.05
        steps: [{at_s: 4.0, delay_s: 0.2}]
    state:
      topic: slave/measured_js
      latency: {delay_s: 0.5}
  plant:
    kind: plant
    robot: slave
    clock_offset_s: 0.03
    command:
      topic: slave/servo_jf
      latency: {delay_s: 0.005}
    command_timeout_s: 0.05
  delay_estimator:
    kind: delay_estimator
    rate_hz: 100
    phase_s: 0.0002       # off the plant's and the controller's instants (lockstep: docs/time.md)
    window_s: 0.5
    clock_probe_every: 10
    links:
      command: {service: plant, topic: slave/servo_jf}
      state: {service: controller, topic: slave/measured_js}
      reference: {service: controller, topic: master/measured_cp}

time:
  mode: lockstep        # the estimator's accuracy, not the host's load, is under test
