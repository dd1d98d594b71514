"""benchmarks/bench_report.py: the report says what each part measured, and a failed part says so."""
import sys
import unittest
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(REPO / "benchmarks"))
import bench_report  # noqa: E402


def bench(parts):
    return {"started_utc": "20261217T000000", "quick": False, "commit": "abc123", "dirty": False,
            "host": {"cpus": 2, "cpu_model": "test cpu", "kernel": "6.1", "load_average": [0.1, 0.1, 0.1],
                     "load_average_after": [0.2, 0.2, 0.2], "root": True},
            "parts": parts}


TICK = {"plans": {"seed": {"phases_ms": {"plant": 0.0, "controller": 0.3, "station": 0.6}, "plant": "plant",
                           "latency": {"budget_ms": {"e2e": 1.4}, "e2e_ms": {"p50": 1.45, "p99": 1.62, "max": 3.1},
                                       "reference_hop_ms": {"p99": 0.8}, "command_hop_ms": {"p99": 0.82},
                                       "over_budget_pct": 0.7},
                           "host_load": {"too_loaded": False}}}}


class Render(unittest.TestCase):
    def test_a_part_s_figures_come_from_its_json(self):
        text = bench_report.render(bench({"tick": {"command": ["/x/benchmarks/tick_latency"], "exit": 0,
                                                   "seconds": 40.0, "output": "the tool's table", "json": TICK}}))
        self.assertIn("commit `abc123`", text)
        row = next(line for line in text.splitlines() if line.startswith("| seed |"))
        self.assertIn("| 1.400 | 1.450 | 1.620 | 3.100 |", row)
        self.assertIn("the tool's table", text)

    def test_a_failed_part_says_so_and_gives_no_table(self):
        text = bench_report.render(bench({"tick": {"command": ["tick_latency"], "exit": 3, "seconds": 1.0,
                                                   "output": "boom"}}))
        self.assertIn("**This part failed** (exit 3); its output:", text)
        self.assertNotIn("| seed |", text)
        self.assertIn("boom", text)

    def test_a_part_that_failed_after_writing_figures_shows_them_and_says_it_failed(self):
        text = bench_report.render(bench({"tick": {"command": ["tick_latency"], "exit": 1, "seconds": 1.0,
                                                   "output": "one run did not complete", "json": TICK}}))
        self.assertIn("**This part failed** (exit 1); the figures it wrote before it ended:", text)
        self.assertIn("| seed |", text)

    def test_terminal_colours_are_left_out_of_the_verbatim_output(self):
        text = bench_report.render(bench({"alloc": {"command": ["x"], "exit": 0, "seconds": 1.0,
                                                    "output": "\x1b[0;32mcoloured\x1b[m line"}}))
        self.assertIn("coloured line", text)
        self.assertNotIn("\x1b", text)

    def test_json_without_the_expected_keys_is_named_not_a_crash(self):
        text = bench_report.render(bench({"tick": {"command": ["tick_latency"], "exit": 0, "seconds": 1.0,
                                                   "output": "", "json": {"plans": {"seed": {}}}}}))
        self.assertIn("(no table: the part's JSON lacks", text)


if __name__ == "__main__":
    unittest.main()
