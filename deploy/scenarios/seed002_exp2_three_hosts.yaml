# Seed 002, experiment 2 (seed002_exp2.yaml) over three hosts, as it is: the station (and the
# launcher) on h1, the controller on h2, the plant on h3. Everything but the `host:` keys, the hosts
# block, domain_id and the name is seed002_exp2.yaml's, and a test keeps it so (tests/deploy), so the
# figures are the one-host run's.
#   namespace hosts on this machine: deploy/hosts up 3; deploy/hosts exec h2 build/bin/teleop_agent
#     --host h2 --scenario THIS & (and h3); deploy/hosts exec h1 build/bin/teleop_launch THIS
#   containers: deploy/compose THIS out/ --from-build --build; docker-compose -f out/docker-compose.yml up
#     --exit-code-from h1 (docs/compose.md)
#   real machines: put their addresses below (docs/hosts.md).
scenario: seed002_exp2_three_hosts
description: master follows the circle, slave follows the master's tip over DDS (no added delay)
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
    host: h1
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
    host: h2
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
    host: h3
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

domain_id: 177
hosts:                      # the addresses of deploy/hosts up 3; deploy/compose gives the containers their own
  h1: {address: 10.77.0.1}  # the launcher's host
  h2: {address: 10.77.0.2}
  h3: {address: 10.77.0.3}
