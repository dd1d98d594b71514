# Seed 003, section 5.5: the Delta-4 (4-RUSR) driven through its (RRR)v virtual chain in the X-Z
# plane along a straight line down the Z axis at 2 units/s (eq. 5.46) until its legs can no longer
# follow (robots/virtual_chain_models.hpp, docs/models.md section 8).
# Seed's verdict: assembled for 28 s, then the legs decouple from the platform.
# Our figures: docs/results.md ("Seed 003").
#
# A station without a master device publishes the chain's joint setpoints on delta/setpoint_js; the
# controller's `kinematic_coupling` law sends them on as joint rates; the plant integrates the
# mechanism's 16 coordinates with dq/dt = S(q) eta, projected back onto the loop-closure equations
# after every step (constraint_projection), and latches a fault (mode 2, `fault` in its loop.json)
# when a leg reaches its workspace boundary. seed003_delta4_zline_drift is the same run without the
# projection: if the two faults come at the same time, the time is the workspace's, not the drift's.
#
# The seed's "u" is read as mm: with its chain of 9.6-12.5 cm links, 2 cm/s for 28 s (56 cm) could not
# stay within reach, 2 mm/s (56 mm) can. The Delta's dimensions and the start are this model's
# (docs/models.md section 8): from z = -0.30 m the line reaches the legs' full stretch, z = -0.3448 m,
# after 22.4 s.
scenario: seed003_delta4_zline
description: "Delta-4 down the Z axis at 2 mm/s through its virtual chain until the legs stretch (seed 003 section 5.5)"
duration_s: 30

robots:
  delta:
    model: delta4
    initial_tip_m: [0, 0, -0.30]
    constraint_projection: true

services:
  station:
    kind: station
    robot: delta
    rate_hz: 1000
    phase_s: 0.0006
    reference:
      space: joint
      type: line
      start_m: [0, 0, -0.30]
      velocity_m_s: [0, 0, -0.002]   # eq. 5.46: Zdot = 2 u/s, u = mm
      duration_s: 30

  controller:
    kind: controller
    robot: delta
    rate_hz: 1000
    phase_s: 0.0003
    control:
      law: kinematic_coupling
      gain_per_s: 0
    reference:
      topic: delta/setpoint_js
      space: joint
    state:
      topic: delta/measured_js

  plant:
    kind: plant
    robot: delta
    rate_hz: 1000
    command:
      topic: delta/servo_jf
    command_timeout_s: 0.03

time:
  mode: lockstep
