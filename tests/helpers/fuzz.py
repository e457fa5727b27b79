"""Run ``curvefold`` on a mutated input under a time and memory limit, and judge what it left.

Each case runs in a fresh folder holding only its input; the subprocess gets
``RLIMIT_AS`` (address space) and ``RLIMIT_CPU`` limits and a wall-clock
timeout, and its peak RSS is read from ``wait4``.  A case passes when the exit
code is 0, 1 or 2, an exit 2 prints one ``error:`` line, nothing prints a
traceback, the input is unchanged, and the folder holds the input and, only on
exit 0 or 1, a complete output folder -- no staging folder, no lock.
"""

import json
import os
import resource
import signal
import stat
import subprocess
import sys
import tempfile
import time
from dataclasses import asdict
from dataclasses import dataclass

CASES = int(os.environ.get("CURVEFOLD_FUZZ_CASES", "0"))
"""Cases per fuzz test asked for on the command line (0: each test's small default)."""

LOG = os.environ.get("CURVEFOLD_FUZZ_LOG")
"""A file each case appends its outcome to as a JSON line (for the counts of a long run)."""

SECONDS = 60
"""Wall-clock limit of one case, seconds (CPU time is limited to the same)."""

MEMORY = 4 * 2**30
"""Address-space limit of one case, bytes (peak RSS is reported, and judged against 2 GiB)."""


@dataclass
class Outcome:
    """What one case did."""

    label: str
    code: int
    seconds: float
    peak_rss_mb: float
    traceback: bool
    hang: bool
    partial_output: bool
    input_changed: bool
    error_line_ok: bool
    stderr: str

    @property
    def ok(self):
        return (
            self.code in (0, 1, 2)
            and not (self.traceback or self.hang or self.partial_output or self.input_changed)
            and self.error_line_ok
            and self.peak_rss_mb < 2048
        )


def _limits():
    resource.setrlimit(resource.RLIMIT_AS, (MEMORY, MEMORY))
    resource.setrlimit(resource.RLIMIT_CPU, (SECONDS, SECONDS + 5))


def _files(folder):
    found = {}
    for root, folders, files in os.walk(folder):
        for name in files + [f for f in folders if os.path.islink(os.path.join(root, f))]:
            path = os.path.join(root, name)
            found[os.path.relpath(path, folder)] = os.lstat(path).st_size
    return found


def run_case(label, folder, inputs, argv, expected_outputs=()):
    """Run ``curvefold *argv`` in ``folder``; the Outcome (logged to :data:`LOG` when set).

    Parameters
    ----------
    label : str
    folder : str
        Holds only the inputs; the command's ``--out`` (when any) is ``folder/out``.
    inputs : list of str
        Paths (relative to ``folder``) that must be unchanged afterwards.
    argv : list of str
    expected_outputs : sequence of str
        Files a complete output folder holds.
    """
    before = {name: _read(os.path.join(folder, name)) for name in inputs}
    env = {**os.environ, "OPENBLAS_NUM_THREADS": "1", "OMP_NUM_THREADS": "1", "MPLBACKEND": "Agg"}
    clock = time.perf_counter()
    with tempfile.TemporaryFile() as stderr:
        process = subprocess.Popen(
            [sys.executable, "-m", "compas_curvefold.cli.main", *argv],
            cwd=folder,
            stdout=subprocess.DEVNULL,
            stderr=stderr,
            env=env,
            preexec_fn=_limits,
        )
        code, peak, hang = _wait(process.pid, SECONDS + 10)
        process.returncode = code
        stderr.seek(0)
        err = stderr.read()
    seconds = time.perf_counter() - clock
    err = err.decode("utf-8", "backslashreplace")
    left = _files(folder)
    out = os.path.join(folder, "out")
    extra = [name for name in left if name not in inputs and not name.startswith("out" + os.sep)]
    complete = all(os.path.exists(os.path.join(out, name)) for name in expected_outputs)
    partial = bool(extra) or (os.path.exists(out) and (code == 2 or not complete))
    outcome = Outcome(
        label=label,
        code=code,
        seconds=round(seconds, 2),
        peak_rss_mb=round(peak, 1),
        traceback="Traceback" in err,
        hang=hang,
        partial_output=partial,
        input_changed=any(_read(os.path.join(folder, name)) != data for name, data in before.items()),
        error_line_ok=code != 2 or (err.startswith("error: ") and err.count("\n") == 1),
        stderr=err[-2000:],
    )
    if LOG:
        with open(LOG, "a", encoding="utf-8") as stream:
            stream.write(json.dumps(asdict(outcome)) + "\n")
    return outcome


def _wait(pid, timeout):
    """(exit code, peak RSS in MiB, hung) of a child, killed after ``timeout`` seconds."""
    stop = time.monotonic() + timeout
    while True:
        done, status, usage = os.wait4(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status), usage.ru_maxrss / 1024, False
        if time.monotonic() > stop:
            os.kill(pid, signal.SIGKILL)
            _, status, usage = os.wait4(pid, 0)
            return os.waitstatus_to_exitcode(status), usage.ru_maxrss / 1024, True
        time.sleep(0.02)


def _read(path):
    """The bytes of a regular file; of anything else (a FIFO, a folder) its type and size, unopened."""
    try:
        status = os.lstat(path)
        if not stat.S_ISREG(status.st_mode):
            return f"{stat.S_IFMT(status.st_mode)} {status.st_size}".encode()
        with open(path, "rb") as stream:
            return stream.read()
    except OSError as error:
        return f"unreadable: {error}".encode()
