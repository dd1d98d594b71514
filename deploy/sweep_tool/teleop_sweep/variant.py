"""One point's scenario: the base scenario with the point's values written in (docs/sweeps.md, "What a point
changes"). The launcher has no command-line overrides, so each point is a scenario file of its own,
validated with `teleop_launch --check` before it runs."""
import copy
from pathlib import Path

import yaml

RELIABLE = {"profile": "control", "reliability": "reliable"}  # the control profile, only reliability differs
SPOT_DOMAIN_ID = 183  # agents of the namespace hosts wait on a domain known in advance (docs/hosts.md)


class VariantError(ValueError):
    """The base scenario lacks what the sweep changes (named in the message)."""


def _services_of(scenario, kind):
    return [(name, svc) for name, svc in (scenario.get("services") or {}).items()
            if isinstance(svc, dict) and svc.get("kind") == kind]


def _one(scenario, kind, base):
    found = _services_of(scenario, kind)
    if len(found) != 1:
        raise VariantError(f"{base}: a sweep needs exactly one service of kind {kind} (found {len(found)})")
    return found[0]


def _estimated_link(scenario, plant_name, command_topic):
    """The delay_estimator link that measures the plant's command reader, or None."""
    for est_name, est in _services_of(scenario, "delay_estimator"):
        for link_name, link in (est.get("links") or {}).items():
            if isinstance(link, dict) and link.get("service") == plant_name and link.get("topic") == command_topic:
                return est_name, link_name
    return None


def make(base_scenario, base_path, point, duration_s=None, settle_s=None, spot_subnet=None):
    """The scenario (a dict) of `point` over `base_scenario` (the parsed base file at `base_path`)."""
    s = copy.deepcopy(base_scenario)
    s["scenario"] = point.scenario_name
    s["description"] = f"sweep point {point.id} over {Path(base_path).name}"
    if duration_s is not None:
        s["duration_s"] = duration_s
    if settle_s is not None:
        s.setdefault("analysis", {})["settle_s"] = settle_s
    plant_name, plant = _one(s, "plant", base_path)
    ctrl_name, ctrl = _one(s, "controller", base_path)
    station_name, station = _one(s, "station", base_path)
    _absolute_reference_file(station, Path(base_path).parent)

    command = plant.setdefault("command", {})
    topic = command.get("topic", f"{plant.get('robot')}/servo_jf")
    latency = {"delay_s": point.delay_s, "loss_probability": point.loss, "seed": 1, "preserve_order": True}
    if point.jitter_s > 0:
        latency["jitter"] = {"type": point.jitter_type, "s": point.jitter_s}
    command["latency"] = latency

    if point.controller == "pd_g":
        ctrl.pop("predictor", None)
    else:
        predictor = ctrl.setdefault("predictor", {})
        predictor["mode"] = point.controller
        predictor["horizon_s"] = point.delay_s  # until the estimator's first estimate
        # horizon + state age + actuation delay must stay below the bound; jitter raises the estimate.
        predictor["max_horizon_s"] = round(min(10.0, max(1.0, 2 * (point.delay_s + 3 * point.jitter_s) + 0.1)), 6)
        if "horizon_from" not in predictor:
            link = _estimated_link(s, plant_name, topic)
            if link is None:
                raise VariantError(f"{base_path}: the predictor points need a delay_estimator link on "
                                   f"services.{plant_name}.command ({topic}): the horizon follows its estimate")
            predictor["horizon_from"] = {"estimator": link[0], "link": link[1], "statistic": "bound"}

    if point.qos == "reliable":
        for svc in (station, ctrl, plant):
            svc["publish_qos"] = dict(RELIABLE)
        for link in (ctrl.setdefault("reference", {}), ctrl.setdefault("state", {}), command):
            link["qos"] = dict(RELIABLE)

    s.setdefault("time", {})["mode"] = point.time
    if point.hosts:
        _place_on_hosts(s, point.hosts, spot_subnet, plant_name)
    return s


def _absolute_reference_file(station, folder):
    reference = station.get("reference") or {}
    if isinstance(reference.get("file"), str) and not Path(reference["file"]).is_absolute():
        reference["file"] = str((folder / reference["file"]).resolve())


def _place_on_hosts(s, hosts, subnet, plant_name):
    """Namespace hosts h1..h<hosts> (deploy/hosts): everything on h1, the launcher's host, except with
    two hosts the plant, on h2: the command link and the slave's state then cross the bridge."""
    s["domain_id"] = SPOT_DOMAIN_ID
    s["hosts"] = {f"h{k}": {"address": f"{subnet}.{k}"} for k in range(1, hosts + 1)}
    for name, svc in s["services"].items():
        svc["host"] = "h2" if hosts >= 2 and name == plant_name else "h1"


def load_base(path):
    with open(path, encoding="utf-8") as f:
        scenario = yaml.safe_load(f)
    if not isinstance(scenario, dict) or not isinstance(scenario.get("services"), dict):
        raise VariantError(f"{path}: not a scenario file (no services mapping)")
    return scenario


def write(scenario, path):
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    text = "# generated by deploy/sweep (docs/sweeps.md): one point of a sweep\n" + \
        yaml.safe_dump(scenario, sort_keys=False, default_flow_style=None)
    path.write_text(text)
    return text
