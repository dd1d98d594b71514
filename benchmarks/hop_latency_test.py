#!/usr/bin/env python3
"""Smoke test of benchmarks/hop_latency: `--quick` (loopback only, no root) runs both sides and writes
JSON whose figures are finite and positive, with ratios for median, p99 and p99.9 and the account of a
round trip stage by stage; hop_benchmark's
diagnostic variants (--type, --no-deadline) complete round trips. Asserts the shape
of the result, never a latency: figures of a shared machine are not a test's business."""
import json
import math
import os
import subprocess
import sys
import tempfile
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
BIN = os.environ.get("HOP_BENCHMARK_BIN", os.path.join(os.path.dirname(HERE), "build", "bin"))


class HopLatencyQuick(unittest.TestCase):
    def test_quick_loopback_writes_finite_positive_figures_for_both_sides(self):
        with tempfile.TemporaryDirectory() as tmp:
            out = os.path.join(tmp, "hop.json")
            run = subprocess.run([os.path.join(HERE, "hop_latency"), "--quick", "--json", out, "--bin", BIN],
                                 stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=120)
            self.assertEqual(run.returncode, 0, run.stdout)
            self.assertIn("hop/ddsperf, both waitset", run.stdout)
            with open(out) as f:
                report = json.load(f)
        self.assertEqual(list(report["paths"]), ["loopback"])
        self.assertGreater(report["payload_bytes"], 12)  # a JointState, not ddsperf's minimal sample
        self.assertEqual(report["modes"], ["waitset", "listener"])
        path = report["paths"]["loopback"]
        for mode in ("waitset", "listener"):
            for side in ("ddsperf", "hop"):
                figures = path[mode][side]
                for key in ("median_us", "p99_us", "p999_us", "max_us"):
                    self.assertTrue(math.isfinite(figures[key]) and figures[key] > 0, "%s %s %s = %r" % (mode, side, key, figures[key]))
                self.assertGreater(figures["samples"], 0)
                self.assertLessEqual(figures["median_us"], figures["p99_us"])
            for key in ("median", "p99", "p999"):
                self.assertTrue(math.isfinite(path[mode]["ratio"][key]) and path[mode]["ratio"][key] > 0)
            self.assertEqual(set(path[mode]["met"]), {"median", "p99"})
            exact = path[mode]["hop"]["exact"]
            self.assertTrue(all(math.isfinite(exact[k]) and exact[k] > 0 for k in ("median_us", "p99_us", "p999_us")))
            # The account of a round trip: ours stage by stage (ping and pong), against ddsperf's.
            account = path[mode]["account"]
            self.assertEqual([label for label, _ in account["stages_us"]][:2], ["ping write -> pong listener", "pong wake-up"])
            self.assertEqual(len(account["stages_us"]), 7)
            self.assertTrue(all(math.isfinite(v) for _, v in account["stages_us"]), account)
            self.assertTrue(math.isfinite(account["sum_us"]) and account["sum_us"] > 0, account)
            self.assertEqual(set(path[mode]["hop"]["stages"]), {"ping", "pong"})
        self.assertEqual(set(path["waitset"]["account"]["wake_estimate_us"]), {"hop", "ddsperf"})
        self.assertEqual(set(path["service_vs_ddsperf_default"]["met"]), {"median", "p99"})

    def test_diagnostic_types_and_qos_variant_complete_round_trips(self):
        """hop_benchmark --type unkeyed|int_keyed and --no-deadline (the diagnosis of the hop gap) run
        a ping/pong pair over loopback and report what they ran."""
        exe = os.path.join(BIN, "hop_benchmark")
        env = dict(os.environ, CYCLONEDDS_URI="file://" + os.path.join(os.path.dirname(HERE), "deploy", "cyclonedds", "loopback.xml"))
        for i, variant in enumerate((["--type", "unkeyed"], ["--type", "int_keyed", "--no-deadline"])):
            common = ["--domain", str(190 + os.getpid() % 20), "--partition", "hop_variant_%d_%d" % (os.getpid(), i)] + variant
            pong = subprocess.Popen([exe, "pong", "--seconds", "20"] + common, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            try:
                run = subprocess.run([exe, "ping", "--seconds", "2", "--warmup-s", "0.5"] + common, env=env,
                                     stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=60)
            finally:
                pong.terminate()
                pong.wait(timeout=10)
            self.assertEqual(run.returncode, 0, run.stdout)
            result = json.loads(next(l for l in run.stdout.splitlines() if l.startswith("HOP_RESULT "))[len("HOP_RESULT "):])
            self.assertEqual(result["type"], variant[1])
            self.assertEqual(result["no_deadline"], "--no-deadline" in variant)
            self.assertGreater(result["samples"], 0)
            self.assertEqual(result["rejected"], 0)

    def test_bad_argument_names_it_and_fails(self):
        run = subprocess.run([os.path.join(HERE, "hop_latency"), "--paths", "moon", "--bin", BIN],
                             stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, timeout=30)
        self.assertNotEqual(run.returncode, 0)
        self.assertIn("moon", run.stdout)


if __name__ == "__main__":
    unittest.main(argv=sys.argv[:1] + ["-v"])
