"""A point's row from summary.json, the stability verdict, the boundaries and the CSV/JSON files."""
import csv
import json
import math
import sys
import tempfile
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "deploy" / "sweep_tool"))

from teleop_sweep import rows, spec  # noqa: E402

STABILITY = spec.Stability(max_lag_mm=20, max_saturated_fraction=0.05)


def point(controller="forward_amortized", delay_s=0.5, jitter_s=0.0, loss=0.0, qos="best_effort", time="lockstep"):
    return spec.Point(controller, delay_s, jitter_s, "normal" if jitter_s else "none", loss, qos, time)


def summary(lag_max=0.4, lag_rms=0.26, end_stops=0, saturated=33, nonfinite=0, safe_stops=0, status="completed",
            final_mode="following", error=None, estimate=500.2, bound=500.4):
    """A summary.json as the launcher writes it (docs/summary.md), with the keys a row reads."""
    slave = {"rms_mm": 18.3, "p99_mm": 18.4, "max_mm": 18.5, "lag_rms_mm": lag_rms, "lag_p99_mm": 0.32,
             "lag_max_mm": lag_max}
    if error:
        slave = {"rms_mm": None, "max_mm": None, "samples": 0, "error": error}
    return {
        "run": {"status": status},
        "tracking": {"master": {"rms_mm": 0.113, "p99_mm": 0.127, "max_mm": 0.127}, "slave": slave},
        "delay": {
            "controller:master/measured_cp": {"service": "controller", "injected": {"delay_ms": 0.0}},
            "plant:slave/servo_jf": {
                "service": "plant", "topic": "slave/servo_jf", "injected": {"delay_ms": 500.0},
                "measured_ms": {"p50": 500.7},
                "estimator": {"forward_ms": {"p50": estimate}, "one_way_bound_ms": bound, "sent": 1000, "lost": 100}}},
        "loops": {
            "station": {"kind": "station", "robot": "master"},
            "plant": {"kind": "plant", "robot": "slave", "end_stop_hits": end_stops,
                      "safe_stop_entries": safe_stops, "final_mode": final_mode},
            "controller": {"kind": "controller", "robot": "slave", "commands_sent": 10000,
                           "saturated_commands": saturated, "undefined_model_ticks": nonfinite},
            "delay_estimator": {"kind": "delay_estimator", "robot": ""}},
        "host_load": None,
    }


class RowTest(unittest.TestCase):
    def test_figures_come_from_the_summarys_robots_and_the_plants_command_link(self):
        row = rows.make_row(point(), ["delay"], summary(), STABILITY, wall_s=2.5)
        self.assertEqual(list(row), rows.COLUMNS)
        self.assertEqual((row["master_rms_mm"], row["slave_rms_mm"], row["slave_lag_max_mm"]), (0.113, 18.3, 0.4))
        self.assertEqual(row["measured_delay_p50_ms"], 500.7)
        self.assertAlmostEqual(row["estimator_error_ms"], 0.2)
        self.assertAlmostEqual(row["estimator_bound_error_ms"], 0.4)
        self.assertAlmostEqual(row["estimator_lost_fraction"], 0.1)
        self.assertAlmostEqual(row["saturated_fraction"], 0.0033)
        self.assertEqual((row["blocks"], row["status"], row["wall_s"]), ("delay", "completed", 2.5))
        self.assertEqual(row["id"], point().id)

    def test_a_point_without_a_summary_is_a_row_with_its_status(self):
        row = rows.make_row(point(), ["delay"], None, STABILITY, status="launcher exit 1: prepare: failed")
        self.assertEqual(row["status"], "launcher exit 1: prepare: failed")
        self.assertEqual(row["stable"], "n/a")
        self.assertIn("launcher exit 1", row["reason"])
        self.assertIsNone(row["slave_rms_mm"])

    def test_a_failed_launch_keeps_the_summarys_failure(self):
        row = rows.make_row(point(), ["d"], summary(status="failed: supervise: service 'plant' crashed"), STABILITY,
                            status="launcher exit 1: ...")
        self.assertEqual(row["status"], "failed: supervise: service 'plant' crashed")
        self.assertEqual(row["stable"], "n/a")


class StabilityTest(unittest.TestCase):
    def verdict(self, **kw):
        row = rows.make_row(point(), ["d"], summary(**kw), STABILITY)
        return row["stable"], row["reason"]

    def test_bounded_error_without_limits_is_stable(self):
        stable, reason = self.verdict()
        self.assertEqual(stable, "yes")
        self.assertIn("lag error max 0.4 mm <= 20 mm", reason)

    def test_each_criterion_alone_makes_a_point_unstable(self):
        cases = {
            "lag error max 25 mm > 20 mm": dict(lag_max=25.0),
            "end stops hit in 12 steps": dict(end_stops=12),
            "plant safe stop entered 2 times": dict(safe_stops=2),
            "plant ended in mode safe_stop": dict(final_mode="safe_stop"),
            "9.9 % of the commands saturated (> 5 %)": dict(saturated=990),
            "non-finite torques in 7 controller ticks": dict(nonfinite=7),
            "slave_lag_rms_mm is nan": dict(lag_rms=math.nan),
        }
        for expected, kw in cases.items():
            with self.subTest(expected):
                stable, reason = self.verdict(**kw)
                self.assertEqual(stable, "no")
                self.assertIn(expected, reason)

    def test_the_thresholds_are_the_sweeps(self):
        row = rows.make_row(point(), ["d"], summary(lag_max=25.0), spec.Stability(max_lag_mm=30))
        self.assertEqual(row["stable"], "yes")

    def test_missing_figures_are_unstable_when_the_loop_failed_else_not_judged(self):
        cut = "truncated: controller log ends at 1.081 s (run 10 s): no tracking figures from a cut window"
        stable, reason = self.verdict(error=cut, nonfinite=2264, safe_stops=15)
        self.assertEqual(stable, "no")
        self.assertIn("non-finite torques in 2264", reason)
        self.assertIn(cut, reason)
        stable, reason = self.verdict(error="missing plant.csv")
        self.assertEqual(stable, "n/a")


class BoundaryTest(unittest.TestCase):
    def rows_for(self, controller, verdicts, **axes):
        result = []
        for delay, stable in verdicts:
            row = {c: None for c in rows.COLUMNS}
            row.update(point(controller, delay, **axes).axes())
            row.update(blocks="delay", stable=stable)
            result.append(row)
        return result

    def test_the_boundary_is_the_last_stable_delay_before_the_first_unstable_one(self):
        data = (self.rows_for("pd_g", [(0.0, "yes"), (0.01, "yes"), (0.02, "no"), (0.5, "yes")])
                + self.rows_for("forward_amortized", [(0.0, "yes"), (0.5, "n/a"), (1.0, "yes")])
                + self.rows_for("incremental_rectangle", [(0.0, "no"), (0.1, "no")])
                # another block's jittered point does not move the boundary
                + self.rows_for("pd_g", [(0.01, "no")], jitter_s=0.01))
        b = rows.boundaries(data, ["delay"])
        self.assertEqual((b["pd_g"]["stable_up_to_s"], b["pd_g"]["first_unstable_s"]), (0.01, 0.02))
        self.assertEqual(b["pd_g"]["stable_at_s"], [0.0, 0.01, 0.5])
        self.assertEqual(b["forward_amortized"]["stable_up_to_s"], 1.0)
        self.assertIsNone(b["forward_amortized"]["first_unstable_s"])
        self.assertEqual(b["forward_amortized"]["failed_points"], 1)
        self.assertIsNone(b["incremental_rectangle"]["stable_up_to_s"])
        self.assertEqual(rows.boundaries(data, ["other"]), {})


class FilesTest(unittest.TestCase):
    def test_csv_and_json_have_one_row_per_point_in_column_order(self):
        data = [rows.make_row(point(delay_s=d), ["d"], summary(lag_rms=math.nan if d else 0.2), STABILITY)
                for d in (0.0, 0.5)]
        data.append(rows.make_row(point(delay_s=1.0), ["d"], None, STABILITY, status="invalid scenario: x, y"))
        with tempfile.TemporaryDirectory() as tmp:
            rows.write_csv(data, Path(tmp) / "s.csv")
            with open(Path(tmp) / "s.csv", newline="") as f:
                table = list(csv.reader(f))
            self.assertEqual(table[0], rows.COLUMNS)
            self.assertEqual(len(table), 4)
            self.assertTrue(all(len(r) == len(rows.COLUMNS) for r in table))
            status = rows.COLUMNS.index("status")
            self.assertEqual(table[3][status], "invalid scenario: x, y")  # quoted, one cell
            self.assertEqual(table[2][rows.COLUMNS.index("slave_lag_rms_mm")], "nan")
            rows.write_json({"rows": data}, Path(tmp) / "s.json")
            back = json.loads((Path(tmp) / "s.json").read_text())  # strict JSON: NaN written as null
            self.assertEqual(len(back["rows"]), 3)
            self.assertIsNone(back["rows"][1]["slave_lag_rms_mm"])
            self.assertEqual(back["rows"][0]["delay_s"], 0.0)


if __name__ == "__main__":
    unittest.main()
