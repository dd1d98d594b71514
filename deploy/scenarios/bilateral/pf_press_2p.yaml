# Bilateral teleoperation, position-force with the two-port time-domain passivity approach, pressing on a
# wall through 200 ms each way (docs/bilateral.md, "Passivity"): pf_press with `passivity: two_port_tdpa`
# and the delay on both directions of the channel. The station and the slave's controller exchange their
# ports' energies (ChannelPort on master/channel and slave/channel, over links that take the same 200 ms);
# each port gives out no more than the other reported it took in.
#
# What follows is pf_press's own description: position-force (force reflection), pressing on a wall.
# An operator (the hand model) holds the PHANToM Premium master and pushes it up at 0.5 s to a point
# 10 mm inside the wall the PHANToM Omni slave meets 20 mm above its home, and holds it there: the
# contact that tells whether the loop stays stable (the textbook case: force reflection under delay). The wall's force on the slave (slave/measured_cf) comes back to the
# station, whose master renders it to the operator's hand.
scenario: bilateral_pf_press_2p
description: position-force with two-port TDPA through 200 ms each way, the operator presses into the wall and holds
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
    rate_hz: 1000
    phase_s: 0.0006       # plant at 0, controller at 0.3 ms, station at 0.6 ms
    reference:            # the operator pushes 10 mm into the wall at 0.5 s and holds
      type: step
      start_m: [0, 0, 0]
      target_m: [0, 0, 0.03]
      time_s: 0.5
    operator:
      model: hand         # the defaults: a relaxed pen grip (docs/bilateral.md, "Operator model")
    feedback:
      law: position_force
      force_scale: 1.0
      passivity: two_port_tdpa
      force:
        topic: slave/measured_cf
        qos: control
        latency: {delay_s: 0.2, preserve_order: true}   # slave -> master

  controller:
    kind: controller
    robot: slave
    rate_hz: 1000
    phase_s: 0.0003
    control:
      law: pd_gravity_tracking
      kp: [2.5, 2.5, 2.5]
      kd: [0.05, 0.05, 0.05]
    reference:
      topic: master/measured_cp
      qos: control
      latency: {delay_s: 0.2, preserve_order: true}     # master -> slave
      scale: 1.0
      offset_m: home
    state:
      topic: slave/measured_js
      qos: control

  plant:
    kind: plant
    robot: slave
    rate_hz: 1000
    command:
      topic: slave/servo_jf
      qos: control
    command_timeout_s: 0.03
    environment:
      type: wall
      origin: home                 # point_m from the Omni's tip at its initial posture
      point_m: [0, 0, 0.02]
      normal: [0, 0, -1]           # free space below; the wall above z = +20 mm
      stiffness_n_per_m: 1000
      damping_n_s_per_m: 2

analysis:
  settle_s: 3

time:
  mode: lockstep
