# Seed 002, experiment 3: experiment 2 with a 500 ms delay injected on the slave's command link
# (controller -> plant) and no compensation. The seed reports poor tracking; PD+G with a 0.5 s
# input delay is expected to oscillate or go unstable. A delay_estimator measures the link.
scenario: seed002_exp3
description: experiment 2 with a 500 ms command delay to the slave, PD+G without compensation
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
      law: pd_gravity_tracking
      kp: [2.0, 2.0, 2.0]
      kd: [0.03, 0.03, 0.03]

  controller:
    kind: controller
    robot: slave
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
      latency:
        delay_s: 0.5      # seed 002 section 4: 500 ms on the command path to the slave
    command_timeout_s: 0.03

  delay_estimator:
    kind: delay_estimator
    rate_hz: 100          # one probe per link every 10 ms (control traffic: 3 x 1000 samples/s)
    phase_s: 0.0002       # off the plant's instants: in lockstep a clock probe and its reply never wait on one instant
    realtime_priority: 30 # probe time stamps taken without being preempted by the 1 kHz loops
    window_s: 0.5         # statistics over the last 0.5 s of probes
    clock_probe_every: 10 # one clock-offset probe per link every 100 ms
    links:
      slave_command:      # the controller -> plant command link, as the plant reads it
        service: plant
        topic: slave/servo_jf

analysis:
  settle_s: 3

time:
  mode: lockstep        # the seed's experiments are simulations: figures independent of the host (docs/time.md)
