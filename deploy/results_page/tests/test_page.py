"""The results page rendered by the real command (deploy/results, which installs matplotlib when it is
missing) from the committed fixture run folders (tests/fixtures/run_folders: real short runs, rows trimmed)
into a temporary folder."""
import json
import shutil
import subprocess
import sys
import tempfile
import unittest
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "deploy" / "results_page"))

from teleop_results import tables  # noqa: E402

import seed003_fixture  # noqa: E402

FIXTURES = REPO / "tests" / "fixtures" / "run_folders"
#: The bilateral fixture (a thinned bilateral_pf_wall run; fixtures/README.md says why it is here).
BILATERAL_FIXTURES = Path(__file__).resolve().parent / "fixtures" / "run_folders"
SVG = "{http://www.w3.org/2000/svg}"


def svg_text(path):
    root = ET.parse(path).getroot()
    assert root.tag == f"{SVG}svg", root.tag
    return root, "".join(root.itertext())


def render(docs, runs_root=FIXTURES):
    r = subprocess.run([str(REPO / "deploy" / "results"), "--runs-root", str(runs_root), "--docs", str(docs)],
                       capture_output=True, text=True)
    if r.returncode != 0:
        raise AssertionError(f"deploy/results failed ({r.returncode}):\n{r.stdout}\n{r.stderr}")
    return r


class PageTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.docs = Path(cls.tmp.name) / "docs"
        cls.output = render(cls.docs)
        cls.page = (cls.docs / "results.md").read_text()
        cls.runs = {}
        for d in FIXTURES.iterdir():
            summary = json.loads((d / "summary.json").read_text())
            cls.runs[summary["scenario"]["scenario"]] = (d, summary)

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def row(self, scenario):
        rows = [line for line in self.page.splitlines() if line.startswith(f"| {scenario} |")]
        self.assertTrue(rows, f"no table row for {scenario}")
        return rows[0]

    def test_fixture_has_both_seeds(self):
        self.assertIn("seed002_exp4", self.runs)
        self.assertIn("seed000_exp1", self.runs)
        self.assertIn("wrote", self.output.stdout)

    def test_seed002_row_has_the_summary_figures(self):
        d, summary = self.runs["seed002_exp4"]
        row = self.row("seed002_exp4")
        self.assertIn(summary["run"]["run_id"], row)
        for robot in ("master", "slave"):
            t = summary["tracking"][robot]
            self.assertIn(f"{t['rms_mm']:.3f} / {t['p99_mm']:.3f} / {t['max_mm']:.3f}", row)
        slave = summary["tracking"]["slave"]
        self.assertIn(f"{slave['lag_rms_mm']:.3f} / {slave['lag_max_mm']:.3f} (shift 500 ms)", row)
        self.assertIn(tables.SEED_REPORTS["seed002_exp4"], row)

    def test_delay_rows_have_injected_measured_and_estimated(self):
        _, summary = self.runs["seed002_exp4"]
        self.assertTrue(summary["delay"])
        for key, d in summary["delay"].items():
            line = next(l for l in self.page.splitlines() if f"| `{key}` |" in l)
            self.assertIn(f"| {d['injected']['delay_ms']:.1f} | {d['measured_ms']['p50']:.1f} |", line)
            if d.get("estimator"):
                self.assertIn(f"| {d['estimator']['forward_ms']['p50']:.1f} |", line)

    def test_seed000_row_has_the_step_response(self):
        _, summary = self.runs["seed000_exp1"]
        sr = summary["step_response"]["spm"]
        row = self.row("seed000_exp1")
        self.assertIn(f"{max(sr['settling_time_s']):.3f}<br>(" +
                      " / ".join(f"{v:.3f}" for v in sr["settling_time_s"]) + ")", row)
        self.assertIn(" / ".join(f"{100 * v:.1f}" for v in sr["overshoot"]), row)
        self.assertIn(" / ".join(f"{1e3 * v:.2f}" for v in sr["steady_state_error_rad"]), row)
        self.assertIn(sr["outcome"], row)
        self.assertIn("state_feedback_integral, critically_damped poles, ts = 2.5 s", row)

    def test_scenarios_without_a_run_say_so(self):
        self.assertIn("not run yet", self.row("seed002_exp1"))
        self.assertIn("not run yet", self.row("seed000_exp4"))
        for scenario in tables.SEED003_EXPERIMENTS:
            self.assertIn("not run yet", self.row(scenario))

    def test_every_plot_is_a_valid_svg_and_linked(self):
        for scenario in self.runs:
            f = self.docs / "results" / f"{scenario}.svg"
            self.assertTrue(f.is_file(), f)
            root = ET.parse(f).getroot()
            self.assertEqual(root.tag, f"{SVG}svg")
            self.assertGreater(len(list(root.iter(f"{SVG}path"))), 10, f"{f}: no drawn data")
            text = "".join(root.itertext())
            self.assertIn(scenario, text)  # the title
            self.assertIn(f"[svg](results/{scenario}.svg)", self.row(scenario))
            self.assertIn(f"](results/{scenario}.svg)", self.page.split("## " + scenario, 1)[1])
        self.assertEqual(sorted(p.stem for p in (self.docs / "results").iterdir()), sorted(self.runs))

    def test_seed002_plot_has_both_panels_and_the_lag_series(self):
        text = "".join(ET.parse(self.docs / "results" / "seed002_exp4.svg").getroot().itertext())
        for label in ("(a) tip trajectories", "(b) tracking error", "reference", "master tip", "slave tip",
                      "slave lag, ref shifted 500 ms", "settle"):
            self.assertIn(label, text)

    def test_step_plot_has_joints_targets_and_prediction(self):
        text = "".join(ET.parse(self.docs / "results" / "seed000_exp1.svg").getroot().itertext())
        for label in ("q0 - start", "q1 - start", "q2 - start", "targets", "+/-5 % band", "predicted ts (linear)"):
            self.assertIn(label, text)

    def test_same_runs_give_the_same_figures(self):
        with tempfile.TemporaryDirectory() as other:
            render(Path(other))
            for scenario in self.runs:
                name = f"results/{scenario}.svg"
                self.assertEqual((Path(other) / name).read_bytes(), (self.docs / name).read_bytes(), name)


class FaultPageTest(unittest.TestCase):
    """A seed 000 run whose plant faulted: the fixture's step run, renamed seed000_exp4 and given the
    fault a Type-II singularity leaves in summary.json."""

    def test_fault_is_named_in_the_row_and_drawn(self):
        source = next(d for d in FIXTURES.iterdir() if d.name.startswith("seed000_exp1-"))
        with tempfile.TemporaryDirectory() as tmp:
            runs = Path(tmp) / "runs"
            run = runs / source.name.replace("seed000_exp1", "seed000_exp4")
            shutil.copytree(source, run)
            summary = json.loads((run / "summary.json").read_text())
            summary["scenario"]["scenario"] = "seed000_exp4"
            sr = summary["step_response"]["spm"]
            sr["fault"] = {"kind": "type_ii_singularity", "time_s": sr["step_time_s"] + 0.738, "q_rad": [0.5, 0.5, -0.6],
                           "singularity_measure": 0.004, "commands_ignored": 6000}
            sr["stable"] = False
            (run / "summary.json").write_text(json.dumps(summary))
            render(Path(tmp) / "docs", runs)
            page = (Path(tmp) / "docs" / "results.md").read_text()
            row = next(l for l in page.splitlines() if l.startswith("| seed000_exp4 |"))
            self.assertIn("plant fault: type_ii_singularity at 0.738 s after the step", row)
            self.assertIn(tables.SEED000["seed000_exp4"][2], row)
            text = "".join(ET.parse(Path(tmp) / "docs" / "results" / "seed000_exp4.svg").getroot().itertext())
            self.assertIn("plant fault: type_ii_singularity at 0.738 s", text)
            self.assertIn("Red: the plant's fault", text)


class BilateralPageTest(unittest.TestCase):
    """The bilateral section rendered by deploy/results from the thinned bilateral_pf_wall run alone: its row,
    the other bilateral scenarios and the seed tables without runs, and its figure."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.docs = Path(cls.tmp.name) / "docs"
        render(cls.docs, BILATERAL_FIXTURES)
        cls.page = (cls.docs / "results.md").read_text()
        cls.run_dir = next(BILATERAL_FIXTURES.glob("bilateral_pf_wall-*"))
        cls.summary = json.loads((cls.run_dir / "summary.json").read_text())

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def row(self, scenario):
        rows = [line for line in self.page.splitlines() if line.startswith(f"| {scenario} |")]
        self.assertEqual(len(rows), 1, f"table rows of {scenario}")
        return rows[0]

    def test_the_section_follows_the_seed_tables_and_precedes_the_figures(self):
        seed000 = self.page.index("## Seed 000: 4B-SPM step responses")
        section = self.page.index("## Bilateral teleoperation (issue 24)")
        self.assertLess(seed000, section)
        self.assertLess(section, self.page.index("## bilateral_pf_wall"))
        self.assertIn(tables.BILATERAL_HEADER[0], self.page[section:])
        self.assertIn("not run yet", self.row("seed002_exp4"))  # the seed rows are there without their runs
        self.assertIn("not run yet", self.row("seed000_exp1"))

    def test_row_has_the_summarys_bilateral_figures_and_the_others_say_not_run(self):
        b = self.summary["bilateral"]["station"]
        row = self.row("bilateral_pf_wall")
        self.assertIn(self.summary["run"]["run_id"], row)
        for text in ("position_force (force_scale 1)", f"| {b['position_rms_mm']:.3f} | {b['contact_s']:.3f} |",
                     f"| {b['felt_stiffness_n_per_m']:.1f} / {b['wall_stiffness_n_per_m']:.0f} | {b['contact_losses']} |",
                     f"| {b['energy_master_port_j']:.4f} / {b['energy_slave_port_j']:.4f} / {b['channel_energy_j']:.4f} |",
                     "[svg](results/bilateral_pf_wall.svg)"):
            self.assertIn(text, row)
        for scenario in tables.BILATERAL_EXPERIMENTS[1:]:
            self.assertIn("not run yet", self.row(scenario))
        self.assertIn("](results/bilateral_pf_wall.svg)", self.page.split("## bilateral_pf_wall", 1)[1])
        self.assertEqual(sorted(p.name for p in (self.docs / "results").iterdir()), ["bilateral_pf_wall.svg"])

    def test_the_figure_has_its_panels_axes_and_series(self):
        root, text = svg_text(self.docs / "results" / "bilateral_pf_wall.svg")
        self.assertGreater(len(list(root.iter(f"{SVG}path"))), 20, "no drawn data")
        for label in ("bilateral_pf_wall", "(a) tip z, master mapped into the slave's frame (position_force)",
                      "(b) force along the wall's normal", "(c) energy of the ports",
                      "time since run start [s]", "z [mm]", "force [N]", "energy [J]",
                      "master tip (mapped): station", "slave tip: plant", "operator's intended point (mapped)",
                      "wall surface (z = -15 mm, k = 1000 N/m)", "slave in contact", "settle",
                      "environment on the slave, F_env . n", "hand into the wall, -F_hand . n",
                      "rendered on the master, F_fb . n", "master port, fb_energy_j",
                      "slave port (summary, at the end)", "channel (summary, at the end)",
                      "offset (0, -110, -35) mm"):
            self.assertIn(label, text)
        for absent in ("(d) console", "po_energy_j"):
            self.assertNotIn(absent, text)

    def test_the_figure_function_draws_the_console_and_the_tdpa_observer(self):
        """write_bilateral on the fixture's series with console traces and a TDPA observer's energy added
        (under the interpreter deploy/results draws with: Debian's python3 with matplotlib)."""
        sys.path.insert(0, str(REPO / "deploy" / "lib"))
        from matplotlib_setup import SYSTEM_PYTHON, has_matplotlib  # noqa: E402
        python = sys.executable if has_matplotlib(sys.executable) else SYSTEM_PYTHON
        out = Path(self.tmp.name) / "console.svg"
        script = (
            "import json, sys\n"
            "from pathlib import Path\n"
            f"sys.path.insert(0, {str(REPO / 'deploy' / 'results_page')!r})\n"
            "from teleop_results import collect, plots\n"
            f"run = Path({str(self.run_dir)!r})\n"
            "summary = json.loads((run / 'summary.json').read_text())\n"
            "d = collect.bilateral_plot_data(run, summary, 'station', 'controller', 'plant')\n"
            "n = len(d['t_station'])\n"
            "d['console'] = {'operator_present': [1] * (n // 2) + [0] * (n - n // 2), 'clutch': [0] * n,\n"
            "                'fb_gain': [min(1.0, 2.0 * i / n) for i in range(n)]}\n"
            "d['po_energy'] = [0.001 * i / n for i in range(n)]\n"
            "d['passivity'] = 'tdpa'\n"
            f"plots.write_bilateral(Path({str(out)!r}), 'bilateral_console_check', d)\n")
        r = subprocess.run([python, "-c", script], capture_output=True, text=True)
        self.assertEqual(r.returncode, 0, r.stderr)
        _, text = svg_text(out)
        for label in ("bilateral_console_check", "(a) tip z, master mapped into the slave's frame (position_force, tdpa)",
                      "(c) energy of the ports", "TDPA observer, po_energy_j", "(d) console", "console",
                      "operator_present", "clutch", "fb_gain", "time since run start [s]"):
            self.assertIn(label, text)

    def test_same_run_gives_the_same_figure(self):
        with tempfile.TemporaryDirectory() as other:
            render(Path(other), BILATERAL_FIXTURES)
            name = "results/bilateral_pf_wall.svg"
            self.assertEqual((Path(other) / name).read_bytes(), (self.docs / name).read_bytes())


class Seed003PageTest(unittest.TestCase):
    """The seed 003 section rendered by deploy/results from the synthetic runs of seed003_fixture, a variant
    (seed003_delta4_zline_fast) and a run whose plant CSV is broken: rows, the Delta paragraph and the figures."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.runs_root = Path(cls.tmp.name) / "runs"
        cls.runs = seed003_fixture.build_runs(cls.runs_root)
        cls.runs["seed003_delta4_zline_fast"] = seed003_fixture.build_run(cls.runs_root, "seed003_delta4_zline_fast",
                                                                          fault_s=11.0)
        broken = seed003_fixture.build_run(cls.runs_root, "seed003_3rrr_broken")
        (broken / "plant.csv").write_text("t_ns,tick\n1,0\n")
        cls.docs = Path(cls.tmp.name) / "docs"
        cls.output = render(cls.docs, cls.runs_root)
        cls.page = (cls.docs / "results.md").read_text()
        cls.summaries = {s: json.loads((d / "summary.json").read_text()) for s, d in cls.runs.items()}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def row(self, scenario):
        rows = [line for line in self.page.splitlines() if line.startswith(f"| {scenario} |")]
        self.assertEqual(len(rows), 1, f"table rows of {scenario}")
        return rows[0]

    def test_title_and_the_section_between_seed_000_and_bilateral(self):
        self.assertTrue(self.page.startswith("# Results: seed 002, seed 000 and seed 003 experiments, bilateral "
                                             "teleoperation\n"))
        seed000 = self.page.index("## Seed 000: 4B-SPM step responses")
        section = self.page.index("## Seed 003: parallel mechanisms driven through a virtual chain (issue 25)")
        bilateral = self.page.index("## Bilateral teleoperation (issue 24)")
        self.assertLess(seed000, section)
        self.assertLess(section, bilateral)
        self.assertIn(tables.SEED003_HEADER[0], self.page[section:bilateral])
        order = [self.page.index(f"| {s} |") for s in tables.SEED003_EXPERIMENTS +
                 ["seed003_3rrr_broken", "seed003_delta4_zline_fast"]]
        self.assertEqual(order, sorted(order))
        self.assertTrue(all(section < i < bilateral for i in order))
        self.assertIn("wrote", self.output.stdout)

    def test_rows_carry_the_figures_and_the_summarys_figures(self):
        for scenario in self.runs:
            row = self.row(scenario)
            self.assertIn(self.summaries[scenario]["run"]["run_id"], row)
            self.assertTrue(row.endswith(f"| [svg](results/{scenario}.svg) |"), row)
            self.assertIn(f"](results/{scenario}.svg)", self.page.split(f"## {scenario}\n", 1)[1])
        self.assertIn("| 3RRR-(RRR)v, lemniscate 6 x 3 cm, 10 s (xy) | on |", self.row("seed003_3rrr_lemniscate"))
        self.assertIn("| assembled to the end |", self.row("seed003_3rrr_lemniscate"))
        self.assertIn("| off | (not in the seed: the same line without drift correction) |",
                      self.row("seed003_delta4_zline_drift"))
        self.assertIn("fault workspace_boundary at 22.380 s, platform z = ", self.row("seed003_delta4_zline"))
        self.assertIn("(variant of delta4_zline)", self.row("seed003_delta4_zline_fast"))
        self.assertIn("fault workspace_boundary at 11.000 s", self.row("seed003_delta4_zline_fast"))

    def test_a_broken_run_folder_does_not_stop_the_page(self):
        row = self.row("seed003_3rrr_broken")
        self.assertIn("no plot: ", row)
        self.assertIn("no column", row)
        self.assertFalse((self.docs / "results" / "seed003_3rrr_broken.svg").exists())
        self.assertNotIn("## seed003_3rrr_broken", self.page)

    def test_the_paragraph_under_the_table(self):
        section = self.page.split("## Seed 003", 1)[1].split("## Bilateral", 1)[0]
        paragraph = next(line for line in section.splitlines() if line.startswith("Delta-4 on the Z line: "))
        self.assertGreater(section.index(paragraph), section.index(tables.SEED003_HEADER[0]))
        self.assertIn("22.380 s", paragraph)
        self.assertIn("22.381 s", paragraph)
        self.assertIn("the boundary is the workspace's, not the drift's", paragraph)
        self.assertIn("z* = -0.344819 m is the model's full stretch of the legs for the default dimensions", paragraph)

    def test_figures_are_written_with_their_panels(self):
        for scenario in self.runs:
            root, text = svg_text(self.docs / "results" / f"{scenario}.svg")
            self.assertGreater(len(list(root.iter(f"{SVG}path"))), 10, f"{scenario}: no drawn data")
            self.assertIn(scenario, text)
        _, text = svg_text(self.docs / "results" / "seed003_3rrr_lemniscate.svg")
        for label in ("(a) platform and chain in the plane", "(b) drift off the chain and loop residual",
                      "virtual chain (chain_x, chain_y)", "platform (tip_x, tip_y): plant", "x [mm]", "y [mm]",
                      "|platform - chain|, platform_error_m", "loop residual |Phi(q)|, loop_residual_m"):
            self.assertIn(label, text)
        self.assertNotIn("fault", text)
        _, text = svg_text(self.docs / "results" / "seed003_delta4_zline_drift.svg")
        for label in ("(a) platform and chain z", "(b) singularity measure", "(c) loop residual",
                      "virtual chain, chain_z", "platform, tip_z: plant", "z* = -0.344819 m (full stretch)",
                      "fault workspace_boundary at 22.381 s", "singularity_measure", "z [m]",
                      "the 76 rows after it"):
            self.assertIn(label, text)
        self.assertEqual(sorted(p.stem for p in (self.docs / "results").iterdir()), sorted(self.runs))

    def test_same_runs_give_the_same_figures(self):
        with tempfile.TemporaryDirectory() as other:
            render(Path(other), self.runs_root)
            for scenario in self.runs:
                name = f"results/{scenario}.svg"
                self.assertEqual((Path(other) / name).read_bytes(), (self.docs / name).read_bytes(), name)

    def test_scenarios_without_a_run_say_so_and_no_paragraph(self):
        with tempfile.TemporaryDirectory() as tmp:
            runs = Path(tmp) / "runs"
            seed003_fixture.build_run(runs, "seed003_delta4_zline")
            render(Path(tmp) / "docs", runs)
            page = (Path(tmp) / "docs" / "results.md").read_text()
        rows = {s: next(l for l in page.splitlines() if l.startswith(f"| {s} |")) for s in tables.SEED003_EXPERIMENTS}
        self.assertIn("not run yet", rows["seed003_3rrr_lemniscate"])
        self.assertIn("not run yet", rows["seed003_delta4_zline_drift"])
        self.assertIn("[svg](results/seed003_delta4_zline.svg)", rows["seed003_delta4_zline"])
        self.assertNotIn("Delta-4 on the Z line: ", page)


class RobustnessSectionTest(unittest.TestCase):
    """deploy/robustness --doc writes docs/results/robustness.md; the page includes it as written."""

    def test_the_robustness_table_is_included_when_present(self):
        with tempfile.TemporaryDirectory() as tmp:
            docs = Path(tmp) / "docs"
            (docs / "results").mkdir(parents=True)
            (docs / "results" / "robustness.md").write_text("| model error | today |\n|---|---|\n| exact model | 0.26 |\n")
            render(docs)
            page = (docs / "results.md").read_text()
            self.assertIn("robustness of the predictor to model errors", page)
            self.assertIn("| exact model | 0.26 |", page)


if __name__ == "__main__":
    unittest.main()

