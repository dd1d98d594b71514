# Example: step_master_slave.yaml with the slave under state feedback with integral action (seed 000
# chapter 3), designed by the controller at start-up on the Omni's linearisation at its initial posture:
# exact-settling poles, ts = 1 s per joint. K, the closed-loop eigenvalues and the predicted settling
# time are in controller.log and controller.loop.json ("design"); the integrator in controller.csv (xi*).
# Run: deploy/run deploy/scenarios/examples/state_feedback_step.yaml
scenario: state_feedback_step
description: master steps 20 mm along x, slave follows the master's tip under state feedback with integral action
duration_s: 5

robots:
  master:
    model: phantom_premium
    initial_q: [0, 0, 0]
  slave:
    model: phantom_omni
    initial_q: [0, 0, 0]

services:
  station:
    kind: station
    robot: master
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0006       # within each 1 ms period: plant at 0, controller at 0.3 ms, station at 0.6 ms
    reference:
      type: step            # 20 mm along x at t = 1 s, from the tip's home position
      start_m: [0, 0, 0]
      target_m: [0.02, 0, 0]
      time_s: 1.0
    control:
      law: pd_gravity_tracking
      kp: [2.0, 2.0, 2.0]
      kd: [0.03, 0.03, 0.03]

  controller:
    kind: controller
    robot: slave
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0003       # runs 0.3 ms after the plant published its state
    control:
      law: state_feedback_integral
      design: pole_placement
      poles: exact_settling     # the whole 3-pole block settles into +/-5 % in exactly ts
      settling_time_s: 1.0
      # operating_point: the slave's initial_q
    reference:
      topic: master/measured_cp   # the master's measured tip
      qos: control
      scale: 1.0
      offset_m: home              # master origin -> the Omni's tip at its initial posture
    state:
      topic: slave/measured_js
      qos: control

  plant:
    kind: plant
    robot: slave
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    command:
      topic: slave/servo_jf
      qos: control
    command_timeout_s: 0.03

analysis:
  settle_s: 3
