# Test scenario: seed002_exp2's three loops in real time for 3 s, each with other real-time options
# (docs/scenario.md): the test reads back what each process got (loop.json `scheduling`).
scenario: realtime_options
duration_s: 3
robots:
  master: {model: phantom_premium, initial_q: [0, 0, 0]}
  slave: {model: phantom_omni, initial_q: [0, 0, 0]}
services:
  station:
    kind: station
    robot: master
    phase_s: 0.0006
    cpu_affinity: [0]              # normal scheduling, pinned
    reference: {type: circle, center_m: [0, 0, 0], radius_m: 0.035, period_s: 6, plane: xz}
    control: {law: pd_gravity_tracking, kp: [2.0, 2.0, 2.0], kd: [0.03, 0.03, 0.03]}
  controller:
    kind: controller
    robot: slave
    phase_s: 0.0003
    realtime_priority: 30
    lock_memory: false             # SCHED_FIFO without mlockall
    control: {law: pd_gravity_tracking, kp: [2.5, 2.5, 2.5], kd: [0.05, 0.05, 0.05]}
    reference: {topic: master/measured_cp, qos: control, offset_m: home}
    state: {topic: slave/measured_js, qos: control}
  plant:
    kind: plant
    robot: slave
    realtime_priority: 30          # SCHED_FIFO and (by default with it) mlockall
    log_writer_cpu_affinity: [0]
    command: {topic: slave/servo_jf, qos: control}
    command_timeout_s: 0.03
analysis:
  settle_s: 1
time:
  mode: realtime
