"""Scenario variants run by the benchmarks (loop_latency, tick_latency, scale): write a variant of a
scenario to a file, run it with teleop_launch, and read the summary.json it leaves in its run folder
(docs/summary.md)."""
import json
import os
import subprocess

import yaml


def write_variant(scenario, path):
    """Writes the scenario mapping `scenario` (as yaml.safe_load gives it) to `path`, keys in order."""
    with open(path, "w") as f:
        yaml.safe_dump(scenario, f, sort_keys=False)
    return path


def launch(command, run_dir, timeout_s):
    """Runs `command` (teleop_launch, its scenario file and options; maybe wrapped in a host's exec)
    with the run folder `run_dir`, for at most `timeout_s` [s].

    Returns (summary, output, returncode): the run's summary.json as a dict, or None if the run wrote
    none (it failed before it started, or timed out); the launcher's stdout and stderr; its exit code
    (None if it timed out)."""
    try:
        r = subprocess.run(command + ["--no-progress", "--run-dir", run_dir], capture_output=True, text=True,
                           timeout=timeout_s)
        output, code = r.stdout + r.stderr, r.returncode
    except subprocess.TimeoutExpired as e:
        stdout = e.stdout.decode(errors="replace") if isinstance(e.stdout, bytes) else (e.stdout or "")
        output, code = f"teleop_launch did not end within {timeout_s:g} s\n{stdout}", None
    summary_file = os.path.join(run_dir, "summary.json")
    summary = None
    if os.path.exists(summary_file):
        with open(summary_file) as f:
            summary = json.load(f)
    return summary, output, code
