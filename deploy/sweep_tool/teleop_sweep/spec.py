"""The sweep file (docs/sweeps.md): loading, validation and the expansion into points.

Every error is a SweepError whose message starts with `<file>:<line>: <field>:` and says what was
expected and what was found, e.g.
`deploy/sweeps/delay.yaml:14: blocks[0].axes.delay_s.step: must be a number > 0 [s] (got '0')`.
"""
import hashlib
import itertools
import math
from dataclasses import dataclass, field
from pathlib import Path

import yaml

CONTROLLERS = ("pd_g", "incremental_rectangle", "incremental_trapezoid", "forward_integration",
               "forward_amortized")
"""`pd_g`: the base scenario's PD+G without the predictor; the others: PD+G on the Krstic predictor in
that mode (docs/predictor.md)."""

QOS = ("best_effort", "reliable")
JITTER_TYPES = ("uniform", "normal")
TIME_MODES = ("lockstep", "realtime")
AXES = ("controller", "delay_s", "jitter_s", "loss", "qos")
AXIS_DEFAULTS = {"controller": ["forward_amortized"], "delay_s": [0.0], "jitter_s": [0.0], "loss": [0.0],
                 "qos": ["best_effort"]}
MAX_DELAY_S = 10.0  # the predictor's max_horizon_s bound (docs/scenario.md)
MAX_POINTS = 5000


class SweepError(ValueError):
    """A sweep file that cannot be run; the message names the file, line and field."""


class _Map(dict):
    """A YAML mapping that remembers its line and each key's line (1-based)."""
    line = 0
    key_lines = None


class _Seq(list):
    line = 0


class _Loader(yaml.SafeLoader):
    pass


def _construct_map(loader, node):
    loader.flatten_mapping(node)
    result = _Map()
    result.line = node.start_mark.line + 1
    result.key_lines = {}
    for key_node, value_node in node.value:
        key = loader.construct_object(key_node, deep=True)
        if key in result:
            raise SweepError(f"{loader.name}:{key_node.start_mark.line + 1}: duplicate key '{key}'")
        result[key] = loader.construct_object(value_node, deep=True)
        result.key_lines[key] = key_node.start_mark.line + 1
    return result


def _construct_seq(loader, node):
    result = _Seq(loader.construct_object(child, deep=True) for child in node.value)
    result.line = node.start_mark.line + 1
    return result


_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, _construct_map)
_Loader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_SEQUENCE_TAG, _construct_seq)


@dataclass(frozen=True)
class Point:
    """One run of the sweep: the axes' values, its time mode and the blocks it belongs to."""
    controller: str
    delay_s: float
    jitter_s: float
    jitter_type: str
    loss: float
    qos: str
    time: str  # lockstep or realtime
    hosts: int = 0  # realtime spot checks: namespace hosts it runs over (0: the launcher's host only)

    @property
    def id(self):
        """A name from the values (the point's folder); the same point in two blocks runs once."""
        jitter = f"j{_num(self.jitter_s * 1e3)}ms{self.jitter_type[0]}" if self.jitter_s > 0 else "j0"
        where = f"-{self.hosts}hosts" if self.hosts else ""
        return (f"{self.controller}-d{_num(self.delay_s * 1e3)}ms-{jitter}-l{_num(self.loss)}-{self.qos}"
                f"-{self.time}{where}")

    @property
    def scenario_name(self):
        """A scenario name short enough for a run id (docs/summary.md: at most 63 characters)."""
        return "sweep_" + hashlib.sha1(self.id.encode()).hexdigest()[:12]

    def axes(self):
        return {"controller": self.controller, "delay_s": self.delay_s, "jitter_s": self.jitter_s,
                "jitter_type": self.jitter_type, "loss": self.loss, "qos": self.qos, "time": self.time,
                "hosts": self.hosts}


def _num(x):
    return f"{x:.6g}"


@dataclass
class Block:
    name: str
    time: str
    axes: dict  # axis -> list of values
    jitter_type: str
    line: int = 0
    extra_points: list = field(default_factory=list)  # spot checks: the points listed one by one

    def varies(self, axis):
        return len(self.axes[axis]) > 1


@dataclass
class Stability:
    """Thresholds of the stability classification (docs/sweeps.md, "Stable")."""
    max_lag_mm: float = 20.0
    max_saturated_fraction: float = 0.05


@dataclass
class Sweep:
    path: Path
    name: str
    description: str
    base: Path
    duration_s: object  # None: the base scenario's
    settle_s: object
    parallel: int
    stability: Stability
    blocks: list
    spot_checks: object  # None or a Block with time realtime over `spot_hosts` hosts
    spot_hosts: int = 2
    quick: bool = False
    points: list = field(default_factory=list)  # expanded: [(Point, [block names])]


class _Checker:
    """Field access with errors that say where: `file:line: field: problem (got 'value')`."""

    def __init__(self, path):
        self.path = path

    def fail(self, where, name, problem, value=None, line=None):
        line = line or getattr(where, "line", 0)
        got = "" if value is None else f" (got '{value}')"
        raise SweepError(f"{self.path}:{line}: {name}: {problem}{got}")

    def line_of(self, mapping, key):
        lines = getattr(mapping, "key_lines", None) or {}
        return lines.get(key, getattr(mapping, "line", 0))

    def mapping(self, value, name, line):
        if not isinstance(value, dict):
            self.fail(None, name, "must be a mapping", _short(value), line)
        return value

    def only_keys(self, mapping, name, known):
        for key in mapping:
            if key not in known:
                self.fail(None, f"{name}.{key}" if name else str(key),
                          f"unknown key (known: {', '.join(known)})", line=self.line_of(mapping, key))

    def number(self, mapping, key, name, low, high, unit="", low_open=False):
        value = mapping[key]
        line = self.line_of(mapping, key)
        bounds = f"in ({low}, {high}]" if low_open else f"in [{low}, {high}]"
        problem = f"must be a number {bounds}" + (f" [{unit}]" if unit else "")
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            self.fail(None, name, problem, _short(value), line)
        if value < low or value > high or (low_open and value == low):
            self.fail(None, name, problem, value, line)
        return float(value)

    def choice(self, value, name, choices, line):
        if not isinstance(value, str) or value not in choices:
            self.fail(None, name, f"must be one of {', '.join(choices)}", _short(value), line)
        return value


def _short(value):
    text = str(value)
    return text if len(text) <= 60 else text[:57] + "..."


AXIS_LIMITS = {"delay_s": (0.0, MAX_DELAY_S, "s"), "jitter_s": (0.0, 1.0, "s"), "loss": (0.0, 1.0, "")}


def _axis_values(check, axes, axis, name):
    """The values of one axis: a scalar, a list, or (numeric axes) a range {from, to, step}."""
    raw = axes[axis]
    line = check.line_of(axes, axis)
    if axis in ("controller", "qos"):
        choices = CONTROLLERS if axis == "controller" else QOS
        items = raw if isinstance(raw, list) else [raw]
        if not items:
            check.fail(None, name, "must not be empty", line=line)
        return [check.choice(v, f"{name}[{i}]" if isinstance(raw, list) else name, choices,
                             getattr(raw, "line", line)) for i, v in enumerate(items)]
    low, high, unit = AXIS_LIMITS[axis]
    if isinstance(raw, dict):
        check.only_keys(raw, name, ("from", "to", "step"))
        for key in ("from", "to", "step"):
            if key not in raw:
                check.fail(None, f"{name}.{key}", "required in a range", line=raw.line)
        start = check.number(raw, "from", f"{name}.from", low, high, unit)
        stop = check.number(raw, "to", f"{name}.to", low, high, unit)
        step = check.number(raw, "step", f"{name}.step", 0, high, unit, low_open=True)
        if stop < start:
            check.fail(None, f"{name}.to", f"must be >= from ({start})", stop, check.line_of(raw, "to"))
        count = (stop - start) / step
        if abs(count - round(count)) > 1e-6:
            check.fail(None, f"{name}.step", f"must divide to - from ({stop - start:g}) into whole steps",
                       step, check.line_of(raw, "step"))
        return [round(start + i * step, 9) for i in range(int(round(count)) + 1)]
    items = raw if isinstance(raw, list) else [raw]
    if not items:
        check.fail(None, name, "must not be empty", line=line)
    holder = _Map({i: v for i, v in enumerate(items)})
    holder.line = getattr(raw, "line", line)
    values = [check.number(holder, i, f"{name}[{i}]" if isinstance(raw, list) else name, low, high, unit)
              for i in range(len(items))]
    if len(set(values)) != len(values):
        check.fail(None, name, "has a value twice", _short(raw), line)
    return values


def _block(check, raw, name, default_time):
    check.mapping(raw, name, getattr(raw, "line", 0))
    check.only_keys(raw, name, ("name", "time", "axes", "jitter_type") if name != "spot_checks"
                    else ("hosts", "axes", "jitter_type", "points"))
    block_name = raw.get("name", name.replace("[", "").replace("]", ""))  # blocks[2] -> blocks2
    if not isinstance(block_name, str) or not block_name.replace("_", "").isalnum():
        check.fail(None, f"{name}.name", "must be a name of letters, digits and _", _short(block_name),
                   check.line_of(raw, "name"))
    time = check.choice(raw.get("time", default_time), f"{name}.time", TIME_MODES, check.line_of(raw, "time"))
    jitter_type = check.choice(raw.get("jitter_type", "normal"), f"{name}.jitter_type", JITTER_TYPES,
                               check.line_of(raw, "jitter_type"))
    axes = {}
    if "axes" in raw:
        given = check.mapping(raw["axes"], f"{name}.axes", check.line_of(raw, "axes"))
        check.only_keys(given, f"{name}.axes", AXES)
        for axis in AXES:
            if axis in given:
                axes[axis] = _axis_values(check, given, axis, f"{name}.axes.{axis}")
    for axis in AXES:
        axes.setdefault(axis, list(AXIS_DEFAULTS[axis]))
    return Block(block_name, time, axes, jitter_type, getattr(raw, "line", 0))


def _expand(block, hosts=0):
    for controller, delay, jitter, loss, qos in itertools.product(*(block.axes[a] for a in AXES)):
        yield Point(controller, delay, jitter, block.jitter_type if jitter > 0 else "none", loss, qos,
                    block.time, hosts)


def expand(sweep):
    """Every point of the sweep, in file order, each once: [(Point, [names of the blocks it is in])].
    Each spot check also gets its lockstep twin (the same point in lockstep on one host), so the
    real-time figures can be read against it."""
    order, blocks_of = [], {}

    def add(point, block_name):
        if point not in blocks_of:
            order.append(point)
            blocks_of[point] = []
        if block_name not in blocks_of[point]:
            blocks_of[point].append(block_name)

    for block in sweep.blocks:
        for point in _expand(block):
            add(point, block.name)
    if sweep.spot_checks is not None:
        spots = list(_expand(sweep.spot_checks, sweep.spot_hosts)) + list(sweep.spot_checks.extra_points)
        for point in spots:
            twin = Point(point.controller, point.delay_s, point.jitter_s, point.jitter_type, point.loss,
                         point.qos, "lockstep")
            add(twin, "spot_checks")
        for point in spots:  # run after every lockstep point: the real-time runs then have the machine
            add(point, "spot_checks")
    return [(p, blocks_of[p]) for p in order]


def load(path, quick=False):
    """Loads and validates the sweep file at `path`; with `quick`, its short version (docs/sweeps.md)."""
    path = Path(path)
    check = _Checker(path)
    try:
        with open(path, encoding="utf-8") as f:
            raw = yaml.load(f, Loader=lambda stream: _named_loader(stream, path))
    except OSError as e:
        raise SweepError(f"{path}: cannot read the sweep file: {e.strerror}")
    except yaml.YAMLError as e:
        mark = getattr(e, "problem_mark", None)
        line = f"{mark.line + 1}:" if mark else ""
        raise SweepError(f"{path}:{line} not valid YAML: {getattr(e, 'problem', e)}")
    if not isinstance(raw, dict):
        raise SweepError(f"{path}:1: the sweep file must be a mapping (docs/sweeps.md)")
    check.only_keys(raw, "", ("sweep", "description", "base", "duration_s", "settle_s", "parallel",
                              "stability", "blocks", "spot_checks"))
    for key in ("sweep", "base", "blocks"):
        if key not in raw:
            check.fail(raw, key, "required", line=1)
    name = raw["sweep"]
    if not isinstance(name, str) or not name.replace("_", "").isalnum():
        check.fail(None, "sweep", "must be a name of letters, digits and _", _short(name), check.line_of(raw, "sweep"))
    base = raw["base"]
    if not isinstance(base, str):
        check.fail(None, "base", "must be a path to a scenario file", _short(base), check.line_of(raw, "base"))
    base_path = (path.parent / base).resolve()
    if not base_path.is_file():
        check.fail(None, "base", f"no such scenario file: {base_path}", base, check.line_of(raw, "base"))
    duration = check.number(raw, "duration_s", "duration_s", 0, 86400, "s", low_open=True) \
        if "duration_s" in raw else None
    settle = check.number(raw, "settle_s", "settle_s", 0, 86400, "s") if "settle_s" in raw else None
    if duration is not None and settle is not None and settle >= duration:
        check.fail(None, "settle_s", f"must be shorter than duration_s ({duration:g} s)", settle,
                   check.line_of(raw, "settle_s"))
    parallel = raw.get("parallel", 2)
    if isinstance(parallel, bool) or not isinstance(parallel, int) or not 1 <= parallel <= 64:
        check.fail(None, "parallel", "must be an integer in [1, 64]", _short(parallel), check.line_of(raw, "parallel"))
    stability = Stability()
    if "stability" in raw:
        given = check.mapping(raw["stability"], "stability", check.line_of(raw, "stability"))
        check.only_keys(given, "stability", ("max_lag_mm", "max_saturated_fraction"))
        if "max_lag_mm" in given:
            stability.max_lag_mm = check.number(given, "max_lag_mm", "stability.max_lag_mm", 0, 1e6, "mm",
                                                low_open=True)
        if "max_saturated_fraction" in given:
            stability.max_saturated_fraction = check.number(given, "max_saturated_fraction",
                                                            "stability.max_saturated_fraction", 0, 1)
    blocks_raw = raw["blocks"]
    if not isinstance(blocks_raw, list) or not blocks_raw:
        check.fail(None, "blocks", "must be a non-empty list of blocks", _short(blocks_raw), check.line_of(raw, "blocks"))
    blocks = [_block(check, b, f"blocks[{i}]", "lockstep") for i, b in enumerate(blocks_raw)]
    seen = {}
    for i, block in enumerate(blocks):
        if block.name in seen:
            check.fail(None, f"blocks[{i}].name", f"already the name of blocks[{seen[block.name]}]", block.name,
                       block.line)
        seen[block.name] = i
    spot, spot_hosts = None, 2
    if "spot_checks" in raw:
        spot_raw = raw["spot_checks"]
        spot = _block(check, spot_raw, "spot_checks", "realtime")
        spot.name = "spot_checks"
        if "hosts" in spot_raw:
            spot_hosts = spot_raw["hosts"]
            if isinstance(spot_hosts, bool) or spot_hosts not in (1, 2):
                check.fail(None, "spot_checks.hosts", "must be 1 (one namespace host) or 2 (plant on its own host)",
                           _short(spot_hosts), check.line_of(spot_raw, "hosts"))
        spot.extra_points = _spot_points(check, spot_raw, spot, spot_hosts)
        if "axes" not in spot_raw:  # only the listed points
            spot.axes = {a: [] for a in AXES}
    sweep = Sweep(path, name, raw.get("description", ""), base_path, duration, settle, parallel, stability,
                  blocks, spot, spot_hosts)
    if quick:
        _make_quick(sweep)
    sweep.points = expand(sweep)
    if len(sweep.points) > MAX_POINTS:
        raise SweepError(f"{path}: the sweep has {len(sweep.points)} points, more than {MAX_POINTS}: "
                         f"use coarser axes")
    return sweep


def _spot_points(check, raw, spot, hosts):
    """`spot_checks.points`: a list of single points, each a mapping of axis values."""
    if "points" not in raw:
        return []
    items = raw["points"]
    if not isinstance(items, list) or not items:
        check.fail(None, "spot_checks.points", "must be a non-empty list of points", _short(items),
                   check.line_of(raw, "points"))
    points = []
    for i, item in enumerate(items):
        name = f"spot_checks.points[{i}]"
        check.mapping(item, name, getattr(items, "line", 0))
        check.only_keys(item, name, AXES + ("jitter_type",))
        values = {}
        for axis in AXES:
            if axis in item:
                got = _axis_values(check, item, axis, f"{name}.{axis}")
                if len(got) != 1:
                    check.fail(None, f"{name}.{axis}", "must be one value in a point", _short(item[axis]),
                               check.line_of(item, axis))
                values[axis] = got[0]
            else:
                values[axis] = AXIS_DEFAULTS[axis][0]
        jitter_type = check.choice(item.get("jitter_type", spot.jitter_type), f"{name}.jitter_type", JITTER_TYPES,
                                   check.line_of(item, "jitter_type"))
        points.append(Point(values["controller"], values["delay_s"], values["jitter_s"],
                            jitter_type if values["jitter_s"] > 0 else "none", values["loss"], values["qos"],
                            "realtime", hosts))
    return points


def _make_quick(sweep):
    """The short version: lockstep blocks only, each axis cut to its first and last value, 3 s runs."""
    sweep.quick = True
    sweep.spot_checks = None
    sweep.blocks = [b for b in sweep.blocks if b.time == "lockstep"] or sweep.blocks[:1]
    for block in sweep.blocks:
        block.time = "lockstep"
        for axis, values in block.axes.items():
            block.axes[axis] = values if len(values) <= 1 else [values[0], values[-1]]
    sweep.duration_s, sweep.settle_s = 3.0, 1.0


def _named_loader(stream, path):
    loader = _Loader(stream)
    loader.name = str(path)
    return loader
