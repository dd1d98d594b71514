# Test scenario: a joint-space station alone (no device, no controller yet reads setpoint_js); the
# test runs it through the launcher and on its own, subscribing to arm/setpoint_js itself.
# telemetry (reliable, deep history) so the test receives every sample; a clock offset so the
# message stamps (application clock) and the DDS source stamps (wall clock) can be told apart.
scenario: joint_station_step
duration_s: 2
robots:
  arm:
    model: phantom_omni
    initial_q: [0.05, 0, 0]
services:
  station:
    kind: station
    robot: arm
    publish_qos: telemetry
    clock_offset_s: 0.25
    reference:
      space: joint
      type: step
      target: [0.1, 0.1, -0.1]   # from initial_q at t = 1 s
      time_s: 1.0
analysis:
  settle_s: 0
