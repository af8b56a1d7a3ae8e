"""Sweep specs are read with limits (issue 15): special files, YAML bombs, and counts that would
take minutes or gigabytes to expand are refused up front, naming the file, key and limit."""

from __future__ import annotations

import os
import time
from pathlib import Path

import pytest

from wisardq.cli import main
from wisardq.errors import UsageError
from wisardq.files.safe_read import MAX_SPEC_BYTES
from wisardq.sweep.spec import MAX_SEEDS, MAX_SETTINGS, MAX_VALUES, MAX_WORLDS, SpecError, load_spec

BASE = {"robot": "sonar13", "worlds": ["env1"], "cycles": 50, "seeds": 3}


def refused(path) -> str:
    started = time.perf_counter()
    with pytest.raises(SpecError) as e:
        load_spec(path)
    assert time.perf_counter() - started < 10  # refused before expanding anything (generous on 2 cores)
    assert str(path) in str(e.value)
    return str(e.value)


@pytest.mark.parametrize(
    ("edit", "message"),
    [
        ({"seeds": 10**12}, f"seeds: a seed count must be at most {MAX_SEEDS} (the limit)"),
        ({"seeds": {"from": 0, "count": 2**63}}, f"count in [1, {MAX_SEEDS}]"),
        ({"grid": {"qlearning.alpha": {"linspace": [0, 1, 10**9]}}}, f"count must be an integer in [1, {MAX_VALUES}]"),
        ({"grid": {"qlearning.alpha": {"from": 0, "to": 1, "step": 1e-9}}}, f"(the limit is {MAX_VALUES})"),
        ({"grid": {"qlearning.alpha": {"linspace": [0, 1, 1000]}, "qlearning.gamma": {"linspace": [0, 1, 1000]}}},
         f"grid: 1000000 settings is over the limit of {MAX_SETTINGS}"),
        ({"random": {"samples": 10**7, "params": {"qlearning.alpha": {"uniform": [0, 1]}}}},
         f"random.samples: expected an integer in [1, {MAX_SETTINGS}]"),
        ({"worlds": ["env1"] * (MAX_WORLDS + 1)}, f"worlds: {MAX_WORLDS + 1} worlds: the limit is {MAX_WORLDS}"),
    ],
)  # fmt: skip
def test_counts_beyond_the_limits_are_refused_before_expansion(write_spec, edit, message):
    assert message in refused(write_spec({**BASE, **edit}))


def test_alias_bomb_and_deep_nesting(tmp_path):
    bomb = tmp_path / "bomb.yaml"
    bomb.write_text('robot: sonar13\nworlds: [env1]\na: &a ["x", "x", "x", "x"]\nb: &b [*a, *a, *a, *a]\nseeds: 3\n')
    assert "bomb.yaml:4: alias *a: aliases are not allowed" in refused(bomb)
    deep = tmp_path / "deep.yaml"
    deep.write_text("robot: sonar13\nfixed: " + "{a: " * 3000 + "}" * 3000 + "\n")
    msg = refused(deep)
    assert "nested too deeply" in msg or "exceeded maximum nesting depth" in msg


def test_size_is_limited_while_reading(tmp_path):
    big = tmp_path / "big.yaml"
    big.write_text("robot: sonar13\n#" + "x" * MAX_SPEC_BYTES + "\n")
    assert f"larger than the {MAX_SPEC_BYTES}-byte limit for a sweep spec file" in refused(big)


def test_special_files_as_spec_or_world_are_refused_by_type(tmp_path, write_spec, capsys):
    fifo = tmp_path / "spec.yaml"
    os.mkfifo(fifo)
    assert "spec.yaml: is a FIFO (named pipe), expected a regular sweep spec file" in refused(fifo)
    os.mkfifo(tmp_path / "w.yaml")
    msg = refused(write_spec({**BASE, "worlds": ["w.yaml"]}, "s2.yaml"))
    assert "worlds[0]" in msg and "w.yaml: is a FIFO (named pipe), expected a regular world file" in msg
    assert main(["sweep", str(tmp_path / "s2.yaml"), "--out", str(tmp_path / "out")]) == 2
    assert "expected a regular world file" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("special", ["fifo", "/dev/zero"])
def test_a_special_file_as_a_sweep_table_is_refused_by_type(tmp_path, capsys, special):
    from wisardq.sweep.table import read_table

    path = tmp_path / "table.csv" if special == "fifo" else Path(special)
    if special == "fifo":
        os.mkfifo(path)
    with pytest.raises(UsageError, match=f"{path}: is a .*, expected a regular sweep table file"):
        read_table(path)
    assert main(["sweep", "report", str(path), "--out", str(tmp_path / "report")]) == 2
    assert "expected a regular sweep table file" in capsys.readouterr().err
