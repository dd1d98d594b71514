# Seed 000, chapter 4: the 4B-SPM rehabilitation robot (robots/spm4b_model.hpp) from theta = 0,
# step (0.7, 0.7, -0.7) rad under computed torque (the seed's named future work).
# Seed's verdict: (not run in the seed). Our figures: docs/results.md.
#
# An operator station without a master device publishes the joint-space step on spm/setpoint_js; the
# controller runs at 1 kHz on the plant's measured_js; the plant simulates the closed-chain mechanism
# and stops safely (mode fault) if it reaches a Type-II singularity or loses its assembly.
scenario: seed000_computed_torque
description: "4B-SPM step (0.7, 0.7, -0.7) rad under computed torque (the seed's named future work)"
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
      target: [0.7, 0.7, -0.7]   # [rad]
      time_s: 1.0       # settling is measured from here; 6 s of response follow

  controller:
    kind: controller
    robot: spm
    rate_hz: 1000
    realtime_priority: 30
    phase_s: 0.0003
    control:
      law: computed_torque
      # Critically damped error dynamics placed with the exact +-5 % rule. 2.4 s, not 2.5: the
      # requirement is to settle within 2.5 s, and the loop adds 2-3 ms of transport (station ->
      # controller -> plant), so the design keeps a margin.
      settling_time_s: 2.4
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
