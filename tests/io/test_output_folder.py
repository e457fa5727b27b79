"""The output folder as one commit: staging, manifest, lock, a user's files never touched (issue #11 §1)."""

import json
import os
import signal
import subprocess
import time

import pytest
from helpers.cli_runs import CURVEFOLD
from helpers.cli_runs import curvefold
from helpers.cli_runs import one_error_line
from helpers.cli_runs import snapshot
from helpers.fab_fixtures import cylinder_fold

from compas_curvefold.errors import InputError
from compas_curvefold.io.fold import write_fold
from compas_curvefold.io.outputs import MANIFEST
from compas_curvefold.io.outputs import OutputFolder
from compas_curvefold.io.outputs import default_writers
from compas_curvefold.io.outputs import foreign_files
from compas_curvefold.io.outputs import write_outputs
from compas_curvefold.io.report_json import write_report_json
from compas_curvefold.pipeline.cases import case_path


@pytest.fixture(scope="module")
def result():
    return cylinder_fold()


def _sheets(path, result):
    os.makedirs(path)
    with open(os.path.join(path, "sheet_1.svg"), "w") as stream:
        stream.write("<svg/>")


FAST = {"pattern.fold": write_fold, "report.json": write_report_json}


def _leftovers(parent):
    return [name for name in os.listdir(parent) if name.startswith(".")]


def test_every_default_output_is_listed_in_the_manifest(result, tmp_path):
    out = tmp_path / "out"
    written = write_outputs(result, str(out))
    manifest = json.loads((out / MANIFEST).read_text())
    assert sorted(manifest["files"]) == sorted(default_writers()) == sorted(os.path.basename(p) for p in written)
    assert foreign_files(str(out)) == [] and _leftovers(tmp_path) == []


def test_a_second_run_replaces_the_whole_folder_and_drops_old_sheets(result, tmp_path):
    out = tmp_path / "out"
    write_outputs(result, str(out), {**FAST, "sheets": _sheets})
    assert (out / "sheets" / "sheet_1.svg").exists()
    write_outputs(result, str(out), FAST)
    assert sorted(os.listdir(out)) == sorted([*FAST, MANIFEST])
    assert _leftovers(tmp_path) == []


def test_a_folder_with_a_users_file_is_refused_by_name_and_left_untouched(result, tmp_path):
    out = tmp_path / "out"
    write_outputs(result, str(out), {**FAST, "sheets": _sheets})
    (out / "sheets" / "plan.txt").write_text("my cutting plan")
    before = snapshot(out)
    with pytest.raises(InputError, match=r"did not write \(sheets/plan.txt\).*--force"):
        write_outputs(result, str(out), FAST)
    assert snapshot(out) == before and _leftovers(tmp_path) == []


def test_force_writes_and_keeps_the_users_files(result, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / "notes.txt").write_text("keep")
    write_outputs(result, str(out), FAST, force=True)
    assert (out / "notes.txt").read_text() == "keep" and (out / "pattern.fold").exists()
    assert "notes.txt" not in json.loads((out / MANIFEST).read_text())["files"]
    with pytest.raises(InputError, match="notes.txt"):
        write_outputs(result, str(out), FAST)


def test_a_failing_writer_leaves_the_previous_folder_as_it_was(result, tmp_path):
    out = tmp_path / "out"
    write_outputs(result, str(out), FAST)
    before = snapshot(out)

    def broken(path, result):
        with open(path, "w") as stream:
            stream.write("half")
        raise OSError(28, "No space left on device")

    with pytest.raises(InputError, match="No space left on device"):
        write_outputs(result, str(out), {**FAST, "result.3dm": broken})
    assert snapshot(out) == before and _leftovers(tmp_path) == []


def test_an_output_folder_holding_the_input_is_refused(tmp_path):
    out = tmp_path / "X"
    out.mkdir()
    source = out / "result.3dm"
    source.write_bytes(open(case_path("hypar-arcs"), "rb").read())
    before = source.read_bytes()
    process = curvefold("run", source, "--out", out, "--divisions", "4")
    assert one_error_line(process) and "holds the input result.3dm" in process.stderr
    assert source.read_bytes() == before and sorted(os.listdir(out)) == ["result.3dm"]


def test_a_held_lock_makes_a_second_run_fail_fast_and_a_stale_one_is_taken_over(result, tmp_path):
    out = tmp_path / "out"
    lock = tmp_path / ".out.curvefold-lock"
    with OutputFolder(str(out)):
        assert lock.read_text() == str(os.getpid())
        clock = time.perf_counter()
        process = curvefold("demo", "--out", out, "--divisions", "4", "--quiet")
        assert one_error_line(process) and "another curvefold run is writing" in process.stderr
        assert time.perf_counter() - clock < 30
    assert not lock.exists() and not out.exists()
    dead = _dead_pid()
    lock.write_text(str(dead))
    write_outputs(result, str(out), FAST)
    assert not lock.exists() and (out / "pattern.fold").exists()


def _dead_pid():
    process = subprocess.Popen(["true"])
    process.wait()
    return process.pid


def test_an_unwritable_target_is_refused_before_the_solve(tmp_path):
    clock = time.perf_counter()
    process = curvefold("demo", "--out", "/sys/curvefold-out", "--divisions", "1024")
    assert one_error_line(process) and "cannot write in /sys" in process.stderr
    assert "creases" not in process.stdout and time.perf_counter() - clock < 30


def test_sigterm_removes_the_staging_folder_and_the_lock(tmp_path):
    out = tmp_path / "out"
    process = subprocess.Popen(
        [*CURVEFOLD, "demo", "--out", str(out), "--mode", "kangaroo", "--divisions", "16", "--iterations", "200000"],
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        for line in process.stdout:
            if "curves:" in line:
                break
        assert [n for n in os.listdir(tmp_path) if "staging" in n], "the run stages before it solves"
        process.send_signal(signal.SIGTERM)
        _, err = process.communicate(timeout=60)
    finally:
        process.kill()
    assert process.returncode == 2 and err.startswith("error: interrupted") and "Traceback" not in err
    assert os.listdir(tmp_path) == []
