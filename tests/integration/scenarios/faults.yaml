# Test scenario of the fault tests (tests/integration/faults_test.cpp): seed002_exp2 in real time,
# 8 s, with the controller and the station restarted when they fail (restart: on-failure).
scenario: faults
description: master follows the circle, slave follows the master's tip over DDS (no added delay)
duration_s: 8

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
    restart: {policy: on-failure, limit: 2}
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0006       # within each 1 ms period: plant at 0, controller at 0.3 ms, station at 0.6 ms
    reference:
      type: circle          # seed 002 eq. 4.1
      center_m: [0, 0, 0]   # the Premium's tip at q = 0
      radius_m: 0.035
      period_s: 6
      plane: xz
    control:
      law: pd_gravity_tracking
      kp: [2.0, 2.0, 2.0]
      kd: [0.03, 0.03, 0.03]

  controller:
    kind: controller
    robot: slave
    restart: {policy: on-failure, limit: 2}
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

analysis:
  settle_s: 3

time:
  mode: realtime        # faults are a matter of the host clock: a stopped process stops nothing else
