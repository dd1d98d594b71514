"""Synthetic seed 003 run folders for the results page's tests (not a test module).

The plant that runs a parallel mechanism through its virtual chain is being built on main; until real runs
can be thinned into fixtures (fixtures/README.md), these are written here in the shape that plant writes:
summary.json with `mechanism.<plant>`, the plant's CSV in the `chain_plant` layout (its header from the
run-folder schema), the station's in `joint_station`, one loop.json per service. A few hundred rows each:

    seed003_3rrr_lemniscate      3RRR, lemniscate 6 x 3 cm in 10 s, projection on, assembled to the end
    seed003_delta4_zline         Delta-4, Z line from -0.30 m at 2 mm/s, projection on, fault at 22.38 s
    seed003_delta4_zline_drift   the same line, projection off, fault at `drift_fault_s` (default 22.381 s)

    runs = build_runs(root)                       # {scenario: run folder}
    build_run(root, "seed003_delta4_zline_fast")  # any other seed003_* (a Delta line unless it names 3rrr)
"""
import json
import math
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from teleop_results import schema  # noqa: E402

START_NS = 1798416000000000000  # 2026-12-28 00:00 UTC
CHAIN_PLANT_COLUMNS = [c["name"] + ("{j}" if c["repeat"] == "per_joint" else "")
                       for c in schema.SCHEMA["csv"]["chain_plant"]]
JOINT_STATION_COLUMNS = [c["name"] + ("{j}" if c["repeat"] == "per_joint" else "")
                         for c in schema.SCHEMA["csv"]["joint_station"]]
JOINTS = 3
FAULT_S = 22.38
Z_START_M, Z_SPEED_M_S = -0.30, 0.002


def header(columns):
    return [c.format(j=j) for c in columns for j in (range(JOINTS) if "{j}" in c else [None])]


def lemniscate(t, ref):
    w = 2 * math.pi * t / ref["period_s"]
    c = ref["center_m"]
    return (c[0] + ref["half_width_m"] * math.sin(w), c[1] + ref["half_height_m"] * math.sin(2 * w), c[2])


def _summary(scenario, robot, model, projection, ref, mechanism, run_id, rows, dt):
    return {
        "run": {"status": "completed", "run_id": run_id, "start_time_ns": START_NS,
                "end_time_ns": START_NS + round(rows * dt * 1e9)},
        "scenario": {"scenario": scenario, "description": f"synthetic {scenario} (results page test fixture)",
                     "robots": {robot: {"model": model, "constraint_projection": projection}},
                     "services": {"station": {"kind": "station", "robot": robot, "reference": ref},
                                  "plant": {"kind": "plant", "robot": robot}}},
        "mechanism": {"plant": mechanism},
    }


def build_run(root, scenario, projection=None, fault_s=FAULT_S, rows=None, stamp="20261228T000000", pid=None):
    """Writes the run folder `<scenario>-<stamp>-<pid>` under `root` and returns it. A scenario naming 3rrr is
    the lemniscate run (assembled to the end), any other a Delta Z line that faults at `fault_s` (None: no
    fault, the line ends above z*); projection defaults to off for a *_drift scenario, on otherwise."""
    three_rrr = "3rrr" in scenario
    projection = (not scenario.endswith("_drift")) if projection is None else projection
    pid = pid or 1000 + sum(map(ord, scenario)) % 9000
    run_id = f"{scenario}-{stamp}-{pid}"
    d = Path(root) / run_id
    d.mkdir(parents=True)
    if three_rrr:
        rows, dt, robot, model = rows or 300, 0.05, "planar", "three_rrr"
        ref = {"type": "lemniscate", "center_m": [0.0, 0.0, 0.0], "half_width_m": 0.03, "half_height_m": 0.015,
               "period_s": 10.0, "plane": "xy"}
        fault_s = None
    else:
        rows, dt, robot, model = rows or 300, 0.1, "delta", "delta4"
        ref = {"type": "line", "start_m": [0.0, 0.0, Z_START_M], "velocity_m_s": [0.0, 0.0, -Z_SPEED_M_S],
               "duration_s": rows * dt}
    drift_rate = 2e-10 if projection else 4e-7  # [m/s] the platform's drift off the chain
    csv, station = [",".join(header(CHAIN_PLANT_COLUMNS))], [",".join(header(JOINT_STATION_COLUMNS))]
    held, figures = None, {"err": [], "loop": [], "sing": []}
    last_assembled = None
    for k in range(rows):
        t = k * dt
        faulted = fault_s is not None and t > fault_s
        if faulted and held is None:
            held = prev
        if three_rrr:
            chain = lemniscate(t, ref)
            sing = 0.8 + 0.1 * math.cos(2 * math.pi * t / ref["period_s"])
        else:
            chain = (0.0, 0.0, Z_START_M - Z_SPEED_M_S * t)
            sing = 0.2 * math.sqrt(max(chain[2] - (-0.344819), 0.0) / 0.044819)
        e = drift_rate * t
        tip = (chain[0] + e, chain[1], chain[2])
        loop = 0.0 if k == 0 else (1e-13 if projection else 1e-9) * (1 + t)
        mode = 0
        if faulted:  # the plant holds its state from the fault on
            chain, tip, sing, e, loop = held
            mode = 2
        else:
            prev = (chain, tip, sing, e, loop)
            last_assembled = t
            figures["err"].append(e)
            figures["loop"].append(loop)
            figures["sing"].append((sing, t))
        q = [0.1 * j + 0.01 * t for j in range(JOINTS)]
        values = {"t_ns": START_NS + round(t * 1e9), "tick": k, "mode": mode, "cmd_seq": k, "cmd_state_seq": k,
                  "cmd_t_ns": START_NS + round(t * 1e9), "cmd_ref_t_ns": START_NS + round(t * 1e9),
                  "tip_x": tip[0], "tip_y": tip[1], "tip_z": tip[2], "tip_vx": 0.0, "tip_vy": 0.0, "tip_vz": 0.0,
                  "singularity_measure": sing, "chain_x": chain[0], "chain_y": chain[1], "chain_z": chain[2],
                  "platform_error_m": e, "loop_residual_m": loop}
        for j in range(JOINTS):
            values.update({f"q{j}": q[j], f"dq{j}": 0.01, f"tau{j}": 0.0})
        csv.append(",".join(f"{values[c]:.10g}" if isinstance(values[c], float) else str(values[c])
                            for c in header(CHAIN_PLANT_COLUMNS)))
        station.append(",".join([str(START_NS + round(t * 1e9)), str(k)] + [f"{v:.10g}" for v in q] +
                                ["0.01"] * JOINTS))
    (d / "plant.csv").write_text("\n".join(csv) + "\n")
    (d / "station.csv").write_text("\n".join(station) + "\n")
    for service, kind in (("plant", "plant"), ("station", "station")):
        (d / f"{service}.loop.json").write_text(json.dumps({"service": service, "kind": kind, "robot": robot}))
    err = figures["err"]
    sing_min, sing_at = min(figures["sing"])
    end = held[1] if held else tip
    mechanism = {
        "rows": rows, "assembled_rows": len(err),
        "platform_error_mm": {"rms": 1e3 * math.sqrt(sum(v * v for v in err) / len(err)), "max": 1e3 * max(err)},
        "chain_path_error_mm": {"rms": 0.03, "max": 0.05} if three_rrr else None,
        "loop_residual_max_m": max(figures["loop"]),
        "singularity_measure_min": sing_min, "singularity_measure_min_at_s": sing_at,
        "last_assembled_s": last_assembled,
        "platform_at_end_m": list(end),
        "fault": None if held is None else {"kind": "workspace_boundary", "time_s": fault_s, "q_rad": [0.1, 0.2, 0.3],
                                            "singularity_measure": 0.0099, "commands_ignored": 7600},
    }
    (d / "summary.json").write_text(json.dumps(_summary(scenario, robot, model, projection, ref, mechanism, run_id,
                                                        rows, dt), indent=2, sort_keys=True))
    return d


def build_runs(root, drift_fault_s=FAULT_S + 0.001):
    """The three seed 003 runs under `root`: {scenario: run folder}."""
    return {"seed003_3rrr_lemniscate": build_run(root, "seed003_3rrr_lemniscate"),
            "seed003_delta4_zline": build_run(root, "seed003_delta4_zline"),
            "seed003_delta4_zline_drift": build_run(root, "seed003_delta4_zline_drift", fault_s=drift_fault_s)}
