#!/usr/bin/env python3
"""Smoke test of benchmarks/scale (CTest label bench): runs `--quick --json` and checks the JSON's
shape and that every figure is finite and positive. Never the figures' size: that is the
benchmark's business, on a quiet machine.

    tests/bench/scale_smoke.py BUILD_DIR
"""
import json
import math
import os
import subprocess
import sys
import tempfile

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
HOPS = ("station_controller", "plant_controller", "controller_plant")
KINDS = ("station", "controller", "plant")


def positive(x):
    return isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0


def main():
    build_dir = sys.argv[1] if len(sys.argv) > 1 else os.path.join(REPO, "build")
    problems = []

    def expect_positive(where, x):
        if not positive(x):
            problems.append(f"{where} = {x!r}, expected a finite positive number")

    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "scale.json")
        r = subprocess.run([os.path.join(REPO, "benchmarks", "scale"), "--quick", "--json", out, "--build-dir", build_dir],
                           capture_output=True, text=True, timeout=600)
        print(r.stdout)
        if r.returncode != 0:
            print(r.stderr, file=sys.stderr)
            print(f"benchmarks/scale --quick exited with {r.returncode}", file=sys.stderr)
            return 1
        with open(out) as f:
            result = json.load(f)
    if result.get("tool") != "scale":
        problems.append(f"tool = {result.get('tool')!r}, expected 'scale'")
    for key in ("pub_rss_mib", "sub_rss_mib"):
        expect_positive(f"ddsperf_memory.{key}", result.get("ddsperf_memory", {}).get(key))
    runs = result.get("runs", [])
    if [(run.get("layout"), run.get("pairs")) for run in runs] != [("one_host", 1), ("one_host", 2)]:
        problems.append(f"runs: expected one_host with 1 and 2 pairs, got {[(r.get('layout'), r.get('pairs')) for r in runs]}")
    for run in runs:
        tag = f"{run.get('layout')}/{run.get('pairs')}"
        if run.get("status") != "completed":
            problems.append(f"{tag}: status {run.get('status')!r}")
        for key in ("run_start_after_s", "ready_after_s_max", "cpu_share_total", "wake_latency_p99_us_max"):
            expect_positive(f"{tag}.{key}", run.get(key))
        for hop in HOPS:
            for stat in ("p50_ms_median", "p99_ms_max"):
                expect_positive(f"{tag}.hops.{hop}.{stat}", run.get("hops", {}).get(hop, {}).get(stat))
        if len(run.get("per_pair", [])) != run.get("pairs"):
            problems.append(f"{tag}: {len(run.get('per_pair', []))} per_pair entries")
        for pair in run.get("per_pair", []):
            for hop in HOPS:
                for stat in ("p50_ms", "p99_ms"):
                    expect_positive(f"{tag}.per_pair[{pair.get('pair')}].{hop}.{stat}", pair.get("hops", {}).get(hop, {}).get(stat))
        for kind in KINDS:
            k = run.get("kinds", {}).get(kind, {})
            if k.get("count") != run.get("pairs"):
                problems.append(f"{tag}.kinds.{kind}.count = {k.get('count')!r}, expected {run.get('pairs')}")
            for key in ("cpu_share_mean", "cpu_share_max", "cpu_s_mean", "max_rss_mib_mean", "max_rss_mib_max",
                        "locked_mib_max", "ready_after_s_max"):
                expect_positive(f"{tag}.kinds.{kind}.{key}", k.get(key))
        memory = run.get("memory", {})
        for key in ("rss_mib_max", "locked_mib_max", "rss_ratio_to_ddsperf"):
            expect_positive(f"{tag}.memory.{key}", memory.get(key))
        for key in ("loop_page_faults_minor_max", "loop_page_faults_major_max"):
            if not (isinstance(memory.get(key), (int, float)) and math.isfinite(memory.get(key)) and memory.get(key) >= 0):
                problems.append(f"{tag}.memory.{key} = {memory.get(key)!r}, expected a count")
        skipped = run.get("skipped_deadlines_total")
        if not (isinstance(skipped, (int, float)) and math.isfinite(skipped) and skipped >= 0):
            problems.append(f"{tag}.skipped_deadlines_total = {skipped!r}, expected a count")
        if not isinstance(run.get("too_loaded"), bool):
            problems.append(f"{tag}.too_loaded = {run.get('too_loaded')!r}, expected true or false")
    for p in problems:
        print("FAIL: " + p, file=sys.stderr)
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
