"""A ``--set`` key the chosen mode never reads is refused with a reason (issue 26, item 3), and the cap can be
set from the Q table's side (``qlearning.max_states``). A refused key must be one that changes nothing,
and an accepted one must change the run: both are checked on real runs."""

from __future__ import annotations

import json

import pytest

from wisardq import knowledge
from wisardq.cli import main
from wisardq.config import settings as S
from wisardq.config.ignored import ignored_reason
from wisardq.config.presets import PRESETS
from wisardq.loop.session import resolve_world, simulate
from wisardq.sweep.spec import SpecError, load_spec


def run(*args: str) -> int:
    return main(["run", "--cycles", "60", "--quiet", *args])


@pytest.mark.parametrize(
    ("items", "said"),
    [
        (["intrinsic.block=2"], "intrinsic.block weighs the intrinsic reward, and this run learns from the reward "
                                "table (reward=table): add --reward intrinsic"),
        (["reward=intrinsic", "rewards.hit=-2"], "rewards.hit is a reward-table value, and the intrinsic reward"),
        (["state_options.radius=4"], "state_options.radius is the leader clusterer's, and this run's state maker "
                                     "is autowisard: add --set state_maker=leader"),
        (["learner_options.lambda_=0.5"], "learner_options.lambda_ is read by the q-lambda learner only, and this "
                                          "run's learner is q: add --set learner=q-lambda"),
        (["learner=sarsa", "learner_options.planning_steps=3"], "read by the dyna-q learner only"),
        (["state_maker=kmeans", "autowisard.w_min=0.5"], "autowisard.w_min configures AutoWiSARD, and this run's "
                                                         "state maker kmeans reads only autowisard.max_classes"),
        (["state_maker=cluswisard", "autowisard.score=fired"], "always scores relative"),
    ],
)  # fmt: skip
def test_a_key_the_mode_ignores_is_refused_with_a_reason_and_nothing_is_written(tmp_path, capsys, items, said):
    out = tmp_path / "r"
    assert run(*[a for i in items for a in ("--set", i)], "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert err.startswith("wisardq run: error: --set ") and "refused: " in err and said in err, err
    assert "Traceback" not in err and len(err.strip().splitlines()) == 1
    assert not out.exists()


def test_the_same_keys_are_taken_in_the_mode_that_reads_them(tmp_path):
    for i, items in enumerate((["reward=intrinsic", "intrinsic.block=2"],
                               ["state_maker=leader", "state_options.radius=4"],
                               ["learner=q-lambda", "learner_options.lambda_=0.5"],
                               ["state_maker=kmeans", "autowisard.max_classes=64"],
                               ["state_maker=cluswisard", "autowisard.theta=5"])):  # fmt: skip
        out = tmp_path / str(i)
        assert run(*[a for it in items for a in ("--set", it)], "--out", str(out)) == 0, items
        recorded = json.loads((out / "knowledge.json").read_text())["settings"]
        assert recorded == S.parse_assignments(items, "sonar13")


# (mode, key, a value other than the preset's): every rule of wisardq.config.ignored, each side of it
CASES = [
    ({}, "intrinsic.block", 3.0),
    ({"reward": "intrinsic"}, "intrinsic.block", 3.0),
    ({"reward": "intrinsic"}, "rewards.hit", -3.0),
    ({}, "rewards.hit", -3.0),
    ({}, "state_options.radius", 6),
    ({"state_maker": "leader"}, "state_options.radius", 6),
    ({"learner": "sarsa"}, "learner_options.lambda_", 0.2),
    ({"learner": "q-lambda"}, "learner_options.lambda_", 0.2),
    ({"learner": "q"}, "learner_options.planning_steps", 20),
    ({"learner": "dyna-q"}, "learner_options.planning_steps", 20),
    ({"state_maker": "leader"}, "autowisard.w_min", 0.4),
    ({}, "autowisard.w_min", 0.4),
    ({"state_maker": "cluswisard"}, "autowisard.score", "fired"),
    ({}, "autowisard.score", "relative"),
]


def learned(setting: S.Setting) -> tuple[list, list, int]:
    """What 400 cycles on env1 (seed 5) leave in the agent: its Q table, its state maker's events, its states."""
    config = S.agent_config(PRESETS["paper-sim"], setting)
    agent = simulate(resolve_world("env1"), "sonar13", 400, 5, config=config).agent
    return agent.q.table[: agent.n_states].tolist(), agent.events.tolist(), agent.n_states


@pytest.mark.parametrize(("mode", "key", "value"), CASES, ids=[f"{m or 'paper'}-{k}" for m, k, _ in CASES])
def test_a_key_is_refused_exactly_when_the_run_does_not_read_it(mode, key, value):
    """Changing a refused key (bypassing the check) leaves every learned number alone; changing an accepted
    one changes them. So the reasons are true, and nothing that matters is refused."""
    reason = ignored_reason(key, S.agent_config(PRESETS["paper-sim"], {**mode, key: value}))
    assert (learned(mode) == learned({**mode, key: value})) == (reason is not None), (reason, key, mode)


def test_qlearning_max_states_sets_the_cap_and_the_two_must_agree(tmp_path, capsys):
    out = tmp_path / "r"
    assert run("--set", "qlearning.max_states=16", "--out", str(out)) == 0
    k = json.loads((out / "knowledge.json").read_text())
    assert k["qlearning"]["config"]["max_states"] == 16 == k["autowisard"]["config"]["max_classes"]
    assert k["settings"] == {"qlearning.max_states": 16}
    assert knowledge.load(out / "knowledge.json").states.config.max_classes == 16  # and it loads back
    assert run("--set", "qlearning.max_states=16", "--set", "autowisard.max_classes=16", "--out",
               str(tmp_path / "both")) == 0  # fmt: skip
    assert run("--set", "qlearning.max_states=16", "--set", "autowisard.max_classes=32", "--out",
               str(tmp_path / "x")) == 2  # fmt: skip
    assert "qlearning.max_states (16) must equal autowisard.max_classes (32)" in capsys.readouterr().err
    assert not (tmp_path / "x").exists()


def test_a_sweep_spec_refuses_an_ignored_key_too(tmp_path):
    spec = tmp_path / "spec.yaml"
    spec.write_text("robot: sonar13\nworlds: [env1]\ncycles: 50\nseeds: 2\nfixed:\n  intrinsic.place: 1.0\n"
                    "grid:\n  reward: [table, intrinsic]\n")  # fmt: skip
    with pytest.raises(SpecError) as e:
        load_spec(spec)
    assert "intrinsic.place weighs the intrinsic reward" in str(e.value) and str(spec) in str(e.value)
    spec.write_text(spec.read_text() + "invalid: skip\n")
    kept = load_spec(spec)
    assert [s["reward"] for s in kept.settings] == ["intrinsic"] and len(kept.skipped) == 1
