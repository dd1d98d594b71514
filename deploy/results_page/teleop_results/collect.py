"""Finding the newest completed run of each scenario and reading its files (format: docs/summary.md).

Column names come from the run-folder schema (schema.py), never from literals here.
"""
import bisect
import csv
import io
import json
import math
import re

from . import schema

RUN_ID = re.compile(r"^(?P<scenario>.+)-(?P<stamp>\d{8}T\d{6})-(?P<pid>\d+)$")
STATION = schema.Layout("station")
PLANT = schema.Layout("plant")
CONTROLLER = schema.Layout("controller")


# ----------------------------------------------------------------------------- finding runs

def scenario_names(runs_root, scenarios_dir, bases, prefix):
    """`bases` (always), then every other `prefix`* scenario file in `scenarios_dir` or run folder, sorted."""
    names = set(bases)
    if scenarios_dir is not None and scenarios_dir.is_dir():
        for f in scenarios_dir.glob(prefix + "*.yaml"):
            names.add(f.stem)
    if runs_root.is_dir():
        for d in runs_root.iterdir():
            m = RUN_ID.match(d.name)
            if m and m["scenario"].startswith(prefix):
                names.add(m["scenario"])
    return list(bases) + sorted(names - set(bases))

def newest_completed_run(runs_root, scenario):
    """(run folder, summary) of the newest completed run of `scenario`, or (None, None)."""
    candidates = []
    if runs_root.is_dir():
        for d in runs_root.iterdir():
            m = RUN_ID.match(d.name)
            # Exact scenario match: "seed002_exp2-" must not pick "seed002_exp2_literal-..." runs.
            if m and m["scenario"] == scenario and (d / "summary.json").is_file():
                candidates.append((m["stamp"], d.stat().st_mtime, d))
    for _, _, d in sorted(candidates, reverse=True):
        try:
            summary = json.loads((d / "summary.json").read_text())
        except (OSError, ValueError):
            continue
        if summary.get("run", {}).get("status") == "completed":
            return d, summary
    return None, None


def service_roles(run_dir, summary):
    """{service name: (kind, robot)} from summary.json's scenario, else from the loop.json files."""
    roles = {}
    services = (summary.get("scenario") or {}).get("services") or {}
    for name, cfg in services.items():
        if isinstance(cfg, dict) and "kind" in cfg:
            roles[name] = (cfg.get("kind"), cfg.get("robot"))
    if not roles:
        for f in run_dir.glob("*.loop.json"):
            try:
                j = json.loads(f.read_text())
                roles[j.get("service", f.name[: -len(".loop.json")])] = (j.get("kind"), j.get("robot"))
            except (OSError, ValueError):
                pass
    return roles


def first_of(roles, kind, robot=None):
    for name, (k, r) in roles.items():
        if k == kind and (robot is None or r == robot):
            return name, r
    return None, None


# ----------------------------------------------------------------------------- run data

# ----------------------------------------------------------------------------- run data

def read_columns(path, names, layout):
    """Columns `names` of a CSV as lists: the schema's integer columns of `layout` as int, others as
    float; unparsable cells as 0 / NaN. Rows whose field count differs from the header's are skipped,
    and so is a last line without its newline (cut by a killed service: its last cell may be short)."""
    integer = {n for n in names if layout.is_integer(n)}
    with open(path, newline="") as f:
        text = f.read()
    if not text.endswith("\n"):
        text = text[: text.rfind("\n") + 1]
    reader = csv.reader(io.StringIO(text))
    header = next(reader, None)
    if header is None:
        raise ValueError(f"{path}: no complete header row")
    index = {h: i for i, h in enumerate(header)}
    missing = [n for n in names if n not in index]
    if missing:
        raise ValueError(f"{path}: no column {', '.join(missing)}")
    cols = {n: [] for n in names}
    for row in reader:
        if len(row) != len(header):
            continue
        for n in names:
            cell = row[index[n]]
            try:
                cols[n].append(int(cell) if n in integer else float(cell))
            except ValueError:
                cols[n].append(0 if n in integer else math.nan)
    return cols


def controller_reference(cols):
    """The controller's reference as (sorted source stamps [ns], points): rows with ref_t_ns > 0,
    de-duplicated by ref_seq, equal stamps collapsed (as the C++ analysis does)."""
    c = CONTROLLER
    seen, pts = set(), []
    for i, t in enumerate(cols[c.ref_t_ns]):
        p = tuple(cols[name][i] for name in c.ref_xyz)
        if t <= 0 or not all(math.isfinite(v) for v in p) or cols[c.ref_seq][i] in seen:
            continue
        seen.add(cols[c.ref_seq][i])
        pts.append((t, p))
    pts.sort(key=lambda tp: tp[0])
    ts, ps = [], []
    for t, p in pts:
        if ts and ts[-1] == t:
            continue
        ts.append(t)
        ps.append(p)
    return ts, ps


def interpolate(ts, ps, t):
    if not ts or t < ts[0] or t > ts[-1]:
        return None
    k = bisect.bisect_left(ts, t)
    if ts[k] == t:
        return ps[k]
    a = (t - ts[k - 1]) / (ts[k] - ts[k - 1])
    return tuple((1 - a) * u + a * v for u, v in zip(ps[k - 1], ps[k]))


def dist_mm(p, q):
    return 1e3 * math.sqrt(sum((u - v) ** 2 for u, v in zip(p, q)))


def centre_of(points, times_s, settle_s):
    """Centre of the bounding box of the reference after settle_s (of all of it if nothing is later):
    the circle's centre, also for a run that is not a whole number of turns (unlike the mean)."""
    good = [p for p, t in zip(points, times_s) if t >= settle_s and all(math.isfinite(v) for v in p)]
    good = good or [p for p in points if all(math.isfinite(v) for v in p)]
    if not good:
        return (0.0, 0.0, 0.0)
    return tuple((min(p[i] for p in good) + max(p[i] for p in good)) / 2 for i in range(3))



def _vec(cols, names, i):
    return tuple(cols[n][i] for n in names)


def plot_data(run_dir, summary):
    """Trajectories [mm] in the circle's plane and error series [(s, mm)] of one seed 002 run:
    {"plane", "traj": {label: [(a, b)]}, "error": {label: [(t, e)]}, "notes", "master", "slave", "settle_s"}."""
    roles = service_roles(run_dir, summary)
    start_ns = summary["run"]["start_time_ns"]
    station, master = first_of(roles, "station")
    plant, slave = first_of(roles, "plant")
    controller, _ = first_of(roles, "controller", slave)
    plane = "xz"
    if station:
        ref_cfg = ((summary.get("scenario") or {}).get("services") or {}).get(station, {}).get("reference") or {}
        plane = ref_cfg.get("plane", "xz") if isinstance(ref_cfg, dict) else "xz"
    ia, ib = "xyz".index(plane[0]), "xyz".index(plane[1])

    data = {"plane": plane, "traj": {}, "error": {}, "notes": [], "master": master, "slave": slave,
            "settle_s": summary.get("tracking", {}).get(master or slave or "", {}).get("settle_s", 3.0)}
    if station:
        s = STATION
        try:
            c = read_columns(run_dir / f"{station}.csv", [s.t_ns, *s.ref_xyz, *s.tip_xyz], s)
            refs = [_vec(c, s.ref_xyz, i) for i in range(len(c[s.t_ns]))]
            tips = [_vec(c, s.tip_xyz, i) for i in range(len(c[s.t_ns]))]
            centre = centre_of(refs, [(t - start_ns) * 1e-9 for t in c[s.t_ns]], data["settle_s"])
            rel = lambda p: (1e3 * (p[ia] - centre[ia]), 1e3 * (p[ib] - centre[ib]))
            data["traj"]["reference"] = [rel(p) for p in refs]
            data["traj"][f"{master} tip"] = [rel(p) for p in tips]
            data["error"][f"{master} |tip - ref|"] = [
                ((t - start_ns) * 1e-9, dist_mm(p, r)) for t, p, r in zip(c[s.t_ns], tips, refs)]
        except (OSError, ValueError, StopIteration) as e:
            data["notes"].append(f"station: {e}")
    if plant and controller:
        k, p_ = CONTROLLER, PLANT
        try:
            cc = read_columns(run_dir / f"{controller}.csv", [k.ref_seq, k.ref_t_ns, *k.ref_xyz], k)
            ts, ps = controller_reference(cc)
            pc = read_columns(run_dir / f"{plant}.csv", [p_.t_ns, *p_.tip_xyz], p_)
            tips = [_vec(pc, p_.tip_xyz, i) for i in range(len(pc[p_.t_ns]))]
            centre = centre_of(ps, [(t - start_ns) * 1e-9 for t in ts], data["settle_s"])
            rel = lambda p: (1e3 * (p[ia] - centre[ia]), 1e3 * (p[ib] - centre[ib]))
            data["traj"][f"{slave} tip"] = [rel(p) for p in tips]
            if "reference" not in data["traj"]:
                data["traj"]["reference"] = [rel(p) for p in ps]
            shift_s = summary.get("tracking", {}).get(slave, {}).get("lag_shift_s") or 0.0
            shift_ns = round(shift_s * 1e9)
            raw, lag = [], []
            for t, p in zip(pc[p_.t_ns], tips):
                r = interpolate(ts, ps, t)
                if r is not None:
                    raw.append(((t - start_ns) * 1e-9, dist_mm(p, r)))
                if shift_ns:
                    r = interpolate(ts, ps, t - shift_ns)
                    if r is not None:
                        lag.append(((t - start_ns) * 1e-9, dist_mm(p, r)))
            data["error"][f"{slave} |tip - ref|"] = raw
            if shift_ns:
                data["error"][f"{slave} lag, ref shifted {shift_s * 1e3:.0f} ms"] = lag
        except (OSError, ValueError, StopIteration) as e:
            data["notes"].append(f"plant/controller: {e}")
    return data

def step_setup(run_dir, summary):
    """(robot, step response) of a seed 000 run: summary.json's `step_response` entry of robot `spm` (else
    its first robot), or, for a run without one, the step rebuilt from the scenario (the first joint-space
    station's reference, the plant and controller of its robot) with `from_scenario` set and no figures."""
    responses = summary.get("step_response") or {}
    if isinstance(responses, dict) and responses:
        robot = "spm" if "spm" in responses else next(iter(responses))
        if isinstance(responses[robot], dict):
            return robot, responses[robot]
    scenario = summary.get("scenario") or {}
    services = scenario.get("services") or {}
    roles = service_roles(run_dir, summary)
    for name, cfg in services.items():
        ref = cfg.get("reference") if isinstance(cfg, dict) else None
        if cfg.get("kind") != "station" or not isinstance(ref, dict) or ref.get("space") != "joint" \
                or not isinstance(ref.get("target"), list):
            continue
        robot = cfg.get("robot")
        initial = ((scenario.get("robots") or {}).get(robot) or {}).get("initial_q")
        start = ref.get("start") or initial or [0.0] * len(ref["target"])
        return robot, {"plant_service": first_of(roles, "plant", robot)[0], "station_service": name,
                       "controller_service": first_of(roles, "controller", robot)[0],
                       "step_time_s": ref.get("time_s", 0.0) or 0.0, "start_rad": start, "target_rad": ref["target"],
                       "band": 0.05, "design": None, "fault": None, "from_scenario": True}
    raise ValueError("no step_response in summary.json and no joint-space station in the scenario")




def step_plot_data(run_dir, summary, sr):
    """Per joint [(time since the step [s], q_i - start_i [rad])] from the plant's CSV, from
    min(step time, 0.5 s) before the step on; non-finite samples dropped."""
    start, target = sr.get("start_rad") or [], sr.get("target_rad") or []
    if not target or len(start) != len(target):
        raise ValueError("step_response: no start_rad/target_rad of the same size")
    plant = sr.get("plant_service") or first_of(service_roles(run_dir, summary), "plant")[0]
    if not plant:
        raise ValueError("no plant service")
    n, p = len(target), PLANT
    q = [p.joint(p.q, i) for i in range(n)]
    cols = read_columns(run_dir / f"{plant}.csv", [p.t_ns] + q, p)
    step_ns = summary["run"]["start_time_ns"] + round(float(sr.get("step_time_s") or 0.0) * 1e9)
    pre_s = min(float(sr.get("step_time_s") or 0.0), 0.5)
    series = [[] for _ in range(n)]
    for k, t_ns in enumerate(cols[p.t_ns]):
        t = (t_ns - step_ns) * 1e-9
        if t < -pre_s:
            continue
        for i in range(n):
            y = cols[q[i]][k] - start[i]
            if math.isfinite(y):
                series[i].append((t, y))
    if not any(series):
        raise ValueError(f"{plant}.csv: no sample after {-pre_s:g} s before the step")
    return {"plant": plant, "series": series, "pre_s": pre_s,
            "steps": [b - a for a, b in zip(start, target)]}
