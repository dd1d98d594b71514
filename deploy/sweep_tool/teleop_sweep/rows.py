"""A point's row from its run's summary.json (docs/summary.md), its stability verdict, and the table files.

Stable (docs/sweeps.md, "Stable"): the run completed, the controller's torques stayed finite, the
slave's figures exist and are finite, its lag error stays within `max_lag_mm`, the plant never hit
a joint end stop, never entered its safe stop or a fault, and the controller saturated at most
`max_saturated_fraction` of its commands.
"""
import csv
import json
import math

COLUMNS = [
    # the point
    "id", "blocks", "time", "hosts", "controller", "delay_s", "jitter_s", "jitter_type", "loss", "qos",
    # the run
    "status", "wall_s",
    # tracking [mm] after analysis.settle_s
    "master_rms_mm", "master_p99_mm", "master_max_mm",
    "slave_rms_mm", "slave_p99_mm", "slave_max_mm",
    "slave_lag_rms_mm", "slave_lag_p99_mm", "slave_lag_max_mm",
    # the command link's delay [ms]: measured by the plant, estimated, and the estimator's errors
    "measured_delay_p50_ms", "estimator_p50_ms", "estimator_bound_ms", "estimator_error_ms",
    "estimator_bound_error_ms", "estimator_lost_fraction",
    # what the stability verdict looks at
    "end_stop_hits", "saturated_fraction", "nonfinite_ticks", "safe_stop_entries", "host_too_loaded",
    "stable", "reason",
    # a spot check's lockstep twin
    "lockstep_slave_lag_rms_mm",
]
AXIS_COLUMNS = COLUMNS[:10]
FIGURE_COLUMNS = ["master_rms_mm", "master_p99_mm", "master_max_mm", "slave_rms_mm", "slave_p99_mm",
                  "slave_max_mm", "slave_lag_rms_mm", "slave_lag_p99_mm", "slave_lag_max_mm"]


def _finite(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x)


def _get(d, *keys):
    for key in keys:
        if not isinstance(d, dict):
            return None
        d = d.get(key)
    return d


def _services_of(summary, kind):
    return [name for name, loop in (summary.get("loops") or {}).items() if isinstance(loop, dict) and loop.get("kind") == kind]


def _robot_of(summary, kind):
    for name in _services_of(summary, kind):
        return summary["loops"][name].get("robot"), name
    return None, None


def figures(summary):
    """The row's figures from a summary.json (a dict): tracking, delay, and the counters."""
    row = {}
    master, _ = _robot_of(summary, "station")
    slave, plant = _robot_of(summary, "plant")
    _, controller = _robot_of(summary, "controller")
    for prefix, robot in (("master", master), ("slave", slave)):
        t = _get(summary, "tracking", robot) or {}
        row[f"{prefix}_rms_mm"] = t.get("rms_mm")
        row[f"{prefix}_p99_mm"] = t.get("p99_mm")
        row[f"{prefix}_max_mm"] = t.get("max_mm")
        if prefix == "slave":
            row["slave_lag_rms_mm"] = t.get("lag_rms_mm")
            row["slave_lag_p99_mm"] = t.get("lag_p99_mm")
            row["slave_lag_max_mm"] = t.get("lag_max_mm")
            row["tracking_error"] = t.get("error")
    plant_loop = _get(summary, "loops", plant) or {}
    command = next((d for d in (summary.get("delay") or {}).values()
                    if isinstance(d, dict) and d.get("service") == plant), None) or {}
    injected = _get(command, "injected", "delay_ms")
    row["measured_delay_p50_ms"] = _get(command, "measured_ms", "p50")
    row["estimator_p50_ms"] = _get(command, "estimator", "forward_ms", "p50")
    row["estimator_bound_ms"] = _get(command, "estimator", "one_way_bound_ms")
    for key, value in (("estimator_error_ms", row["estimator_p50_ms"]),
                       ("estimator_bound_error_ms", row["estimator_bound_ms"])):
        row[key] = value - injected if _finite(value) and _finite(injected) else None
    sent, lost = _get(command, "estimator", "sent"), _get(command, "estimator", "lost")
    row["estimator_lost_fraction"] = lost / sent if _finite(sent) and sent > 0 and _finite(lost) else None
    row["end_stop_hits"] = plant_loop.get("end_stop_hits")
    row["safe_stop_entries"] = plant_loop.get("safe_stop_entries")
    row["final_mode"] = plant_loop.get("final_mode")
    row["fault"] = _get(plant_loop, "fault", "kind")
    ctrl_loop = _get(summary, "loops", controller) or {}
    sent, saturated = ctrl_loop.get("commands_sent"), ctrl_loop.get("saturated_commands")
    row["nonfinite_ticks"] = ctrl_loop.get("undefined_model_ticks")
    row["saturated_fraction"] = saturated / sent if _finite(sent) and sent > 0 and _finite(saturated) else None
    row["host_too_loaded"] = _get(summary, "host_load", "too_loaded")
    row["status"] = _get(summary, "run", "status")
    return row


def classify(row, stability):
    """(stable, reason): "yes"/"no" and why, from the row's figures; "n/a" when the run did not complete
    (then the reason is the failure)."""
    if row.get("status") != "completed":
        return "n/a", f"run not completed: {row.get('status')}"
    reasons = []
    if (row.get("nonfinite_ticks") or 0) > 0:
        # The law's torque was NaN/Inf (a diverged prediction): no command, the plant stops.
        reasons.append(f"non-finite torques in {row['nonfinite_ticks']} controller ticks")
    if row.get("tracking_error"):
        reasons.append(f"no tracking figures: {row['tracking_error']}")
    else:
        reasons += [f"{key} is {row.get(key)}" for key in ("slave_rms_mm", "slave_lag_rms_mm", "slave_lag_max_mm")
                    if not _finite(row.get(key))]
    if reasons:
        loop_failed = row.get("nonfinite_ticks") or row.get("safe_stop_entries") or row.get("end_stop_hits")
        if row.get("tracking_error") and not loop_failed:
            return "n/a", "; ".join(reasons)  # nothing says the loop failed: the analysis did
        return "no", "; ".join(reasons + _counter_reasons(row))
    if row["slave_lag_max_mm"] > stability.max_lag_mm:
        reasons.append(f"lag error max {row['slave_lag_max_mm']:.3g} mm > {stability.max_lag_mm:g} mm")
    reasons += _counter_reasons(row)
    if _finite(row.get("saturated_fraction")) and row["saturated_fraction"] > stability.max_saturated_fraction:
        reasons.append(f"{100 * row['saturated_fraction']:.1f} % of the commands saturated "
                       f"(> {100 * stability.max_saturated_fraction:g} %)")
    if reasons:
        return "no", "; ".join(reasons)
    return "yes", (f"lag error max {row['slave_lag_max_mm']:.3g} mm <= {stability.max_lag_mm:g} mm, "
                   f"no end-stop hit, no safe stop, saturated {100 * (row.get('saturated_fraction') or 0):.1f} %")


def _counter_reasons(row):
    reasons = []
    if (row.get("end_stop_hits") or 0) > 0:
        reasons.append(f"end stops hit in {row['end_stop_hits']} steps")
    if (row.get("safe_stop_entries") or 0) > 0:
        reasons.append(f"plant safe stop entered {row['safe_stop_entries']} times")
    if row.get("fault"):
        reasons.append(f"plant fault {row['fault']}")
    elif row.get("final_mode") not in (None, "following"):
        reasons.append(f"plant ended in mode {row['final_mode']}")
    return reasons


def make_row(point, blocks, summary, stability, status=None, wall_s=None):
    """The table row of `point` (in `blocks`): from its summary.json dict, or, without one (a run that
    never started, a refused scenario), its `status`."""
    row = {c: None for c in COLUMNS}
    row.update(point.axes())
    row["id"] = point.id
    row["blocks"] = ";".join(blocks)
    if summary is not None:
        row.update(figures(summary))
    if status is not None and (summary is None or row.get("status") in (None, "completed")):
        row["status"] = status
    row["stable"], row["reason"] = classify(row, stability)
    row["wall_s"] = round(wall_s, 3) if wall_s is not None else None
    return {c: row.get(c) for c in COLUMNS}


def boundaries(rows, block_names):
    """Where each controller stops being stable, over the rows of the blocks that vary the delay
    (`block_names`) in lockstep: per controller `stable_up_to_s` (the largest delay d such that every
    point at a delay <= d is stable; None if the smallest already is not), `first_unstable_s` (the
    smallest delay of an unstable point; None if none), `stable_at_s` (every stable delay) and
    `points`. Points with jitter, loss or reliable QoS count only if the block varies them too: the
    boundary is read at the other axes' first value."""
    by_controller = {}
    for row in rows:
        if row["time"] != "lockstep" or not set(row["blocks"].split(";")) & set(block_names):
            continue
        by_controller.setdefault(row["controller"], []).append(row)
    result = {}
    for controller, items in by_controller.items():
        base = min((r["jitter_s"], r["loss"], r["qos"] != "best_effort") for r in items)
        items = sorted((r for r in items if (r["jitter_s"], r["loss"], r["qos"] != "best_effort") == base),
                       key=lambda r: r["delay_s"])
        judged = [r for r in items if r["stable"] in ("yes", "no")]
        up_to, first_unstable = None, None
        for r in judged:
            if r["stable"] == "no":
                first_unstable = r["delay_s"]
                break
            up_to = r["delay_s"]
        result[controller] = {"stable_up_to_s": up_to, "first_unstable_s": first_unstable,
                              "stable_at_s": [r["delay_s"] for r in judged if r["stable"] == "yes"],
                              "points": len(items), "failed_points": len(items) - len(judged)}
    return result


def _cell(value):
    if value is None:
        return ""
    if isinstance(value, bool):
        return "yes" if value else "no"
    if isinstance(value, float):
        return f"{value:.6g}"
    return str(value)


def write_csv(rows, path):
    with open(path, "w", newline="", encoding="utf-8") as f:
        writer = csv.writer(f)
        writer.writerow(COLUMNS)
        for row in rows:
            writer.writerow([_cell(row.get(c)) for c in COLUMNS])


def _json_safe(value):
    if isinstance(value, float) and not math.isfinite(value):
        return None
    if isinstance(value, dict):
        return {k: _json_safe(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_json_safe(v) for v in value]
    return value


def write_json(document, path):
    with open(path, "w", encoding="utf-8") as f:
        json.dump(_json_safe(document), f, indent=1, allow_nan=False)
        f.write("\n")
