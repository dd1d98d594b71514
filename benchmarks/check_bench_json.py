#!/usr/bin/env python3
"""Smoke check of a benchmark's --json output: the documented keys are there and every figure is a
finite positive number (never its size: rates are not asserted in tests).

  check_bench_json.py predictor FILE   (predictor_benchmark --quick --json FILE)
  check_bench_json.py device FILE      (device_benchmark --quick --json FILE)
"""
import json
import math
import sys

MODES = ["incremental_rectangle", "incremental_trapezoid", "forward_integration", "forward_amortized"]
ROBOTS = ["phantom_premium", "phantom_omni", "spm4b"]


def positive(where, value):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value <= 0:
        raise SystemExit(f"{where}: expected a finite positive number, got {value!r}")


def nonnegative(where, value):
    if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) or value < 0:
        raise SystemExit(f"{where}: expected a finite number >= 0, got {value!r}")


def boolean(where, value):
    if not isinstance(value, bool):
        raise SystemExit(f"{where}: expected true/false, got {value!r}")


def check_predictor(j):
    for mode in MODES:
        for key in ("h5_ns", "h500_ns", "ratio"):
            positive(f"predictor.{mode}.{key}", j["predictor"][mode][key])
    for key in ("forward_amortized_h5_met", "forward_amortized_h500_met", "forward_amortized_ratio_met"):
        boolean(f"targets.{key}", j["targets"][key])
    acc = j["amortized_accuracy"]
    positive("amortized_accuracy.horizon_s", acc["horizon_s"])
    nonnegative("amortized_accuracy.reference_error_q_rad", acc["reference_error_q_rad"])
    if not acc["steps"]:
        raise SystemExit("amortized_accuracy.steps is empty")
    for steps, a in acc["steps"].items():
        for key in ("vs_forward_q_rad", "vs_forward_dq_rad_s", "error_q_rad", "error_dq_rad_s"):
            nonnegative(f"amortized_accuracy.steps.{steps}.{key}", a[key])
        positive(f"amortized_accuracy.steps.{steps}.max_anchor_age_ticks", a["max_anchor_age_ticks"])


def check_device(j):
    for robot in ROBOTS:
        for key in ("step_ns", "tick_ns", "realtime_factor"):
            positive(f"plant.{robot}.{key}", j["plant"][robot][key])
        for key in ("inverse_dynamics_ns", "forward_dynamics_ns", "matrices_ns"):
            positive(f"model.{robot}.{key}", j["model"][robot][key])
        boolean(f"targets.{robot}_met", j["targets"][f"{robot}_met"])


def main():
    if len(sys.argv) != 3 or sys.argv[1] not in ("predictor", "device"):
        raise SystemExit(__doc__)
    with open(sys.argv[2]) as f:
        j = json.load(f)
    try:
        (check_predictor if sys.argv[1] == "predictor" else check_device)(j)
    except KeyError as e:
        raise SystemExit(f"{sys.argv[2]}: missing key {e}")
    print(f"{sys.argv[2]}: {sys.argv[1]} JSON shape ok")


if __name__ == "__main__":
    main()
