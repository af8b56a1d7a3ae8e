"""Issue 26, item 4: every subcommand, run in this one process with fuzzed arguments, ends with an exit code
and never with a traceback.

The arguments are drawn (a fixed seed, so every run draws the same) from each subcommand's own parser: its
options, their choices, and for each value a pool of good and hostile ones (numbers out of range or not
numbers, files that are missing, empty, a folder, of the wrong kind; unknown keys, worlds and envs). Each
command line is run by :func:`wisardq.cli.main` under a time budget: a run that would go on past it (a
valid command line that starts real work) is stopped by an alarm and counted as over budget, which is not a
failure; anything else that leaves ``main`` as an exception is (an exception after the alarm fired counts as
over budget: a library the alarm lands in may turn it into an error of its own). About 100 command lines, 40-60 s on a
loaded 2-core machine. Exit codes allowed: 0, 1 (argparse's and
ours), 2, 74, 141; SystemExit from argparse (0 for --help, 2 for a refused value) counts as its code.

Not fuzzed, to keep the machine to ourselves: ``bench`` always runs with ``--no-peers --no-start`` (those
start processes), ``export --brick lejos`` (it builds the jar with Maven inside the checkout) and ``serve``
on hosts other than loopback ones.
"""

from __future__ import annotations

import argparse
import json
import os
import random
import signal
import traceback
from pathlib import Path

import pytest

from wisardq.cli import main
from wisardq.cli.program import COMMANDS, build_parser

SEED = 26
PER_COMMAND = 8
BUDGET_S = 1.0  # a command line still running after this is stopped (and counted, not failed)
BUDGETS = {"gym": 2.5}  # Gymnasium's first import and env make take longer
AGAIN_S = 0.2  # the alarm repeats: one that lands in a finaliser is swallowed there (Python reports it unraisable)
# Put first (so that a drawn option overrides them) on most lines: bounds on the work a valid line starts
BOUNDS = {"view": ["--cycles", "20", "--screenshot", "shot.png"], "gym": ["--episodes", "3", "--eval-episodes", "2"],
          "compare": ["--seeds", "1", "--no-dqn", "--methods", "tabular-q", "--out", "c.md"],
          "reproduce": ["--seeds", "1", "--learning-seeds", "1"], "bench": ["--quick", "--repeats", "1"],
          "run": ["--cycles", "200"]}  # fmt: skip
ALLOWED = {0, 1, 2, 74, 141}

# (good, hostile) values: a value is drawn from the good ones two times in three, so runs get past parsing
NUMBERS = (["1", "2", "3", "10", "40"], ["0", "-1", "abc", "1e3", "2.5", "", "0x10", "100000000000", "nan", "١٢"])
FLOATS = (["0.5", "1", "2", "30"], ["0", "-1", "nan", "inf", "abc", "1e-9", "1e9", ""])
KEY_VALUES = (["qlearning.alpha=0.5", "qlearning.epsilon=0", "learner=sarsa", "state_maker=cluswisard",
               "qlearning.gamma=0.8", "is_slippery=false", "map_name=4x4"],
              ["qlearning.epsilon=abc", "qlearning.max_states=3", "nope=1", "=", "gamma=abc", "autowisard.w_min=99",
               "qlearning.gamma=1.5", "intrinsic.block=2"])  # fmt: skip
WORLDS = (["env1", "env2", "ev3-arena"], ["nowhere", "", "-"])
ENV_IDS = (["FrozenLake-v1", "CliffWalking-v1"], ["NoSuch-v0", "", "CartPole-v1"])
HOSTS = (["127.0.0.1", "::1", "localhost"], ["no such host", "", "127.0.0.999"])
LISTS = (["tabular-q", "paper-sim", "env1"], ["nope", "", "paper-sim,,nav"])


class OverBudget(BaseException):
    """Raised by the alarm into a command that runs past BUDGET_S."""


FIRED: list[bool] = []


def _alarm(signum, frame):
    FIRED.append(True)
    raise OverBudget


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """Files for the pools: a real run folder (knowledge, trace), a world, and broken ones."""
    root = tmp_path_factory.mktemp("fuzz-files")
    env = pytest.MonkeyPatch()
    env.setenv("SDL_VIDEODRIVER", "dummy")  # undone after this module's tests
    run = root / "run"
    # also compiles what the runs below need, outside their budget
    assert main(["run", "--cycles", "30", "--seed", "1", "--out", str(run), "--trace", "--quiet"]) == 0
    assert main(["run", "--robot", "ev3", "--cycles", "20", "--out", str(root / "run-ev3"), "--quiet"]) == 0
    assert main(["view", "--cycles", "2", "--screenshot", str(root / "shot.png")]) == 0
    assert main(["worlds", "generate", "--seed", "3", "--out", str(root / "w.yaml")]) == 0
    (root / "empty").write_bytes(b"")
    (root / "junk.json").write_text("{not json")
    (root / "list.json").write_text("[1, 2]")
    (root / "bad.yaml").write_text("segments: [[1, 2]]\nsize: -3\n")
    (root / "spec.yaml").write_text("name: s\nseeds: [0]\ncycles: 10\nworlds: [env1]\ngrid: {qlearning.alpha: [0.5]}\n")
    (root / "folder").mkdir()
    knowledge = json.loads((run / "knowledge.json").read_text())
    knowledge["qlearning"]["table"] = "x"
    (root / "broken-knowledge.json").write_text(json.dumps(knowledge))
    good = [run, run / "trace", run / "knowledge.json", root / "run-ev3" / "knowledge.json", root / "w.yaml",
            root / "spec.yaml", "out.gif", "out.mcap", "out.png", "out.md", "new-dir", "new.json"]
    bad = [root / "empty", root / "junk.json", root / "list.json", root / "bad.yaml", root / "folder",
           root / "broken-knowledge.json", root / "missing", root / "no" / "such" / "x", "out.txt", "out.mp4",
           "/proc/version", "/dev/null"]
    yield {"paths": ([str(p) for p in good], [str(p) for p in bad]),
            "worlds": ([*WORLDS[0], str(root / "w.yaml")], [*WORLDS[1], str(root / "bad.yaml"),
                                                             str(root / "empty")])}  # fmt: skip
    env.undo()


def _values(action: argparse.Action, files: dict) -> tuple[list[str], list[str]]:
    """(good, hostile) values of one option or positional."""
    dest, meta = action.dest, str(action.metavar or "")
    if action.choices:
        return [*map(str, action.choices)], ["nope", ""]
    if "world" in dest or meta == "NAME_OR_PATH":
        return files["worlds"]
    if dest in ("set", "env_arg") or "=" in meta:
        return KEY_VALUES
    if dest == "host":
        return HOSTS
    if dest == "env_id" or meta == "ENV_ID":
        return ENV_IDS
    if dest in ("speed", "timeout", "hello_timeout") or action.type is float:
        return FLOATS
    if action.type is not None and action.type is not str and not isinstance(action.type, type(Path)):
        return NUMBERS  # ints and the project's own integer types
    if dest in ("methods", "presets", "worlds"):
        return LISTS
    return files["paths"]


def _pick(action: argparse.Action, files: dict, rng: random.Random) -> str:
    good, bad = _values(action, files)
    return rng.choice(good if rng.random() < 2 / 3 else bad)


def _draw(parser: argparse.ArgumentParser, prefix: list[str], files: dict, rng: random.Random) -> list[str]:
    argv = list(prefix)
    options = [a for a in parser._actions if a.option_strings and a.dest != "help"]
    positionals = [a for a in parser._actions if not a.option_strings]
    for a in positionals:
        if isinstance(a, argparse._SubParsersAction):
            continue
        if rng.random() < 0.9:  # now and then leave a required one out
            argv += [_pick(a, files, rng) for _ in range(2 if a.nargs in ("+", "*") and rng.random() < 0.3 else 1)]
    required = [a for a in options if a.required]
    optional = [a for a in options if not a.required]
    chosen = [a for a in required if rng.random() < 0.9] + rng.sample(optional, k=min(len(optional),
                                                                                      rng.randint(0, 3)))  # fmt: skip
    for a in chosen:
        flag = rng.choice(a.option_strings)
        if a.nargs == 0:
            argv.append(flag)
        else:
            argv += [flag, _pick(a, files, rng)]
    if rng.random() < 0.05:
        argv.append("--no-such-option")
    return argv


def _subparser(name: str) -> tuple[argparse.ArgumentParser, list[tuple[list[str], argparse.ArgumentParser]]]:
    """The parser of subcommand ``name`` and its own subcommands, as (prefix, parser) pairs."""
    top = build_parser([name])
    sub = next(a for a in top._actions if isinstance(a, argparse._SubParsersAction))
    parser = sub.choices[name]
    pairs = [([name], parser)]
    for a in parser._actions:
        if isinstance(a, argparse._SubParsersAction):
            pairs += [([name, n], p) for n, p in a.choices.items()]
    return parser, pairs


def command_lines(files: dict) -> list[list[str]]:
    rng = random.Random(SEED)
    lines: list[list[str]] = []
    for name in COMMANDS:
        _, pairs = _subparser(name)
        lines.append([name])  # no argument at all
        for k in range(PER_COMMAND):
            prefix, parser = pairs[k % len(pairs)]
            argv = _draw(parser, prefix, files, rng)
            if name in BOUNDS and rng.random() < 0.7:
                argv[len(prefix) : len(prefix)] = BOUNDS[name]
            if name == "run" and rng.random() < 0.7:
                argv[1:1] = ["--out", f"runs/fuzz-{k}"]  # a folder of its own, not the last line's default one
            if name == "bench":
                argv += ["--no-peers", "--no-start"]
            if name == "export" and "lejos" in argv:
                argv[argv.index("lejos")] = "ev3dev"
            if name == "serve" and "--port" not in argv and "-p" not in argv:
                argv += ["--port", "0"]  # never the fixed default port: other sessions share this machine
            lines.append(argv)
    return lines


def run_one(argv: list[str]) -> tuple[str, int | None, str]:
    """(outcome, exit code, what went wrong): outcome is "exit", "over budget" or "exception"."""
    FIRED.clear()
    old = signal.signal(signal.SIGALRM, _alarm)
    signal.setitimer(signal.ITIMER_REAL, BUDGETS.get(argv[0], BUDGET_S), AGAIN_S)
    try:
        try:
            code = main(argv)
        finally:
            signal.setitimer(signal.ITIMER_REAL, 0)
        return "exit", code, ""
    except OverBudget:
        return "over budget", None, ""
    except SystemExit as e:  # argparse: --help (0) or a refused value (2)
        return "exit", e.code if isinstance(e.code, int) else 1, ""
    except BaseException:  # what the test is looking for
        if FIRED:  # the alarm's exception, turned into another by a library it landed in (pybind11 does)
            return "over budget", None, ""
        return "exception", None, traceback.format_exc()
    finally:
        signal.signal(signal.SIGALRM, old)


@pytest.mark.filterwarnings("ignore::pytest.PytestUnraisableExceptionWarning")  # an alarm landing in a finaliser
def test_no_subcommand_ends_in_a_traceback(files, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)  # relative outputs (runs/, docs/COMPARISON.md, out.gif) land here
    monkeypatch.setenv("SDL_VIDEODRIVER", "dummy")
    monkeypatch.delenv("DISPLAY", raising=False)
    lines = command_lines(files)
    assert {argv[0] for argv in lines} == set(COMMANDS)
    results, bad = [], []
    for argv in lines:
        outcome, code, tb = run_one(argv)
        out = capsys.readouterr()
        if outcome == "exception" or "Traceback (most recent call last)" in out.err + out.out:
            bad.append((argv, tb or out.err[-2000:]))
        elif outcome == "exit" and code not in ALLOWED:
            bad.append((argv, f"exit {code}: {out.err[-500:]}"))
        results.append((argv, outcome, code))
    if os.environ.get("WISARDQ_FUZZ_SHOW"):
        with capsys.disabled():
            for argv, outcome, code in results:
                print(outcome, code, argv)
    assert not bad, "\n\n".join(f"{a}:\n{t}" for a, t in bad)
    codes = {code for _, outcome, code in results if outcome == "exit"}
    assert {0, 2} <= codes  # the draw reaches both sides: runs that work and inputs refused
    over = [a for a, outcome, _ in results if outcome == "over budget"]
    assert len(over) <= len(lines) * 2 // 5, over  # mostly whole runs, not a test of the alarm
    per_command = {name: sum(1 for a, o, _ in results if a[0] == name and o == "exit") for name in COMMANDS}
    assert all(n >= 2 for n in per_command.values()), per_command  # every command ran to an exit code


@pytest.mark.parametrize("argv", [
    ["gym", "FrozenLake-v1", "--episodes", "2", "--plot", "curves.md"],  # found by the draw above: a traceback
    ["gym", "FrozenLake-v1", "--episodes", "2", "--plot", "no/such/folder/curves.png"],
    ["compare", "--seeds", "1", "--methods", "random", "--plot", "c.txt"],
])  # fmt: skip
def test_a_plot_file_matplotlib_cannot_write_is_refused_before_the_work(argv, tmp_path, monkeypatch, capsys):
    monkeypatch.chdir(tmp_path)
    assert main(argv) == 2
    err = capsys.readouterr().err
    assert "--plot" in err and "Traceback" not in err and "training" not in err and "running" not in err
    assert len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []
