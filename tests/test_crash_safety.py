"""Crash-safe runs: SIGKILL at random moments, resume, and the result is the uninterrupted run's."""

import json
import os
import random
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest

from wisardq.cli import main
from wisardq.files.manifest import NAME as MANIFEST
from wisardq.output.metrics import read_without_timing

CYCLES = "30000"
EVERY = "2000"


def start(*args: str) -> subprocess.Popen[str]:
    cmd = [sys.executable, "-m", "wisardq", "run", *args, "--quiet"]
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    return subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=env)


def assert_whole(folder: Path) -> None:
    """Every file in the run folder is complete: JSON parses, arrays load, PNGs end properly."""
    for f in folder.iterdir():
        assert not f.name.startswith(".") or f.name == MANIFEST, f"temporary file {f.name} in the run folder"
        if f.suffix == ".json":
            json.loads(f.read_text())
        elif f.suffix == ".npz":
            with np.load(f, allow_pickle=False) as z:
                assert "done" in z.files  # the run's tally
        elif f.suffix == ".png":
            assert f.read_bytes().endswith(b"IEND\xaeB`\x82")


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "run"
    assert main(["run", "--cycles", CYCLES, "--seed", "8", "--out", str(out), "--quiet"]) == 0
    return out


@pytest.mark.parametrize("trial", range(10))
def test_killed_and_resumed_run_equals_the_uninterrupted_one(tmp_path, reference, trial):
    rng = random.Random(trial)
    out = tmp_path / "run"
    p = start("--cycles", CYCLES, "--seed", "8", "--checkpoint-every", EVERY, "--out", str(out))
    # wait until the run is under way, then kill it at a random moment
    deadline = time.monotonic() + 120
    while not (out / "checkpoint.json").exists() and p.poll() is None and time.monotonic() < deadline:
        time.sleep(0.01)
    time.sleep(rng.uniform(0.0, 0.6))
    p.send_signal(signal.SIGKILL)
    p.communicate()
    assert_whole(out)
    finished = (out / "metrics.json").exists() and not (out / "checkpoint.json").exists()
    if not finished:
        r = start("--resume", str(out))
        _, err = r.communicate(timeout=300)
        assert r.returncode == 0, err
    assert_whole(out)
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")
    assert not list(out.glob("tally-*.npz")) and not (out / "checkpoint.json").exists()
    assert not (tmp_path / ".run.staging").exists()


def test_resume_errors_are_clear(tmp_path, capsys):
    assert main(["run", "--resume", str(tmp_path / "nothing")]) == 2
    assert "no such run folder" in capsys.readouterr().err
    assert main(["run", "--out", str(tmp_path / "done"), "--cycles", "50", "--quiet"]) == 0
    assert main(["run", "--resume", str(tmp_path / "done")]) == 2
    assert "already finished" in capsys.readouterr().err
    broken = tmp_path / "broken"
    assert main(["run", "--out", str(broken), "--cycles", "9000", "--checkpoint-every", "4000", "--quiet"]) == 0
    broken.joinpath("checkpoint.json").write_text('{"format": "wisardq-checkpoint", "version": 2, "args": {}}')
    assert main(["run", "--resume", str(broken)]) == 2
    assert "damaged checkpoint" in capsys.readouterr().err
