"""Checkpoints are documents of their own: schema, indices checked against the carried knowledge, and
a resume that gives the uninterrupted run (also for a run that started from a knowledge file)."""

import json
import os
import shutil
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wisardq.cli import main
from wisardq.config.presets import PRESETS
from wisardq.config.settings import agent_config, parse_assignments
from wisardq.errors import UsageError
from wisardq.knowledge import KnowledgeError
from wisardq.loop.session import Session, resolve_world
from wisardq.output import checkpoint
from wisardq.output.metrics import read_without_timing

CYCLES, DONE = 3000, 1200


def save_midway(out: Path, knowledge: Path | None, cycles: int = CYCLES, done: int = DONE, seed: int = 4) -> None:
    """The checkpoint ``wisardq run --checkpoint-every`` leaves after ``done`` cycles (the same saved args)."""
    world = resolve_world("env1")
    session = Session.start(world, "sonar13", cycles, [seed], knowledge_in=[knowledge], streamed=True)
    session.advance(done)
    out.mkdir(parents=True)
    args = {"world": "env1", "robot": "sonar13", "preset": None, "cycles": cycles, "seed": seed,
            "knowledge": None if knowledge is None else str(knowledge), "checkpoint_every": done, "settings": {}}
    checkpoint.save(out, session, checkpoint.RunArgs(**args))


@pytest.fixture(scope="module")
def learned(tmp_path_factory) -> Path:
    """A knowledge file learned before (800 cycles, seed 1): the start of the runs below."""
    out = tmp_path_factory.mktemp("first") / "run"
    assert main(["run", "--cycles", "800", "--seed", "1", "--out", str(out), "--quiet"]) == 0
    return out / "knowledge.json"


def test_resume_of_a_run_from_a_knowledge_file_equals_the_uninterrupted_run(tmp_path, learned):
    ref = tmp_path / "ref"
    assert main(["run", "--knowledge", str(learned), "--cycles", str(CYCLES), "--seed", "4", "--out", str(ref),
                 "--quiet"]) == 0  # fmt: skip
    cut = tmp_path / "cut"
    save_midway(cut, learned)
    assert main(["run", "--resume", str(cut), "--quiet"]) == 0
    m, want = read_without_timing(cut / "metrics.json"), read_without_timing(ref / "metrics.json")
    assert m == want
    # the states the file brought are not new: new_states counts from the file's state count
    before = len(json.loads(learned.read_text())["autowisard"]["classes"])
    assert before > 0 and m["new_states"] == m["states"] - before
    assert (cut / "knowledge.json").read_bytes() == (ref / "knowledge.json").read_bytes()


@pytest.fixture
def midway(tmp_path) -> Path:
    out = tmp_path / "run"
    save_midway(out, None, cycles=600, done=200)
    return out


def edit(folder: Path, change) -> dict:
    doc = json.loads((folder / "checkpoint.json").read_text())
    change(doc)
    (folder / "checkpoint.json").write_text(json.dumps(doc))
    return doc


def n_states(doc: dict) -> int:
    return len(doc["knowledge"]["autowisard"]["classes"])


BAD = [
    ("state far out of range", lambda d: d.update(state=1_000_000), "state: expected an integer in [0, "),
    ("state past the last class", lambda d: d.update(state=n_states(d)), "state: expected an integer in [0, "),
    ("state -1 after cycles were done", lambda d: d.update(state=-1), "state: expected an integer in [0, "),
    ("state a string", lambda d: d.update(state="x"), "state: input should be a valid integer"),
    ("checkpoint_every 0", lambda d: d["args"].update(checkpoint_every=0), "args.checkpoint_every: input should be"),
    ("checkpoint_every -5", lambda d: d["args"].update(checkpoint_every=-5), "args.checkpoint_every: input should be"),
    ("done past cycles", lambda d: d.update(done=601), "done: expected at most cycles (600), got 601"),
    ("done negative", lambda d: d.update(done=-1), "done: input should be greater than or equal to 0"),
    ("done a float", lambda d: d.update(done=200.0), "done: input should be a valid integer"),
    ("no seed", lambda d: d["args"].pop("seed"), "args.seed: missing"),
    ("seed too big", lambda d: d["args"].update(seed=2**64), "args.seed: input should be less than or equal to"),
    ("short pose", lambda d: d.update(pose=[1.0, 1.0]), "pose: list should have at least 3 items"),
    ("pose outside the world", lambda d: d.update(pose=[1e9, 1.0, 0.0]), "pose: expected a point inside world env1"),
    ("pose in a wall", lambda d: d.update(pose=[0.0, 0.0, 0.0]), "args.settings / pose: pose (0.0, 0.0, 0.0) is not"),
    ("states_before past the states", lambda d: d.update(states_before=10**6), "states_before: expected at most"),
    ("tally outside the folder", lambda d: d.update(tally="../../etc/passwd"), "tally: string should match pattern"),
    ("tally of other cycles", lambda d: d.update(tally="tally-7.npz"), "tally: expected 'tally-200.npz'"),
    ("cycles differ from args", lambda d: d.update(cycles=700), "cycles: 700 differs from args.cycles 600"),
    ("an unknown key", lambda d: d.update(extra=1), "extra: unknown key"),
    ("no knowledge", lambda d: d.pop("knowledge"), "knowledge: missing"),
    ("knowledge of the other robot", lambda d: d["args"].update(robot="ev3"), "knowledge.robot: 'sonar13', but"),
    ("a bad Q-table", lambda d: d["knowledge"]["qlearning"].update(table=[]), "knowledge: qlearning.table: expected"),
    ("a RAM index out of range", lambda d: d["knowledge"]["autowisard"]["classes"][0][0].__setitem__(0, 10**6),
     "knowledge: autowisard.classes[0][0][0] (ram): expected an integer"),
    ("not a checkpoint", lambda d: d.update(format="wisardq-knowledge"), "not a version-2 wisardq checkpoint"),
    ("version true", lambda d: d.update(version=True), "not a version-2 wisardq checkpoint"),
    ("version 1 (a whole trace)", lambda d: d.update(version=1), "a version-1 checkpoint (it holds the whole trace)"),
]


@pytest.mark.parametrize(("change", "message"), [b[1:] for b in BAD], ids=[b[0] for b in BAD])
def test_a_damaged_checkpoint_is_refused_naming_the_file_and_key(midway, capsys, change, message):
    edit(midway, change)
    before = {f.name: f.read_bytes() for f in midway.iterdir()}
    assert main(["run", "--resume", str(midway), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{midway / 'checkpoint.json'}: " in err and message in err, err
    assert "Traceback" not in err
    assert {f.name: f.read_bytes() for f in midway.iterdir()} == before  # nothing written, nothing removed


def rewrite_tally(folder: Path, **changes) -> None:
    path = folder / "tally-200.npz"
    with np.load(path) as z:
        arrays = {f: z[f] for f in z.files}
    for k, v in changes.items():
        if v is None:
            arrays.pop(k)
        else:
            arrays[k] = v(arrays[k])
    with open(path, "wb") as f:
        np.savez(f, **arrays)


TALLY_BAD = [
    ("done differs", {"done": lambda a: a + 1}, "done: expected 200 (checkpoint.json's done)"),
    ("more hits than cycles", {"hits": lambda a: a + 10**6}, "hits: expected in [0, 200]"),
    ("negative event counts", {"events": lambda a: a - 10**6}, "events: expected counts adding up to 201"),
    ("events that do not add up", {"events": lambda a: a + 1}, "events: expected counts adding up to 201"),
    ("a coverage grid of another world", {"visited": lambda a: a[:-1]}, "visited: expected shape"),
    ("floats for the hits", {"hits": lambda a: a.astype(float)}, "hits: expected shape (1,) of int64"),
    ("NaN in the path", {"path": lambda a: a * np.nan}, "path: expected finite numbers"),
    ("hit marks past their array", {"hit_meta": lambda a: a + 10**9}, "hit_meta: expected [kept in [0, 100000]"),
    ("an array missing", {"scores": None}, "expected an .npz of the arrays"),
]


@pytest.mark.parametrize(("changes", "message"), [b[1:] for b in TALLY_BAD], ids=[b[0] for b in TALLY_BAD])
def test_a_damaged_tally_is_refused(midway, capsys, changes, message):
    rewrite_tally(midway, **changes)
    assert main(["run", "--resume", str(midway), "--quiet"]) == 2
    err = capsys.readouterr().err
    assert f"{midway / 'tally-200.npz'}: " in err and message in err, err
    assert "Traceback" not in err


def test_special_and_oversized_checkpoint_files_are_refused(midway, capsys):
    (midway / "checkpoint.json").write_text('{"format": "wisardq-checkpoint", "format": "x"}')
    assert main(["run", "--resume", str(midway), "--quiet"]) == 2
    assert "duplicate key" in capsys.readouterr().err
    save_midway(midway.parent / "other", None, cycles=600, done=200)
    (midway.parent / "other" / "tally-200.npz").write_bytes(b"PK\x03\x04 not really")
    assert main(["run", "--resume", str(midway.parent / "other"), "--quiet"]) == 2
    assert "not a tally file" in capsys.readouterr().err
    (midway.parent / "other" / "tally-200.npz").unlink()
    os.mkfifo(midway.parent / "other" / "tally-200.npz")  # a FIFO in its place must not hang the resume
    assert main(["run", "--resume", str(midway.parent / "other"), "--quiet"]) == 2
    assert "is missing or not a regular file" in capsys.readouterr().err


def test_a_valid_checkpoint_resumes(midway):
    assert main(["run", "--resume", str(midway), "--quiet"]) == 0
    assert json.loads((midway / "metrics.json").read_text())["cycles"] == 600
    assert not (midway / "checkpoint.json").exists()


# -- any one change to a valid checkpoint: refused naming the file, or a run that resumes safely --
_VALUES = st.sampled_from([0, 1, -1, 2, 199, 200, 201, 599, 600, 601, 10**6, 2**31, 2**63, -(2**63), 2**64, 0.5, -0.5,
                           1e308, True, False, None, "", "x", "env2", "ev3", [], {}, [0.0, 0.0, 0.0], [1.0, 1.0, 1e9]])


@st.composite
def one_change(draw: st.DrawFn, doc: dict) -> tuple[dict, str]:
    doc = json.loads(json.dumps(doc))
    node, path = doc, []
    depth = 6 - draw(st.integers(0, 5))  # the simplest example is the deepest
    while True:
        keys = list(node) if isinstance(node, dict) else list(range(len(node)))
        inner = [k for k in keys if isinstance(node[k], dict | list) and node[k]]
        deeper = bool(inner) and len(path) + 1 < depth
        k = draw(st.sampled_from(inner if deeper else keys))
        path.append(str(k))
        if deeper:
            node = node[k]
            continue
        if draw(st.integers(0, 4)) == 0 and isinstance(node, dict):
            del node[k]
            path.append("(deleted)")
        else:
            node[k] = draw(_VALUES)
        return doc, "/".join(path)


@pytest.fixture(scope="module")
def valid_checkpoint(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("cp") / "run"
    save_midway(out, None, cycles=600, done=200)
    return out


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(data=st.data())
def test_any_one_change_is_refused_or_resumes_safely(valid_checkpoint, tmp_path_factory, data):
    """The kernels run only on checkpoints that passed every check: a change that slips through
    must still give a session that runs (a bad index would crash here, not be refused)."""
    folder = tmp_path_factory.mktemp("mut") / "run"
    shutil.copytree(valid_checkpoint, folder)
    doc, where = data.draw(one_change(json.loads((folder / "checkpoint.json").read_text())))
    (folder / "checkpoint.json").write_text(json.dumps(doc))
    try:
        session, _ = checkpoint.load(folder)
    except (UsageError, KnowledgeError) as e:
        assert str(folder / "checkpoint.json") in str(e) or str(folder / "tally-200.npz") in str(e), (where, str(e))
        return
    session.advance(50)  # the compiled kernels on the accepted state
    session.sync()
    assert 0 <= session.agents[0].state < session.agents[0].n_states


def test_a_run_of_another_pairing_with_the_intrinsic_reward_resumes_exactly(tmp_path):
    """The stepwise path (leader + SARSA) and the place memory survive a checkpoint: the resumed run is the
    uninterrupted one, and a damaged place memory is refused naming the key."""
    setting = ["--preset", "nav", "--set", "state_maker=leader", "--set", "learner=sarsa", "--reward", "intrinsic"]
    ref = tmp_path / "ref"
    assert main(["run", *setting, "--cycles", "3000", "--seed", "6", "--out", str(ref), "--quiet"]) == 0
    world = resolve_world("env1")
    given = parse_assignments(["reward=intrinsic", "state_maker=leader", "learner=sarsa"], "sonar13")
    session = Session.start(world, "sonar13", 3000, [6], preset_name="nav", config=agent_config(PRESETS["nav"], given),
                            streamed=True)  # fmt: skip
    session.advance(1300)
    cut = tmp_path / "cut"
    cut.mkdir()
    args = {"world": "env1", "robot": "sonar13", "preset": "nav", "cycles": 3000, "seed": 6, "knowledge": None,
            "checkpoint_every": 1300, "settings": given}  # fmt: skip
    checkpoint.save(cut, session, checkpoint.RunArgs(**args))
    doc = json.loads((cut / "checkpoint.json").read_text())
    assert doc["intrinsic"]["cells"] and doc["knowledge"]["learner"] == "sarsa"
    broken = tmp_path / "broken"
    shutil.copytree(cut, broken)
    doc["intrinsic"]["clock"] = -1
    (broken / "checkpoint.json").write_text(json.dumps(doc))
    with pytest.raises(UsageError, match=r"checkpoint\.json: intrinsic\.clock: expected an integer"):
        checkpoint.load(broken)
    assert main(["run", "--resume", str(cut), "--quiet"]) == 0
    assert read_without_timing(cut / "metrics.json") == read_without_timing(ref / "metrics.json")
    assert (cut / "knowledge.json").read_bytes() == (ref / "knowledge.json").read_bytes()
