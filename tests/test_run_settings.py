"""``wisardq run --set KEY=VALUE``, and the preset and settings a knowledge file records."""

import json
from pathlib import Path

import pytest

from wisardq import knowledge
from wisardq.cli import main
from wisardq.config import settings
from wisardq.config.presets import preset
from wisardq.knowledge import KnowledgeError
from wisardq.loop.session import resolve_world, simulate
from wisardq.output import checkpoint


def run(*args: str) -> int:
    return main(["run", "--cycles", "120", "--quiet", *args])


def read(path: Path) -> dict:
    return json.loads(path.read_text())


def test_set_changes_the_run_and_is_recorded(tmp_path):
    assert run("--out", str(tmp_path / "plain")) == 0
    assert run("--set", "qlearning.epsilon=0", "--set", "robot.spin_deg=45", "--out", str(tmp_path / "set")) == 0
    plain, m = read(tmp_path / "plain" / "metrics.json"), read(tmp_path / "set" / "metrics.json")
    assert plain["config"]["qlearning"]["epsilon"] == 0.1 and plain["settings"] == {}
    assert m["config"]["qlearning"]["epsilon"] == 0.0 and m["config"]["sim"]["spin_deg"] == 45.0
    assert m["settings"] == {"qlearning.epsilon": 0.0, "robot.spin_deg": 45.0}
    assert m["hits_curve"] != plain["hits_curve"] or m["states_curve"] != plain["states_curve"]
    k = read(tmp_path / "set" / "knowledge.json")
    assert k["preset"] == "paper-sim" and k["settings"] == m["settings"]
    assert k["qlearning"]["config"]["epsilon"] == 0.0
    assert read(tmp_path / "plain" / "knowledge.json")["settings"] == {}


def test_set_values_are_coerced_like_a_sweep_spec(tmp_path):
    out = tmp_path / "r"
    assert run("--set", "autowisard.theta=null", "--set", "autowisard.partial=true", "--set",
               "autowisard.max_classes=64.0", "--set", "autowisard.score=relative", "--out", str(out)) == 0  # fmt: skip
    cfg = read(out / "metrics.json")["config"]
    assert cfg["autowisard"]["theta"] is None and cfg["autowisard"]["partial"] is True
    assert cfg["autowisard"]["max_classes"] == 64 == cfg["qlearning"]["max_states"]  # the Q table follows the cap
    assert cfg["autowisard"]["score"] == "relative"


@pytest.mark.parametrize(
    ("item", "said"),
    [
        ("qlearning.epsilom=0", "unknown parameter 'qlearning.epsilom' (did you mean 'qlearning.epsilon'?)"),
        ("brain.size=3", "unknown parameter 'brain.size': expected SECTION.FIELD with SECTION one of autowisard"),
        ("qlearning.alpha=fast", "--set qlearning.alpha=fast: expected a finite number, got 'fast'"),
        ("autowisard.tuple_size=2.5", "--set autowisard.tuple_size=2.5: expected an integer, got 2.5"),
        ("autowisard.partial=1", "expected true or false, got 1"),
        ("autowisard.score=best", "expected one of fired, relative, got 'best'"),
        ("qlearning.alpha", "--set 'qlearning.alpha': expected KEY=VALUE"),
        ("robot.touch_reach_m=0.1", "robot.touch_reach_m applies to the ev3 robot only, not sonar13"),
        ("qlearning.alpha=1.5", "refused: "),
        ("robot.step_m=0", "refused: step_m must be"),
    ],
)
def test_bad_set_is_exit_2_naming_the_key_and_writes_nothing(tmp_path, capsys, item, said):
    out = tmp_path / "r"
    assert run("--set", item, "--out", str(out)) == 2
    err = capsys.readouterr().err
    assert err.startswith("wisardq run: error: ") and said in err and "Traceback" not in err
    assert not out.exists() and list(tmp_path.iterdir()) == []


def test_every_bad_set_is_reported_and_a_key_twice_is_an_error(capsys):
    assert run("--set", "qlearning.alpah=0.2", "--set", "rewards.hit=x") == 2
    err = capsys.readouterr().err
    assert "qlearning.alpah" in err and "rewards.hit=x: expected a finite number" in err
    assert run("--set", "qlearning.alpha=0.2", "--set", "qlearning.alpha=0.3") == 2
    assert "qlearning.alpha is set twice" in capsys.readouterr().err


def test_ev3_only_key_works_on_the_ev3(tmp_path):
    out = tmp_path / "r"
    assert run("--robot", "ev3", "--set", "robot.touch_reach_m=0.02", "--out", str(out)) == 0
    assert read(out / "knowledge.json")["settings"] == {"robot.touch_reach_m": 0.02}
    assert read(out / "knowledge.json")["preset"] == "paper-ev3"


def test_a_run_from_knowledge_keeps_its_preset_and_settings(tmp_path, capsys):
    first, second = tmp_path / "first", tmp_path / "second"
    assert run("--set", "qlearning.alpha=0.2", "--set", "robot.spin_deg=45", "--out", str(first)) == 0
    k1 = first / "knowledge.json"
    # robot.* keys may change; an agent key that agrees with the file is no contradiction
    assert run("--knowledge", str(k1), "--set", "robot.step_m=0.06", "--set", "qlearning.alpha=0.2",
               "--world", "env2", "--out", str(second)) == 0  # fmt: skip
    m, k2 = read(second / "metrics.json"), read(second / "knowledge.json")
    want = {"qlearning.alpha": 0.2, "robot.spin_deg": 45.0, "robot.step_m": 0.06}
    assert m["settings"] == k2["settings"] == want and k2["preset"] == m["preset"] == "paper-sim"
    assert m["config"]["sim"]["spin_deg"] == 45.0 and m["config"]["sim"]["step_m"] == 0.06  # carried to the robot
    assert k2["qlearning"]["config"]["alpha"] == 0.2
    # a contradiction is refused, naming the key, the file and what it holds
    assert run("--knowledge", str(k1), "--set", "qlearning.alpha=0.3", "--out", str(tmp_path / "x")) == 2
    err = capsys.readouterr().err
    assert "--set qlearning.alpha=0.3 contradicts" in err and str(k1) in err and "qlearning.alpha=0.2" in err
    assert not (tmp_path / "x").exists()


def test_a_preset_that_contradicts_the_knowledge_file_is_refused(tmp_path, capsys):
    k = tmp_path / "k.json"
    agent = simulate(resolve_world("env1"), "sonar13", 50, 1).agent
    knowledge.save(k, agent, preset="nav-test", settings={})
    assert run("--knowledge", str(k), "--preset", "paper-sim", "--out", str(tmp_path / "r")) == 2
    assert "--preset paper-sim contradicts" in capsys.readouterr().err
    # without --preset the file's preset is kept, even one this wisardq does not have
    assert run("--knowledge", str(k), "--out", str(tmp_path / "r")) == 0
    assert read(tmp_path / "r" / "knowledge.json")["preset"] == "nav-test"
    assert read(tmp_path / "r" / "metrics.json")["preset"] == "nav-test"


def test_old_knowledge_without_the_keys_still_continues(tmp_path):
    k = tmp_path / "old.json"
    knowledge.save(k, simulate(resolve_world("env1"), "sonar13", 50, 1).agent)
    assert "preset" not in read(k) and "settings" not in read(k)
    assert run("--knowledge", str(k), "--out", str(tmp_path / "r")) == 0
    assert read(tmp_path / "r" / "knowledge.json")["settings"] == {}


def test_bad_settings_in_a_knowledge_file_are_exit_2(tmp_path, capsys):
    k = tmp_path / "k.json"
    knowledge.save(k, simulate(resolve_world("env1"), "sonar13", 50, 1).agent, preset="paper-sim",
                   settings={"qlearning.alpah": 0.2})  # fmt: skip
    assert run("--knowledge", str(k), "--out", str(tmp_path / "r")) == 2
    err = capsys.readouterr().err
    assert f"{k}: settings: unknown parameter 'qlearning.alpah' (did you mean 'qlearning.alpha'?)" in err


def test_resume_keeps_the_settings(tmp_path, monkeypatch):
    args = ["--cycles", "3000", "--seed", "2", "--set", "robot.spin_deg=40", "--set", "qlearning.gamma=0.8"]
    assert main(["run", *args, "--out", str(tmp_path / "whole"), "--quiet"]) == 0
    real_save, calls = checkpoint.save, []

    def save_then_die(*a, **k):
        real_save(*a, **k)
        calls.append(1)
        if len(calls) == 2:
            raise KeyboardInterrupt

    monkeypatch.setattr(checkpoint, "save", save_then_die)
    out = tmp_path / "cut"
    assert main(["run", *args, "--checkpoint-every", "1000", "--out", str(out), "--quiet"]) == 130
    monkeypatch.setattr(checkpoint, "save", real_save)
    assert main(["run", "--resume", str(out), "--set", "robot.spin_deg=10"]) == 2  # --set cannot change it
    assert main(["run", "--resume", str(out), "--quiet"]) == 0
    whole = tmp_path / "whole"
    assert (out / "knowledge.json").read_bytes() == (whole / "knowledge.json").read_bytes()
    m_cut, m_whole = read(out / "metrics.json"), read(whole / "metrics.json")
    m_cut.pop("timing"), m_whole.pop("timing")
    assert m_cut == m_whole and m_cut["config"]["sim"]["spin_deg"] == 40.0


# -- the knowledge file's preset and settings ---------------------------------------------------------
@pytest.fixture(scope="module")
def agent():
    return simulate(resolve_world("env1"), "sonar13", 80, 5).agent


def test_knowledge_round_trips_preset_and_settings(tmp_path, agent):
    p, again = tmp_path / "k.json", tmp_path / "again.json"
    knowledge.save(p, agent, preset="paper-sim", settings={"qlearning.alpha": 0.2, "autowisard.theta": None})
    loaded, name, setting = knowledge.load_with_origin(p)
    assert name == "paper-sim" and setting == {"qlearning.alpha": 0.2, "autowisard.theta": None}
    knowledge.save(again, loaded, preset=name, settings=setting)
    assert again.read_bytes() == p.read_bytes()
    assert knowledge.load(p).n_states == agent.n_states


def test_knowledge_without_preset_and_settings_loads(tmp_path, agent):
    p = tmp_path / "k.json"
    knowledge.save(p, agent)
    assert knowledge.load_with_origin(p)[1:] == (None, {})


@pytest.mark.parametrize(
    ("patch", "said"),
    [
        ({"preset": 3}, "preset: expected a preset name (a non-empty string), got 3"),
        ({"preset": ""}, "preset: expected a preset name"),
        ({"preset": None}, "preset: expected a preset name"),
        ({"settings": [1]}, "settings: expected an object of SECTION.FIELD: value, got 'list'"),
        ({"settings": {"alpha": 0.2}}, "settings: expected SECTION.FIELD keys such as qlearning.alpha, got 'alpha'"),
        ({"settings": {"qlearning.alpha": [0.2]}}, "settings.qlearning.alpha: expected null, true, false, a finite"),
        ({"presets": "paper-sim"}, "unknown: presets"),
    ],
)
def test_bad_preset_or_settings_are_clear_errors(tmp_path, agent, patch, said):
    d = knowledge.to_dict(agent, "paper-sim", {}) | patch
    p = tmp_path / "k.json"
    p.write_text(json.dumps(d))
    with pytest.raises(KnowledgeError) as e:
        knowledge.load(p)
    assert str(e.value).startswith(f"{p}: ") and said in str(e.value)


def test_settings_module_is_the_one_table():
    from wisardq.sweep import spec

    assert spec.PARAMS is settings.PARAMS and spec.agent_config is settings.agent_config
    cfg = settings.agent_config(preset("paper-sim"), settings.parse_assignments(["qlearning.alpha=0.25"], "sonar13"))
    assert cfg.qlearning.alpha == 0.25 and settings.current(cfg, "qlearning.alpha") == 0.25


def test_a_run_from_knowledge_gets_the_body_of_the_preset_it_was_learned_with(tmp_path):
    from wisardq.config.presets import PRESETS, preset_body

    name = next((n for n in PRESETS if preset_body(n)), None)
    if name is None:
        pytest.skip("no preset implies a body")
    first, second = tmp_path / "first", tmp_path / "second"
    assert run("--robot", PRESETS[name].robot, "--preset", name, "--out", str(first)) == 0
    assert run("--robot", PRESETS[name].robot, "--knowledge", str(first / "knowledge.json"), "--out", str(second)) == 0
    m = read(second / "metrics.json")
    assert m["preset"] == name
    for k, v in preset_body(name).items():
        assert m["config"]["sim"][k] == v
