# Example: the master replays a recorded task-space path (a 25 mm figure eight in the X-Z plane,
# figure_eight.csv); the Omni follows the master's tip over DDS as in seed002_exp2.
# Run: deploy/run deploy/scenarios/examples/csv_replay_figure_eight.yaml
scenario: csv_replay_figure_eight
description: master replays a figure-eight CSV path, slave follows the master's tip
duration_s: 12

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
      type: csv             # replayed from a file: t_s,x,y,z, relative to this scenario's folder
      file: figure_eight.csv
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
      law: pd_gravity_tracking
      kp: [2.5, 2.5, 2.5]
      kd: [0.05, 0.05, 0.05]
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
