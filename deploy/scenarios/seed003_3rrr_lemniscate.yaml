# Seed 003, section 4.3: the planar 3RRR-(RRR)v driven through its massless virtual chain along a
# lemniscate (robots/virtual_chain_models.hpp, docs/models.md section 7).
# Seed's verdict: the mechanism follows the chain's lemniscate (its Illustration 4-10, no figure given).
# Our figures: docs/results.md ("Seed 003").
#
# The seed's coupling is kinematic: the chain's joint rates are the mechanism's input. Here a station
# without a master device publishes the chain's joint setpoints on rrr/setpoint_js (the tip's
# lemniscate through the chain's inverse position and its inverted velocity propagation, eqs.
# 3.13-3.15); the controller's `kinematic_coupling` law sends them on as commanded joint rates (gain 0:
# the seed's direct coupling); the plant integrates dq/dt = S(q) eta of the whole mechanism (15
# coordinates) and logs where the platform is against where the chain puts it (platform_error_m) and
# the loop-closure residual. No projection: the seed integrates ideally, and the drift is what is
# measured.
#
# The seed prints no centre, size or period of its lemniscate (only the rates v_xmax, v_ymax of an
# unstated scale): a Gerono figure eight of 3 x 1.5 cm about the home posture in 10 s is this
# scenario's choice (docs/models.md section 7, deviation 6).
scenario: seed003_3rrr_lemniscate
description: "3RRR-(RRR)v along a 6 x 3 cm lemniscate in 10 s, driven through its virtual chain (seed 003 section 4.3)"
duration_s: 20

robots:
  rrr:
    model: three_rrr
    initial_tip_m: [0, 0, 0]     # the home posture: platform centre on the base centre, theta_p = 0
    constraint_projection: false # the seed's ideal integration: the loop-closure drift is measured

services:
  station:
    kind: station
    robot: rrr
    rate_hz: 1000
    phase_s: 0.0006
    reference:
      space: joint
      type: lemniscate
      center_m: [0, 0, 0]
      half_width_m: 0.03
      half_height_m: 0.015
      period_s: 10
      plane: xy

  controller:
    kind: controller
    robot: rrr
    rate_hz: 1000
    phase_s: 0.0003
    control:
      law: kinematic_coupling
      gain_per_s: 0              # the seed's direct coupling: the chain moves at the reference's rates
    reference:
      topic: rrr/setpoint_js
      space: joint
    state:
      topic: rrr/measured_js

  plant:
    kind: plant
    robot: rrr
    rate_hz: 1000
    command:
      topic: rrr/servo_jf
    command_timeout_s: 0.03

time:
  mode: lockstep
