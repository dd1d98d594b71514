"""One point's scenario: the base scenario with the point's values written in (docs/sweeps.md, "What a point
changes"). The launcher has no command-line overrides, so each point is a scenario file of its own,
validated with `teleop_launch --check` before it runs."""
import copy
from pathlib import Path

import yaml

RELIABLE = {"profile": "control", "reliability": "reliable"}  # the control profile, only reliability differs
SPOT_DOMAIN_ID = 183  # agents of the namespace hosts wait on a domain known in advance (docs/hosts.md)
CHANNEL_MAX_AGE_S = 0.1  # a channel link's max_age_s under jitter or loss, unless the base sets one
FEEDBACK_LINKS = ("state", "force", "channel")
LAW_READS = {"position_force": ("force", "measured_cf"), "position_position": ("state", "measured_cp"),
             "wave_variables": ("channel", "channel")}
"""The feedback link each built-in law reads (docs/scenario.md, "Bilateral feedback") and its default
topic's suffix: `<slave>/<suffix>` (wave_variables: the slave's ChannelPort, which carries its waves)."""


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


def _feedback_links(station_name, station, slave, base):
    """The station's feedback links (`state`, `force`): those its block has, and the one its law reads
    created as `{topic: <slave>/<default>}` when the block lacks it. [] without a feedback block."""
    feedback = station.get("feedback")
    if not isinstance(feedback, dict):
        return []
    reads = LAW_READS.get(feedback.get("law"))
    if reads and not isinstance(feedback.get(reads[0]), dict):
        feedback[reads[0]] = {"topic": f"{feedback.get('slave') or slave}/{reads[1]}"}
    links = [feedback[key] for key in FEEDBACK_LINKS if isinstance(feedback.get(key), dict)]
    if not links:
        raise VariantError(f"{base}: services.{station_name}.feedback (law {feedback.get('law')}) names neither a "
                           f"state nor a force link: give the one its law reads, for the sweep to put the "
                           f"channel's latency on")
    return links


def make(base_scenario, base_path, point, duration_s=None, settle_s=None, spot_subnet=None, feedback=None,
         environment=None):
    """The scenario (a dict) of `point` over `base_scenario` (the parsed base file at `base_path`).
    `feedback`: a block that replaces the station's `feedback` (the point's feedback axis value);
    `environment`: None keeps the plant's, "none" removes it, a mapping replaces it (its task's)."""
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
    if feedback is not None:
        station["feedback"] = copy.deepcopy(feedback)
    if environment == "none":
        plant.pop("environment", None)
    elif isinstance(environment, dict):
        plant["environment"] = copy.deepcopy(environment)
    fb = station.get("feedback")
    if isinstance(fb, dict) and "environment" not in plant and (
            fb.get("law") == "position_force" or isinstance(fb.get("force"), dict)):
        raise VariantError(f"{base_path}: point {point.id}: services.{station_name}.feedback (law {fb.get('law')}) "
                           f"reads the slave's contact force, and services.{plant_name} has no environment to "
                           f"publish it (the loader refuses a reader nobody writes): in free space use a law "
                           f"that reads the slave's state (position_position)")

    command = plant.setdefault("command", {})
    topic = command.get("topic", f"{plant.get('robot')}/servo_jf")
    latency = {"delay_s": point.delay_s, "loss_probability": point.loss, "seed": 1, "preserve_order": True}
    if point.jitter_s > 0:
        latency["jitter"] = {"type": point.jitter_type, "s": point.jitter_s}
    feedback_links = []
    if point.delay_on == "channel":
        # Both directions of the bilateral channel: master -> slave (the controller's reference) and
        # slave -> master (the station's feedback). The controller and the plant share the slave's site.
        feedback_links = _feedback_links(station_name, station, ctrl.get("robot"), base_path)
        if not feedback_links:
            raise VariantError(f"{base_path}: delay_on: channel needs a bilateral station: services.{station_name} "
                               f"has no feedback block (give one, or a feedback axis)")
        for link in [ctrl.setdefault("reference", {})] + feedback_links:
            link["latency"] = copy.deepcopy(latency)
            if point.jitter_s > 0 or point.loss > 0:
                link.setdefault("max_age_s", CHANNEL_MAX_AGE_S)
    else:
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
        feedback_links = feedback_links or _feedback_links(station_name, station, ctrl.get("robot"), base_path)
        for link in [ctrl.setdefault("reference", {}), ctrl.setdefault("state", {}), command] + feedback_links:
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


def make_for(sweep, point, bases, duration_s=None, settle_s=None, spot_subnet=None):
    """The scenario of `point` of `sweep` (spec.Sweep): over its task's base, or the sweep's, with its
    task's environment and its feedback axis value's block. `bases`: a cache path -> parsed base."""
    base_path = sweep.base_of(point)
    if base_path not in bases:
        bases[base_path] = load_base(base_path)
    task = sweep.tasks[point.task] if point.task else None
    return make(bases[base_path], base_path, point, duration_s, settle_s, spot_subnet,
                feedback=sweep.feedbacks[point.feedback] if point.feedback else None,
                environment=task.environment if task else None)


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
