"""No finished work is thrown away (issue 15, item 2): targets checked before the run, --overwrite
replaces only a complete folder, SIGINT/SIGTERM save a resumable checkpoint or the finished results,
stale temporary folders are cleaned up, run folder names cannot escape runs/."""

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from process_state import wait_until_it_catches
from wisardq.cli import main
from wisardq.files.manifest import NAME as MANIFEST
from wisardq.loop.session import Session
from wisardq.output.metrics import read_without_timing
from wisardq.output.runfolder import OWNER, safe_part

CYCLES = "30000"


def files(folder: Path) -> dict[str, bytes]:
    return {f.name: f.read_bytes() for f in sorted(folder.iterdir())}


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "run"
    assert main(["run", "--cycles", CYCLES, "--seed", "3", "--out", str(out), "--quiet"]) == 0
    return out


def signal_after(monkeypatch, calls: int, signum: int) -> None:
    """Deliver ``signum`` to this process once the run has advanced ``calls`` chunks (as a user would, mid-run)."""
    advance = Session.advance
    seen = {"n": 0}

    def advancing(self, n):
        done = advance(self, n)
        seen["n"] += 1
        if seen["n"] == calls:
            os.kill(os.getpid(), signum)
        return done

    monkeypatch.setattr(Session, "advance", advancing)


def test_out_under_a_regular_file_fails_before_the_run(tmp_path, capsys):
    blocker = tmp_path / "file"
    blocker.write_text("x")
    start = time.perf_counter()
    # 10^12 cycles: had the run started, this test would never end
    assert main(["run", "--cycles", str(10**12), "--out", str(blocker / "sub" / "run"), "--quiet"]) == 2
    assert time.perf_counter() - start < 30
    err = capsys.readouterr().err
    assert f"{blocker} is not a folder" in err and "Traceback" not in err
    assert blocker.read_text() == "x"


def test_a_world_named_to_escape_stays_under_runs(tmp_path, monkeypatch, capsys):
    (tmp_path / "w.yaml").write_text("name: ../../escaped\nsize: [4.0, 4.0]\n")
    work = tmp_path / "a" / "b"
    work.mkdir(parents=True)
    monkeypatch.chdir(work)
    assert main(["run", "--world", str(tmp_path / "w.yaml"), "--cycles", "50", "--quiet"]) == 0
    assert sorted(p.name for p in (work / "runs").iterdir()) == ["escaped-sonar13-paper-sim-seed0"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a", "w.yaml"]  # nothing written above
    assert safe_part("../..") == "world" and safe_part(".hidden/x") == "hidden-x"


@pytest.mark.parametrize(("signum", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_a_signal_saves_a_checkpoint_and_the_resume_equals_the_uninterrupted_run(
    tmp_path, monkeypatch, capsys, reference, signum, code
):
    out = tmp_path / "run"
    signal_after(monkeypatch, 2, signum)  # a run without --checkpoint-every
    assert main(["run", "--cycles", CYCLES, "--seed", "3", "--out", str(out), "--quiet"]) == code
    err = capsys.readouterr().err
    assert f"stopped after 10,000 of 30,000 cycles; checkpoint saved, continue with: wisardq run --resume {out}" in err
    assert sorted(files(out)) == [MANIFEST, "checkpoint.json", "tally-10000.npz"]
    assert [p.name for p in tmp_path.iterdir()] == ["run"]  # no temporary folder left
    monkeypatch.undo()
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")


def test_overwrite_with_checkpoints_keeps_the_old_folder_until_the_new_one_is_complete(
    tmp_path, monkeypatch, capsys, reference
):
    out = tmp_path / "run"
    assert main(["run", "--cycles", "500", "--seed", "9", "--out", str(out), "--quiet"]) == 0
    old = files(out)
    signal_after(monkeypatch, 3, signal.SIGTERM)
    argv = ["run", "--cycles", CYCLES, "--seed", "3", "--out", str(out), "--overwrite", "--checkpoint-every", "4000"]
    assert main([*argv, "--quiet"]) == 143
    capsys.readouterr()
    assert files(out) == old  # the good old run is untouched while the new one is unfinished
    assert (tmp_path / ".run.replacing" / "checkpoint.json").exists()
    monkeypatch.undo()
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # replaced; nothing hidden left


def test_a_signal_while_the_results_are_written_waits_for_them(tmp_path, monkeypatch, capsys, reference):
    from wisardq.output import single_run

    write = single_run.write_run_folder

    def interrupted(folder, session, m, staging=None):
        os.kill(os.getpid(), signal.SIGTERM)  # e.g. kill during the final write
        write(folder, session, m, staging)

    monkeypatch.setattr(single_run, "write_run_folder", interrupted)
    out = tmp_path / "run"
    assert main(["run", "--cycles", CYCLES, "--seed", "3", "--out", str(out), "--quiet"]) == 143
    assert "SIGTERM while the results were written: they are complete" in capsys.readouterr().err
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert not (out / "checkpoint.json").exists()


def test_stale_temporary_folders_of_killed_runs_are_removed_and_no_others(tmp_path):
    dead = subprocess.run([sys.executable, "-c", "import os; print(os.getpid())"], capture_output=True, text=True)
    dead_pid = int(dead.stdout)
    made = {}
    for name, owner in [(".run.aaaa.tmp", dead_pid), (".run.staging", dead_pid), (".run.bbbb.tmp", os.getpid()),
                        (".run.cccc.tmp", None), (".other.dddd.tmp", dead_pid)]:  # fmt: skip
        d = tmp_path / name
        d.mkdir()
        (d / "part.json").write_text("{}")
        if owner is not None:
            (d / OWNER).write_text(json.dumps({"pid": owner}))
        made[name] = d
    assert main(["run", "--cycles", "50", "--out", str(tmp_path / "run"), "--quiet"]) == 0
    left = sorted(p.name for p in tmp_path.iterdir())
    # the dead run's folders went; a live owner's, an unowned one and another target's stay
    assert left == [".other.dddd.tmp", ".run.bbbb.tmp", ".run.cccc.tmp", "run"]


def test_sigterm_to_the_real_program_saves_a_resumable_checkpoint(tmp_path, reference):
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "wisardq", "run", "--cycles", "3000000", "--seed", "3", "--out", str(out), "--quiet"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         env={**os.environ, "SDL_VIDEODRIVER": "dummy"})  # fmt: skip
    wait_until_it_catches(p, signal.SIGTERM)  # the run is under way: its stop logic answers the signal
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 143, err
    assert "checkpoint saved, continue with: wisardq run --resume" in err
    assert (out / "checkpoint.json").exists() and not list(tmp_path.glob(".*"))
    done = json.loads((out / "checkpoint.json").read_text())["done"]
    assert 0 < done < 3_000_000


@pytest.mark.parametrize(("every", "files_at_stop"), [
    (None, [(0, 10_000), (10_000, 15_000)]),
    ("4000", [(0, 4_000), (4_000, 8_000), (8_000, 12_000)]),  # files end where checkpoints are
])  # fmt: skip
def test_the_trace_streams_to_disk_and_survives_a_stop_and_a_resume(tmp_path, monkeypatch, capsys, every,
                                                                      files_at_stop):  # fmt: skip
    """--trace: the per-cycle record in chunk files equals the in-memory trace of the same run, also
    when the run was stopped by a signal (no checkpoints asked for) and resumed."""
    from wisardq.loop.session import resolve_world, simulate
    from wisardq.output import trace_stream

    monkeypatch.setattr(trace_stream, "FLUSH_CYCLES", 7_000)  # several files, the last cut short by the stop
    want = simulate(resolve_world("env1"), "sonar13", 30_000, 3).trace
    out = tmp_path / "run"
    plain = Session.advance
    signal_after(monkeypatch, 3, signal.SIGTERM)
    argv = ["run", "--cycles", CYCLES, "--seed", "3", "--out", str(out), "--trace", "--quiet"]
    assert main(argv + (["--checkpoint-every", every] if every else [])) == 143
    capsys.readouterr()
    assert [(a, b) for a, b, _ in trace_stream.files(out)] == files_at_stop
    monkeypatch.setattr(Session, "advance", plain)  # no more signals
    (out / "trace" / "trace-000000020000-000000021000.npz").write_bytes(b"written after the checkpoint")
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    got = trace_stream.read(out)
    for f in trace_stream.CYCLE_FIELDS + trace_stream.ROW_FIELDS:
        assert np.array_equal(getattr(got, f), getattr(want, f)), f
    assert trace_stream.files(out)[-1][1] == 30_000


def test_a_trace_that_cannot_fit_on_the_disk_is_refused_before_the_run(tmp_path, capsys):
    assert main(["run", "--cycles", str(10**11), "--trace", "--out", str(tmp_path / "run"), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert "--trace: 100,000,000,000 cycles need" in err and "GB free" in err
    assert not (tmp_path / "run").exists()


def test_a_run_of_10_to_the_12_cycles_is_a_clear_refusal_or_runs_in_bounded_memory(tmp_path):
    """--cycles 10**12: exit 2 with a message (a bound a run could pass) or a run that a signal stops
    cleanly with a checkpoint; never a traceback or an allocation of the whole run."""
    out = tmp_path / "run"
    cmd = [sys.executable, "-m", "wisardq", "run", "--cycles", str(10**12), "--out", str(out), "--quiet"]
    p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    wait_until_it_catches(p, signal.SIGTERM)  # exits at once with a refusal, or runs (its stop logic installed)
    if p.poll() is None:  # it runs: stop it as a user would
        p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    assert "Traceback" not in err and "MemoryError" not in err, err
    if p.returncode == 2:
        assert "--cycles" in err and "at most" in err
    else:
        assert p.returncode == 143 and (out / "checkpoint.json").exists(), err


def test_replacing_a_run_folder_swaps_it_whole(tmp_path):
    from wisardq.output.runfolder import commit, prepare, seal

    out = tmp_path / "run"
    out.mkdir()
    (out / "old.json").write_text("old")
    seal(out)  # a folder wisardq wrote
    tmp = prepare(out, overwrite=True)
    (tmp / "new.json").write_text("new")
    commit(tmp, out)
    assert sorted(p.name for p in out.iterdir()) == [MANIFEST, "new.json"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # the old folder is gone, nothing hidden left


@pytest.mark.parametrize("target", [".", "..", "/", "sub/.."])
def test_a_run_folder_is_a_folder_of_its_own(tmp_path, monkeypatch, capsys, target):
    (tmp_path / "sub").mkdir()
    monkeypatch.chdir(tmp_path / "sub" if target != "sub/.." else tmp_path)
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["run", "--cycles", "50", "--out", target, "--overwrite", "--quiet"]) == 2
    assert "a run needs a folder of its own" in capsys.readouterr().err
    assert sorted(p.name for p in tmp_path.iterdir()) == before


def test_the_staging_folder_is_gone_before_the_checkpoint_is(tmp_path, monkeypatch, capsys, reference):
    """A kill after the checkpoint is cleared leaves a finished run, which nothing resumes: nothing
    hidden may be left beside it then (a crash-safety trial once found ``.run.staging`` there)."""
    from wisardq.output import checkpoint

    clear = checkpoint.clear
    seen = []

    def clearing(folder):
        seen.append(sorted(p.name for p in tmp_path.iterdir()))
        clear(folder)

    monkeypatch.setattr(checkpoint, "clear", clearing)
    out = tmp_path / "run"
    assert main(["run", "--cycles", CYCLES, "--seed", "3", "--checkpoint-every", "20000", "--out", str(out),
                 "--quiet"]) == 0  # fmt: skip
    assert seen == [[".run.lock", "run"]]  # the run's lock (files/target_lock.py), which goes with the run
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()


def test_a_temporary_folder_loses_its_owner_record_last(tmp_path, scratch_mount):
    """Stopped while it is removed, a temporary folder must still be one the next run may remove: its
    owner record goes last, and stays while anything else does (here a mount point, which removal
    never empties or removes)."""
    from wisardq.output import runfolder

    d = runfolder.owned_folder(tmp_path / ".run.staging")
    for name in ("a.tmp", "b.tmp", "zz.tmp"):
        (d / name).write_text("{}")
    (d / "sub").mkdir()
    (d / "sub" / "c").write_text("x")
    with scratch_mount(d / "mounted") as mounted:
        (mounted / "theirs.txt").write_text("not wisardq's")
        runfolder.remove_owned(d)
        assert sorted(p.name for p in d.iterdir()) == [OWNER, "mounted"]  # all else went, the record stayed
        assert (mounted / "theirs.txt").read_text() == "not wisardq's"
    runfolder.remove_owned(d)
    assert not d.exists()


def test_a_run_stopped_while_it_cleared_its_checkpoint_resumes_to_a_clean_finished_folder(
        tmp_path, monkeypatch, capsys, reference):  # fmt: skip
    from wisardq.output import checkpoint

    def killed_midway(folder):  # clear() removes the tally first; the kill comes before checkpoint.json goes
        for f in folder.glob("tally-*.npz"):
            f.unlink()

    monkeypatch.setattr(checkpoint, "clear", killed_midway)
    out = tmp_path / "run"
    assert main(["run", "--cycles", CYCLES, "--seed", "3", "--checkpoint-every", "20000", "--out", str(out),
                 "--quiet"]) == 0  # fmt: skip
    assert (out / "checkpoint.json").exists() and not list(out.glob("tally-*.npz"))
    monkeypatch.undo()
    capsys.readouterr()
    assert main(["run", "--resume", str(out)]) == 0
    assert "stopped while it cleared its checkpoint" in capsys.readouterr().err
    assert not (out / "checkpoint.json").exists()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")
