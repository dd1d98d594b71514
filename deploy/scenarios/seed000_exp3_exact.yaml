# Seed 000, chapter 4: the 4B-SPM rehabilitation robot (robots/spm4b_model.hpp) from theta = 0,
# step (0.1, 0.1, -0.1) rad, exact underdamped poles: the block overshoots by exactly Mp = 0.4 and settles at ts.
# Not in the seed: the design rule that meets ts and Mp exactly (docs/state_space.md). Our figures: docs/results.md.
#
# An operator station without a master device publishes the joint-space step on spm/setpoint_js; the
# controller runs at 1 kHz on the plant's measured_js; the plant simulates the closed-chain mechanism
# and stops safely (mode fault) if it reaches a Type-II singularity or loses its assembly.
scenario: seed000_exp3_exact
description: "4B-SPM step (0.1, 0.1, -0.1) rad, exact underdamped poles (block overshoot 0.4 and settling time ts exactly)"
duration_s: 7

robots:
  spm:
    model: spm4b
    initial_q: [0, 0, 0]   # the symmetric working posture the seed linearises at

services:
  station:
    kind: station
    robot: spm
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0006       # within each 1 ms period: plant at 0, controller at 0.3 ms, station at 0.6 ms
    reference:
      space: joint
      type: step
      start: [0, 0, 0]
      target: [0.1, 0.1, -0.1]   # [rad]
      time_s: 1.0       # settling is measured from here; 6 s of response follow

  controller:
    kind: controller
    robot: spm
    rate_hz: 1000
    realtime_priority: 30
    phase_s: 0.0003
    control:
      law: state_feedback_integral
      design: pole_placement     # Luenberger block canonical form on the linearisation at theta = 0
      poles: exact_underdamped   # overshoot and settling time of the whole third-order block exact
      settling_time_s: 2.5
      overshoot: 0.4
      operating_point: [0, 0, 0]
    reference:
      topic: spm/setpoint_js
      space: joint
    state:
      topic: spm/measured_js

  plant:
    kind: plant
    robot: spm
    rate_hz: 1000
    realtime_priority: 30
    command:
      topic: spm/servo_jf
    command_timeout_s: 0.03

time:
  mode: lockstep        # the seed's experiments are simulations: figures independent of the host (docs/time.md)
