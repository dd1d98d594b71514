"""The sweep file: grid expansion, the quick version, and validation errors that name file, line and field."""
import sys
import tempfile
import textwrap
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parents[3]
sys.path.insert(0, str(REPO / "deploy" / "sweep_tool"))

from teleop_sweep import spec  # noqa: E402

BASE = REPO / "deploy" / "scenarios" / "seed002_exp4.yaml"


class SweepFileTest(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.dir = Path(self.tmp.name)

    def tearDown(self):
        self.tmp.cleanup()

    def write(self, body):
        path = self.dir / "sweep.yaml"
        path.write_text(f"sweep: t\nbase: {BASE}\n" + textwrap.dedent(body))
        return path

    def load(self, body, **kw):
        return spec.load(self.write(body), **kw)

    def error(self, body):
        with self.assertRaises(spec.SweepError) as caught:
            self.load(body)
        return str(caught.exception)


class ExpansionTest(SweepFileTest):
    def test_a_block_is_the_product_of_its_axes_in_file_order(self):
        sweep = self.load("""
            blocks:
              - name: d
                axes:
                  controller: [pd_g, forward_amortized]
                  delay_s: {from: 0, to: 0.3, step: 0.1}
                  qos: [best_effort, reliable]
            """)
        points = [p for p, _ in sweep.points]
        self.assertEqual(len(points), 2 * 4 * 2)
        self.assertEqual([p.delay_s for p in points[:8:2]], [0.0, 0.1, 0.2, 0.3])  # no 0.30000000000000004
        self.assertEqual(points[0].controller, "pd_g")
        self.assertEqual(points[-1].controller, "forward_amortized")
        self.assertEqual({p.qos for p in points}, {"best_effort", "reliable"})
        self.assertTrue(all(p.time == "lockstep" and p.hosts == 0 for p in points))
        self.assertEqual(len({p.id for p in points}), len(points))
        # Axes not given take their defaults: no jitter, no loss.
        self.assertTrue(all(p.jitter_s == 0 and p.loss == 0 and p.jitter_type == "none" for p in points))

    def test_a_point_in_two_blocks_runs_once_and_names_both(self):
        sweep = self.load("""
            blocks:
              - {name: a, axes: {delay_s: [0.05, 0.5]}}
              - {name: b, axes: {delay_s: 0.5, jitter_s: [0, 0.01]}}
            """)
        self.assertEqual(len(sweep.points), 3)
        blocks = {p.id: b for p, b in sweep.points}
        shared = [b for b in blocks.values() if len(b) == 2]
        self.assertEqual(shared, [["a", "b"]])
        jittered = [p for p, _ in sweep.points if p.jitter_s > 0]
        self.assertEqual(jittered[0].jitter_type, "normal")

    def test_spot_checks_run_last_in_real_time_each_with_its_lockstep_twin(self):
        sweep = self.load("""
            blocks:
              - {name: a, axes: {delay_s: [0.1]}}
            spot_checks:
              hosts: 2
              points:
                - {controller: pd_g, delay_s: 0.005, qos: reliable}
                - {delay_s: 0.1}
            """)
        points = [p for p, _ in sweep.points]
        self.assertEqual([p.time for p in points], ["lockstep", "lockstep", "realtime", "realtime"])
        self.assertEqual(points[-2].hosts, 2)
        self.assertEqual((points[-2].controller, points[-2].qos), ("pd_g", "reliable"))
        twin = points[1]
        self.assertEqual((twin.controller, twin.delay_s, twin.qos, twin.hosts), ("pd_g", 0.005, "reliable", 0))
        # The second spot check's twin is the block's point: it is not run twice.
        self.assertEqual(dict((p.id, b) for p, b in sweep.points)[points[0].id], ["a", "spot_checks"])

    def test_quick_keeps_lockstep_blocks_with_the_ends_of_each_axis(self):
        sweep = self.load("""
            duration_s: 10
            blocks:
              - {name: a, axes: {controller: [pd_g, incremental_rectangle, forward_amortized], delay_s: [0, 0.1, 0.5, 1]}}
              - {name: r, time: realtime, axes: {delay_s: [0.1, 0.2]}}
            spot_checks:
              points: [{delay_s: 0.1}]
            """, quick=True)
        self.assertTrue(sweep.quick)
        self.assertIsNone(sweep.spot_checks)
        self.assertEqual([b.name for b in sweep.blocks], ["a"])
        self.assertEqual(sorted({(p.controller, p.delay_s) for p, _ in sweep.points}),
                         [("forward_amortized", 0.0), ("forward_amortized", 1.0), ("pd_g", 0.0), ("pd_g", 1.0)])
        self.assertEqual((sweep.duration_s, sweep.settle_s), (3.0, 1.0))

    def test_the_shipped_default_sweep_loads(self):
        sweep = spec.load(REPO / "deploy" / "sweeps" / "delay.yaml")
        self.assertEqual(sweep.name, "delay")
        self.assertEqual(sweep.parallel, 2)
        self.assertEqual(set(sweep.blocks[0].axes["controller"]), set(spec.CONTROLLERS))
        self.assertEqual(max(sweep.blocks[0].axes["delay_s"]), 1.0)
        self.assertTrue(any(p.time == "realtime" and p.hosts == 2 for p, _ in sweep.points))


class ValidationTest(SweepFileTest):
    def test_unknown_keys_name_their_line_and_field(self):
        message = self.error("""
            blocks:
              - name: a
                axes:
                  delay: [0.1]
            """)
        self.assertIn("sweep.yaml:7: blocks[0].axes.delay: unknown key", message)
        self.assertIn("delay_s", message)  # the known keys are listed

    def test_bad_values_name_the_field_and_the_value(self):
        cases = {
            "blocks: [{axes: {controller: [pd_g, smith]}}]": "blocks[0].axes.controller[1]: must be one of",
            "blocks: [{axes: {delay_s: [0.1, -1]}}]": "blocks[0].axes.delay_s[1]: must be a number in [0.0, 10.0] [s] (got '-1')",
            "blocks: [{axes: {delay_s: {from: 0, to: 1, step: 0}}}]": "blocks[0].axes.delay_s.step: must be a number in (0",
            "blocks: [{axes: {delay_s: {from: 0, to: 1, step: 0.3}}}]": "must divide to - from (1) into whole steps",
            "blocks: [{axes: {delay_s: {from: 0.5, to: 0.1, step: 0.1}}}]": "blocks[0].axes.delay_s.to: must be >= from",
            "blocks: [{axes: {delay_s: {from: 0, step: 0.1}}}]": "blocks[0].axes.delay_s.to: required in a range",
            "blocks: [{axes: {loss: [1.5]}}]": "blocks[0].axes.loss[0]: must be a number in [0.0, 1.0] (got '1.5')",
            "blocks: [{axes: {qos: reliable_ish}}]": "blocks[0].axes.qos: must be one of best_effort, reliable",
            "blocks: [{axes: {delay_s: [0.1, 0.1]}}]": "blocks[0].axes.delay_s: has a value twice",
            "blocks: [{time: sometimes}]": "blocks[0].time: must be one of lockstep, realtime (got 'sometimes')",
            "blocks: [{name: a}, {name: a}]": "blocks[1].name: already the name of blocks[0]",
            "blocks: []": "blocks: must be a non-empty list",
            "parallel: 0\nblocks: [{}]": "parallel: must be an integer in [1, 64] (got '0')",
            "duration_s: 5\nsettle_s: 5\nblocks: [{}]": "settle_s: must be shorter than duration_s (5 s)",
            "blocks: [{}]\nspot_checks: {hosts: 3, points: [{}]}": "spot_checks.hosts: must be 1",
            "blocks: [{}]\nspot_checks: {points: [{delay_s: [0.1, 0.2]}]}": "spot_checks.points[0].delay_s: must be one value",
            "stability: {max_lag_mm: 0}\nblocks: [{}]": "stability.max_lag_mm: must be a number in (0",
        }
        for body, expected in cases.items():
            with self.subTest(body=body):
                message = self.error(body)
                self.assertIn(expected, message)
                self.assertRegex(message, r"sweep\.yaml:\d+: ")

    def test_the_line_is_the_offending_keys(self):
        message = self.error("blocks:\n  - name: a\n    time: lockstep\n    jitter_type: cauchy\n")
        self.assertIn("sweep.yaml:6: blocks[0].jitter_type: must be one of uniform, normal (got 'cauchy')", message)

    def test_file_level_errors(self):
        path = self.dir / "s.yaml"
        path.write_text("sweep: t\nbase: nowhere.yaml\nblocks: [{}]\n")
        with self.assertRaisesRegex(spec.SweepError, r"s\.yaml:2: base: no such scenario file: .*nowhere\.yaml"):
            spec.load(path)
        path.write_text("sweep: t\nsweep: u\n")
        with self.assertRaisesRegex(spec.SweepError, r"s\.yaml:2: duplicate key 'sweep'"):
            spec.load(path)
        path.write_text("sweep: t\nblocks: [\n")
        with self.assertRaisesRegex(spec.SweepError, r"s\.yaml:\d+: not valid YAML"):
            spec.load(path)
        path.write_text(f"base: {BASE}\nblocks: [{{}}]\n")
        with self.assertRaisesRegex(spec.SweepError, r"s\.yaml:1: sweep: required"):
            spec.load(path)
        with self.assertRaisesRegex(spec.SweepError, r"missing\.yaml: cannot read the sweep file"):
            spec.load(self.dir / "missing.yaml")


PF_WALL = REPO / "deploy" / "scenarios" / "bilateral" / "pf_wall.yaml"
PF_PRESS = REPO / "deploy" / "scenarios" / "bilateral" / "pf_press.yaml"


class BilateralSweepFileTest(SweepFileTest):
    """delay_on, the feedbacks: and tasks: maps and the axes that name their entries."""

    HEAD = f"""
        delay_on: channel
        tasks:
          wall: {{base: {PF_WALL}}}
          free: {{base: {PF_WALL}, environment: none}}
        feedbacks:
          pf: {{law: position_force}}
          pp: {{law: position_position, stiffness_n_per_m: 150}}
        """

    def write_bilateral(self, body):
        path = self.dir / "sweep.yaml"
        path.write_text("sweep: t\n" + textwrap.dedent(self.HEAD) + textwrap.dedent(body))
        return path

    def bilateral_error(self, body):
        with self.assertRaises(spec.SweepError) as caught:
            spec.load(self.write_bilateral(body))
        return str(caught.exception)

    def test_tasks_and_feedbacks_are_axes_and_the_controller_defaults_to_pd_g(self):
        sweep = spec.load(self.write_bilateral("""
            blocks:
              - {axes: {task: [wall, free], feedback: [pp, pf], delay_s: [0, 0.5]}}
            """))
        self.assertTrue(sweep.bilateral)
        self.assertIsNone(sweep.base)
        points = [p for p, _ in sweep.points]
        self.assertEqual(len(points), 8)
        self.assertEqual([(p.task, p.feedback) for p in points[::2]],
                         [("wall", "pp"), ("wall", "pf"), ("free", "pp"), ("free", "pf")])
        self.assertTrue(all(p.controller == "pd_g" and p.delay_on == "channel" for p in points))
        self.assertEqual(points[1].id, "wall-pp-pd_g-ch500ms-j0-l0-best_effort-lockstep")
        self.assertEqual(sweep.base_of(points[0]), PF_WALL)
        self.assertEqual(sweep.tasks["free"].environment, "none")
        self.assertEqual(sweep.feedbacks["pp"], {"law": "position_position", "stiffness_n_per_m": 150})
        quick = spec.load(self.write_bilateral("blocks: [{axes: {task: [wall, free], feedback: [pp, pf]}}]"),
                          quick=True)
        self.assertEqual(len(quick.points), 4)

    def test_a_command_sweep_keeps_its_point_names(self):
        self.assertEqual(spec.Point("pd_g", 0.02, 0.0, "none", 0.0, "best_effort", "lockstep").id,
                         "pd_g-d20ms-j0-l0-best_effort-lockstep")
        sweep = self.load("blocks: [{axes: {delay_s: 0.1}}]")
        self.assertFalse(sweep.bilateral)
        self.assertEqual(sweep.points[0][0].controller, "forward_amortized")  # the command sweep's default
        self.assertEqual(sweep.points[0][0].delay_on, "command")

    def test_a_bilateral_base_makes_a_bilateral_sweep(self):
        path = self.dir / "s.yaml"
        path.write_text(f"sweep: t\nbase: {PF_PRESS}\nblocks: [{{axes: {{delay_s: 0.1}}}}]\n")
        sweep = spec.load(path)
        self.assertTrue(sweep.bilateral)
        self.assertEqual((sweep.points[0][0].controller, sweep.points[0][0].task), ("pd_g", ""))

    def test_the_shipped_bilateral_sweep_loads(self):
        sweep = spec.load(REPO / "deploy" / "sweeps" / "bilateral.yaml")
        self.assertEqual((sweep.name, sweep.delay_on, sweep.duration_s, sweep.settle_s),
                         ("bilateral", "channel", 12, 3))
        self.assertEqual(set(sweep.tasks), {"free", "wall", "press"})
        self.assertEqual(set(sweep.feedbacks), {"pf", "pp", "pf_tdpa", "pf_2p", "pp_2p", "wave"})
        points = [p for p, _ in sweep.points]
        self.assertEqual({p.delay_s for p in points}, {0.0, 0.05, 0.2, 0.5})
        # free space is the environment free_space (a zero force is published): every feedback runs there
        self.assertIn(("free", "pf"), {(p.task, p.feedback) for p in points})
        jittered = [p for p in points if p.jitter_s > 0]
        self.assertTrue(jittered and all((p.delay_s, p.jitter_s, p.jitter_type, p.loss) == (0.5, 0.005, "normal", 0.01)
                                         for p in jittered))
        self.assertEqual(len(jittered), 18)  # 3 tasks x 6 feedbacks
        self.assertEqual(len(points), 90)
        self.assertTrue(all(p.time == "lockstep" for p in points))

    def test_bilateral_errors_name_their_line_and_field(self):
        cases = {
            "blocks: [{axes: {task: roof}}]": "blocks[0].axes.task: must be one of wall, free (got 'roof')",
            "blocks: [{axes: {feedback: [pp, tdpa]}}]":
                "blocks[0].axes.feedback[1]: must be one of pf, pp (got 'tdpa')",
            "blocks: [{axes: {feedback: [pp, pp]}}]": "blocks[0].axes.feedback: has a value twice",
            "blocks: [{axes: {delay_s: 0.1}}]": "blocks[0].axes.task: required: the file has no `base:`",
            "blocks: [{axes: {task: wall, controller: [pd_g, forward_amortized]}}]":
                "blocks[0].axes.controller: must be pd_g with delay_on: channel",
            "stability: {max_channel_energy_j: 0}\nblocks: [{axes: {task: wall}}]":
                "stability.max_channel_energy_j: must be a number in (0",
            "stability: {max_contact_losses: 2.5}\nblocks: [{axes: {task: wall}}]":
                "stability.max_contact_losses: must be an integer >= 0 (got '2.5')",
        }
        for body, expected in cases.items():
            with self.subTest(body=body):
                message = self.bilateral_error(body)
                self.assertIn(expected, message)
                self.assertRegex(message, r"sweep\.yaml:\d+: ")
        head = {
            "delay_on: both": "delay_on: must be one of command, channel (got 'both')",
            "feedbacks: {pf: {force_scale: 1}}": "feedbacks.pf.law: required",
            "feedbacks: {pf: position_force}": "feedbacks.pf: must be a mapping",
            "tasks: {wall: {base: nowhere.yaml}}": "tasks.wall.base: no such scenario file",
            "tasks: {wall: {}}": "tasks.wall.base: required",
            f"tasks: {{wall: {{base: {PF_WALL}, environment: off}}}}": "tasks.wall.environment: must be none",
            f"tasks: {{wall: {{base: {PF_WALL}, roof: 1}}}}": "tasks.wall.roof: unknown key",
        }
        for line, expected in head.items():
            with self.subTest(line=line):
                path = self.dir / "h.yaml"
                path.write_text(f"sweep: t\nbase: {BASE}\n{line}\nblocks: [{{}}]\n")
                with self.assertRaises(spec.SweepError) as caught:
                    spec.load(path)
                self.assertIn(f"h.yaml:3: {expected}", str(caught.exception))
        path = self.dir / "h.yaml"
        path.write_text(f"sweep: t\nbase: {BASE}\nblocks: [{{axes: {{feedback: pf}}}}]\n")
        with self.assertRaisesRegex(spec.SweepError, r"blocks\[0\]\.axes\.feedback: names an entry of `feedbacks:`"):
            spec.load(path)


if __name__ == "__main__":
    unittest.main()
