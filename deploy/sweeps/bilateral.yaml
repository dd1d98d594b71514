# Bilateral delay sweep (docs/sweeps.md, "Bilateral sweeps"): the hand model on the PHANToM Premium
# master, PD+G on the PHANToM Omni slave, the delay on both directions of the bilateral channel
# (the master's tip to the slave's controller, the slave's state or contact force back to the
# station), for position-force and position-position, in free space, along a circle through a wall
# and pressing into the wall and holding.
#
# Cost: 90 points of 12 s in lockstep, about 3 minutes with --jobs 2 on the 2-core machine (measured
# 2026-12-24: 174.5 s from a fresh clone, 253 s beside a build). Results: docs/sweeps.md, "The bilateral sweep".
sweep: bilateral
description: bilateral channel delay 0-0.5 s, jitter and loss; position-force and position-position; free, wall, press
delay_on: channel       # the point's latency on the reference link and on the station's feedback link
duration_s: 12          # the wall task's run length (the press task's 8 s base runs 12 s too)
settle_s: 3
parallel: 2             # lockstep points at a time (two cores)
stability:
  max_channel_energy_j: 0.05   # the defaults: a passive channel generates none; 0.011 J at 0 ms on the wall
  max_contact_losses: 10

tasks:
  free: {base: ../scenarios/bilateral/pf_wall.yaml, environment: {type: free_space}}   # the circle, nothing to touch
  wall: {base: ../scenarios/bilateral/pf_wall.yaml}                      # the circle crosses the wall
  press: {base: ../scenarios/bilateral/pf_press.yaml}                    # press 10 mm in and hold

feedbacks:
  pf: {law: position_force, force_scale: 1}                                    # force reflection
  pp: {law: position_position, stiffness_n_per_m: 150, damping_n_s_per_m: 1}   # spring-damper coupling
  pf_tdpa: {law: position_force, force_scale: 1, passivity: tdpa}              # force reflection, TDPA at the master port
  pf_2p: {law: position_force, force_scale: 1, passivity: two_port_tdpa}       # force reflection, TDPA at both ports
  pp_2p: {law: position_position, stiffness_n_per_m: 150, damping_n_s_per_m: 1, passivity: two_port_tdpa}
  wave: {law: wave_variables, impedance_n_s_per_m: 1}                           # wave variables, b = 1 N s/m

# Free space is the environment `free_space` (zero force, still published on measured_cf), so that
# position-force has a force link to read in free motion too.
blocks:
  - name: free
    axes:
      task: free
      feedback: [pf, pp, pf_tdpa, pf_2p, pp_2p, wave]
      delay_s: [0, 0.05, 0.2, 0.5]
  - name: delay
    time: lockstep
    axes:
      task: [wall, press]
      feedback: [pf, pp, pf_tdpa, pf_2p, pp_2p, wave]
      delay_s: [0, 0.05, 0.2, 0.5]
  # 0.5 s with normal jitter (5 ms standard deviation, preserve_order) and 1 % loss on both directions.
  - name: jitter_loss
    jitter_type: normal
    axes:
      task: [wall, press]
      feedback: [pf, pp, pf_tdpa, pf_2p, pp_2p, wave]
      delay_s: 0.5
      jitter_s: 0.005
      loss: 0.01
  - name: free_jitter_loss
    jitter_type: normal
    axes:
      task: free
      feedback: [pf, pp, pf_tdpa, pf_2p, pp_2p, wave]
      delay_s: 0.5
      jitter_s: 0.005
      loss: 0.01
