# Seed 002, Appendix A: integral control via linearisation on the PHANToM Premium 1.0. The station's
# circle (eq. A.15: centre at the origin of the x-z plane, r = 0.02 m, ts = 10 s, two cycles in the
# seed) is the reference of the Premium (plant) steered by the remote controller with
#   u = G(q) - k1 [q - qd; dq - dqd] - k2 sigma,   sigma' = q - qd,
# kappa = [k1 k2] placed on the gravity-compensated linearisation at q0 = 0 (the rank condition
# A.14 is checked when the file is loaded). The seed reports joint-space convergence in < 1 s.
# The plant simulates the Premium with its documented joint friction (docs/models.md), which the
# controller does not model: the integrator absorbs it.
scenario: seed002_appA_integral
description: seed 002 Appendix A integral control, PHANToM Premium following a circle r = 0.02 m, period 10 s
duration_s: 10

robots:
  master:
    model: phantom_premium
    initial_q: [0, 0, 0]
  slave:
    model: phantom_premium
    initial_q: [0, 0, 0]

services:
  station:
    kind: station
    robot: master
    rate_hz: 1000
    realtime_priority: 30 # SCHED_FIFO for the whole process (falls back with a message if not allowed)
    phase_s: 0.0006       # within each 1 ms period: plant at 0, controller at 0.3 ms, station at 0.6 ms
    reference:
      type: circle          # seed 002 eq. A.15
      center_m: [0, 0, 0]   # h1 = h2 = 0: the Premium's tip at q = 0
      radius_m: 0.02
      period_s: 10
      plane: xz
    control:
      law: pd_gravity_tracking
      kp: [2.0, 2.0, 2.0]
      kd: [0.03, 0.03, 0.03]

  controller:
    kind: controller
    robot: slave
    rate_hz: 1000
    realtime_priority: 30
    phase_s: 0.0003       # runs 0.3 ms after the plant published its state
    control:
      law: linearized_integral
      gravity: feedforward      # G(q) fed forward; kappa designed on the gravity-compensated robot
      operating_point: [0, 0, 0]
      design: pole_placement
      poles: critically_damped  # (s + 4.73/ts)^2 (s + 12 * 4.73/ts) per joint
      settling_time_s: 0.5
    reference:
      topic: master/setpoint_cp   # the station's circle itself
      qos: control
      scale: 1.0
      offset_m: home              # circle centre -> the slave's tip at its initial posture
    state:
      topic: slave/measured_js
      qos: control

  plant:
    kind: plant
    robot: slave
    rate_hz: 1000
    realtime_priority: 30
    command:
      topic: slave/servo_jf
      qos: control
    command_timeout_s: 0.03

analysis:
  settle_s: 1   # the seed's claim: converged in joint space within 1 s

time:
  mode: lockstep        # the seed's experiments are simulations: figures independent of the host (docs/time.md)
