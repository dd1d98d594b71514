"""docs/results.md: the seed 002, seed 000, seed 003 and bilateral tables from the newest completed run of
each scenario, and one figure per run (plots.py)."""
import argparse
import datetime
import sys
from pathlib import Path
from xml.sax.saxutils import escape

from . import collect, plots, tables


def seed002_section(runs_root, scenarios_dir, docs):
    """Rows of the seed 002 table and of its delay table, and its figures [(scenario, description, alt)]."""
    rows, delay_rows, figures = [], [], []
    for scenario in collect.scenario_names(runs_root, scenarios_dir, tables.BASE_EXPERIMENTS, "seed002_"):
        run_dir, summary = collect.newest_completed_run(runs_root, scenario)
        if not run_dir:
            rows.append(tables.seed002_row(scenario, None, None, ""))
            continue
        plot = f"[svg](results/{scenario}.svg)"
        try:
            plots.write_seed002(docs / "results" / f"{scenario}.svg", scenario, collect.plot_data(run_dir, summary))
            figures.append((scenario, summary.get("scenario", {}).get("description", ""),
                            "trajectories and tracking error"))
        except Exception as e:  # a broken run folder must not stop the page
            plot = f"no plot: {escape(str(e))}"
            print(f"results: {scenario}: no plot: {e}", file=sys.stderr)
        rows.append(tables.seed002_row(scenario, run_dir, summary, plot))
        delay_rows += tables.delay_rows(scenario, summary)
    return rows, delay_rows, figures


def seed000_section(runs_root, scenarios_dir, docs):
    """Rows of the seed 000 table and its figures [(scenario, description, alt)]."""
    rows, figures = [], []
    for scenario in collect.scenario_names(runs_root, scenarios_dir, tables.SEED000_EXPERIMENTS, "seed000_"):
        run_dir, summary = collect.newest_completed_run(runs_root, scenario)
        if not run_dir:
            rows.append(tables.seed000_not_run_row(scenario))
            continue
        try:
            robot, sr = collect.step_setup(run_dir, summary)
        except Exception as e:
            rows.append(tables.seed000_error_row(scenario, run_dir, summary, e))
            print(f"results: {scenario}: {e}", file=sys.stderr)
            continue
        plot = f"[svg](results/{scenario}.svg)"
        try:
            plots.write_step(docs / "results" / f"{scenario}.svg", scenario, sr,
                             collect.step_plot_data(run_dir, summary, sr))
            figures.append((scenario, summary.get("scenario", {}).get("description", ""),
                            f"step response of {robot}"))
        except Exception as e:  # a broken run folder must not stop the page
            plot = f"no plot: {escape(str(e))}"
            print(f"results: {scenario}: no plot: {e}", file=sys.stderr)
        rows.append(tables.seed000_row(scenario, run_dir, summary, sr, plot))
    return rows, figures


def seed003_section(runs_root, scenarios_dir, docs):
    """Rows of the seed 003 table, the paragraph on the two Delta runs under it ('' unless both ran) and its
    figures [(scenario, description, alt)]."""
    rows, figures, delta = [], [], {}
    for scenario in collect.scenario_names(runs_root, scenarios_dir, tables.SEED003_EXPERIMENTS, "seed003_"):
        run_dir, summary = collect.newest_completed_run(runs_root, scenario)
        if not run_dir:
            rows.append(tables.seed003_not_run_row(scenario))
            continue
        try:
            setup = collect.mechanism_setup(run_dir, summary)
        except Exception as e:
            rows.append(tables.seed003_error_row(scenario, run_dir, summary, e))
            print(f"results: {scenario}: {e}", file=sys.stderr)
            continue
        if scenario in tables.SEED003_DELTA_PAIR:
            delta[scenario] = setup
        plot = f"[svg](results/{scenario}.svg)"
        try:
            plots.write_mechanism(docs / "results" / f"{scenario}.svg", scenario,
                                  collect.mechanism_plot_data(run_dir, summary, setup))
            figures.append((scenario, summary.get("scenario", {}).get("description", ""),
                            "platform and chain paths, drift and loop residual" if setup["model"] == "three_rrr"
                            else "platform and chain z, singularity measure and loop residual"))
        except Exception as e:  # a broken run folder must not stop the page
            plot = f"no plot: {escape(str(e))}"
            print(f"results: {scenario}: no plot: {e}", file=sys.stderr)
        rows.append(tables.seed003_row(scenario, run_dir, summary, setup, plot))
    return rows, tables.delta_paragraph(delta), figures


def bilateral_section(runs_root, scenarios_dir, docs):
    """Rows of the bilateral table (one per scenario and station with a feedback) and its figures
    [(scenario, description, alt)]; the scenarios are deploy/scenarios/bilateral's (by `scenario:` name)."""
    rows, figures = [], []
    bilateral_dir = scenarios_dir / "bilateral" if scenarios_dir is not None else None
    for scenario in collect.bilateral_scenario_names(runs_root, bilateral_dir, tables.BILATERAL_EXPERIMENTS):
        run_dir, summary = collect.newest_completed_run(runs_root, scenario)
        if not run_dir:
            rows.append(tables.bilateral_not_run_row(scenario))
            continue
        pairs = collect.bilateral_pairs(summary)
        figures_of = summary.get("bilateral") if isinstance(summary.get("bilateral"), dict) else {}
        if not pairs or not figures_of:
            why = "no station with a feedback" if not pairs else "no bilateral figures in summary.json"
            rows.append(tables.bilateral_no_figures_row(scenario, run_dir, summary, why))
            continue
        for station, controller, plant in pairs:
            b = figures_of.get(station) if isinstance(figures_of.get(station), dict) else \
                {"error": "no bilateral figures of this station in summary.json"}
            name = scenario if len(pairs) == 1 else f"{scenario}_{station}"
            plot = f"[svg](results/{name}.svg)"
            try:
                plots.write_bilateral(docs / "results" / f"{name}.svg", name,
                                      collect.bilateral_plot_data(run_dir, summary, station, controller, plant))
                figures.append((name, summary.get("scenario", {}).get("description", ""),
                                "tip z, forces, energy" + (" and console" if "console" in scenario else "")))
            except Exception as e:  # a broken run folder must not stop the page
                plot = f"no plot: {escape(str(e))}"
                print(f"results: {name}: no plot: {e}", file=sys.stderr)
            loops = {s: collect.loop_json(run_dir, summary, s) for s in (station, plant) if s}
            rows.append(tables.bilateral_row(scenario, run_dir, summary, station, b, plot, loops))
    return rows, figures


def render(runs_root, docs, scenarios_dir, shown_root, now=None):
    """Writes docs/results.md and docs/results/<scenario>.svg; returns the number of figures."""
    rows, delay_rows, figures = seed002_section(runs_root, scenarios_dir, docs)
    step_rows, step_figures = seed000_section(runs_root, scenarios_dir, docs)
    seed003_rows, delta_text, seed003_figures = seed003_section(runs_root, scenarios_dir, docs)
    bilateral_rows, bilateral_figures = bilateral_section(runs_root, scenarios_dir, docs)
    now = now or datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    md = ["# Results: seed 002, seed 000 and seed 003 experiments, bilateral teleoperation", "",
          f"Generated by `deploy/results` on {now} from the newest completed run of each scenario in "
          f"`{shown_root}/` (run id and date per row). To regenerate: run the scenarios "
          "(`deploy/run deploy/scenarios/<scenario>.yaml`, the bilateral ones deploy/scenarios/bilateral/<name>.yaml), "
          "then `deploy/results`. Each seed table puts what the seed reports beside our figures; the plots follow "
          "the tables.", "",
          "## Seed 002: teleoperation with delay", "",
          "Errors are Cartesian tip errors |tip - reference| in mm after `analysis.settle_s` (docs/summary.md): "
          "rms / p99 / max. The slave's reference is its controller's (the master's tip, mapped into the slave's "
          "frame), so its raw error includes every transport delay; its lag error is against the reference "
          "shifted by the configured delay of its path (`tracking.slave.lag_shift_s`).", ""] + \
        tables.SEED002_HEADER + rows + [""]
    if delay_rows:
        md += ["Delay per impaired link [ms]: injected (scenario), measured (release time - source stamp, in "
               "the reading service), estimated one-way (delay estimator's forward p50 and its bound).", ""] + \
            tables.DELAY_HEADER + delay_rows + [""]
    robustness = docs / "results" / "robustness.md"
    if robustness.exists():  # deploy/robustness --doc: the predictor methods against model errors
        md += ["## Seed 002, experiment 4: robustness of the predictor to model errors", "",
               "The methods of docs/predictor.md (\"Robustness to model error\") over the same model errors of "
               "the simulated slave; the table is `deploy/robustness --doc docs/results/robustness.md`'s, "
               "included as written.", "", robustness.read_text().strip(), ""]
    md += ["## Seed 000: 4B-SPM step responses", "",
           "The 4B-SPM (robot `spm`, 3 motor angles) steps from theta = 0 at `step_time_s` after the run start; the "
           "seed's chapter 4 designs for ts = 2.5 s and judges by the +/-5 % settling band. Figures from "
           "summary.json `step_response.<robot>`, measured on the plant's joint positions from the step on: "
           "settling time = time after the step from which |q_i - target_i| stays within the band "
           "(band x |step_i|): the worst joint, then q0 / q1 / q2 (\"-\": not settled by the end); overshoot = "
           "max (q_i - target_i) / (target_i - start_i), clamped at 0; steady-state error = |q_i - target_i| at "
           "the last sample. Predicted = the design's own linear closed loop (the controller's 1 kHz discrete law on "
           "the ZOH linearisation, coupling included) run on the same step: its worst joint's settling time and "
           "overshoot (`step_response.linear_prediction`), with the decoupled 3-pole block's settling time beside "
           "it; for computed torque, the designed settling time. Design = the scenario's controller "
           "`control` block. A plant fault (type II singularity, loss of assembly) latches the plant (motors "
           "off, state held) and ends the response; the outcome names it with its time after the step.", ""] + \
        tables.SEED000_HEADER + step_rows + [""]
    md += ["## Seed 003: parallel mechanisms driven through a virtual chain (issue 25)", "",
           "The seed's planar 3RRR-(RRR)v and Delta-4 (4-RUSR) (kinematic models: docs/models.md sections 7 and 8), "
           "each driven through its massless virtual (RRR)v chain: the station publishes the chain's joint setpoints "
           "along its path (the scenario's reference), the plant moves the mechanism's platform with the chain "
           "(qdot = S(q) eta) and, with projection on (the robot's `constraint_projection`), corrects the "
           "integration's drift off the loop closure Phi(q) = 0. Figures from summary.json `mechanism.<plant>`: "
           "platform vs chain = |platform - chain| (the drift: rms / max); chain vs path = |chain tip - FK(station's "
           "setpoint)| (max; n/a where the summary has none); loop residual = max |Phi(q)|; singularity measure = "
           "its minimum over the run and when (0 where a leg or the chain is stretched or folded). A fault latches "
           "the plant (mode 2, state held); the outcome names its kind, its time since the run start and the "
           "platform's z where the plant holds it (`platform_at_end_m`). The figures leave out the rows after the "
           "fault.", ""] + \
        tables.SEED003_HEADER + seed003_rows + [""]
    if delta_text:
        md += [delta_text, ""]
    md += ["## Bilateral teleoperation (issue 24)", "",
           "The bilateral scenarios (deploy/scenarios/bilateral/<name>.yaml, run folders named after their "
           "`scenario:`, docs/bilateral.md): an operator model (the hand) holds the PHANToM Premium master and "
           "moves it along the path it intends; the PHANToM Omni slave follows the master's tip over DDS and, in "
           "these scenarios, meets a wall 20 mm above its home; the force the slave side sends back is rendered on the master "
           "(position-force: the wall's force, position-position: a spring-damper to the slave's tip). Figures "
           "from summary.json `bilateral.<station>` (docs/bilateral.md#metrics): position rms = |x_s - (offset + "
           "scale x_m)| after `analysis.settle_s`, same tick; contact = time the slave's tip is in the wall; force "
           "error rms = in contact, |F_hand + F_env| (transparency: the hand balances the wall), with the mean "
           "magnitudes of both; felt stiffness = least-squares slope of the hand's push into the wall against the "
           "depth of the operator's mapped point (n/a when those depths span < 2 mm, as in a press held at one "
           "depth), beside the wall's k; contact losses = times the slave left the wall while the operator's "
           "mapped point was still inside it; energy = what the master port's rendered force put into the master "
           "(the station's fb_energy_j), what the slave's controller put in beyond its gravity compensation, and "
           "their sum, the energy the channel generated (<= 0: passive; a sweep point with more than 0.05 J is "
           "unstable, docs/sweeps.md).", ""] + \
        tables.BILATERAL_HEADER + bilateral_rows + [""]
    figures_all = figures + step_figures + seed003_figures + bilateral_figures
    for scenario, description, alt in figures_all:
        md += [f"## {scenario}", ""] + ([description, ""] if description else []) + \
              [f"![{scenario}: {alt}](results/{scenario}.svg)", ""]
    docs.mkdir(parents=True, exist_ok=True)
    (docs / "results.md").write_text("\n".join(md))
    return len(figures_all)


def main(repo, argv=None):
    ap = argparse.ArgumentParser(description="Regenerates the results page of the seed 002, seed 000, seed 003 and "
                                             "bilateral experiments from the newest completed runs.")
    ap.add_argument("--runs-root", type=Path, default=repo / "runs", help="folder of run folders (default: runs/)")
    ap.add_argument("--docs", type=Path, default=repo / "docs",
                    help="where results.md and results/<scenario>.svg go (default: docs/)")
    ap.add_argument("--scenarios", type=Path, default=repo / "deploy" / "scenarios",
                    help="scenario files whose runs get a row even when not run yet (default: deploy/scenarios/; "
                         "the bilateral ones in its bilateral/)")
    args = ap.parse_args(argv)
    runs_root, docs = args.runs_root.resolve(), args.docs.resolve()
    try:
        shown_root = runs_root.relative_to(repo)
    except ValueError:
        shown_root = runs_root
    n = render(runs_root, docs, args.scenarios, shown_root)
    print(f"wrote {docs / 'results.md'} and {n} figure(s) in {docs / 'results'}")
    return 0
