# Bilateral teleoperation with wave variables (Niemeyer & Slotine), pressing on a wall through 200 ms
# each way (docs/bilateral.md, "Wave variables over DDS"): pf_press with the feedback law
# wave_variables. The station's master sends the wave u on master/channel, the slave's controller
# turns it into its target and sends the wave v back on slave/channel; the channel stores the energy
# of the waves in flight and generates none, whatever the delay.
#
# What follows is pf_press's own description (its law there is position-force).
# An operator (the hand model) holds the PHANToM Premium master and pushes it up at 0.5 s to a point
# 10 mm inside the wall the PHANToM Omni slave meets 20 mm above its home, and holds it there: the
# contact that tells whether the loop stays stable (the textbook case: force reflection under delay). The wall's force on the slave (slave/measured_cf) comes back to the
# station, whose master renders it to the operator's hand.
scenario: bilateral_wave_press
description: wave variables through 200 ms each way, the operator presses into the wall and holds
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
      law: wave_variables
      impedance_n_s_per_m: 1.0        # b: b dt / 4.9 g (the Premium's lightest tip) = 0.2
      channel:                         # slave -> master: the slave's waves
        qos: control
        latency: {delay_s: 0.2, preserve_order: true}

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
      latency: {delay_s: 0.2, preserve_order: true}     # master -> slave, the master's waves too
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
