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

FIXTURES = REPO / "tests" / "fixtures" / "run_folders"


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


if __name__ == "__main__":
    unittest.main()
