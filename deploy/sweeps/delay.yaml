# The default delay sweep over the seed 002 set-up (docs/sweeps.md): seed002_exp4 (master on the
# circle of eq. 4.1, the slave's remote PD+G, the delay estimator on the command link) with the
# command link's delay, jitter and loss swept, for PD+G alone and PD+G on the Krstic predictor in
# each of its modes. Sized to finish in about 5-10 minutes on the project's 2-core machine.
sweep: delay
description: seed 002 set-up, command delay 0-1 s, jitter, loss, QoS; PD+G and the predictor modes
base: ../scenarios/seed002_exp4.yaml
duration_s: 10          # the seed's run length; figures after analysis.settle_s
settle_s: 3
parallel: 2             # lockstep points at a time (two cores)
stability:
  max_lag_mm: 20        # the circle's radius is 35 mm
  max_saturated_fraction: 0.05

blocks:
  # Where each controller stops being stable: the delay from 0 to 1 s, finer where PD+G gives up.
  - name: delay
    axes:
      controller: [pd_g, incremental_rectangle, incremental_trapezoid, forward_integration, forward_amortized]
      delay_s: [0, 0.005, 0.01, 0.02, 0.03, 0.05, 0.075, 0.1, 0.15, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
  # The estimator (and the predictor following its bound) under jitter: normal, preserve_order.
  - name: jitter
    jitter_type: normal
    axes:
      controller: forward_amortized
      delay_s: [0.05, 0.5]
      jitter_s: [0, 0.001, 0.002, 0.005, 0.01, 0.02, 0.05]
  # ... and under loss of commands (and of the probes, which take the same link).
  - name: loss
    axes:
      controller: forward_amortized
      delay_s: [0.05, 0.5]
      loss: [0, 0.01, 0.05, 0.1, 0.2, 0.3, 0.5]

# Real time across two namespace hosts (the plant on h2): does lockstep's verdict hold on real DDS
# with real scheduling, and what does reliable QoS change (in lockstep every endpoint is reliable)?
spot_checks:
  hosts: 2
  points:
    - {controller: pd_g, delay_s: 0.005, qos: best_effort}
    - {controller: pd_g, delay_s: 0.005, qos: reliable}
    - {controller: forward_amortized, delay_s: 0.5, qos: best_effort}
    - {controller: forward_amortized, delay_s: 0.5, qos: reliable}
    - {controller: forward_amortized, delay_s: 0.5, loss: 0.1, qos: best_effort}
