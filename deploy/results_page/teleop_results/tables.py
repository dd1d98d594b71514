"""The tables of the results page: what each seed reports beside our figures from summary.json (seed 003: its
`mechanism.<plant>`, and the paragraph on the two Delta runs' faults), and the bilateral runs' figures
(summary.json `bilateral.<station>`)."""
import datetime
import math
from xml.sax.saxutils import escape

from .collect import first_of, service_roles

#: What seed 002 reports per experiment (its text, not ours).
SEED_REPORTS = {
    "seed002_exp1": "master and slave converge to the circle within 2-3 s",
    "seed002_exp2": "< 1 mm (< 0.2 mm master, < 0.5 mm slave)",
    "seed002_exp3": "500 ms delay, no compensation: poor tracking / instability",
    "seed002_exp4": "500 ms delay with predictor: < 0.5 mm",
}
BASE_EXPERIMENTS = list(SEED_REPORTS)

#: Seed 000 chapter 4 (ts = 2.5 s, +/-5 % band, from theta = 0): the step [rad], the seed's controller and
#: what it reports (its text, not ours; checked against the seed's sections 4.1-4.4).
SEED000 = {
    "seed000_exp1": ("(0.1, 0.1, -0.1)", "critically damped",
                     "valid (the outputs reach values very close to the +/-5 % band at ts)"),
    "seed000_exp2": ("(0.7, 0.7, -0.7)", "critically damped",
                     "too slow: longer than ts = 2.5 s to enter the +/-5 % band (theta2 about 3.5 s); "
                     "the linear design is not valid this far from theta = 0"),
    "seed000_exp3": ("(0.1, 0.1, -0.1)", "underdamped, Mp = 0.4", "valid (meets ts and Mp approximately)"),
    "seed000_exp4": ("(0.7, 0.7, -0.7)", "underdamped, Mp = 0.4",
                     "never stabilises (neither the transient nor the steady state is met): not valid"),
    "seed000_computed_torque": ("(0.7, 0.7, -0.7)", "computed torque",
                                "(not run in the seed: its named future work)"),
    "seed000_exp1_exact": ("(0.1, 0.1, -0.1)", "exact settling (whole 3-pole block settles at ts)",
                           "(not in the seed)"),
    "seed000_exp3_exact": ("(0.1, 0.1, -0.1)", "exact underdamped (block overshoot Mp and settling ts exact)",
                           "(not in the seed)"),
}
SEED000_EXPERIMENTS = list(SEED000)


def fnum(v, digits=3):
    return f"{v:.{digits}f}" if isinstance(v, (int, float)) and v is not None and math.isfinite(v) else "n/a"


def triple(tr):
    if not tr or tr.get("rms_mm") is None:
        return "n/a"
    return f"{fnum(tr['rms_mm'])} / {fnum(tr['p99_mm'])} / {fnum(tr['max_mm'])}"


def base_experiment(scenario, bases=BASE_EXPERIMENTS):
    """The longest of `bases` that `scenario` is or is a variant of (`<base>_...`), or None."""
    found = [b for b in bases if scenario == b or scenario.startswith(b + "_")]
    return max(found, key=len) if found else None


def gnum(v):
    """A scenario value as written: numbers with %g, lists in brackets, anything else as text."""
    if isinstance(v, bool) or v is None:
        return str(v)
    if isinstance(v, (int, float)):
        return f"{v:g}"
    if isinstance(v, list):
        return "[" + ", ".join(gnum(x) for x in v) + "]"
    return str(v)


def vector(vs):
    return "(" + ", ".join(gnum(v) for v in vs) + ")"


def per_joint(values, scale=1.0, digits=3):
    """'a / b / c' of a per-joint list; '-' for null (or non-numeric) entries."""
    if not isinstance(values, list):
        return "n/a"
    return " / ".join(fnum(v * scale, digits) if isinstance(v, (int, float)) else "-" for v in values)


def describe_control(cfg):
    """The design of a controller from its scenario `control` block: law, pole set, ts, Mp, gains."""
    c = cfg.get("control") if isinstance(cfg, dict) else None
    if not isinstance(c, dict) or not c.get("law"):
        return "n/a"
    law, parts = c["law"], [str(c["law"])]
    if law == "state_feedback_integral":
        if "gains" in c:
            parts.append("given gains")
        elif c.get("design") == "lqr":
            parts.append("LQR")
        else:
            parts.append(f"{c.get('poles', 'critically_damped')} poles")
    if c.get("settling_time_s") is not None:
        parts.append(f"ts = {gnum(c['settling_time_s'])} s")
    if c.get("overshoot") is not None:
        parts.append(f"Mp = {gnum(c['overshoot'])}")
    if c.get("band") is not None and c.get("band") != 0.05:
        parts.append(f"band {gnum(c['band'])}")
    if law != "state_feedback_integral" and c.get("settling_time_s") is None:
        parts += [f"{k} = {gnum(c[k])}" for k in ("kp", "kd") if k in c]
    if c.get("operating_point") is not None:
        parts.append(f"linearised at {gnum(c['operating_point'])}")
    return ", ".join(parts)


def step_outcome(sr):
    """The outcome of a step response; a plant fault named with its time after the step."""
    fault = sr.get("fault")
    if isinstance(fault, dict):
        text = f"plant fault: {fault.get('kind', '?')}"
        if isinstance(fault.get("time_s"), (int, float)):
            text += f" at {fault['time_s'] - float(sr.get('step_time_s') or 0.0):.3f} s after the step"
        extra = []
        if isinstance(fault.get("singularity_measure"), (int, float)):
            extra.append(f"singularity measure {fault['singularity_measure']:.2g}")
        if isinstance(fault.get("q_rad"), list):
            extra.append(f"q = {vector([round(v, 3) if isinstance(v, float) else v for v in fault['q_rad']])} rad")
        if isinstance(fault.get("commands_ignored"), (int, float)):
            extra.append(f"{fault['commands_ignored']:g} commands ignored")
        return text + (f" ({', '.join(extra)})" if extra else "")
    if sr.get("error"):
        return f"n/a: {sr['error']}"
    return str(sr.get("outcome") or "n/a")


def step_row(scenario, run_dir, summary, sr, seed):
    """The cells of a seed 000 table row from a run (without the plot cell)."""
    start, target = sr.get("start_rad") or [], sr.get("target_rad") or []
    step = vector(target) if not any(start) else f"{vector(start)} -> {vector(target)}"
    services = ((summary.get("scenario") or {}).get("services") or {})
    controller = sr.get("controller_service") or first_of(service_roles(run_dir, summary), "controller")[0]
    design = describe_control(services.get(controller)) if controller else "n/a (no controller)"
    rid = summary["run"].get("run_id", run_dir.name)
    ts = sr.get("settling_time_s")
    if isinstance(ts, list) and ts:
        worst = max(ts) if all(isinstance(v, (int, float)) for v in ts) else None
        settling = f"{fnum(worst) if worst is not None else 'not settled'}<br>({per_joint(ts)})"
    else:
        settling = "n/a"
    d = sr.get("design") if isinstance(sr.get("design"), dict) else {}
    lin = sr.get("linear_prediction") if isinstance(sr.get("linear_prediction"), dict) else {}
    lin_ts, lin_os = lin.get("settling_time_s"), lin.get("overshoot")
    if isinstance(lin_ts, list) and lin_ts and isinstance(lin_os, list) and lin_os:
        worst = max(lin_ts) if all(isinstance(v, (int, float)) for v in lin_ts) else None
        predicted = f"{fnum(worst) if worst is not None else 'not settled'} s / {fnum(100 * max(lin_os), 1)} %"
        if isinstance(d.get("predicted_settling_time_s"), (int, float)):
            predicted += f"<br>(block {fnum(d['predicted_settling_time_s'])} s)"
    elif d.get("predicted_settling_time_s") is not None or d.get("predicted_overshoot") is not None:
        os_p = d.get("predicted_overshoot")
        predicted = f"{fnum(d.get('predicted_settling_time_s'))} s / " + \
                    (f"{fnum(100 * os_p, 1)} %" if isinstance(os_p, (int, float)) else "n/a")
    else:
        predicted = "n/a"
    overshoot = per_joint(sr.get("overshoot"), 100, 1)
    sse = per_joint(sr.get("steady_state_error_rad"), 1e3, 2)
    outcome = step_outcome(sr) if not sr.get("from_scenario") else "n/a: no step_response in summary.json"
    return [scenario, step, design, seed, f"`{rid}`<br>{run_date(summary)}",
            settling, predicted, overshoot, sse, outcome]


def run_date(summary):
    ns = summary.get("run", {}).get("start_time_ns")
    if not ns:
        return "?"
    return datetime.datetime.fromtimestamp(ns / 1e9, datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")



def cell(text):
    """Text safe inside a markdown table cell."""
    return escape(str(text)).replace("|", "\\|").replace("\n", " ")



# ----------------------------------------------------------------------------- seed 002 rows

SEED002_HEADER = [
    "| experiment | seed 002 reports | run | master rms / p99 / max [mm] | slave rms / p99 / max [mm] "
    "| slave lag rms / max [mm] | plot |",
    "|---|---|---|---|---|---|---|"]
DELAY_HEADER = [
    "| experiment | link | injected | measured p50 | measured p99 | estimator p50 | estimator bound |",
    "|---|---|---|---|---|---|---|"]


def seed002_reports(scenario):
    """What seed 002 reports for `scenario` (or for the experiment it is a variant of)."""
    base = base_experiment(scenario)
    if scenario in SEED_REPORTS:
        return SEED_REPORTS[scenario]
    return f"(variant of {base[len('seed002_'):]}) {SEED_REPORTS[base]}" if base else ""


def seed002_row(scenario, run_dir, summary, plot):
    """The seed 002 table row of `scenario`'s run (None: not run yet); `plot` is the plot cell."""
    seed = seed002_reports(scenario)
    if not run_dir:
        return f"| {scenario} | {seed} | not run yet | | | | |"
    roles = service_roles(run_dir, summary)
    _, master = first_of(roles, "station")
    _, slave = first_of(roles, "plant")
    tracking = summary.get("tracking", {})
    st = tracking.get(slave, {}) if slave else {}
    lag = "n/a"
    if st.get("lag_rms_mm") is not None:
        lag = f"{fnum(st['lag_rms_mm'])} / {fnum(st['lag_max_mm'])} (shift {fnum(1e3 * st.get('lag_shift_s', 0), 0)} ms)"
    rid = summary["run"].get("run_id", run_dir.name)
    return (f"| {scenario} | {seed} | `{rid}`<br>{run_date(summary)} | "
            f"{triple(tracking.get(master)) if master else 'n/a'} | {triple(st)} | {lag} | {plot} |")


def delay_rows(scenario, summary):
    """One delay-table row per impaired link of the run: injected, measured, estimated [ms]."""
    rows = []
    for key, d in sorted((summary.get("delay") or {}).items()):
        inj, meas, est = d.get("injected") or {}, d.get("measured_ms") or {}, d.get("estimator") or {}
        fwd = est.get("forward_ms") or {}
        rows.append(f"| {scenario} | `{key}` | {fnum(inj.get('delay_ms'), 1)} | {fnum(meas.get('p50'), 1)} | "
                    f"{fnum(meas.get('p99'), 1)} | {fnum(fwd.get('p50'), 1)} | "
                    f"{fnum(est.get('one_way_bound_ms'), 1)} |")
    return rows


# ----------------------------------------------------------------------------- seed 000 rows

SEED000_HEADER = [
    "| experiment | step [rad] | design | seed 000 reports | run | settling time [s]: worst<br>(q0 / q1 / q2) "
    "| predicted (linear loop) ts / overshoot | overshoot [%] | steady-state error [mrad] | outcome | plot |",
    "|---|---|---|---|---|---|---|---|---|---|---|"]


def seed000_reports(scenario):
    """(step, design, what seed 000 reports) for `scenario` or the experiment it is a variant of."""
    base = base_experiment(scenario, SEED000_EXPERIMENTS)
    seed_step, seed_design, seed = SEED000.get(scenario) or SEED000.get(base) or ("", "", "")
    if scenario not in SEED000 and base:
        seed = f"(variant of {base[len('seed000_'):]}) {seed}"
    return seed_step, seed_design, seed


def seed000_not_run_row(scenario):
    seed_step, seed_design, seed = seed000_reports(scenario)
    return f"| {scenario} | {seed_step} | {seed_design} | {seed} | not run yet | | | | | | |"


def seed000_error_row(scenario, run_dir, summary, error):
    """The row of a run whose step response cannot be read."""
    seed = seed000_reports(scenario)[2]
    rid = summary["run"].get("run_id", run_dir.name)
    controller = first_of(service_roles(run_dir, summary), "controller")[0]
    design = describe_control(((summary.get("scenario") or {}).get("services") or {}).get(controller))
    return (f"| {scenario} | n/a | {cell(design)} | {seed} | `{rid}`<br>{run_date(summary)} | | | | | "
            f"n/a: {cell(error)} | |")


def seed000_row(scenario, run_dir, summary, sr, plot):
    """The seed 000 table row of a run with step response `sr`; `plot` is the plot cell."""
    cells = step_row(scenario, run_dir, summary, sr, seed000_reports(scenario)[2])
    return "| " + " | ".join(cell(c) if k in (2, 3, 9) else c for k, c in enumerate(cells)) + f" | {plot} |"


# ----------------------------------------------------------------------------- bilateral rows

#: The bilateral scenarios (deploy/scenarios/bilateral/*.yaml, by their `scenario:` names), in the page's order.
BILATERAL_EXPERIMENTS = ["bilateral_pf_wall", "bilateral_pf_press", "bilateral_pf_press_2p", "bilateral_wave_press",
                         "bilateral_pp_wall", "bilateral_pp_press", "bilateral_console"]

BILATERAL_HEADER = [
    "| experiment | architecture | task | run | position rms [mm] | contact [s] "
    "| force error rms [N]<br>(mean env / hand force) | felt / wall stiffness [N/m] | contact losses "
    "| energy [J]: master port / slave port / channel | plot |",
    "|---|---|---|---|---|---|---|---|---|---|---|"]


def describe_feedback(station_loop, station_cfg):
    """The bilateral law with its gains (the station's loop.json `feedback`, else the scenario's), its
    passivity and whether the station runs a console schedule."""
    fb = station_loop.get("feedback") if isinstance(station_loop.get("feedback"), dict) else None
    cfg = station_cfg.get("feedback") if isinstance(station_cfg.get("feedback"), dict) else {}
    fb = fb or {k: v for k, v in cfg.items() if not isinstance(v, (dict, list))}
    # K before B (summary.json's objects come with sorted keys), then any other gain.
    first = ["force_scale", "stiffness_n_per_m", "damping_n_s_per_m"]
    order = [k for k in first if k in fb] + sorted(k for k in fb if k not in first)
    gains = [f"{k} {gnum(fb[k])}" for k in order
             if k not in ("law", "passivity") and not isinstance(fb[k], (dict, list))]
    text = str(fb.get("law") or cfg.get("law") or "?") + (f" ({', '.join(gains)})" if gains else "")
    reported = fb.get("passivity")
    passivity = cfg.get("passivity") or (reported.get("method") if isinstance(reported, dict) else reported)
    if passivity and passivity != "none":
        text += f", passivity {passivity}"
    if isinstance(station_cfg.get("console"), dict):
        events = station_cfg["console"].get("events") or []
        text += f", console ({len(events)} events)"
    return text


def describe_task(station_cfg, environment):
    """What the operator means to do (the station's reference) and what the slave meets (its environment)."""
    ref = station_cfg.get("reference") if isinstance(station_cfg.get("reference"), dict) else {}
    kind = ref.get("type")
    if kind == "circle":
        task = (f"circle r {gnum(1e3 * float(ref.get('radius_m', 0)))} mm, period {gnum(ref.get('period_s'))} s"
                f" ({ref.get('plane', 'xz')})")
    elif kind == "step" and isinstance(ref.get("target_m"), list):
        start = ref.get("start_m") or [0.0, 0.0, 0.0]
        d = math.sqrt(sum((b - a) ** 2 for a, b in zip(start, ref["target_m"])))
        task = f"press: a step of {gnum(round(1e3 * d, 3))} mm at {gnum(ref.get('time_s', 0))} s, held"
    else:
        task = str(kind or "?")
    if isinstance(environment, dict):
        if environment.get("type") == "wall":
            task += f"; wall {gnum(environment.get('stiffness_n_per_m'))} N/m"
        else:
            task += f"; {environment.get('type', '?')}"
    return task


def channel_delay(summary, station, controller, station_cfg, controller_cfg):
    """The injected delays of the channel's two links [ms] (master -> slave: the controller's reference;
    slave -> master: the station's feedback link), '' when both are 0."""
    delay = summary.get("delay") or {}
    fb = station_cfg.get("feedback") or {}
    back = ((fb.get("force") or fb.get("state") or {}).get("topic")) if isinstance(fb, dict) else None
    ref = (controller_cfg.get("reference") or {}).get("topic")
    ms = lambda key: ((delay.get(key) or {}).get("injected") or {}).get("delay_ms")
    fwd, bwd = ms(f"{controller}:{ref}"), ms(f"{station}:{back}")
    if not any(isinstance(v, (int, float)) and v > 0 for v in (fwd, bwd)):
        return ""
    return f", channel delay {fnum(fwd, 1)} / {fnum(bwd, 1)} ms"


def bilateral_not_run_row(scenario):
    return f"| {scenario} | | | not run yet | | | | | | | |"


def bilateral_row(scenario, run_dir, summary, station, b, plot, loops=None):
    """The bilateral table row of one pair's figures `b` (summary.json `bilateral.<station>`); `plot` is the
    plot cell; `loops` {service: loop.json} for the law's gains and the environment."""
    services = (summary.get("scenario") or {}).get("services") or {}
    loops = loops or summary.get("loops") or {}
    st_cfg = services.get(station) or {}
    controller = next((n for n, c in services.items() if isinstance(c, dict) and c.get("kind") == "controller"
                       and (c.get("reference") or {}).get("topic") ==
                       (st_cfg.get("measured_cp_topic") or f"{st_cfg.get('robot')}/measured_cp")), None)
    plant = b.get("plant")
    arch = describe_feedback(loops.get(station) or {}, st_cfg) + \
        channel_delay(summary, station, controller, st_cfg, services.get(controller) or {})
    task = describe_task(st_cfg, (loops.get(plant) or {}).get("environment") if plant else None)
    rid = summary["run"].get("run_id", run_dir.name)
    name = scenario if len([s for s in (summary.get("bilateral") or {})]) <= 1 else f"{scenario} ({station})"
    run = f"`{rid}`<br>{run_date(summary)}"
    if "error" in b or "channel_energy_j" not in b:
        return (f"| {name} | {cell(arch)} | {cell(task)} | {run} | | | | | | "
                f"n/a: {cell(b.get('error', 'no energy figures in summary.json bilateral'))} | {plot} |")
    felt = b.get("felt_stiffness_n_per_m")
    felt = fnum(felt, 1) if isinstance(felt, (int, float)) else "n/a (depths span < 2 mm)"
    force = fnum(b.get("force_error_rms_n"))
    if b.get("environment_force_mean_n") is not None:
        force += f"<br>({fnum(b.get('environment_force_mean_n'))} / {fnum(b.get('hand_force_mean_n'))})"
    energy = " / ".join(fnum(b.get(k), 4) for k in ("energy_master_port_j", "energy_slave_port_j", "channel_energy_j"))
    return (f"| {name} | {cell(arch)} | {cell(task)} | {run} | {fnum(b.get('position_rms_mm'))} | "
            f"{fnum(b.get('contact_s'))} | {force} | {felt} / {fnum(b.get('wall_stiffness_n_per_m'), 0)} | "
            f"{b.get('contact_losses', 'n/a')} | {energy} | {plot} |")


def bilateral_no_figures_row(scenario, run_dir, summary, why):
    rid = summary["run"].get("run_id", run_dir.name)
    return f"| {scenario} | | | `{rid}`<br>{run_date(summary)} | | | | | | n/a: {cell(why)} | |"


# ----------------------------------------------------------------------------- seed 003 rows

#: What seed 003 reports per experiment (its text, not ours).
SEED003 = {
    "seed003_3rrr_lemniscate": "the mechanism follows the virtual chain's lemniscate (Illustrations 4-9, 4-10; "
                               "no figures)",
    "seed003_delta4_zline": "assembled for 28 s, then the legs decouple from the platform (the theta_n3 cannot "
                            "follow)",
    "seed003_delta4_zline_drift": "(not in the seed: the same line without drift correction)",
}
SEED003_EXPERIMENTS = list(SEED003)
#: The two Delta runs the paragraph under the seed 003 table compares: (with projection, without).
SEED003_DELTA_PAIR = ("seed003_delta4_zline", "seed003_delta4_zline_drift")

#: z* [m]: the model's full stretch of the Delta-4's legs for the default dimensions (docs/models.md section 8,
#: common/robots/parallel/delta4.hpp): on the Z axis no assembly exists below it.
Z_FULL_STRETCH_M = -0.344819
#: Fault times closer than this [s] are the same boundary: the workspace's, not the drift's.
SAME_BOUNDARY_S = 0.002

MODEL_NAMES = {"three_rrr": "3RRR-(RRR)v", "delta4": "Delta-4 (4-RUSR)"}

SEED003_HEADER = [
    "| experiment | mechanism | projection | seed 003 reports | run | platform vs chain rms / max [mm] "
    "| chain vs path max [mm] | loop residual max [m] | singularity measure min (at t s) | outcome | plot |",
    "|---|---|---|---|---|---|---|---|---|---|---|"]


def seed003_reports(scenario):
    """What seed 003 reports for `scenario` (or for the experiment it is a variant of)."""
    base = base_experiment(scenario, SEED003_EXPERIMENTS)
    if scenario in SEED003:
        return SEED003[scenario]
    return f"(variant of {base[len('seed003_'):]}) {SEED003[base]}" if base else ""


def gsig(v, digits=2):
    """A small figure with `digits` significant digits (1.2e-07), 'n/a' for null."""
    return f"{v:.{digits}g}" if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else "n/a"


def cm(v):
    return gnum(round(100 * float(v), 4))


def describe_path(ref):
    """The station's reference: 'lemniscate 6 x 3 cm, 10 s (xy)', 'line from z=-0.30 m at 2 mm/s for 30 s'."""
    kind = ref.get("type")
    try:
        if kind == "lemniscate":
            text = (f"lemniscate {cm(2 * ref['half_width_m'])} x {cm(2 * ref['half_height_m'])} cm, "
                    f"{gnum(ref['period_s'])} s")
            if ref.get("plane"):
                text += f" ({ref['plane']})"
            centre = ref.get("center_m")
            if isinstance(centre, list) and any(centre):
                text += f" around {vector(centre)} m"
            return text
        if kind == "line":
            start, v = ref["start_m"], ref["velocity_m_s"]
            v = v if isinstance(v, list) else [0.0, 0.0, float(v)]
            speed = math.sqrt(sum(float(c) ** 2 for c in v))
            if not any(start[:2]) and not any(v[:2]):
                text = f"line from z={float(start[2]):.2f} m"
            else:
                text = f"line from {vector(start)} m"
            text += f" at {gnum(round(1e3 * speed, 6))} mm/s"
            if ref.get("duration_s") is not None:
                text += f" for {gnum(ref['duration_s'])} s"
            return text
    except (KeyError, TypeError, ValueError, IndexError):
        return f"{kind} (incomplete reference)"
    return str(kind or "no reference")


def describe_mechanism(setup):
    model = setup.get("model")
    name = MODEL_NAMES.get(model, model or "?")
    return f"{name}, {describe_path(setup.get('reference') or {})}"


def projection_cell(setup):
    return {True: "on", False: "off"}.get(setup.get("projection"), "n/a")


def mechanism_outcome(m):
    """'assembled to the end' or 'fault <kind> at <t> s, platform z = <z> m (...)' of summary.json `mechanism.<plant>`."""
    fault = m.get("fault")
    end = m.get("platform_at_end_m")
    if isinstance(fault, dict):
        text = f"fault {fault.get('kind', '?')}"
        if isinstance(fault.get("time_s"), (int, float)):
            text += f" at {fault['time_s']:.3f} s"
        if isinstance(end, list) and len(end) == 3 and isinstance(end[2], (int, float)):
            text += f", platform z = {end[2]:.6f} m"
        extra = []
        if isinstance(fault.get("singularity_measure"), (int, float)):
            extra.append(f"singularity measure {fault['singularity_measure']:.2g}")
        if isinstance(fault.get("commands_ignored"), (int, float)):
            extra.append(f"{fault['commands_ignored']:g} commands ignored")
        return text + (f" ({', '.join(extra)})" if extra else "")
    rows, assembled = m.get("rows"), m.get("assembled_rows")
    if isinstance(rows, int) and isinstance(assembled, int) and assembled < rows:
        last = m.get("last_assembled_s")
        return f"assembled for {assembled} of {rows} rows" + \
            (f", last at {last:.3f} s" if isinstance(last, (int, float)) else "")
    return "assembled to the end"


def seed003_not_run_row(scenario):
    return f"| {scenario} | | | {seed003_reports(scenario)} | not run yet | | | | | | |"


def seed003_row(scenario, run_dir, summary, setup, plot):
    """The seed 003 table row of a run (`setup` from collect.mechanism_setup); `plot` is the plot cell."""
    rid = summary["run"].get("run_id", run_dir.name)
    head = (f"| {scenario} | {cell(describe_mechanism(setup))} | {projection_cell(setup)} | "
            f"{seed003_reports(scenario)} | `{rid}`<br>{run_date(summary)} | ")
    m = setup.get("mechanism")
    if not m:
        return head + f"| | | | n/a: no mechanism.{setup.get('plant')} in summary.json | {plot} |"
    pe = m.get("platform_error_mm") if isinstance(m.get("platform_error_mm"), dict) else {}
    ce = m.get("chain_path_error_mm") if isinstance(m.get("chain_path_error_mm"), dict) else {}
    sing = gsig(m.get("singularity_measure_min"), 3)
    if isinstance(m.get("singularity_measure_min_at_s"), (int, float)):
        sing += f" (at {m['singularity_measure_min_at_s']:.3f} s)"
    return head + (f"{gsig(pe.get('rms'))} / {gsig(pe.get('max'))} | {gsig(ce.get('max'), 3)} | "
                   f"{gsig(m.get('loop_residual_max_m'))} | {sing} | {cell(mechanism_outcome(m))} | {plot} |")


def seed003_error_row(scenario, run_dir, summary, error):
    rid = summary["run"].get("run_id", run_dir.name)
    return (f"| {scenario} | n/a | n/a | {seed003_reports(scenario)} | `{rid}`<br>{run_date(summary)} | | | | | "
            f"n/a: {cell(error)} | |")


def delta_paragraph(runs):
    """The paragraph under the seed 003 table from the two Delta runs {scenario: collect.mechanism_setup(...)}
    (SEED003_DELTA_PAIR; '' unless both have one): the fault times with and without projection, their
    difference (< SAME_BOUNDARY_S: the boundary is the workspace's, not the drift's), and the platform's z at
    the fault against the full stretch z*."""
    if not all(isinstance(runs.get(s), dict) for s in SEED003_DELTA_PAIR):
        return ""
    # With projection first: by the scenarios' constraint_projection, else by name (zline on, _drift off).
    pair = list(SEED003_DELTA_PAIR)
    if runs[pair[0]].get("projection") is False and runs[pair[1]].get("projection") is True:
        pair.reverse()
    label = lambda s: {True: "with projection", False: "without projection"}.get(
        runs[s].get("projection"), "with projection" if s == SEED003_DELTA_PAIR[0] else "without projection")
    faults, parts = {}, []
    for s in pair:
        m = runs[s].get("mechanism") or {}
        f = m.get("fault") if isinstance(m.get("fault"), dict) else None
        if f and isinstance(f.get("time_s"), (int, float)):
            faults[s] = f
            parts.append(f"{label(s)} (`{s}`) the plant faults ({f.get('kind', '?')}) at {f['time_s']:.3f} s")
        elif not m:
            parts.append(f"{label(s)} (`{s}`) summary.json has no mechanism figures")
        else:
            parts.append(f"{label(s)} (`{s}`) it {mechanism_outcome(m)}")
    text = "Delta-4 on the Z line: " + "; ".join(parts) + "."
    if len(faults) == 2:
        t0, t1 = (faults[s]["time_s"] for s in pair)
        diff = t1 - t0
        if abs(diff) < SAME_BOUNDARY_S:
            text += (f" The fault times differ by {1e3 * abs(diff):.1f} ms (< {1e3 * SAME_BOUNDARY_S:g} ms): "
                     "the boundary is the workspace's, not the drift's.")
        else:
            text += (f" The fault times differ by {abs(diff):.3f} s: the drift moves it by {diff:+.3f} s "
                     f"({'later' if diff > 0 else 'earlier'} without projection).")
    zs = []
    for s in pair:
        end = (runs[s].get("mechanism") or {}).get("platform_at_end_m")
        if s in faults and isinstance(end, list) and len(end) == 3 and isinstance(end[2], (int, float)):
            dz = 1e6 * (end[2] - Z_FULL_STRETCH_M)
            zs.append(f"z = {end[2]:.6f} m {label(s)} ({abs(dz):.1f} um {'above' if dz >= 0 else 'below'} z*)")
    if zs:
        text += (f" At the fault the platform is at {' and '.join(zs)}; z* = {Z_FULL_STRETCH_M:g} m is the "
                 "model's full stretch of the legs for the default dimensions (docs/models.md section 8: no assembly "
                 "below it on the Z axis).")
    return text
