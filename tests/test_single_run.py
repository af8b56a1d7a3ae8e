"""wisardq.output.single_run: ``wisardq run`` as a library call gives the command's run folder, and a stop asked
for through a StopFlag leaves a checkpoint that resume_folder finishes exactly."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from stop_flags import StopAfter
from wisardq.cli import build_parser, main
from wisardq.cli.commands.run import request
from wisardq.errors import UsageError
from wisardq.output import checkpoint
from wisardq.output.metrics import read_without_timing
from wisardq.output.single_run import RunRequest, resume_folder, run_to_folder

CYCLES = 3000


@pytest.fixture(scope="module")
def reference(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("ref") / "run"
    assert main(["run", "--cycles", str(CYCLES), "--seed", "3", "--set", "qlearning.gamma=0.8", "--out", str(out),
                 "--quiet"]) == 0  # fmt: skip
    return out


def test_a_request_runs_to_the_folder_the_command_writes(tmp_path, reference):
    out = tmp_path / "lib"
    result = run_to_folder(RunRequest(cycles=CYCLES, seed=3, settings=("qlearning.gamma=0.8",), out=out))
    assert (result.status, result.out, result.done, result.cycles) == ("finished", out, CYCLES, CYCLES)
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")
    assert result.metrics == json.loads((out / "metrics.json").read_text())


def test_a_stop_leaves_a_checkpoint_that_resume_folder_finishes(tmp_path, reference):
    out = tmp_path / "cut"
    stop = StopAfter(1)
    result = run_to_folder(RunRequest(cycles=CYCLES, seed=3, settings=("qlearning.gamma=0.8",), out=out,
                                      checkpoint_every=1000), stop)  # fmt: skip
    assert (result.status, result.done, result.metrics, stop.entered) == ("stopped", 1000, None, 1)
    assert checkpoint.exists(out) and not (out / "metrics.json").exists()
    _, saved = checkpoint.load(out)
    assert saved == checkpoint.RunArgs(world="env1", robot="sonar13", preset=None, cycles=CYCLES, seed=3,
                                       knowledge=None, checkpoint_every=1000, settings={"qlearning.gamma": 0.8})
    done = resume_folder(out)
    assert (done.status, done.done) == ("finished", CYCLES)
    assert (out / "knowledge.json").read_bytes() == (reference / "knowledge.json").read_bytes()
    assert read_without_timing(out / "metrics.json") == read_without_timing(reference / "metrics.json")
    with pytest.raises(UsageError, match="the run is already finished"):
        resume_folder(out)


def test_the_command_line_becomes_one_request():
    def parsed(*argv: str) -> RunRequest:
        return request(build_parser(["run"]).parse_args(["run", *argv]))

    assert parsed("--world", "env2", "--cycles", "40", "--set", "qlearning.alpha=0.2", "--reward", "intrinsic",
                  "--trace", "--json") == RunRequest(world="env2", cycles=40, settings=("qlearning.alpha=0.2",),
                                                     reward="intrinsic", trace=True, progress=False)  # fmt: skip
    assert parsed() == RunRequest(progress=True)
