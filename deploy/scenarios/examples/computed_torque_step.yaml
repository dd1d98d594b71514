# Example: step_master_slave.yaml with the slave under computed torque, critically damped error
# dynamics that settle a step into +/-5 % in exactly 0.5 s with the exact model (the plant's joint
# friction, which the controller's model lacks, is the difference). ddqd = 0: the reference carries
# position and velocity only.
# Run: deploy/run deploy/scenarios/examples/computed_torque_step.yaml
scenario: computed_torque_step
description: master steps 20 mm along x, slave follows the master's tip under computed torque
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
      law: computed_torque
      settling_time_s: 0.5      # Kp = w^2, Kd = 2 w with (1 + w ts) e^(-w ts) = 0.05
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
