"""collect, tables and schema of the results page, without matplotlib: run-folder reading on small
files written here, and the table cells."""
import json
import math
import sys
import tempfile
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "deploy" / "results_page"))

from teleop_results import collect, schema, tables  # noqa: E402

import seed003_fixture  # noqa: E402

FIXTURES = REPO / "tests" / "fixtures" / "run_folders"
#: The bilateral fixture (a thinned bilateral_pf_wall run, fixtures/README.md says why it is here).
BILATERAL_FIXTURES = Path(__file__).resolve().parent / "fixtures" / "run_folders"
BILATERAL_RUN = next(BILATERAL_FIXTURES.glob("bilateral_pf_wall-*"))


class SchemaTest(unittest.TestCase):
    def test_layout_names_come_from_the_schema(self):
        plant = schema.Layout("plant")
        self.assertEqual(plant.t_ns, "t_ns")
        self.assertEqual(plant.tip_xyz, ("tip_x", "tip_y", "tip_z"))
        self.assertEqual(plant.joint(plant.q, 2), "q2")
        self.assertTrue(plant.is_integer(plant.t_ns))
        self.assertFalse(plant.is_integer("q1"))
        self.assertEqual(plant.unit("tau2"), "N m")
        with self.assertRaisesRegex(AttributeError, "plant CSV has no column 'ref_seq'"):
            plant.ref_seq
        with self.assertRaisesRegex(AttributeError, "no per-joint column 't_ns'"):
            plant.joint(plant.t_ns, 0)
        with self.assertRaises(KeyError):
            schema.Layout("teleporter")

    def test_fixture_headers_are_the_schema_columns(self):
        """Every fixture CSV (written by the real services) has only columns the schema declares."""
        checked = 0
        for run in FIXTURES.iterdir():
            summary = json.loads((run / "summary.json").read_text())
            for name, svc in summary["scenario"]["services"].items():
                if svc["kind"] not in ("plant", "controller"):
                    continue
                header = (run / f"{name}.csv").read_text().split("\n", 1)[0].split(",")
                layout = schema.Layout(svc["kind"])
                law = schema.SCHEMA["laws"].get((svc.get("control") or {}).get("law"), [])
                extra = {c["name"] for c in law}
                for column in header:
                    self.assertTrue(layout.spec(column) or column.rstrip("0123456789") in extra, f"{run.name}/{name}: {column}")
                checked += 1
        self.assertGreaterEqual(checked, 4)


class CollectTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.root = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def run_folder(self, name, status):
        d = self.root / name
        d.mkdir()
        (d / "summary.json").write_text(json.dumps({"run": {"status": status, "start_time_ns": 1}}))
        return d

    def test_newest_completed_run_of_exactly_that_scenario(self):
        self.run_folder("seed002_exp2-20261214T100000-1", "completed")
        self.run_folder("seed002_exp2-20261214T110000-2", "interrupted")
        self.run_folder("seed002_exp2_literal-20261214T120000-3", "completed")
        d, summary = collect.newest_completed_run(self.root, "seed002_exp2")
        self.assertEqual(d.name, "seed002_exp2-20261214T100000-1")
        self.assertEqual(summary["run"]["status"], "completed")
        self.assertEqual(collect.newest_completed_run(self.root, "seed002_exp9"), (None, None))
        names = collect.scenario_names(self.root, None, ["seed002_exp1"], "seed002_")
        self.assertEqual(names, ["seed002_exp1", "seed002_exp2", "seed002_exp2_literal"])

    def test_read_columns_types_from_the_schema_and_skips_short_rows(self):
        c = schema.Layout("controller")
        f = self.root / "ctrl.csv"
        f.write_text(f"{c.ref_seq},{c.ref_t_ns},{c.ref_x},{c.ref_y},{c.ref_z}\n1,10,0.5,0,0\n2,x,nan,0,0\n3,30\n")
        cols = collect.read_columns(f, [c.ref_seq, c.ref_t_ns, c.ref_x], c)
        self.assertEqual(cols[c.ref_seq], [1, 2])
        self.assertEqual(cols[c.ref_t_ns], [10, 0])  # unparsable integer cell -> 0
        self.assertEqual(cols[c.ref_x][0], 0.5)
        self.assertTrue(math.isnan(cols[c.ref_x][1]))
        with self.assertRaisesRegex(ValueError, "no column tip_x"):
            collect.read_columns(f, ["tip_x"], c)

    def test_read_columns_skips_a_cut_last_line_even_with_all_its_fields(self):
        c = schema.Layout("controller")
        f = self.root / "cut.csv"
        f.write_text(f"{c.ref_seq},{c.ref_x}\n1,0.5\n2,0.1234\n3,0.12")  # killed inside "0.1234..."
        self.assertEqual(collect.read_columns(f, [c.ref_x], c)[c.ref_x], [0.5, 0.1234])

    def test_controller_reference_deduplicates_and_interpolates(self):
        c = schema.Layout("controller")
        cols = {c.ref_t_ns: [0, 100, 100, 300, 300], c.ref_seq: [0, 1, 1, 2, 3],
                c.ref_x: [9, 0.0, 0.0, 2.0, 5.0], c.ref_y: [9, 0, 0, 0, 0], c.ref_z: [9, 0, 0, 0, 0]}
        ts, ps = collect.controller_reference(cols)
        self.assertEqual(ts, [100, 300])  # stamp 0 (no reference yet) skipped, seq 1 once, equal stamps collapsed
        self.assertEqual(ps[1][0], 2.0)
        self.assertAlmostEqual(collect.interpolate(ts, ps, 200)[0], 1.0)
        self.assertIsNone(collect.interpolate(ts, ps, 301))
        self.assertAlmostEqual(collect.dist_mm((0, 0, 0), (0.003, 0.004, 0)), 5.0)


class TablesTest(unittest.TestCase):
    def test_number_cells(self):
        self.assertEqual(tables.fnum(0.12345), "0.123")
        self.assertEqual(tables.fnum(None), "n/a")
        self.assertEqual(tables.fnum(math.inf), "n/a")
        self.assertEqual(tables.per_joint([0.1, None, 2], 100, 1), "10.0 / - / 200.0")
        self.assertEqual(tables.triple({"rms_mm": 1, "p99_mm": 2, "max_mm": 3}), "1.000 / 2.000 / 3.000")
        self.assertEqual(tables.triple({"rms_mm": None}), "n/a")
        self.assertEqual(tables.cell("a|b\nc"), "a\\|b c")

    def test_variants_name_their_base_experiment(self):
        self.assertEqual(tables.base_experiment("seed002_exp4_mass110"), "seed002_exp4")
        self.assertTrue(tables.seed002_reports("seed002_exp4_mass110").startswith("(variant of exp4)"))
        self.assertEqual(tables.base_experiment("seed000_exp1_exact", tables.SEED000_EXPERIMENTS),
                         "seed000_exp1_exact")

    def test_fault_outcome_names_kind_and_time_after_the_step(self):
        sr = {"step_time_s": 1.0, "fault": {"kind": "type_ii_singularity", "time_s": 1.738,
                                            "singularity_measure": 0.004, "q_rad": [0.5, 0.6, -0.7],
                                            "commands_ignored": 5000}}
        text = tables.step_outcome(sr)
        self.assertIn("plant fault: type_ii_singularity at 0.738 s after the step", text)
        self.assertIn("5000 commands ignored", text)

    def test_design_of_a_state_feedback_controller(self):
        cfg = {"control": {"law": "state_feedback_integral", "design": "pole_placement", "poles": "critically_damped",
                           "settling_time_s": 2.5, "operating_point": [0, 0, 0]}}
        self.assertEqual(tables.describe_control(cfg),
                         "state_feedback_integral, critically_damped poles, ts = 2.5 s, linearised at [0, 0, 0]")


class BilateralCollectTest(unittest.TestCase):
    """The bilateral section's run data, from the committed thinned bilateral_pf_wall run."""

    @classmethod
    def setUpClass(cls):
        cls.summary = json.loads((BILATERAL_RUN / "summary.json").read_text())

    def test_fixture_headers_are_the_operator_station_and_contact_plant_columns(self):
        for service, kind in (("station", "operator_station"), ("plant", "contact_plant"), ("controller", "controller")):
            header = (BILATERAL_RUN / f"{service}.csv").read_text().split("\n", 1)[0].split(",")
            layout = schema.Layout(kind)
            for column in header:
                self.assertTrue(layout.spec(column), f"{service}: {column}")
        self.assertEqual(self.summary["scenario"]["services"]["station"]["kind"], "station")

    def test_scenario_names_come_from_the_files_scenario_key_and_the_runs(self):
        files = collect.scenario_file_names(REPO / "deploy" / "scenarios" / "bilateral")
        self.assertEqual(sorted(files), sorted(tables.BILATERAL_EXPERIMENTS))
        self.assertEqual(files["bilateral_pf_wall"].name, "pf_wall.yaml")
        with tempfile.TemporaryDirectory() as tmp:
            root = Path(tmp)
            for name in ("bilateral_pf_wall_delayed-20261224T000000-1", "seed002_exp1-20261224T000000-2",
                         "sweep_0123456789ab-20261224T000000-3"):
                (root / name).mkdir()
            names = collect.bilateral_scenario_names(root, REPO / "deploy" / "scenarios" / "bilateral",
                                                     tables.BILATERAL_EXPERIMENTS)
        self.assertEqual(names, tables.BILATERAL_EXPERIMENTS + ["bilateral_pf_wall_delayed"])
        d, summary = collect.newest_completed_run(BILATERAL_FIXTURES, "bilateral_pf_wall")
        self.assertEqual(d, BILATERAL_RUN)
        self.assertEqual(collect.newest_completed_run(BILATERAL_FIXTURES, "bilateral_pf"), (None, None))

    def test_pair_mapping_wall_and_series_of_the_figure(self):
        self.assertEqual(collect.bilateral_pairs(self.summary), [("station", "controller", "plant")])
        data = collect.bilateral_plot_data(BILATERAL_RUN, self.summary, "station", "controller", "plant")
        # offset_m: home = FK(slave's initial_q) = the Omni's home tip, the plant's first row.
        self.assertEqual(data["offset"], (0.0, -0.11, -0.035))
        self.assertEqual(data["scale"], 1.0)
        self.assertEqual(data["notes"], [])
        self.assertAlmostEqual(data["wall"]["z_mm"], -15.0)
        self.assertEqual(data["wall"]["normal"], (0.0, 0.0, -1.0))
        self.assertAlmostEqual(data["master_z_mm"][0], -35.0)  # the master at its home maps onto the slave's
        self.assertAlmostEqual(data["slave_z_mm"][0], -35.0)
        rows = len(data["t_station"])
        self.assertEqual(rows, 301)  # every 40th of 12001 rows
        for key in ("master_z_mm", "intended_z_mm", "hand_fn", "fb_fn", "fb_energy"):
            self.assertEqual(len(data[key]), rows, key)
        self.assertEqual(len(data["env_fn"]), len(data["t_plant"]))
        b = self.summary["bilateral"]["station"]
        # The station's last row is the run's last tick: its fb_energy_j is the summary's master port.
        self.assertEqual(data["fb_energy"][-1], b["energy_master_port_j"])
        # Two contacts (the circle's top passes the wall twice); at 25 rows/s their length is the summary's
        # contact time within a row per edge.
        self.assertEqual(len(data["contact"]), 2)
        self.assertAlmostEqual(sum(t1 - t0 for t0, t1 in data["contact"]), b["contact_s"], delta=4 * 0.04)
        self.assertTrue(all(f >= 0 for f in data["env_fn"]))  # a wall pushes, never pulls
        self.assertIsNone(data["po_energy"])  # passivity none
        self.assertIsNone(data["console"])  # no console schedule, traces at their defaults
        self.assertEqual(data["bilateral"], b)

    def test_offset_from_the_first_rows_when_the_plant_does_not_start_at_its_initial_posture(self):
        p = collect.CONTACT_PLANT
        cols = {p.t_ns: [5], p.tick: [3], "q0": [0.1], "q1": [0.0], "q2": [0.0], p.tip_x: [1], p.tip_y: [2], p.tip_z: [3]}
        offset, note = collect._offset_from_plant({"scenario": {"robots": {"slave": {"initial_q": [0, 0, 0]}}}},
                                                   "slave", cols)
        self.assertIsNone(offset)
        self.assertIn("slave tip - scale x master tip at t = 0", note)
        cols[p.tick], cols["q0"] = [0], [0.0]
        self.assertEqual(collect._offset_from_plant({}, "slave", cols), ((1, 2, 3), None))


class BilateralTablesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.summary = json.loads((BILATERAL_RUN / "summary.json").read_text())

    def test_row_has_the_summarys_bilateral_figures(self):
        b = self.summary["bilateral"]["station"]
        row = tables.bilateral_row("bilateral_pf_wall", BILATERAL_RUN, self.summary, "station", b,
                                   "[svg](results/bilateral_pf_wall.svg)")
        cells = [c.strip() for c in row.strip().strip("|").split(" | ")]
        self.assertEqual(len(cells), len(tables.BILATERAL_HEADER[0].strip("|").split(" | ")))
        self.assertEqual(cells[0], "bilateral_pf_wall")
        self.assertEqual(cells[1], "position_force (force_scale 1)")
        self.assertEqual(cells[2], "circle r 35 mm, period 6 s (xz); wall 1000 N/m")
        self.assertIn(self.summary["run"]["run_id"], cells[3])
        self.assertEqual(cells[4], f"{b['position_rms_mm']:.3f}")
        self.assertEqual(cells[5], f"{b['contact_s']:.3f}")
        self.assertEqual(cells[6], f"{b['force_error_rms_n']:.3f}<br>({b['environment_force_mean_n']:.3f} / "
                                   f"{b['hand_force_mean_n']:.3f})")
        self.assertEqual(cells[7], f"{b['felt_stiffness_n_per_m']:.1f} / 1000")
        self.assertEqual(cells[8], str(b["contact_losses"]))
        self.assertEqual(cells[9], f"{b['energy_master_port_j']:.4f} / {b['energy_slave_port_j']:.4f} / "
                                   f"{b['channel_energy_j']:.4f}")
        self.assertEqual(cells[10], "[svg](results/bilateral_pf_wall.svg)")

    def test_a_press_has_no_felt_stiffness_and_an_error_is_named(self):
        b = dict(self.summary["bilateral"]["station"], felt_stiffness_n_per_m=None)
        row = tables.bilateral_row("bilateral_pf_press", BILATERAL_RUN, self.summary, "station", b, "")
        self.assertIn("| n/a (depths span < 2 mm) / 1000 |", row)
        row = tables.bilateral_row("bilateral_pf_wall", BILATERAL_RUN, self.summary, "station",
                                   {"station": "station", "error": "no CSV of the station"}, "")
        self.assertIn("n/a: no CSV of the station", row)
        self.assertIn("not run yet", tables.bilateral_not_run_row("bilateral_console"))
        self.assertEqual(tables.bilateral_not_run_row("x").count("|"), tables.BILATERAL_HEADER[1].count("|"))

    def test_architecture_names_passivity_console_and_channel_delay(self):
        station = {"feedback": {"law": "position_position", "stiffness_n_per_m": 150, "passivity": "tdpa"},
                   "console": {"events": [{"at_s": 1, "clutch": True}, {"at_s": 2, "clutch": False}]}}
        loop = {"feedback": {"law": "position_position", "stiffness_n_per_m": 150.0, "damping_n_s_per_m": 1.0,
                             "passivity": {"method": "tdpa", "observed_energy_j": 0.1}}}
        self.assertEqual(tables.describe_feedback(loop, station),
                         "position_position (stiffness_n_per_m 150, damping_n_s_per_m 1), passivity tdpa, "
                         "console (2 events)")
        summary = {"delay": {"controller:master/measured_cp": {"injected": {"delay_ms": 50.0}},
                             "station:slave/measured_cp": {"injected": {"delay_ms": 50.0}}}}
        self.assertEqual(tables.channel_delay(summary, "station", "controller",
                                              {"feedback": {"state": {"topic": "slave/measured_cp"}}},
                                              {"reference": {"topic": "master/measured_cp"}}),
                         ", channel delay 50.0 / 50.0 ms")
        self.assertEqual(tables.describe_task({"reference": {"type": "step", "start_m": [0, 0, 0],
                                                             "target_m": [0, 0, 0.03], "time_s": 0.5}},
                                              {"type": "free_space"}),
                         "press: a step of 30 mm at 0.5 s, held; free_space")


class Seed003CollectTest(unittest.TestCase):
    """The seed 003 section's run data, from the synthetic runs of seed003_fixture (the chain_plant layout)."""

    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.root = Path(cls.tmp.name)
        cls.runs = seed003_fixture.build_runs(cls.root)
        cls.summaries = {s: json.loads((d / "summary.json").read_text()) for s, d in cls.runs.items()}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def test_chain_plant_layout_is_the_plants_then_five_more(self):
        names = lambda kind: [c["name"] for c in schema.SCHEMA["csv"][kind]]
        self.assertEqual(names("chain_plant"), names("plant") + ["chain_x", "chain_y", "chain_z", "platform_error_m",
                                                                 "loop_residual_m"])
        layout = schema.Layout("chain_plant")
        self.assertEqual(layout.chain_xyz, ("chain_x", "chain_y", "chain_z"))
        self.assertEqual(layout.unit("loop_residual_m"), "m")
        self.assertEqual(layout.joint(layout.q, 2), "q2")
        for d in self.runs.values():
            header = (d / "plant.csv").read_text().split("\n", 1)[0].split(",")
            self.assertTrue(all(layout.spec(c) for c in header), header)
            header = (d / "station.csv").read_text().split("\n", 1)[0].split(",")
            self.assertTrue(all(schema.Layout("joint_station").spec(c) for c in header), header)
        self.assertEqual(collect.scenario_names(self.root, None, tables.SEED003_EXPERIMENTS, "seed003_"),
                         tables.SEED003_EXPERIMENTS)

    def test_setup_finds_the_plant_model_projection_and_reference(self):
        setup = collect.mechanism_setup(self.runs["seed003_3rrr_lemniscate"], self.summaries["seed003_3rrr_lemniscate"])
        self.assertEqual((setup["plant"], setup["robot"], setup["model"], setup["projection"]),
                         ("plant", "planar", "three_rrr", True))
        self.assertEqual(setup["reference"]["type"], "lemniscate")
        self.assertEqual(setup["mechanism"], self.summaries["seed003_3rrr_lemniscate"]["mechanism"]["plant"])
        setup = collect.mechanism_setup(self.runs["seed003_delta4_zline_drift"],
                                        self.summaries["seed003_delta4_zline_drift"])
        self.assertEqual((setup["model"], setup["projection"], setup["reference"]["type"]), ("delta4", False, "line"))
        summary = dict(self.summaries["seed003_delta4_zline"])
        del summary["mechanism"]
        setup = collect.mechanism_setup(self.runs["seed003_delta4_zline"], summary)
        self.assertEqual((setup["plant"], setup["model"], setup["mechanism"]), ("plant", "delta4", None))

    def test_plot_data_drops_the_rows_after_the_fault(self):
        d, summary = self.runs["seed003_delta4_zline"], self.summaries["seed003_delta4_zline"]
        data = collect.mechanism_plot_data(d, summary, collect.mechanism_setup(d, summary))
        fault_s = summary["mechanism"]["plant"]["fault"]["time_s"]
        self.assertEqual(data["fault"]["kind"], "workspace_boundary")
        self.assertTrue(data["t"] and data["t"][-1] <= fault_s)
        self.assertEqual(len(data["t"]) + data["dropped"], summary["mechanism"]["plant"]["rows"])
        self.assertEqual(len(data["t"]), summary["mechanism"]["plant"]["assembled_rows"])
        for key in ("tip", "chain", "singularity", "platform_error", "loop_residual"):
            self.assertEqual(len(data[key]), len(data["t"]), key)
        self.assertAlmostEqual(data["t"][0], 0.0)
        self.assertAlmostEqual(data["chain"][0][2], seed003_fixture.Z_START_M)
        d, summary = self.runs["seed003_3rrr_lemniscate"], self.summaries["seed003_3rrr_lemniscate"]
        data = collect.mechanism_plot_data(d, summary, collect.mechanism_setup(d, summary))
        self.assertEqual((data["dropped"], data["fault"], data["model"]), (0, None, "three_rrr"))
        self.assertEqual(len(data["t"]), summary["mechanism"]["plant"]["rows"])

    def test_plot_data_stops_at_a_fault_mode_row_without_a_summary_fault(self):
        d, summary = self.runs["seed003_delta4_zline"], self.summaries["seed003_delta4_zline"]
        setup = collect.mechanism_setup(d, summary)
        setup["mechanism"] = dict(setup["mechanism"], fault=None)
        data = collect.mechanism_plot_data(d, summary, setup)
        self.assertEqual(len(data["t"]), summary["mechanism"]["plant"]["assembled_rows"])
        self.assertIsNone(data["fault"])


class Seed003TablesTest(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        cls.tmp = tempfile.TemporaryDirectory()
        cls.root = Path(cls.tmp.name)
        cls.runs = seed003_fixture.build_runs(cls.root)
        cls.summaries = {s: json.loads((d / "summary.json").read_text()) for s, d in cls.runs.items()}
        cls.setups = {s: collect.mechanism_setup(d, cls.summaries[s]) for s, d in cls.runs.items()}

    @classmethod
    def tearDownClass(cls):
        cls.tmp.cleanup()

    def cells(self, scenario, plot="[svg](results/x.svg)"):
        row = tables.seed003_row(scenario, self.runs[scenario], self.summaries[scenario], self.setups[scenario], plot)
        cells = [c.strip() for c in row.strip().strip("|").split(" | ")]
        self.assertEqual(len(cells), len(tables.SEED003_HEADER[0].strip("|").split(" | ")), row)
        return cells

    def test_lemniscate_row(self):
        m = self.summaries["seed003_3rrr_lemniscate"]["mechanism"]["plant"]
        cells = self.cells("seed003_3rrr_lemniscate", "[svg](results/seed003_3rrr_lemniscate.svg)")
        self.assertEqual(cells[:4], ["seed003_3rrr_lemniscate", "3RRR-(RRR)v, lemniscate 6 x 3 cm, 10 s (xy)", "on",
                                     tables.SEED003["seed003_3rrr_lemniscate"]])
        self.assertIn(self.summaries["seed003_3rrr_lemniscate"]["run"]["run_id"], cells[4])
        self.assertIn("2026-12-28 00:00 UTC", cells[4])
        self.assertEqual(cells[5], f"{m['platform_error_mm']['rms']:.2g} / {m['platform_error_mm']['max']:.2g}")
        self.assertEqual(cells[6], "0.05")
        self.assertEqual(cells[7], f"{m['loop_residual_max_m']:.2g}")
        self.assertEqual(cells[8], f"{m['singularity_measure_min']:.3g} (at {m['singularity_measure_min_at_s']:.3f} s)")
        self.assertEqual(cells[9], "assembled to the end")
        self.assertEqual(cells[10], "[svg](results/seed003_3rrr_lemniscate.svg)")

    def test_delta_rows_name_the_fault_and_the_platforms_z(self):
        for scenario, projection in (("seed003_delta4_zline", "on"), ("seed003_delta4_zline_drift", "off")):
            m = self.summaries[scenario]["mechanism"]["plant"]
            cells = self.cells(scenario)
            self.assertEqual(cells[1], "Delta-4 (4-RUSR), line from z=-0.30 m at 2 mm/s for 30 s")
            self.assertEqual(cells[2], projection)
            self.assertEqual(cells[3], tables.SEED003[scenario])
            self.assertEqual(cells[6], "n/a")  # chain_path_error_mm null
            self.assertTrue(cells[9].startswith(f"fault workspace_boundary at {m['fault']['time_s']:.3f} s, "
                                                f"platform z = {m['platform_at_end_m'][2]:.6f} m"), cells[9])
            self.assertIn("7600 commands ignored", cells[9])

    def test_row_without_mechanism_figures_and_rows_without_a_run(self):
        setup = dict(self.setups["seed003_delta4_zline"], mechanism=None)
        row = tables.seed003_row("seed003_delta4_zline", self.runs["seed003_delta4_zline"],
                                 self.summaries["seed003_delta4_zline"], setup, "p")
        self.assertIn("n/a: no mechanism.plant in summary.json", row)
        self.assertEqual(row.count("|"), tables.SEED003_HEADER[1].count("|"))
        for scenario in tables.SEED003_EXPERIMENTS + ["seed003_delta4_zline_fast"]:
            row = tables.seed003_not_run_row(scenario)
            self.assertIn("not run yet", row)
            self.assertEqual(row.count("|"), tables.SEED003_HEADER[1].count("|"))
        self.assertIn("(variant of delta4_zline) assembled for 28 s", tables.seed003_not_run_row("seed003_delta4_zline_fast"))
        self.assertEqual(tables.seed003_reports("seed003_delta4_zline_drift"), tables.SEED003["seed003_delta4_zline_drift"])

    def test_paths_and_outcomes(self):
        self.assertEqual(tables.describe_path({"type": "line", "start_m": [0, 0, -0.3], "velocity_m_s": -0.002}),
                         "line from z=-0.30 m at 2 mm/s")
        self.assertEqual(tables.describe_path({"type": "line", "start_m": [0.01, 0, -0.3], "velocity_m_s": [0, 0, -0.002],
                                               "duration_s": 20}), "line from (0.01, 0, -0.3) m at 2 mm/s for 20 s")
        self.assertEqual(tables.describe_path({"type": "lemniscate", "center_m": [0.01, 0, 0], "half_width_m": 0.03,
                                               "half_height_m": 0.015, "period_s": 10}),
                         "lemniscate 6 x 3 cm, 10 s around (0.01, 0, 0) m")
        self.assertEqual(tables.describe_path({"type": "line"}), "line (incomplete reference)")
        self.assertEqual(tables.mechanism_outcome({"rows": 100, "assembled_rows": 80, "last_assembled_s": 7.9,
                                                   "fault": None}), "assembled for 80 of 100 rows, last at 7.900 s")
        self.assertEqual(tables.projection_cell({"projection": None}), "n/a")

    def test_paragraph_same_boundary(self):
        text = tables.delta_paragraph(self.setups)
        self.assertIn("with projection (`seed003_delta4_zline`) the plant faults (workspace_boundary) at 22.380 s", text)
        self.assertIn("without projection (`seed003_delta4_zline_drift`) the plant faults (workspace_boundary) at "
                      "22.381 s", text)
        self.assertIn("differ by 1.0 ms", text)
        self.assertIn("the boundary is the workspace's, not the drift's", text)
        self.assertNotIn("the drift moves it", text)
        z = self.summaries["seed003_delta4_zline"]["mechanism"]["plant"]["platform_at_end_m"][2]
        self.assertIn(f"z = {z:.6f} m with projection ({1e6 * (z - tables.Z_FULL_STRETCH_M):.1f} um above z*)", text)
        self.assertIn("z* = -0.344819 m is the model's full stretch of the legs for the default dimensions", text)

    def test_paragraph_drift_moves_the_boundary(self):
        with tempfile.TemporaryDirectory() as tmp:
            runs = seed003_fixture.build_runs(Path(tmp), drift_fault_s=22.6)
            setups = {s: collect.mechanism_setup(d, json.loads((d / "summary.json").read_text()))
                      for s, d in runs.items()}
        text = tables.delta_paragraph(setups)
        self.assertIn("the drift moves it by +0.220 s (later without projection)", text)
        self.assertNotIn("the boundary is the workspace's", text)
        self.assertIn("below z*", text)  # the drifting platform held past the full stretch
        # Just under 2 ms is still the same boundary; the order of the flags, not the names, says which is which.
        setups["seed003_delta4_zline_drift"]["mechanism"]["fault"]["time_s"] = 22.38 + 0.0019
        self.assertIn("the boundary is the workspace's, not the drift's", tables.delta_paragraph(setups))
        swapped = {"seed003_delta4_zline": dict(setups["seed003_delta4_zline"], projection=False),
                   "seed003_delta4_zline_drift": dict(setups["seed003_delta4_zline_drift"], projection=True)}
        self.assertIn("with projection (`seed003_delta4_zline_drift`)", tables.delta_paragraph(swapped))

    def test_paragraph_needs_both_runs_and_says_when_one_did_not_fault(self):
        self.assertEqual(tables.delta_paragraph({"seed003_delta4_zline": self.setups["seed003_delta4_zline"]}), "")
        setups = dict(self.setups)
        setups["seed003_delta4_zline"] = dict(setups["seed003_delta4_zline"],
                                              mechanism=dict(setups["seed003_delta4_zline"]["mechanism"], fault=None,
                                                             assembled_rows=300))
        text = tables.delta_paragraph(setups)
        self.assertIn("with projection (`seed003_delta4_zline`) it assembled to the end", text)
        self.assertNotIn("differ by", text)


if __name__ == "__main__":
    unittest.main()
