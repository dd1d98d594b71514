"""docs/performance.md from deploy/bench's bench.json: one section per part, its key figures as a
table against the issue's targets, then the part's own printed output verbatim.

render(bench, plots_dir, plots_link) -> markdown text. Figures only ever come from `bench`: a part
that failed or did not run says so instead of a table.
"""
import math
import os
import re

TITLES = {
    "predictor": "Cost per tick: the predictor",
    "device": "Cost per tick: the plant simulation",
    "alloc": "Allocations on the 1 kHz path",
    "hop": "Hop latency against ddsperf",
    "tick": "End-to-end latency of a teleoperation tick",
    "loops": "Loop wake-up latency against cyclictest",
    "scale": "Scale: N teleoperation pairs",
    "sweep": "Delay sweep",
}
WHAT = {
    "predictor": "predict + commit of the Krstic predictor per 1 ms tick at h = 5 ms and 500 ms, per mode "
                 "(`build/bin/predictor_benchmark`, Google Benchmark).",
    "device": "one 1 ms plant step of each robot's simulated device, and the real-time factor it allows "
              "(`build/bin/device_benchmark`). The 4B-SPM step is a Runge-Kutta-Nystrom step with a Newton "
              "solve of the passive angles per stage posture (two per step, docs/models.md), its Type-II check the bound 1/(|A|_F |A^-1|_F) with an SVD only near the threshold; "
              "its torque keeps it within 0.1 rad of home, and a fault during the benchmark is an error (before "
              "2026-12-17 it drove the device into its singularity, so most measured steps were a faulted "
              "device's no-ops and the figure was too low).",
    "alloc": "the real nodes over in-process Cyclone DDS tick N times after start-up; the test counts "
             "operator new calls on the ticking thread (`build/bin/teleop_node_alloc_tests`).",
    "hop": "round trip of a JointState-sized sample at 1 kHz: ddsperf ping/pong against our own ping/pong "
           "through common/dds (Writer, ImpairedReader with no impairment, the received-sample check, the "
           "reply), interleaved in one invocation, both pings paced as ddsperf paces (no ping closer than half "
           "a period to the previous one); ddsperf's half round trips are doubled (`benchmarks/hop_latency`). "
           "In waitset mode `wait_for_data()` (and `DataWaiter`) wakes from the reader's DATA_AVAILABLE listener, "
           "after Cyclone releases the reader cache, through a signal notified outside its lock (a read condition "
           "is signalled under the cache's lock, a guard condition under its waitset's: the woken thread then "
           "waits for the receive thread once more). The account splits one round trip of ours into its stages "
           "(medians, so their sum is near but not the median round trip); ddsperf prints no stages, only the "
           "cost of its wake-ups can be estimated (waitset minus listener median, for both sides alike).",
    "tick": "from the station's sample to the plant applying the command computed from it, from the "
            "plant's stamps (summary.json `latency`), in real time for several phase plans "
            "(`benchmarks/tick_latency`).",
    "loops": "the services' wake-up latency (wake - deadline, loop.json) against cyclictest with the same "
             "threads, period, priority and options, per real-time configuration (`benchmarks/loop_latency`).",
    "scale": "N station/controller/plant pairs in one domain, on one host and across namespace hosts, with each "
             "service's peak resident and locked memory against ddsperf's in the same invocation "
             "(`benchmarks/scale`).",
    "sweep": "the seed 002 set-up over delay, jitter, loss, QoS and controller, in lockstep, with real-time "
             "spot checks (`deploy/sweep deploy/sweeps/delay.yaml`).",
}


def num(v, digits=2):
    if v is None or (isinstance(v, float) and not math.isfinite(v)):
        return "n/a"
    return f"{v:.{digits}f}"


def table(header, rows):
    out = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    out += ["| " + " | ".join(str(c) for c in r) + " |" for r in rows]
    return "\n".join(out)


def tick_section(j):
    rows = []
    for plan, p in j.get("plans", {}).items():
        lat = p["latency"]
        ph = p["phases_ms"]
        e2e = lat.get("e2e_ms") or {}
        rows.append([plan, f"{ph['plant']:g} / {ph['controller']:g} / {ph['station']:g}",
                     num(lat["budget_ms"]["e2e"], 3), num(e2e.get("p50"), 3), num(e2e.get("p99"), 3),
                     num(e2e.get("max"), 3), num((lat.get("reference_hop_ms") or {}).get("p99"), 3),
                     num((lat.get("command_hop_ms") or {}).get("p99"), 3), num(lat.get("over_budget_pct"), 2),
                     "yes" if (p.get("host_load") or {}).get("too_loaded") else "no"])
    return table(["plan", "phases plant / controller / station [ms]", "budget [ms]", "e2e p50", "e2e p99",
                  "e2e max", "reference hop p99", "command hop p99", "over budget [%]", "host too loaded"], rows)


def loops_section(j):
    rows = []
    for name, c in j.get("configs", {}).items():
        base = c["baseline"]
        for svc, l in sorted(c["loops"].items()):
            s = l.get("scheduling") or {}
            rows.append([name, svc, num(base["p50_us"], 0), num(base["p99_us"], 0), num(l["wake_latency_p50_us"], 0),
                         num(l["wake_latency_p99_us"], 0), num(l["p50_ratio"]), num(l["p99_ratio"]),
                         l.get("skipped_deadlines"),
                         f"{s.get('policy', '?')}{' mlock' if s.get('memory_locked') else ''} cpus {s.get('cpus')}"])
    return table(["configuration", "service", "cyclictest p50 [us]", "cyclictest p99 [us]", "loop p50 [us]",
                  "loop p99 [us]", "p50 ratio", "p99 ratio", "skipped deadlines", "what the service got"], rows)


def sweep_section(j):
    def ms(v):
        return "none" if v is None else f"{v * 1e3:g}"
    rows = [[c, ms(b.get("stable_up_to_s")), ms(b.get("first_unstable_s")), b.get("points"), b.get("failed_points")]
            for c, b in j.get("boundaries", {}).items()]
    t = j.get("timing", {})
    return (table(["controller", "stable up to [ms]", "first unstable at [ms]", "points", "failed points"], rows) +
            f"\n\n{t.get('points')} points in {num(t.get('wall_s'), 0)} s wall ({t.get('jobs')} at a time in lockstep; "
            f"lockstep {num(t.get('lockstep_wall_s'), 0)} s, real-time spot checks {num(t.get('realtime_wall_s'), 0)} s). "
            f"Stable: {j.get('stability')}; the table of every point is `sweep/sweep.csv` of the run folder "
            "(docs/sweeps.md).")


ANSI_ESCAPE = re.compile(r"\x1b\[[0-9;]*m")  # Google Benchmark colours its console output


ALLOC_LINE = re.compile(r"\[ alloc \] (\S+)\s+(\d+) ticks: (\d+) operator new, (\d+) malloc/calloc/realloc \(([\d.]+) per tick\)")


def alloc_section(output):
    """From the test's printed lines: per node and test, ticks, operator new and C heap calls."""
    rows, test = [], ""
    for line in output.splitlines():
        if line.startswith("[ RUN      ] "):
            test = line.split(".", 1)[-1]
        m = ALLOC_LINE.search(line)
        if m:
            rows.append([test, m.group(1), m.group(2), m.group(3), m.group(5)])
    return (table(["test", "node", "ticks", "operator new (ours: must be 0)", "C heap calls per tick (Cyclone's)"], rows) +
            "\n\nThe test fails on any operator new in a tick. The C heap calls are counted by interposing "
            "malloc: they are Cyclone DDS's own, inside dds_write (4 per JointState write, "
            "`NodeAlloc.CycloneWriteAndTakeCHeapUseIsMeasured`), reported, not asserted.")


def hop_section(j):
    rows = []
    for path, modes in j.get("paths", {}).items():
        for mode in ("waitset", "listener"):
            m = modes.get(mode)
            if not m:
                continue
            d, h, r, met = m["ddsperf"], m["hop"], m["ratio"], m["met"]
            rows.append([path, f"both {mode}", num(d["median_us"], 1), num(h["median_us"], 1), num(d["p99_us"], 0),
                         num(h["p99_us"], 0), num(d["p999_us"], 0), num(h["p999_us"], 0), num(r["median"]),
                         num(r["p99"]), num(r["p999"]),
                         ("met" if met["median"] else "**not met**") + " / " + ("met" if met["p99"] else "**not met**")])
        sv = modes.get("service_vs_ddsperf_default")
        if sv:
            rr, mm = sv["ratio"], sv["met"]
            rows.append([path, "ours waitset / ddsperf listener", "", "", "", "", "", "", num(rr["median"]),
                         num(rr["p99"]), num(rr.get("p999")),
                         ("met" if mm["median"] else "**not met**") + " / " + ("met" if mm["p99"] else "**not met**")])
    return (f"JointState round trip, {j.get('payload_bytes')} bytes at {j.get('rate_hz')} Hz, profile "
            f"`{j.get('profile')}`, {j.get('rounds')} rounds of {j.get('seconds')} s per side and mode, "
            "interleaved. Round trips [us]; ratios ours / ddsperf; targets median <= 1.10x, p99 <= 1.5x.\n\n" +
            table(["path", "modes", "ddsperf median", "ours median", "ddsperf p99", "ours p99", "ddsperf p99.9",
                   "ours p99.9", "median ratio", "p99 ratio", "p99.9 ratio", "targets median / p99"], rows) +
            hop_account(j))


def hop_account(j):
    """The per-stage account of a round trip (hop_latency's "account"), if the JSON has one."""
    rows, labels = [], None
    for path, modes in j.get("paths", {}).items():
        for mode in ("waitset", "listener"):
            a = (modes.get(mode) or {}).get("account")
            if not a:
                continue
            labels = labels or [label for label, _ in a["stages_us"]]
            est = a.get("wake_estimate_us") or {}
            rows.append([path, f"both {mode}"] + [num(v, 1) for _, v in a["stages_us"]] +
                        [num(a["sum_us"], 1), num(a["hop_exact_median_us"], 1), num(a["ddsperf_median_us"], 1),
                         num(a["gap_us"], 1), num(est.get("hop"), 1), num(est.get("ddsperf"), 1)])
    if not rows:
        return ""
    return ("\n\nWhere a round trip of ours goes [us, medians over the rounds], against ddsperf's round trip; "
            "wake-up cost estimated as waitset minus listener median round trip, ours and ddsperf's.\n\n" +
            table(["path", "modes"] + labels + ["sum", "ours median (exact)", "ddsperf median", "gap",
                                                "ours wake-ups (estimate)", "ddsperf wake-ups (estimate)"], rows))


def scale_section(j):
    rows = []
    for r in j.get("runs", []):
        k = r.get("kinds") or {}
        hops = r.get("hops") or {}
        e2e = hops.get("station_plant_e2e") or {}
        m = r.get("memory") or {}

        def kind(name, key, scale=1.0, digits=1):
            v = (k.get(name) or {}).get(key)
            return num(v * scale if v is not None else None, digits)
        rows.append([r["layout"], r["pairs"], r.get("status"), num(e2e.get("p50_ms_median"), 3), num(e2e.get("p99_ms_max"), 3),
                     num((hops.get("controller_plant") or {}).get("p99_ms_max"), 3),
                     kind("station", "cpu_share_mean", 100), kind("controller", "cpu_share_mean", 100),
                     kind("plant", "cpu_share_mean", 100), num(m.get("rss_mib_max"), 1), num(m.get("rss_ratio_to_ddsperf")),
                     num(m.get("locked_mib_max"), 1), m.get("loop_page_faults_minor_max"),
                     num(r.get("ready_after_s_max")), num(r.get("cpu_share_total")), r.get("skipped_deadlines_total"),
                     {True: "yes", False: "no"}.get(r.get("too_loaded"), "-")])
    base = j.get("ddsperf_memory") or {}
    return ((f"Memory baseline in the same invocation: `ddsperf pub` {num(base.get('pub_rss_mib'), 1)} MiB, `ddsperf sub` "
             f"{num(base.get('sub_rss_mib'), 1)} MiB peak RSS (204 bytes at 1 kHz). Targets: a service's peak RSS <= 2x "
             "ddsperf's, locked <= 32 MiB (docs/time.md#memory).\n\n") +
            table(["layout", "pairs", "status", "e2e p50 [ms] (median of pairs)", "e2e p99 [ms] (max of pairs)",
                   "command hop p99 [ms]", "station CPU [%]", "controller CPU [%]", "plant CPU [%]",
                   "peak RSS max [MiB]", "RSS / ddsperf", "locked max [MiB]", "loop page faults max",
                   "READY max [s]", "all services [cores]", "skipped deadlines", "host too loaded"], rows))


def predictor_section(j):
    t = j.get("targets", {})
    rows = [[mode, num(v["h5_ns"] / 1e3), num(v["h500_ns"] / 1e3), num(v["ratio"])]
            for mode, v in j.get("predictor", {}).items()]
    met = lambda ok: "met" if ok else "**not met**"  # noqa: E731
    out = table(["mode", "h = 5 ms [us]", "h = 500 ms [us]", "ratio 500 / 5 ms"], rows)
    out += (f"\n\nTargets for `forward_amortized`: <= {t.get('forward_amortized_h5_ns_max', 5000) / 1e3:g} us per tick "
            f"(h = 5 ms {met(t.get('forward_amortized_h5_met'))}, h = 500 ms {met(t.get('forward_amortized_h500_met'))}), "
            f"<= {t.get('forward_amortized_ratio_max', 1.2):g}x from 5 to 500 ms ({met(t.get('forward_amortized_ratio_met'))}).")
    acc = j.get("amortized_accuracy")
    if acc:
        rows = [[steps, num(v["vs_forward_q_rad"], 4), num(v["error_q_rad"], 4), v.get("max_anchor_age_ticks")]
                for steps, v in sorted(acc.get("steps", {}).items(), key=lambda kv: int(kv[0]))]
        out += ("\n\nWhat the flat cost trades (h = 500 ms, plant masses +2 %, friction x1.5; forward_integration's own "
                f"error against the plant {num(acc.get('reference_error_q_rad'), 4)} rad; docs/predictor.md):\n\n" +
                table(["background steps per tick", "max abs(rho - rho_forward), q [rad]", "max prediction error, q [rad]",
                       "oldest measurement behind the prediction [ticks]"], rows))
    return out


def device_section(j):
    t = j.get("targets", {})
    rows = []
    for robot, v in j.get("plant", {}).items():
        m = j.get("model", {}).get(robot, {})
        rows.append([robot, num(v["step_ns"] / 1e3, 3), num(v.get("tick_ns", 0) / 1e3, 3), num(v["realtime_factor"], 0),
                     "met" if t.get(f"{robot}_met") else "**not met**", num(m.get("forward_dynamics_ns"), 0),
                     num(m.get("inverse_dynamics_ns"), 0)])
    return table(["robot", "plant step [us]", "plant tick [us]", "real-time factor", f">= {t.get('realtime_factor_min', 1000)}x",
                  "forward dynamics [ns]", "inverse dynamics [ns]"], rows)


SECTIONS = {"predictor": predictor_section, "device": device_section, "tick": tick_section, "loops": loops_section, "sweep": sweep_section, "hop": hop_section,
            "scale": scale_section}
TEXT_SECTIONS = {"alloc": alloc_section}


def median(values):
    v = sorted(x for x in values if x is not None and math.isfinite(x))
    return v[len(v) // 2] if v else None


def findings(parts):
    """One line per part: its headline figures against the targets, computed from its JSON."""
    out = []

    def js(name):
        p = parts.get(name)
        return p.get("json") if p else None
    if js("predictor"):
        a = js("predictor")["predictor"].get("forward_amortized", {})
        t = js("predictor").get("targets", {})
        ok = t.get("forward_amortized_h5_met") and t.get("forward_amortized_h500_met") and t.get("forward_amortized_ratio_met")
        out.append(f"- predictor, exact `forward_amortized` mode: {num(a.get('h5_ns', 0) / 1e3)} us per tick at h = 5 ms, "
                   f"{num(a.get('h500_ns', 0) / 1e3)} us at 500 ms, ratio {num(a.get('ratio'))} (targets <= 5 us, <= 1.2x: "
                   f"{'met' if ok else '**not met**'})")
    if js("device"):
        d = js("device")
        out.append("- plant simulation, real-time factor (target >= 1000x): " + ", ".join(
            f"{robot} {num(v['realtime_factor'], 0)}x ({'met' if d.get('targets', {}).get(robot + '_met') else '**not met**'})"
            for robot, v in d.get("plant", {}).items()))
    if "alloc" in parts:
        rows = [m for m in (ALLOC_LINE.search(line) for line in parts["alloc"]["output"].splitlines()) if m]
        out.append(f"- allocations: {'no' if parts['alloc']['exit'] == 0 else '**some**'} operator new in {len(rows)} node "
                   f"ticks measured (the test {'passed' if parts['alloc']['exit'] == 0 else '**failed**'}); Cyclone's own C "
                   f"heap calls per tick: {', '.join(sorted(set(m.group(5) for m in rows)))}")
    if js("hop"):
        for path, modes in js("hop").get("paths", {}).items():
            bits = []
            for mode in ("waitset", "listener"):
                m = modes.get(mode)
                if m:
                    bits.append(f"both {mode}: median {num(m['ratio']['median'])}x "
                                f"({'met' if m['met']['median'] else '**not met**'}), p99 {num(m['ratio']['p99'])}x "
                                f"({'met' if m['met']['p99'] else '**not met**'})")
            out.append(f"- hop against ddsperf, {path}: " + "; ".join(bits))
    if js("tick"):
        plans = js("tick").get("plans", {})
        seed = plans.get("seed", {}).get("latency", {})
        ok = [(p["latency"]["e2e_ms"]["p50"], name) for name, p in plans.items()
              if (p["latency"].get("e2e_ms") or {}).get("p50") is not None and p["latency"].get("over_budget_pct", 100) <= 5]
        best = min(ok) if ok else None
        line = (f"- tick latency, seed phases: e2e p50 {num((seed.get('e2e_ms') or {}).get('p50'), 3)} ms, p99 "
                f"{num((seed.get('e2e_ms') or {}).get('p99'), 3)} ms against a budget of {num((seed.get('budget_ms') or {}).get('e2e'), 3)} ms")
        if best:
            line += (f"; the lowest p50 with at most 5 % of commands over budget: plan `{best[1]}`, {num(best[0], 3)} ms"
                     + (" (the seed phases are the best of the plans tried)" if best[1] == "seed" else
                        " (so the seed phases are not the best of the plans tried)"))
        out.append(line)
    if js("loops"):
        cfgs = js("loops").get("configs", {})
        rows = [(median(l["wake_latency_p99_us"] for l in c["loops"].values()),
                 median(l["p99_ratio"] for l in c["loops"].values()), name) for name, c in cfgs.items()]
        out.append("- loop wake-up p99 (median over the services [us], and its ratio to cyclictest with the same options): " +
                   ", ".join(f"{name} {num(p99, 0)} us ({num(ratio)}x)" for p99, ratio, name in rows))
    if js("scale"):
        runs = js("scale").get("runs", [])
        done = [f"{r['layout']} {r['pairs']}" for r in runs if r.get("status") == "completed"]
        bad = [f"{r['layout']} {r['pairs']} ({r.get('status')})" for r in runs if r.get("status") != "completed"]
        out.append(f"- scale: completed {', '.join(done) or 'none'}" + (f"; **did not complete**: {'; '.join(bad)}" if bad else ""))
        out.append(memory_finding(js("scale")))
    if js("sweep"):
        b = js("sweep").get("boundaries", {})
        out.append("- sweep, largest stable delay per controller: " + ", ".join(
            f"{c} {'none' if v.get('stable_up_to_s') is None else format(v['stable_up_to_s'] * 1e3, 'g') + ' ms'}"
            for c, v in b.items()))
    return out


def memory_finding(scale):
    """Peak RSS and locked memory per service against ddsperf, for one pair and for the most pairs."""
    base = scale.get("ddsperf_memory") or {}
    runs = scale.get("runs", [])
    picked = [r for r in runs if r.get("pairs") == 1][:1] + sorted(
        (r for r in runs if r.get("layout") == "three_hosts"), key=lambda r: r.get("pairs", 0))[-1:]
    bits = []
    for r in picked:
        m = r.get("memory") or {}
        ratio, locked = m.get("rss_ratio_to_ddsperf"), m.get("locked_mib_max")
        met = lambda ok: "met" if ok else "**not met**"  # noqa: E731
        bits.append(f"{r['layout']} {r['pairs']} pair(s): peak RSS max {num(m.get('rss_mib_max'), 1)} MiB = "
                    f"{num(ratio)}x ({met(ratio is not None and ratio <= 2)}), locked max {num(locked, 1)} MiB "
                    f"({met(locked is not None and locked <= 32)})")
    return (f"- memory per service against ddsperf ({num(max(base.get('pub_rss_mib') or 0, base.get('sub_rss_mib') or 0), 1)} "
            "MiB; targets <= 2x, locked <= 32 MiB): " + "; ".join(bits))


def render(bench, plots_dir=None, plots_link=None):
    host = bench["host"]
    lines = [
        "# Performance",
        "",
        "Generated by `deploy/bench` (do not edit by hand): every figure below comes from one invocation on "
        "one host, and ratios compare figures measured minutes apart. Absolute figures on this shared "
        "2-core machine move 3x from day to day; the ratios are what to compare. Regenerate with "
        "`deploy/bench --update-doc docs/performance.md` (about the times below).",
        "",
        f"- commit `{bench.get('commit')}`{' (with uncommitted changes)' if bench.get('dirty') else ''}, "
        f"started {bench.get('started_utc')} UTC{', quick mode (smoke figures)' if bench.get('quick') else ''}",
        f"- host: {host.get('cpu_model')}, {host.get('cpus')} CPUs, kernel {host.get('kernel')}, "
        f"load average before {host.get('load_average')}, after {host.get('load_average_after')}, "
        f"{'root' if host.get('root') else 'not root (no SCHED_FIFO, no namespaces)'}",
        "",
        table(["part", "command", "exit", "time [s]"],
              [[name, "`" + " ".join(os.path.basename(c) if i == 0 else c for i, c in enumerate(p["command"][:1])) + "`",
                p["exit"], p["seconds"]] for name, p in bench["parts"].items()]),
        "",
        "## Findings against the targets",
        "",
        "Computed from the parts' JSON below (each part's section has the full table).",
        "",
    ]
    try:
        lines += findings(bench["parts"]) + [""]
    except (KeyError, TypeError) as e:
        lines += [f"(no findings: a part's JSON lacks {e})", ""]
    for name, p in bench["parts"].items():
        lines += [f"## {TITLES.get(name, name)}", "", WHAT.get(name, ""), ""]
        if p["exit"] != 0:
            lines += [f"**This part failed** (exit {p['exit']})" +
                      ("; the figures it wrote before it ended:" if "json" in p else "; its output:"), ""]
        if p["exit"] != 0 and "json" not in p:
            pass
        elif name in TEXT_SECTIONS:
            lines += [TEXT_SECTIONS[name](p["output"]), ""]
        elif name in SECTIONS and "json" in p:
            try:
                lines += [SECTIONS[name](p["json"]), ""]
            except (KeyError, TypeError) as e:
                lines += [f"(no table: the part's JSON lacks {e})", ""]
        if name == "sweep" and plots_dir and os.path.isdir(plots_dir):
            for svg in sorted(f for f in os.listdir(plots_dir) if f.endswith(".svg")):
                lines += [f"![{svg}]({(plots_link or '') + svg})", ""]
        lines += ["```", ANSI_ESCAPE.sub("", p["output"]).rstrip(), "```", ""]
    return "\n".join(lines)
