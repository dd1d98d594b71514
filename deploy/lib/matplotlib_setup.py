"""Makes matplotlib importable for the deploy/ tools that draw figures (deploy/results, deploy/sweep).

Debian's python3-matplotlib is the one source of matplotlib here (no pip): it is installed with apt-get
when missing, and a tool started under another interpreter (e.g. a pyenv python3 first on PATH) is
re-run under Debian's python3, which is the one that package is installed for.
"""
import importlib.util
import os
import shutil
import subprocess
import sys
from pathlib import Path

SYSTEM_PYTHON = "/usr/bin/python3"  # the interpreter Debian's python3-matplotlib is installed for


def has_matplotlib(python):
    return subprocess.run([python, "-c", "import matplotlib"], capture_output=True).returncode == 0


def ensure_matplotlib(tool, script):
    """Makes matplotlib importable for the command `tool` (its name in messages) started as `script`:
    installs python3-matplotlib with apt-get (as root, else through sudo) if Debian's python3 lacks
    it, and re-runs `script` with the same arguments under Debian's python3 when the current
    interpreter cannot see it."""
    if importlib.util.find_spec("matplotlib") is not None:
        return
    if not has_matplotlib(SYSTEM_PYTHON):
        print(f"{tool}: installing python3-matplotlib (Debian) for the figures", file=sys.stderr)
        sudo = [] if os.geteuid() == 0 else (["sudo"] if shutil.which("sudo") else [])
        env = dict(os.environ, DEBIAN_FRONTEND="noninteractive")
        install = sudo + ["apt-get", "install", "-y", "-q", "python3-matplotlib"]
        if subprocess.run(install, env=env).returncode != 0:
            subprocess.run(sudo + ["apt-get", "update", "-q"], env=env, check=True)
            subprocess.run(install, env=env, check=True)
    if Path(sys.executable).resolve() != Path(SYSTEM_PYTHON).resolve() and has_matplotlib(SYSTEM_PYTHON):
        os.execv(SYSTEM_PYTHON, [SYSTEM_PYTHON, str(script)] + sys.argv[1:])
    if importlib.util.find_spec("matplotlib") is None:
        sys.exit(f"{tool}: python3-matplotlib is installed but {sys.executable} cannot import it")
