"""The figures of the results page, drawn by matplotlib (Debian's python3-matplotlib) as SVG.

seed 002: (a) tip trajectories in the circle's plane, (b) tracking error over time (log axis);
seed 000: q_i(t) - start_i after the step, with the targets, the settling band, the measured and the
predicted settling times and the plant's fault;
bilateral: (a) master (mapped) and slave tip z with the wall's surface, (b) the hand's and the environment's
force along the wall's normal, (c) the ports' energy, (d) the console's traces (with a console);
seed 003: the 3RRR's (a) platform and chain in the plane, (b) drift off the chain and loop residual; the
Delta-4's (a) platform and chain z with the full stretch z*, (b) singularity measure, (c) loop residual.
"""
import math
import textwrap

import matplotlib

matplotlib.use("Agg")  # files only, no display
import matplotlib.pyplot as plt  # noqa: E402

from .tables import Z_FULL_STRETCH_M  # noqa: E402

MAX_POINTS = 2000          # per plotted series, so an SVG stays small
ERROR_FLOOR_MM = 1e-3      # log axis floor: smaller errors (and exact zeros) are drawn on it
ERROR_CEIL_MM = 1e3        # log axis ceiling: an unstable run is clipped here
STEP_Y_LIMIT = 4.0         # seed 000 plots: the y axis is clipped at this many times the largest step
COLORS = {"ref": "#999999", "master": "#1f77b4", "slave": "#d62728", "lag": "#2ca02c"}
JOINT_COLORS = ["#1f77b4", "#ff7f0e", "#2ca02c", "#9467bd", "#8c564b", "#e377c2"]
FAULT_COLOR = "#d62728"
CAPTION_WIDTH = 150        # characters per caption line

# Reproducible files: the same data gives the same bytes (no date, fixed element ids).
plt.rcParams["svg.hashsalt"] = "teleop-results"
plt.rcParams["svg.fonttype"] = "none"  # text stays text: searchable, smaller
plt.rcParams["font.size"] = 9


def decimate(points, n=MAX_POINTS):
    """Every k-th point so that about n remain (smooth trajectories)."""
    k = max(1, math.ceil(len(points) / n))
    return points[::k] + ([points[-1]] if points and (len(points) - 1) % k else [])


def decimate_min_max(points, n=MAX_POINTS):
    """Per bucket its minimum and maximum, in time order, so that spikes survive (about n points)."""
    buckets = max(1, n // 2)
    k = max(1, math.ceil(len(points) / buckets))
    out = []
    for i in range(0, len(points), k):
        chunk = points[i:i + k]
        lo = min(chunk, key=lambda p: p[1])
        hi = max(chunk, key=lambda p: p[1])
        out.extend(sorted({lo, hi}, key=lambda p: p[0]))
    return out




def series_style(label, master, slave):
    """(color, line style) of a series by its label."""
    if label == "reference":
        return COLORS["ref"], (0, (4, 3))
    if "lag" in label:
        return COLORS["lag"], "-"
    if master and label.startswith(master):
        return COLORS["master"], "-"
    return COLORS["slave"], "-"


def _xy(points):
    pts = [(x, y) for x, y in points if math.isfinite(x) and math.isfinite(y)]
    return [p[0] for p in pts], [p[1] for p in pts]


def _title_and_legend(ax, title, ncol):
    """The panel's title, then its legend in rows between the title and the plot area (never over the data)."""
    handles, _ = ax.get_legend_handles_labels()
    rows = math.ceil(len(handles) / ncol) if handles else 0
    if handles:
        ax.legend(loc="lower left", bbox_to_anchor=(0, 1.0), ncol=ncol, fontsize=8, frameon=False,
                  borderaxespad=0.2)
    ax.set_title(title, loc="left", fontweight="bold", pad=4 + 13 * rows)


def _save(fig, path, caption):
    """Writes `fig` with the caption lines under its axes."""
    lines = [w for line in caption for w in textwrap.wrap(line, CAPTION_WIDTH)]
    fig.text(0.01, 0.01, "\n".join(lines), ha="left", va="bottom", fontsize=8, color="#333")
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, format="svg", metadata={"Date": None})
    plt.close(fig)


def seed002_caption(data, clipped):
    lines = [f"(a) tips in the {data['plane']} plane over the whole run, each robot relative to the centre of its "
             "own reference (its bounding box after settle), so both overlay; dashed: the reference.",
             f"(b) |tip - reference| [mm] on a log axis: values below {ERROR_FLOOR_MM:g} mm are drawn at "
             f"{ERROR_FLOOR_MM:g} mm" + (f", above {ERROR_CEIL_MM:g} mm at {ERROR_CEIL_MM:g} mm" if clipped else "")
             + "; slave reference = controller's, interpolated at the plant's ticks; min/max per bucket."]
    if data["notes"]:
        lines.append("missing: " + "; ".join(data["notes"]))
    return lines


def write_seed002(path, scenario, data):
    """(a) trajectories, equal aspect; (b) the error series over time on a log axis, with the settle time."""
    err = {k: v for k, v in data["error"].items() if v}
    peak = max((e for s in err.values() for _, e in s if math.isfinite(e)), default=0.0)
    caption = seed002_caption(data, peak > ERROR_CEIL_MM)
    n_lines = sum(len(textwrap.wrap(line, CAPTION_WIDTH)) for line in caption)
    fig = plt.figure(figsize=(10, 5.2 + 0.16 * n_lines))
    bottom = (0.5 + 0.16 * n_lines) / (5.2 + 0.16 * n_lines)
    gs = fig.add_gridspec(1, 2, width_ratios=[1, 1.45], left=0.07, right=0.98, top=0.82, bottom=bottom + 0.04,
                          wspace=0.22)
    fig.suptitle(scenario, x=0.01, ha="left", fontweight="bold")

    a = fig.add_subplot(gs[0])
    traj = data["traj"]
    radius = max((math.hypot(x, y) for x, y in traj.get("reference", [])), default=35.0) or 35.0
    lim = math.ceil(radius * 1.5 / 5) * 5
    for label in ["reference"] + [k for k in traj if k != "reference"]:
        if label not in traj:
            continue
        color, style = series_style(label, data["master"], data["slave"])
        a.plot(*_xy(decimate(traj[label])), color=color, linestyle=style,
               linewidth=1.5 if label == "reference" else 1.0, label=label)
    a.set_xlim(-lim, lim)
    a.set_ylim(-lim, lim)
    a.set_aspect("equal")
    a.grid(True, color="#eee")
    a.set_xlabel(f"{data['plane'][0]} - centre [mm]")
    a.set_ylabel(f"{data['plane'][1]} - centre [mm]")
    _title_and_legend(a, "(a) tip trajectories", 2)

    b = fig.add_subplot(gs[1])
    t_end = max((s[-1][0] for s in err.values()), default=10.0)
    y_hi = min(ERROR_CEIL_MM, 10 ** math.ceil(math.log10(max(peak, 10 * ERROR_FLOOR_MM))))
    for label, s in err.items():
        color, style = series_style(label, data["master"], data["slave"])
        x, y = _xy(decimate_min_max(s))
        b.plot(x, [min(max(v, ERROR_FLOOR_MM), y_hi) for v in y], color=color, linestyle=style, linewidth=1.0,
               label=label)
    b.set_yscale("log")
    b.set_xlim(0.0, t_end)
    b.set_ylim(ERROR_FLOOR_MM, y_hi)
    if 0 <= data["settle_s"] <= t_end:
        b.axvline(data["settle_s"], color="#666", linestyle=(0, (2, 3)), linewidth=1)
        b.annotate("settle", (data["settle_s"], ERROR_FLOOR_MM), xytext=(3, 3), textcoords="offset points",
                   color="#666")
    if not err:
        b.text(0.5, 0.5, "no data", transform=b.transAxes, ha="center")
    b.grid(True, which="major", color="#eee")
    b.set_xlabel("time since run start [s]")
    b.set_ylabel("error [mm] (log scale)")
    _title_and_legend(b, "(b) tracking error", 2)
    _save(fig, path, caption)


def step_caption(sr, data, clipped):
    band = float(sr.get("band") or 0.05)
    step_time = float(sr.get("step_time_s") or 0.0)
    text = (f"q_i - start_i [rad] of the plant ({data['plant']}) against the time since the step (t = {step_time:g} s "
            f"after the run start), min/max per bucket; dashed: the step targets; light bands: +/-{100 * band:g} % of "
            "each joint's step around its target; short ticks on the time axis: measured settling time per joint "
            "(summary.json step_response); dotted: the controller's predicted (linear) settling time.")
    if isinstance(sr.get("fault"), dict):
        text += " Red: the plant's fault; from then on the plant holds its state (motors off)."
    if clipped:
        text += f" The y axis is clipped at {STEP_Y_LIMIT:g} times the largest step."
    if sr.get("from_scenario"):
        text += " summary.json has no step_response: the step is the scenario's, no settling figures."
    return [text]


def predicted_settling(sr):
    """The design's own linear loop on this step (its slowest joint), else the designed block's figure [s]."""
    design = sr.get("design") if isinstance(sr.get("design"), dict) else {}
    lin = sr.get("linear_prediction") if isinstance(sr.get("linear_prediction"), dict) else {}
    lin_ts = lin.get("settling_time_s")
    predicted = max(lin_ts) if isinstance(lin_ts, list) and lin_ts and \
        all(isinstance(v, (int, float)) for v in lin_ts) else design.get("predicted_settling_time_s")
    return predicted if isinstance(predicted, (int, float)) and math.isfinite(predicted) else None


def write_step(path, scenario, sr, data):
    """One panel: q_i - start_i against the time since the step, the targets (dashed), the settling band
    around each, ticks at the measured settling times, the predicted settling time and the fault."""
    series, steps = data["series"], data["steps"]
    band = float(sr.get("band") or 0.05)
    fault = sr.get("fault") if isinstance(sr.get("fault"), dict) else None
    step_time = float(sr.get("step_time_s") or 0.0)
    scale = max((abs(d) for d in steps), default=0.0) or 1e-3
    t_end = max((s[-1][0] for s in series if s), default=1.0)
    predicted = predicted_settling(sr)
    fault_t = fault.get("time_s") if fault else None
    fault_t = fault_t - step_time if isinstance(fault_t, (int, float)) else None
    x_hi = max([t_end] + [v * 1.05 for v in (predicted, fault_t) if v is not None and v > 0])
    x_lo = -data["pre_s"]

    ys = [y for s in series for _, y in s] + [0.0] + [d * (1 + band) for d in steps] + [d * (1 - band) for d in steps]
    lim = STEP_Y_LIMIT * scale
    lo, hi = max(min(ys), -lim), min(max(ys), lim)
    clipped = min(ys) < -lim or max(ys) > lim
    pad = 0.06 * (hi - lo or 1.0)

    caption = step_caption(sr, data, clipped)
    n_lines = sum(len(textwrap.wrap(line, CAPTION_WIDTH)) for line in caption)
    height = 5.0 + 0.16 * n_lines
    fig, ax = plt.subplots(figsize=(10, height))
    fig.subplots_adjust(left=0.08, right=0.98, top=0.84, bottom=(0.55 + 0.16 * n_lines) / height)
    fig.suptitle(scenario, x=0.01, ha="left", fontweight="bold")
    if fault_t is not None and x_lo <= fault_t <= x_hi:  # after the fault: the plant holds its state
        ax.axvspan(fault_t, x_hi, color=FAULT_COLOR, alpha=0.05, linewidth=0)
    for i, d in enumerate(steps):
        color = JOINT_COLORS[i % len(JOINT_COLORS)]
        if d:
            ax.axhspan(d - band * abs(d), d + band * abs(d), color=color, alpha=0.12, linewidth=0)
        ax.plot([x_lo, 0.0, 0.0, x_hi], [0.0, 0.0, d, d], color=color, linestyle=(0, (6, 3)), linewidth=1.0)
    for i, s in enumerate(series):
        ax.plot(*_xy(decimate_min_max(s)), color=JOINT_COLORS[i % len(JOINT_COLORS)], linewidth=1.4,
                label=f"q{i} - start")
    ax.plot([], [], color="#666", linestyle=(0, (6, 3)), label="targets")
    ax.fill_between([], [], color="#cccccc", label=f"+/-{100 * band:g} % band")
    for i, ts in enumerate(sr.get("settling_time_s") or []):
        if isinstance(ts, (int, float)) and x_lo <= ts <= x_hi:
            ax.plot([ts, ts], [0, 0.04], transform=ax.get_xaxis_transform(), linewidth=2.5,
                    color=JOINT_COLORS[i % len(JOINT_COLORS)])
    if predicted is not None and x_lo <= predicted <= x_hi:
        ax.axvline(predicted, color="#444", linestyle=(0, (1, 2)), linewidth=1)
        ax.annotate(f"predicted ts (linear) {predicted:.3g} s", (predicted, 0.96), xycoords=("data", "axes fraction"),
                    xytext=(3, 0), textcoords="offset points", color="#444", va="top",
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8})
    if fault_t is not None and x_lo <= fault_t <= x_hi:
        ax.axvline(fault_t, color=FAULT_COLOR, linewidth=1.5)
        ax.annotate(f"plant fault: {fault.get('kind', '?')} at {fault_t:.3g} s", (fault_t, 0.88),
                    xycoords=("data", "axes fraction"), xytext=(3, 0), textcoords="offset points",
                    color=FAULT_COLOR, va="top",
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8})
    ax.set_xlim(x_lo, x_hi)
    ax.set_ylim(lo - pad, hi + pad)
    ax.grid(True, color="#eee")
    ax.set_xlabel("time since the step [s]")
    ax.set_ylabel("q - start [rad]")
    _title_and_legend(ax, "joint positions after the step", len(series) + 2)
    _save(fig, path, caption)


# ----------------------------------------------------------------------------- bilateral

CONTACT_COLOR = "#ff7f0e"
WALL_COLOR = "#333333"


def changes(points):
    """The points of a piecewise-constant trace where its value changes (each with the point before it), so
    that a step trace of 10^4 samples keeps every step exactly with a few points."""
    out = []
    for i, p in enumerate(points):
        if i == 0 or i == len(points) - 1 or p[1] != points[i - 1][1]:
            if i > 0 and out and out[-1] != points[i - 1]:
                out.append(points[i - 1])
            out.append(p)
    return out


def _shade_contact(ax, contact, label=True):
    for k, (t0, t1) in enumerate(contact):
        ax.axvspan(t0, t1, color=CONTACT_COLOR, alpha=0.10, linewidth=0,
                   label="slave in contact" if label and k == 0 else None)


def bilateral_caption(data):
    off = ", ".join(f"{1e3 * v or 0.0:.4g}" for v in data["offset"])  # no "-0"
    b = data["bilateral"]
    lines = [f"(a) z of the tips in the slave's base frame [mm]: the master's tip and the operator's intended point "
             f"mapped as the controller maps them, offset + scale x, scale {data['scale']:g}, offset ({off}) mm; "
             "light orange: the slave's tip in the environment (env_penetration_m > 0).",
             "(b) force components along the wall's normal n (out of the wall): the environment's force on the slave "
             "F_env . n, the hand's push into the wall -F_hand . n (they coincide when the channel is transparent) "
             "and the force the master renders F_fb . n.",
             "(c) energy into the master port, fb_energy_j = integral of F_fb . v_m (station CSV)"
             + (", and the TDPA observer's energy po_energy_j" if data["po_energy"] is not None else "")
             + "; the slave's port is in summary.json only: "
             + (f"master {b['energy_master_port_j']:.4g} J, slave {b['energy_slave_port_j']:.4g} J, "
                f"channel {b['channel_energy_j']:.4g} J (<= 0: passive)."
                if all(isinstance(b.get(k), (int, float)) for k in
                       ("energy_master_port_j", "energy_slave_port_j", "channel_energy_j"))
                else "n/a.")]
    if data["console"] is not None:
        lines.append("(d) the console the station publishes: operator_present, clutch (1 pressed), fb_gain (the "
                     "rendered force's gain after the fade).")
    if data["notes"]:
        lines.append("notes: " + "; ".join(data["notes"]))
    return lines


def write_bilateral(path, scenario, data):
    """(a) master (mapped) and slave tip z with the wall's surface, (b) the hand's and the environment's force
    along the wall's normal, (c) the master port's energy, (d) with a console, its traces; one time axis."""
    caption = bilateral_caption(data)
    n_lines = sum(len(textwrap.wrap(line, CAPTION_WIDTH)) for line in caption)
    panels = 4 if data["console"] is not None else 3
    height = 2.75 * panels + 1.3 + 0.16 * n_lines
    fig = plt.figure(figsize=(10, height))
    bottom = (0.5 + 0.16 * n_lines) / height
    gs = fig.add_gridspec(panels, 1, left=0.08, right=0.98, top=1 - 0.95 / height, bottom=bottom + 0.3 / height,
                          hspace=0.62)
    fig.suptitle(scenario, x=0.01, ha="left", fontweight="bold")
    t_st, t_pl = data["t_station"], data["t_plant"]
    t_end = max(t_st[-1] if t_st else 0.0, t_pl[-1] if t_pl else 0.0) or 1.0
    law = data["law"] or "?"
    if data["passivity"] and data["passivity"] != "none":
        law += f", {data['passivity']}"

    a = fig.add_subplot(gs[0])
    _shade_contact(a, data["contact"])
    a.plot(*_xy(decimate_min_max(list(zip(t_st, data["intended_z_mm"])))), color=COLORS["ref"],
           linestyle=(0, (4, 3)), linewidth=1.0, label="operator's intended point (mapped)")
    a.plot(*_xy(decimate_min_max(list(zip(t_st, data["master_z_mm"])))), color=COLORS["master"], linewidth=1.2,
           label=f"master tip (mapped): {data['station']}")
    a.plot(*_xy(decimate_min_max(list(zip(t_pl, data["slave_z_mm"])))), color=COLORS["slave"], linewidth=1.2,
           label=f"slave tip: {data['plant']}")
    wall = data["wall"]
    if wall and wall.get("z_mm") is not None:
        a.axhline(wall["z_mm"], color=WALL_COLOR, linewidth=1.5,
                  label=f"wall surface (z = {wall['z_mm']:.4g} mm" +
                  (f", k = {wall['k']:g} N/m)" if isinstance(wall.get("k"), (int, float)) else ")"))
    if 0 <= data["settle_s"] <= t_end:
        a.axvline(data["settle_s"], color="#666", linestyle=(0, (2, 3)), linewidth=1)
        a.annotate("settle", (data["settle_s"], 0.0), xycoords=("data", "axes fraction"), xytext=(3, 3),
                   textcoords="offset points", color="#666")
    a.set_xlim(0.0, t_end)
    a.grid(True, color="#eee")
    a.set_xlabel("time since run start [s]")
    a.set_ylabel("z [mm]")
    _title_and_legend(a, f"(a) tip z, master mapped into the slave's frame ({law})", 3)

    b = fig.add_subplot(gs[1], sharex=a)
    _shade_contact(b, data["contact"], label=False)
    if data["env_fn"] is not None:
        b.plot(*_xy(decimate_min_max(list(zip(t_pl, data["env_fn"])))), color=COLORS["slave"], linewidth=1.2,
               label="environment on the slave, F_env . n")
    b.plot(*_xy(decimate_min_max(list(zip(t_st, data["hand_fn"])))), color=COLORS["master"], linewidth=1.0,
           label="hand into the wall, -F_hand . n")
    b.plot(*_xy(decimate_min_max(list(zip(t_st, data["fb_fn"])))), color=COLORS["lag"], linewidth=0.8,
           linestyle=(0, (1, 1)), label="rendered on the master, F_fb . n")
    b.axhline(0.0, color="#999", linewidth=0.6)
    b.grid(True, color="#eee")
    b.set_xlabel("time since run start [s]")
    b.set_ylabel("force [N]")
    _title_and_legend(b, "(b) force along the wall's normal", 3)

    c = fig.add_subplot(gs[2], sharex=a)
    c.plot(*_xy(decimate_min_max(list(zip(t_st, data["fb_energy"])))), color=COLORS["master"], linewidth=1.2,
           label="master port, fb_energy_j")
    if data["po_energy"] is not None:
        c.plot(*_xy(decimate_min_max(list(zip(t_st, data["po_energy"])))), color=COLORS["lag"], linewidth=1.0,
               label="TDPA observer, po_energy_j")
    bb = data["bilateral"]
    for key, label, style in (("energy_slave_port_j", "slave port (summary, at the end)", "s"),
                              ("channel_energy_j", "channel (summary, at the end)", "D")):
        if isinstance(bb.get(key), (int, float)):
            c.plot([t_end], [bb[key]], marker=style, color=COLORS["slave"] if style == "s" else "#000",
                   linestyle="none", clip_on=False, label=f"{label}: {bb[key]:.4g} J")
    c.axhline(0.0, color="#999", linewidth=0.6)
    c.grid(True, color="#eee")
    c.set_xlabel("time since run start [s]")
    c.set_ylabel("energy [J]")
    _title_and_legend(c, "(c) energy of the ports", 2)

    if data["console"] is not None:
        d = fig.add_subplot(gs[3], sharex=a)
        styles = {"operator_present": (COLORS["master"], "-", 2.4), "clutch": (COLORS["slave"], (0, (4, 2)), 1.4),
                  "fb_gain": ("#000", "-", 0.9)}
        for name, series in data["console"].items():
            color, style, width = styles.get(name, ("#666", "-", 1.0))
            d.plot(*_xy(changes(list(zip(t_st, series)))), color=color, linestyle=style, linewidth=width,
                   drawstyle="steps-post" if name != "fb_gain" else "default", label=name)
        d.set_ylim(-0.1, 1.15)
        d.grid(True, color="#eee")
        d.set_xlabel("time since run start [s]")
        d.set_ylabel("console")
        _title_and_legend(d, "(d) console", 3)
    _save(fig, path, caption)


# ----------------------------------------------------------------------------- seed 003 (parallel mechanisms)

RESIDUAL_FLOOR_M = 1e-18   # log axes of the seed 003 figures (below rounding, ~1e-16 m): exact zeros are drawn on it
CHAIN_COLOR = "#999999"


def _floored(points, floor=RESIDUAL_FLOOR_M):
    return [(t, max(v, floor)) for t, v in points if math.isfinite(v)]


def _mark_fault(ax, fault, label=True):
    """A vertical line at the fault's time (time since the run start), annotated in the panel that has `label`."""
    if not fault or not isinstance(fault.get("time_s"), (int, float)):
        return
    ax.axvline(fault["time_s"], color=FAULT_COLOR, linewidth=1.5)
    if label:
        ax.annotate(f"fault {fault.get('kind', '?')} at {fault['time_s']:.3f} s", (fault["time_s"], 0.96),
                    xycoords=("data", "axes fraction"), xytext=(-3, 0), textcoords="offset points", ha="right",
                    va="top", color=FAULT_COLOR,
                    bbox={"boxstyle": "square,pad=0.1", "fc": "white", "ec": "none", "alpha": 0.8})


def mechanism_caption(data):
    lines = []
    if data["model"] == "three_rrr":
        lines += ["(a) the mechanism's platform (tip_x, tip_y) and where the virtual chain puts it (chain_x, chain_y) "
                  "in the base frame [mm], equal aspect; they coincide unless the integration drifts off the chain.",
                  f"(b) |platform - chain| (platform_error_m) and the loop-closure residual |Phi(q)| (loop_residual_m) "
                  f"[m] on a log axis, values below {RESIDUAL_FLOOR_M:g} m drawn at {RESIDUAL_FLOOR_M:g} m; min/max per "
                  "bucket."]
    else:
        lines += [f"(a) z of the platform (tip_z) and of where the virtual chain puts it (chain_z) [m]; dashed: "
                  f"z* = {Z_FULL_STRETCH_M:g} m, the model's full stretch of the legs (default dimensions).",
                  "(b) the plant's singularity measure (0: a leg stretched or folded, the legs can no longer follow).",
                  f"(c) the loop-closure residual |Phi(q)| (loop_residual_m) [m] on a log axis, floor "
                  f"{RESIDUAL_FLOOR_M:g} m; min/max per bucket."]
    if data["fault"]:
        lines.append(f"Red: the plant's fault ({data['fault'].get('kind', '?')}); the {data['dropped']} rows after it "
                     "(the plant holds its state) are left out.")
    return lines


def write_mechanism(path, scenario, data):
    """A seed 003 figure: the 3RRR's (a) platform and chain paths in the plane, (b) drift and loop residual; the
    Delta's (a) platform and chain z with z*, (b) singularity measure, (c) loop residual; the fault marked."""
    if data["model"] not in ("three_rrr", "delta4"):
        raise ValueError(f"no figure for the model {data['model']!r}")
    caption = mechanism_caption(data)
    n_lines = sum(len(textwrap.wrap(line, CAPTION_WIDTH)) for line in caption)
    t = data["t"]
    t_end = t[-1] if t and t[-1] > 0 else 1.0
    fault = data["fault"]
    if fault and isinstance(fault.get("time_s"), (int, float)):  # the fault's line inside the axes
        t_end = 1.03 * max(t_end, fault["time_s"])
    if data["model"] == "three_rrr":
        height = 5.4 + 0.16 * n_lines
        fig = plt.figure(figsize=(10, height))
        gs = fig.add_gridspec(1, 2, width_ratios=[1, 1.45], left=0.08, right=0.98, top=1 - 0.95 / height,
                              bottom=(0.75 + 0.16 * n_lines) / height, wspace=0.25)
        fig.suptitle(scenario, x=0.01, ha="left", fontweight="bold")
        a = fig.add_subplot(gs[0])
        mm = lambda pts: [(1e3 * x, 1e3 * y) for x, y, _ in pts]
        a.plot(*_xy(decimate(mm(data["chain"]))), color=CHAIN_COLOR, linestyle=(0, (4, 3)), linewidth=1.8,
               label="virtual chain (chain_x, chain_y)")
        a.plot(*_xy(decimate(mm(data["tip"]))), color=COLORS["slave"], linewidth=1.0,
               label=f"platform (tip_x, tip_y): {data['plant']}")
        a.set_aspect("equal", adjustable="datalim")
        a.grid(True, color="#eee")
        a.set_xlabel("x [mm]")
        a.set_ylabel("y [mm]")
        _title_and_legend(a, "(a) platform and chain in the plane", 1)

        b = fig.add_subplot(gs[1])
        b.plot(*_xy(decimate_min_max(_floored(zip(t, data["platform_error"])))), color=COLORS["slave"],
               linewidth=1.0, label="|platform - chain|, platform_error_m")
        b.plot(*_xy(decimate_min_max(_floored(zip(t, data["loop_residual"])))), color=COLORS["master"],
               linewidth=1.0, label="loop residual |Phi(q)|, loop_residual_m")
        b.set_yscale("log")
        b.set_ylim(bottom=RESIDUAL_FLOOR_M / 2)
        b.set_xlim(0.0, t_end)
        _mark_fault(b, fault)
        b.grid(True, which="major", color="#eee")
        b.set_xlabel("time since run start [s]")
        b.set_ylabel("[m] (log scale)")
        _title_and_legend(b, "(b) drift off the chain and loop residual", 1)
        _save(fig, path, caption)
        return

    height = 2.6 * 3 + 1.3 + 0.16 * n_lines
    fig = plt.figure(figsize=(10, height))
    gs = fig.add_gridspec(3, 1, left=0.09, right=0.98, top=1 - 0.95 / height,
                          bottom=(0.8 + 0.16 * n_lines) / height, hspace=0.62)
    fig.suptitle(scenario, x=0.01, ha="left", fontweight="bold")
    a = fig.add_subplot(gs[0])
    a.plot(*_xy(decimate_min_max(list(zip(t, (p[2] for p in data["chain"]))))), color=CHAIN_COLOR,
           linestyle=(0, (4, 3)), linewidth=1.8, label="virtual chain, chain_z")
    a.plot(*_xy(decimate_min_max(list(zip(t, (p[2] for p in data["tip"]))))), color=COLORS["slave"], linewidth=1.0,
           label=f"platform, tip_z: {data['plant']}")
    a.axhline(Z_FULL_STRETCH_M, color="#333", linestyle=(0, (2, 2)), linewidth=1.0,
              label=f"z* = {Z_FULL_STRETCH_M:g} m (full stretch)")
    a.set_xlim(0.0, t_end)
    _mark_fault(a, fault)
    a.grid(True, color="#eee")
    a.set_xlabel("time since run start [s]")
    a.set_ylabel("z [m]")
    _title_and_legend(a, "(a) platform and chain z", 3)

    b = fig.add_subplot(gs[1], sharex=a)
    b.plot(*_xy(decimate_min_max(list(zip(t, data["singularity"])))), color=COLORS["master"], linewidth=1.2,
           label="singularity_measure")
    b.set_ylim(bottom=0.0)
    _mark_fault(b, fault, label=False)
    b.grid(True, color="#eee")
    b.set_xlabel("time since run start [s]")
    b.set_ylabel("singularity measure")
    _title_and_legend(b, "(b) singularity measure", 1)

    c = fig.add_subplot(gs[2], sharex=a)
    c.plot(*_xy(decimate_min_max(_floored(zip(t, data["loop_residual"])))), color=COLORS["master"], linewidth=1.0,
           label="loop residual |Phi(q)|, loop_residual_m")
    c.set_yscale("log")
    c.set_ylim(bottom=RESIDUAL_FLOOR_M / 2)
    _mark_fault(c, fault, label=False)
    c.grid(True, which="major", color="#eee")
    c.set_xlabel("time since run start [s]")
    c.set_ylabel("[m] (log scale)")
    _title_and_legend(c, "(c) loop residual", 1)
    _save(fig, path, caption)
