"""The shape of a sweep spec (top-level keys and their types) is checked by pydantic models
(wisardq.sweep.spec._Document, through wisardq.files.yaml_schema like the world files): each mistake is
reported by ``wisardq sweep`` with exit 2, the file, the line and the key, and what was expected."""

from __future__ import annotations

import pytest

from wisardq.cli import main

HEAD = "robot: sonar13\nworlds: [env1]\n"


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        (HEAD + "seeds: abc\n", ":3: seeds: expected a count, a list of seeds or {from: S, count: N}, got 'abc'"),
        (HEAD + "seeds: true\n", ":3: seeds: expected a count, a list of seeds or {from: S, count: N}, got True"),
        (HEAD + "seeds:\n  - 1\n  - x\n", ":5: seeds[1]: expected a seed, an integer in [0, 2**64), got 'x'"),
        (
            HEAD + "seeds: {from: 3, cout: 2}\n",
            ":3: seeds.cout: unknown key (did you mean 'count'?); expected one of from, count",
        ),
        (HEAD + "seeds: {from: 3, cout: 2}\n", ":3: seeds: missing key 'count'"),
        ("robot: sonar13\nworlds:\n  - env1\n  - 3\nseeds: 2\n", ":4: worlds[1]: expected a world name or path, got 3"),
        ("robot: sonar13\nworlds: []\nseeds: 2\n", ":2: worlds: expected a world name or a non-empty list of them"),
        (HEAD + "seeds: 2\ncycles: '50'\n", ":4: cycles: expected a positive integer"),  # no coercion of strings
        (HEAD + "seeds: 2\nfixed: [1]\n", ":4: fixed: expected a mapping of parameter: value, got [1]"),
        (HEAD + "seeds: 2\ngrid:\n", ":4: grid: expected a mapping of parameter: values, got None"),
        (HEAD + "seeds: 2\ninvalid: maybe\n", ":4: invalid: expected error or skip, got 'maybe'"),
        (
            HEAD + "seeds: 2\nrandom:\n  samples: many\n",
            ":5: random.samples: expected an integer in [1, 100000], got 'many'",
        ),
        (HEAD + "seeds: 2\nrandom:\n  samples: 3\n", ":4: random: missing key 'params'"),
        (
            HEAD + "seeds: 2\nrandom:\n  samples: 3\n  sead: 1\n  params: {qlearning.alpha: {uniform: [0, 1]}}\n",
            ":6: random.sead: unknown key (did you mean 'seed'?); expected one of samples, seed, params",
        ),
        (HEAD + "seeds: 2\n7: x\n", ":4: 7: unknown key; expected one of robot, preset, worlds"),
        ("- robot\n", ":1: <top level>: expected a mapping with keys robot, preset, worlds, cycles, seeds"),
    ],
)
def test_structural_errors_name_the_line_and_key_with_exit_2(write_spec, capsys, tmp_path, text, expected):
    path = write_spec(text)
    out = tmp_path / "out"
    assert main(["sweep", str(path), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert f"wisardq sweep: error: {path}" in err
    assert f"{path}{expected}" in err
    assert "Traceback" not in err
    assert not out.exists()  # refused before anything is written


def test_every_structural_mistake_is_reported_at_once(write_spec, capsys):
    path = write_spec("robot: 5\nworlds: env1\nseeds: [1, 2.5]\ncycles: 1.5\nfixed: 3\n")
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    for line, key in [(1, "robot"), (3, "seeds[1]"), (4, "cycles"), (5, "fixed")]:
        assert f"{path}:{line}: {key}: expected " in err


def test_a_duplicate_key_is_named_beside_the_structural_errors(write_spec, capsys):
    path = write_spec(HEAD + "seeds: 2\nseeds: 3\ninvalid: never\n")
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"{path}:4: seeds: duplicate key" in err
    assert f"{path}:5: invalid: expected error or skip, got 'never'" in err
