"""The ``curvefold`` command run as a user runs it: a subprocess, its exit code, stdout and stderr."""

import os
import subprocess
import sys

CURVEFOLD = [sys.executable, "-m", "compas_curvefold.cli.main"]


def curvefold(*args, timeout=120, cwd=None):
    """Run ``curvefold *args``; the CompletedProcess (text, captured)."""
    env = {**os.environ, "PYTHONWARNINGS": "default"}
    return subprocess.run(
        [*CURVEFOLD, *map(os.fspath, args)], capture_output=True, text=True, timeout=timeout, cwd=cwd, env=env
    )


def one_error_line(process):
    """True when a process failed as bad input must: exit 2, one ``error:`` line on stderr, no traceback."""
    err = process.stderr
    return process.returncode == 2 and err.startswith("error: ") and err.count("\n") == 1 and "Traceback" not in err


def snapshot(folder):
    """Relative path -> bytes of every file under ``folder`` (to compare before and after)."""
    found = {}
    for root, _, files in os.walk(folder):
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as stream:
                found[os.path.relpath(path, folder)] = stream.read()
    return found
