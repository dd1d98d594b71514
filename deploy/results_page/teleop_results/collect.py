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

def _run_scenarios(runs_root, prefix):
    """The scenario names of the run folders in `runs_root` that start with `prefix`."""
    if not runs_root.is_dir():
        return set()
    return {m["scenario"] for m in (RUN_ID.match(d.name) for d in runs_root.iterdir())
            if m and m["scenario"].startswith(prefix)}


def scenario_names(runs_root, scenarios_dir, bases, prefix):
    """`bases` (always), then every other `prefix`* scenario file in `scenarios_dir` or run folder, sorted."""
    names = set(bases) | _run_scenarios(runs_root, prefix)
    if scenarios_dir is not None and scenarios_dir.is_dir():
        names |= {f.stem for f in scenarios_dir.glob(prefix + "*.yaml")}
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


# ----------------------------------------------------------------------------- bilateral runs

OPERATOR_STATION = schema.Layout("operator_station")
CONTACT_PLANT = schema.Layout("contact_plant")


def xyz(layout, prefix):
    """The three columns `prefix`x, `prefix`y, `prefix`z of `layout` (hand_f -> hand_fx, hand_fy, hand_fz)."""
    return tuple(getattr(layout, prefix + axis) for axis in "xyz")


SCENARIO_KEY = re.compile(r"^scenario:\s*[\"']?(?P<name>[A-Za-z0-9_.-]+)[\"']?\s*(#.*)?$", re.M)


def scenario_file_names(scenarios_dir):
    """{scenario name: file} of the scenario files in `scenarios_dir` (their top-level `scenario:` key;
    a run folder is named after it, not after the file: pf_wall.yaml runs as bilateral_pf_wall-...)."""
    names = {}
    if scenarios_dir is not None and scenarios_dir.is_dir():
        for f in sorted(scenarios_dir.glob("*.yaml")):
            try:
                m = SCENARIO_KEY.search(f.read_text())
            except OSError:
                continue
            if m:
                names.setdefault(m["name"], f)
    return names


def bilateral_scenario_names(runs_root, scenarios_dir, bases, prefix="bilateral_"):
    """`bases` (always), then every other scenario of the files in `scenarios_dir` (deploy/scenarios/bilateral)
    and every `prefix`* run folder, sorted."""
    names = set(bases) | set(scenario_file_names(scenarios_dir)) | _run_scenarios(runs_root, prefix)
    return list(bases) + sorted(names - set(bases))


def bilateral_pairs(summary):
    """[(station, controller, plant)] service names of each station with a `feedback` (the analyser's pairs):
    the controller that follows the station's tip (its reference topic is the station's measured_cp) and
    the plant of that controller's robot; None where there is none."""
    services = (summary.get("scenario") or {}).get("services") or {}
    pairs = []
    for name, cfg in services.items():
        if not isinstance(cfg, dict) or cfg.get("kind") != "station" or not isinstance(cfg.get("feedback"), dict):
            continue
        topic = cfg.get("measured_cp_topic") or f"{cfg.get('robot')}/measured_cp"
        controller = next((n for n, c in services.items() if isinstance(c, dict) and c.get("kind") == "controller"
                           and ((c.get("reference") or {}).get("topic") == topic)), None)
        robot = services[controller].get("robot") if controller else None
        plant = next((n for n, c in services.items() if isinstance(c, dict) and c.get("kind") == "plant"
                      and c.get("robot") == robot), None) if robot else None
        pairs.append((name, controller, plant))
    return pairs


def loop_json(run_dir, summary, service):
    """The loop.json of `service`: summary.json's `loops` copy, else the file."""
    loops = summary.get("loops") or {}
    if isinstance(loops.get(service), dict):
        return loops[service]
    try:
        return json.loads((run_dir / f"{service}.loop.json").read_text())
    except (OSError, ValueError):
        return {}


def _offset_from_plant(summary, slave, plant_cols):
    """The controller's `offset_m: home`, FK(slave's initial_q), as common/config's resolve_feedback makes it,
    without the robot models here: the plant's first row is tick 0, whose q is the initial posture and
    whose tip_x..z is FK of it. (offset, note): if that row is not the initial posture (the CSV does not
    start at tick 0, or q differs from initial_q), the offset is taken from the first rows instead: the
    slave's tip at t = 0 minus scale * the master's tip at t = 0 (None here; the caller does that) and the
    note says so."""
    p = CONTACT_PLANT
    robot = ((summary.get("scenario") or {}).get("robots") or {}).get(slave) or {}
    rows = len(plant_cols[p.t_ns])
    n = sum(1 for name in plant_cols if name.rstrip("0123456789") == p.q and name != p.q)
    q0 = [plant_cols[p.joint(p.q, j)][0] for j in range(n)] if rows else []
    initial = robot.get("initial_q") or [0.0] * len(q0)
    if rows and plant_cols[p.tick][0] == 0 and len(initial) == len(q0) and \
            all(abs(a - b) <= 1e-9 for a, b in zip(q0, initial)):
        return tuple(plant_cols[name][0] for name in p.tip_xyz), None
    return None, "offset from the first rows (slave tip - scale x master tip at t = 0): the plant's first row is not its initial posture"


def bilateral_plot_data(run_dir, summary, station, controller, plant):
    """The series of one bilateral pair's figure, against the time since the run start [s]:
    {"t_station", "t_plant", "master_z_mm" (mapped into the slave's frame), "slave_z_mm", "intended_z_mm"
    (the operator's intended point, mapped), "wall" ({"z_mm", "normal", "point_m", "k"} or None),
    "env_fn", "hand_fn", "fb_fn" (force components along the wall's normal [N]), "contact" ([(t0, t1)] while
    env_penetration_m > 0), "fb_energy", "po_energy" (None without TDPA), "console" ({name: series} or None),
    "scale", "offset", "notes", "bilateral" (the summary's figures), "settle_s", "law", "passivity"}."""
    s, p = OPERATOR_STATION, CONTACT_PLANT
    services = (summary.get("scenario") or {}).get("services") or {}
    st_cfg = services.get(station) or {}
    ctrl_cfg = services.get(controller) or {}
    fb_cfg = st_cfg.get("feedback") or {}
    start_ns = summary["run"]["start_time_ns"]
    notes = []
    if not plant:
        raise ValueError(f"no plant of the controller that follows {station}")
    sc = read_columns(run_dir / f"{station}.csv",
                      [s.t_ns, *s.ref_xyz, *s.tip_xyz, *xyz(s, "hand_f"), *xyz(s, "fb_f"), s.fb_energy_j, s.operator_present,
                       s.clutch, s.fb_gain, s.po_energy_j], s)
    with open(run_dir / f"{plant}.csv") as f:
        header = f.readline().strip().split(",")
    joints = [h for h in header if h.rstrip("0123456789") == p.q and h != p.q]
    plant_names = [p.t_ns, p.tick, *joints, *p.tip_xyz]
    has_env = p.env_fx in header
    if has_env:
        plant_names += [*xyz(p, "env_f"), p.env_penetration_m]
    else:
        notes.append(f"{plant}.csv has no environment columns (no environment)")
    pc = read_columns(run_dir / f"{plant}.csv", plant_names, p)

    # The mapping target = offset + scale * x_m of the controller's reference (fb.scale, fb.offset_m of the
    # analyser, which common/config's resolve_feedback copies from the controller).
    ref = ctrl_cfg.get("reference") or {}
    scale = float(ref.get("scale", 1.0))
    offset = ref.get("offset_m", [0.0, 0.0, 0.0])
    if offset == "home":
        slave = ctrl_cfg.get("robot")
        offset, note = _offset_from_plant(summary, slave, pc)
        if offset is None:
            notes.append(note)
            m0 = [sc[n][0] for n in s.tip_xyz]
            offset = tuple(pc[n][0] - scale * m for n, m in zip(p.tip_xyz, m0))
    offset = tuple(float(v) for v in offset)

    t_st = [(t - start_ns) * 1e-9 for t in sc[s.t_ns]]
    t_pl = [(t - start_ns) * 1e-9 for t in pc[p.t_ns]]
    mapped = lambda name, axis: [1e3 * (offset[axis] + scale * v) for v in sc[name]]

    env = loop_json(run_dir, summary, plant).get("environment")
    wall = None
    normal = (0.0, 0.0, -1.0)
    if isinstance(env, dict) and isinstance(env.get("normal"), list) and isinstance(env.get("point_m"), list):
        normal = tuple(float(v) for v in env["normal"])
        wall = {"point_m": env["point_m"], "normal": normal, "k": env.get("stiffness_n_per_m"),
                "z_mm": 1e3 * float(env["point_m"][2]) if abs(normal[2]) > 0.999 else None}
        if wall["z_mm"] is None:
            notes.append("the wall's normal is not along z: its surface is not drawn in (a)")
    elif isinstance(env, dict):
        notes.append(f"environment {env.get('type', '?')}: no wall")
    dot = lambda cols, names: [sum(cols[n][i] * normal[k] for k, n in enumerate(names)) for i in range(len(cols[names[0]]))]

    contact = []
    if has_env:
        start = None
        for t, d in zip(t_pl, pc[p.env_penetration_m]):
            if d > 0 and start is None:
                start = t
            elif not d > 0 and start is not None:
                contact.append((start, t))
                start = None
        if start is not None:
            contact.append((start, t_pl[-1]))

    passivity = fb_cfg.get("passivity", "none")
    po = sc[s.po_energy_j] if passivity == "tdpa" or any(v != 0 for v in sc[s.po_energy_j]) else None
    console = None
    if isinstance(st_cfg.get("console"), dict) or any(v != 1 for v in sc[s.operator_present]) or \
            any(v != 0 for v in sc[s.clutch]) or any(v != 1 for v in sc[s.fb_gain]):
        console = {"operator_present": sc[s.operator_present], "clutch": sc[s.clutch], "fb_gain": sc[s.fb_gain]}
        reindex = (loop_json(run_dir, summary, controller).get("console") or {}).get("clutch_reindexes")
        if reindex:
            notes.append(f"the controller re-indexed its offset at {reindex} clutch release(s) "
                         "(loop.json console.clutch_offset_m); the mapping in (a), like the analyser's, leaves that out")
    b = (summary.get("bilateral") or {}).get(station) or {}
    return {
        "station": station, "plant": plant, "t_station": t_st, "t_plant": t_pl,
        "master_z_mm": mapped(s.tip_z, 2), "intended_z_mm": mapped(s.ref_z, 2),
        "slave_z_mm": [1e3 * v for v in pc[p.tip_z]], "wall": wall,
        "env_fn": dot(pc, xyz(p, "env_f")) if has_env else None,
        "hand_fn": [-v for v in dot(sc, xyz(s, "hand_f"))], "fb_fn": dot(sc, xyz(s, "fb_f")),
        "contact": contact, "fb_energy": sc[s.fb_energy_j], "po_energy": po, "console": console,
        "scale": scale, "offset": offset, "notes": notes, "bilateral": b,
        "settle_s": (summary.get("scenario") or {}).get("analysis", {}).get("settle_s", 3.0),
        "law": b.get("law") or (fb_cfg.get("law")), "passivity": passivity}


# ----------------------------------------------------------------------------- seed 003 runs (parallel mechanisms)

CHAIN_PLANT = schema.Layout("chain_plant")
FAULT_MODE = 2  # the plant's `mode` column: 2 = fault (the plant holds its state from then on)


def mechanism_setup(run_dir, summary):
    """What a seed 003 run's row and figure need: {"plant", "robot", "model", "projection" (True, False or
    None), "reference" (the reference of the station of that robot, {} without one), "mechanism" (summary.json
    `mechanism.<plant>`, None without one)}. The plant is the first one with a `mechanism` entry, else the first
    plant of a robot with a `model`, else the first plant."""
    scenario = summary.get("scenario") or {}
    services = scenario.get("services") or {}
    robots = scenario.get("robots") or {}
    roles = service_roles(run_dir, summary)
    mechanisms = summary.get("mechanism") if isinstance(summary.get("mechanism"), dict) else {}
    plants = [n for n, (kind, _) in roles.items() if kind == "plant"]
    plant = next((n for n in mechanisms if isinstance(mechanisms[n], dict)), None) or \
        next((n for n in plants if ((robots.get(roles[n][1]) or {}).get("model"))), None) or \
        (plants[0] if plants else None)
    if not plant:
        raise ValueError("no plant service")
    robot = roles.get(plant, (None, None))[1]
    robot_cfg = robots.get(robot) if isinstance(robots.get(robot), dict) else {}
    station = next((n for n, c in services.items() if isinstance(c, dict) and c.get("kind") == "station"
                    and c.get("robot") == robot), None) or first_of(roles, "station")[0]
    ref = (services.get(station) or {}).get("reference") if station else None
    projection = robot_cfg.get("constraint_projection")
    return {"plant": plant, "robot": robot, "model": robot_cfg.get("model"),
            "projection": projection if isinstance(projection, bool) else None,
            "reference": ref if isinstance(ref, dict) else {},
            "mechanism": mechanisms.get(plant) if isinstance(mechanisms.get(plant), dict) else None}


def mechanism_plot_data(run_dir, summary, setup):
    """The series of a seed 003 figure from the plant's CSV (layout chain_plant), against the time since the run
    start [s], the rows after the fault dropped (from the first `mode` = fault row on, and after the summary's
    fault time): {"t", "tip" [(x, y, z)], "chain" [(x, y, z)], "singularity", "platform_error", "loop_residual"
    (lists, m and 1), "fault" (summary.json's, or None), "model", "plant", "dropped" (rows left out)}."""
    p = CHAIN_PLANT
    plant = setup["plant"]
    cols = read_columns(run_dir / f"{plant}.csv",
                        [p.t_ns, p.mode, *p.tip_xyz, *p.chain_xyz, p.singularity_measure, p.platform_error_m,
                         p.loop_residual_m], p)
    start_ns = summary["run"]["start_time_ns"]
    fault = (setup.get("mechanism") or {}).get("fault")
    fault = fault if isinstance(fault, dict) else None
    fault_t = fault.get("time_s") if fault else None
    fault_t = float(fault_t) if isinstance(fault_t, (int, float)) else None
    t = [(v - start_ns) * 1e-9 for v in cols[p.t_ns]]
    keep = 0
    for keep, (ti, mode) in enumerate(zip(t, cols[p.mode])):
        if mode == FAULT_MODE or (fault_t is not None and ti > fault_t + 1e-9):
            break
    else:
        keep = len(t)
    if not keep:
        raise ValueError(f"{plant}.csv: no row before the fault")
    rows = lambda names: list(zip(*(cols[n][:keep] for n in names)))
    return {"t": t[:keep], "tip": rows(p.tip_xyz), "chain": rows(p.chain_xyz),
            "singularity": cols[p.singularity_measure][:keep], "platform_error": cols[p.platform_error_m][:keep],
            "loop_residual": cols[p.loop_residual_m][:keep], "fault": fault, "model": setup.get("model"),
            "plant": plant, "dropped": len(t) - keep}
