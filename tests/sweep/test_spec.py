"""Sweep specs: expansion, stable run ids, seeded random samples, and errors that name file, line and key."""

from __future__ import annotations

import itertools
from pathlib import Path

import pytest

from wisardq.cli import main
from wisardq.config.presets import PRESETS
from wisardq.sweep.spec import SpecError, agent_config, load_spec, robot_params

BASE = {"robot": "sonar13", "worlds": ["env1"], "cycles": 50, "seeds": 3}


def test_grid_expands_to_the_cartesian_product(write_spec):
    spec = load_spec(write_spec({**BASE, "fixed": {"qlearning.alpha": 0.2}, "grid": {
        "autowisard.tuple_size": [2, 3],
        "autowisard.w_min": {"linspace": [0.6, 0.7, 3]},
        "robot.spin_deg": {"from": 15, "to": 45, "step": 15},
    }}))  # fmt: skip
    assert len(spec.settings) == 2 * 3 * 3
    assert spec.swept == ["autowisard.tuple_size", "autowisard.w_min", "robot.spin_deg"]
    assert spec.params == ["qlearning.alpha", *spec.swept]
    assert sorted({s["autowisard.w_min"] for s in spec.settings}) == [0.6, 0.65, 0.7]
    assert sorted({s["robot.spin_deg"] for s in spec.settings}) == [15.0, 30.0, 45.0]
    assert all(s["qlearning.alpha"] == 0.2 for s in spec.settings)
    assert isinstance(spec.settings[0]["robot.spin_deg"], float)  # 15 in YAML is the float parameter 15.0
    runs = spec.runs()
    assert len(runs) == 18 * 3
    assert len({r.run_id for r in runs}) == len(runs)
    # runs that can share a batch are adjacent: tuple size changes once
    sizes = [spec.settings[r.setting]["autowisard.tuple_size"] for r in runs]
    assert sum(a != b for a, b in itertools.pairwise(sizes)) == 1


def test_run_ids_and_fingerprint_do_not_depend_on_the_yaml_layout(write_spec):
    a = load_spec(write_spec({**BASE, "grid": {"qlearning.epsilon": [0.1, 0.2]}}, "a.yaml"))
    text = "# same sweep, other layout\nseeds: [0, 1, 2]\ncycles: 50\ngrid:\n  qlearning.epsilon: [0.1, 0.2]\n"
    b = load_spec(write_spec(text + "worlds: env1\nrobot: sonar13\n", "b.yaml"))
    assert a.fingerprint == b.fingerprint
    assert [r.run_id for r in a.runs()] == [r.run_id for r in b.runs()]
    c = load_spec(write_spec({**BASE, "cycles": 51, "grid": {"qlearning.epsilon": [0.1, 0.2]}}, "c.yaml"))
    assert c.fingerprint != a.fingerprint
    assert not {r.run_id for r in c.runs()} & {r.run_id for r in a.runs()}


def test_settings_become_agent_configs_and_robot_bodies(write_spec):
    spec = load_spec(write_spec({**BASE, "grid": {
        "autowisard.max_classes": [64], "encoder.threshold": [0.1], "rewards.hit": [-2.0], "robot.step_m": [0.04],
    }}))  # fmt: skip
    s = spec.settings[0]
    cfg = agent_config(PRESETS["paper-sim"], s)
    assert cfg.autowisard.max_classes == 64 and cfg.qlearning.max_states == 64  # the Q table follows the cap
    assert cfg.encoder.threshold == 0.1 and cfg.rewards.hit == -2.0
    assert cfg.qlearning.epsilon == PRESETS["paper-sim"].qlearning.epsilon
    assert robot_params(s) == {"step_m": 0.04}


def test_random_samples_are_seeded_and_in_range(write_spec):
    body = {**BASE, "random": {"samples": 40, "seed": 7, "params": {
        "qlearning.epsilon": {"uniform": [0.05, 0.3]},
        "encoder.threshold": {"loguniform": [0.02, 0.2]},
        "autowisard.max_classes": {"int": [32, 40]},
        "autowisard.tuple_size": {"choice": [2, 3]},
    }}}  # fmt: skip
    a = load_spec(write_spec(body, "a.yaml"))
    b = load_spec(write_spec(body, "b.yaml"))
    assert a.settings == b.settings and len(a.settings) == 40
    assert all(0.05 <= s["qlearning.epsilon"] <= 0.3 for s in a.settings)
    assert all(0.02 <= s["encoder.threshold"] <= 0.2 for s in a.settings)
    assert {s["autowisard.max_classes"] for s in a.settings} <= set(range(32, 41))
    assert {s["autowisard.tuple_size"] for s in a.settings} == {2, 3}
    body["random"]["seed"] = 8
    assert load_spec(write_spec(body, "c.yaml")).settings != a.settings


def error_of(write_spec, body) -> str:
    path = write_spec(body)
    with pytest.raises(SpecError) as e:
        load_spec(path)
    msg = str(e.value)
    assert str(path) in msg  # every problem names the file
    return msg


def test_unknown_keys_are_named_with_line_and_a_suggestion(write_spec):
    msg = error_of(write_spec, "robot: sonar13\nworlds: [env1]\nseeds: 2\ngird:\n  qlearning.epsilon: [0.1]\n")
    assert ":4: gird: unknown key (did you mean 'grid'?)" in msg
    msg = error_of(write_spec, {**BASE, "grid": {"qlearning.epsilom": [0.1]}})
    assert "grid.qlearning.epsilom: unknown parameter 'qlearning.epsilom' (did you mean 'qlearning.epsilon'?)" in msg
    msg = error_of(write_spec, {**BASE, "grid": {"brain.size": [1]}})
    assert "grid.brain.size: unknown parameter 'brain.size'" in msg
    msg = error_of(write_spec, {**BASE, "random": {"samples": 2, "sead": 1, "params": {}}})
    assert "random.sead: unknown key (did you mean 'seed'?)" in msg


def test_the_score_is_a_choice_of_names(write_spec):
    spec = load_spec(write_spec({**BASE, "grid": {"autowisard.score": ["fired", "relative"]}}))
    assert [agent_config(PRESETS["paper-sim"], s).autowisard.score for s in spec.settings] == ["fired", "relative"]
    assert "grid.autowisard.score[0]: expected one of fired, relative, got 'loud'" in error_of(
        write_spec, {**BASE, "grid": {"autowisard.score": ["loud"]}}
    )


def test_bad_values_and_ranges(write_spec):
    assert "grid.autowisard.tuple_size[1]: expected an integer, got 2.5" in error_of(
        write_spec, {**BASE, "grid": {"autowisard.tuple_size": [2, 2.5]}}
    )
    assert "need step > 0 and to >= from" in error_of(
        write_spec, {**BASE, "grid": {"robot.spin_deg": {"from": 45, "to": 15, "step": 15}}}
    )
    assert "random.params.qlearning.epsilon.uniform: bad range: lo 0.3 > hi 0.1" in error_of(
        write_spec, {**BASE, "random": {"samples": 3, "params": {"qlearning.epsilon": {"uniform": [0.3, 0.1]}}}}
    )
    assert "loguniform needs lo > 0" in error_of(
        write_spec, {**BASE, "random": {"samples": 3, "params": {"encoder.threshold": {"loguniform": [0, 1]}}}}
    )
    assert "seeds: a seed count must be >= 1, got 0" in error_of(write_spec, {**BASE, "seeds": 0})
    assert "cycles: expected a positive integer" in error_of(write_spec, {**BASE, "cycles": -5})
    assert "robot.touch_reach_m applies to the ev3 robot only" in error_of(
        write_spec, {**BASE, "grid": {"robot.touch_reach_m": [0.02]}}
    )
    assert "use either grid or random" in error_of(write_spec, {**BASE, "grid": {"qlearning.alpha": [0.1]},
                                                              "random": {"samples": 1, "params": {}}})  # fmt: skip
    assert "unknown world 'nowhere'" in error_of(write_spec, {**BASE, "worlds": ["nowhere"]})
    assert "missing key 'seeds'" in error_of(write_spec, {"robot": "sonar13", "worlds": ["env1"]})


def test_settings_the_agent_refuses(write_spec):
    body = {**BASE, "grid": {"autowisard.w_min": [0.6, 0.9], "autowisard.w_max": [0.8, 0.99]}}
    msg = error_of(write_spec, body)
    assert "the setting autowisard.w_min=0.9, autowisard.w_max=0.8 is refused" in msg
    assert "W_min < W_max" in msg and "invalid: skip" in msg
    spec = load_spec(write_spec({**body, "invalid": "skip"}))
    assert len(spec.settings) == 3 and len(spec.skipped) == 1
    assert spec.skipped[0][0] == {"autowisard.w_min": 0.9, "autowisard.w_max": 0.8}
    assert "step_m" in error_of(write_spec, {**BASE, "grid": {"robot.step_m": [0.5]}})  # longer than the diameter


def test_cli_reports_spec_errors_with_exit_2(write_spec, capsys):
    path = write_spec({**BASE, "grid": {"autowisard.w_min": [1.5]}})
    assert main(["sweep", str(path)]) == 2
    err = capsys.readouterr().err
    assert f"wisardq sweep: error: {path}" in err and "w_min must be a fraction" in err
    assert main(["sweep", str(path), "--target", "env1=17"]) == 2
    assert "--target is for 'wisardq sweep report'" in capsys.readouterr().err
    assert main(["sweep", "report"]) == 2
    assert "report needs the sweep table" in capsys.readouterr().err


@pytest.mark.parametrize("name", ["bench-env1-1000", "study-window-env1", "study-window-ev3"])
def test_the_example_specs_of_docs_sweeps_md_load(name):
    spec = load_spec(Path(__file__).parents[2] / "src/wisardq/sweep/examples" / f"{name}.yaml")
    runs = spec.runs()
    assert len(runs) == {"bench-env1-1000": 1000, "study-window-env1": 4860, "study-window-ev3": 4860}[name]
    assert len(spec.seeds) == 20 and len({r.run_id for r in runs}) == len(runs)


def test_each_world_file_is_read_once_and_its_bytes_digested(write_spec, tmp_path, monkeypatch):
    import hashlib

    from wisardq.files import safe_read
    from wisardq.sim.world import WORLDS_DIR

    (tmp_path / "room.yaml").write_text("name: room\nsize: [2.0, 2.0]\nstart: [1.0, 1.0, 0.0]\n")
    reads: list[str] = []
    read_bytes = safe_read.read_bytes

    def counted(path, **kw):
        reads.append(Path(path).name)
        return read_bytes(path, **kw)

    monkeypatch.setattr(safe_read, "read_bytes", counted)
    spec = load_spec(write_spec({**BASE, "worlds": ["env1", "room.yaml"]}))
    assert sorted(reads) == ["env1.yaml", "room.yaml", "spec.yaml"]
    digest = {name: hashlib.sha256(file.read_bytes()).hexdigest()[:16]
              for name, file in (("env1", WORLDS_DIR / "env1.yaml"), ("room", tmp_path / "room.yaml"))}  # fmt: skip
    assert spec.world_digests == {name: f"{name}:{d}" for name, d in digest.items()}
    assert list(spec.worlds) == ["env1", "room"] and spec.worlds["room"].size == (2.0, 2.0)
