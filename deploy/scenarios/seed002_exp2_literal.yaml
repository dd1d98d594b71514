# Seed 002, experiment 2: unilateral synchronisation. A PHANToM Premium 1.0 (master, at the station)
# follows the circle of eq. 4.1; its measured tip position, sent over DDS, is the reference of a
# PHANToM Omni (slave, at the plant), steered by a remote PD+G controller.
#
# This variant runs the seed's printed law (damping on the absolute velocity) with the seed's gains,
# on the same plants (with joint friction) as seed002_exp2, for comparison with its defaults.
scenario: seed002_exp2_literal
description: seed002_exp2 with the seed's literal PD+G law and gains (Premium Kp 0.3 Kd 0.001, Omni Kp 0.35 Kd 0.002)
duration_s: 10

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
      type: circle          # seed 002 eq. 4.1
      center_m: [0, 0, 0]   # the Premium's tip at q = 0
      radius_m: 0.035
      period_s: 6
      plane: xz
    control:
      law: pd_gravity_literal
      kp: [0.3, 0.3, 0.3]
      kd: [0.001, 0.001, 0.001]

  controller:
    kind: controller
    robot: slave
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0003       # runs 0.3 ms after the plant published its state
    control:
      law: pd_gravity_literal
      kp: [0.35, 0.35, 0.35]
      kd: [0.002, 0.002, 0.002]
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

time:
  mode: lockstep        # the seed's experiments are simulations: figures independent of the host (docs/time.md)
