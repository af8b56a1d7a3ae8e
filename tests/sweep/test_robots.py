"""Sweeps over robot files (issue 27, item 2): ``robot:`` takes a robot file, ``robots:`` is an axis of them.

A row of a robot's run equals ``wisardq run --robot R --preset P --seed S --set ...`` (the same agent and
body through the same Session), and every robot is checked before any work.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from wisardq.cli import main
from wisardq.errors import SpecError
from wisardq.output.single_run import RunRequest, run_to_folder
from wisardq.sim.robot_file import ROBOTS_DIR
from wisardq.sweep.driver import run_sweep
from wisardq.sweep.spec import load_spec
from wisardq.sweep.table import read_table

BASE = {"worlds": ["env1"], "cycles": 120, "seeds": [3]}


def _my_sonar(folder: Path, step: float = 0.04) -> Path:
    """A Table 1 robot file that is not the paper's: sonar13 with another step."""
    data = yaml.safe_load((ROBOTS_DIR / "sonar13.yaml").read_text())
    data.update(robot="my-sonar", step_m=step)
    path = folder / "my-sonar.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    return path


def _error(write_spec, body) -> str:
    with pytest.raises(SpecError) as e:
        load_spec(write_spec(body))
    return str(e.value)


def test_robot_takes_a_builtin_robot_file_and_keeps_the_paper_robots_as_they_were(write_spec):
    fine = load_spec(write_spec({"robot": "sonar13-fine", **BASE}, "fine.yaml"))
    paper = load_spec(write_spec({"robot": "sonar13", **BASE}, "paper.yaml"))
    (r,) = fine.robots.values()
    assert (r.name, r.kind, r.preset, fine.preset) == ("sonar13-fine", "file", "nav", "nav")  # run's default preset
    assert r.robot_def is not None and r.robot_def.pattern_bits > 30
    assert paper.robots["sonar13"].robot_def is None and paper.robots["sonar13"].key == "sonar13"
    assert fine.fingerprint != paper.fingerprint
    assert {x.run_id for x in fine.runs()}.isdisjoint(x.run_id for x in paper.runs())


def test_the_paper_robot_file_by_path_is_the_paper_robot(write_spec, tmp_path):
    """sonar13.yaml copied elsewhere is still the paper's robot: the same runs (run ids) as robot: sonar13."""
    copy = tmp_path / "copy.yaml"
    copy.write_text((ROBOTS_DIR / "sonar13.yaml").read_text())
    a = load_spec(write_spec({"robot": "copy.yaml", **BASE}, "a.yaml"))
    b = load_spec(write_spec({"robot": "sonar13", **BASE}, "b.yaml"))
    assert a.fingerprint == b.fingerprint and [x.run_id for x in a.runs()] == [x.run_id for x in b.runs()]


def test_robots_axis_resolves_paths_against_the_spec_folder(tmp_path, monkeypatch):
    folder = tmp_path / "study"
    folder.mkdir()
    _my_sonar(folder)
    spec_path = folder / "spec.yaml"
    spec_path.write_text(yaml.safe_dump({"robots": ["sonar13", "sonar13-fine", "my-sonar.yaml"], **BASE,
                                         "grid": {"qlearning.epsilon": [0.1, 0.2]}}))  # fmt: skip
    monkeypatch.chdir(tmp_path)  # not the spec's folder: my-sonar.yaml is found beside the spec
    spec = load_spec(spec_path)
    assert list(spec.robots) == ["sonar13", "sonar13-fine", "my-sonar"]
    assert [r.kind for r in spec.robots.values()] == ["sonar13", "file", "sonar13"]
    assert [r.preset for r in spec.robots.values()] == ["paper-sim", "nav", "paper-sim"]
    runs = spec.runs()
    assert len(runs) == 3 * 2 and len({r.run_id for r in runs}) == 6
    assert {r.robot for r in runs} == {"sonar13", "sonar13-fine", "my-sonar"}
    one = load_spec(_write(folder / "one.yaml", {"robots": ["sonar13"], **BASE}))
    plain = load_spec(_write(folder / "plain.yaml", {"robot": "sonar13", **BASE}))
    assert one.fingerprint != plain.fingerprint  # an axis is another table (it has robots in its hash)
    assert [r.run_id for r in one.runs()] == [r.run_id for r in plain.runs()]  # but the same runs


def _write(path: Path, body: dict) -> Path:
    path.write_text(yaml.safe_dump(body, sort_keys=False))
    return path


def test_sweep_rows_equal_wisardq_run_with_the_robot(tmp_path):
    """Each row's hits, forward moves and states are those of run_to_folder with the same robot and settings."""
    _my_sonar(tmp_path)
    spec = load_spec(_write(tmp_path / "spec.yaml", {"robots": ["sonar13-fine", "my-sonar.yaml", "sonar13"],
                                                     "worlds": ["env1"], "cycles": 150, "seeds": [3, 8],
                                                     "fixed": {"qlearning.alpha": 0.3},
                                                     "grid": {"qlearning.epsilon": [0.05, 0.3]}}))  # fmt: skip
    res = run_sweep(spec, out=tmp_path / "t.csv", fmt="csv", chunk=3, progress=False)
    assert res.ran == 3 * 2 * 2
    rows = read_table(res.table).to_pylist()
    assert {r["robot"] for r in rows} == {"sonar13-fine", "my-sonar", "sonar13"}
    robot_arg = {"sonar13-fine": "sonar13-fine", "my-sonar": str(tmp_path / "my-sonar.yaml"), "sonar13": "sonar13"}
    checked = 0
    for row in rows:
        if row["seed"] != 8:
            continue
        eps = row["qlearning.epsilon"]
        got = run_to_folder(RunRequest(world="env1", robot=robot_arg[row["robot"]], cycles=150, seed=8,
                                       settings=("qlearning.alpha=0.3", f"qlearning.epsilon={eps}"),
                                       out=tmp_path / f"run-{row['robot']}-{eps}"))  # fmt: skip
        assert got.metrics is not None
        m = got.metrics
        assert (row["hits"], row["forward_moves"], row["states"]) == (m["hits"], m["forward_moves"], m["states"])
        assert (row["robot"], row["preset"]) == (m["robot"], m["preset"])
        checked += 1
    assert checked == 6
    fine = [r for r in rows if r["robot"] == "sonar13-fine"]
    paper = [r for r in rows if r["robot"] == "sonar13"]
    assert [r["states"] for r in fine] != [r["states"] for r in paper]  # the robots did differ
    # the report keeps the robots apart: one group (and heat map) per world and robot
    from wisardq.sweep.report import load_groups, report

    _, _, groups = load_groups(res.table)
    assert sorted(groups) == ["env1-my-sonar", "env1-sonar13", "env1-sonar13-fine"]
    assert all(len(g.states) == 2 for gs in groups.values() for g in gs)  # the two seeds of one robot, not six
    md = report(res.table, tmp_path / "rep").read_text()
    assert "robot my-sonar, sonar13, sonar13-fine" in md
    assert (tmp_path / "rep" / "heatmap-env1-sonar13-fine.png").exists()


def test_robot_and_robots_together_is_an_error_naming_both(write_spec, tmp_path, capsys):
    path = write_spec({"robot": "sonar13", "robots": ["ev3"], **BASE})
    assert main(["sweep", str(path), "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and f"{path}:" in err[0] and "robots:" in err[0]
    assert "either robot (one robot) or robots" in err[0] and "Traceback" not in err[0]
    assert "missing key 'robot'" in _error(write_spec, dict(BASE))


def test_a_bad_robot_file_names_spec_line_key_and_the_robot_file(write_spec, tmp_path, capsys):
    bad = tmp_path / "bad.yaml"
    bad.write_text("robot: bad\nradius_m: -1\n")
    path = write_spec("worlds: [env1]\nseeds: 2\nrobots:\n  - sonar13\n  - bad.yaml\n")
    assert main(["sweep", str(path), "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err
    assert f"{path}:5: robots[1]: " in err and str(bad) in err and "Traceback" not in err
    assert not (tmp_path / "t").exists()  # nothing ran
    msg = _error(write_spec, {"robots": ["sonar13", "nosuch.yaml"], **BASE})
    assert "robots[1]: unknown robot 'nosuch.yaml': not a built-in robot" in msg and "sonar13-fine" in msg
    msg = _error(write_spec, {"robots": ["sonar13-fine", "sonar13-fine"], **BASE})
    assert "robots[1]: two robots named 'sonar13-fine'" in msg


def test_a_preset_that_cannot_run_a_robot_is_refused_naming_both(write_spec, tmp_path, capsys):
    path = write_spec({"robots": ["sonar13-fine", "sonar13"], "preset": "nav-fine", **BASE})
    assert main(["sweep", str(path), "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ": preset: " in err[0] and "'nav-fine'" in err[0] and "'sonar13'" in err[0]
    assert "'ev3'" in _error(write_spec, {"robot": "ev3", "preset": "paper-sim", **BASE})  # as before robot files
    load_spec(write_spec({"robots": ["sonar13-fine"], "preset": "paper-sim", **BASE}))  # a paper preset runs files


def test_robot_keys_are_refused_for_a_robot_file_on_the_general_sensor_model(write_spec, tmp_path, capsys):
    path = write_spec({"robots": ["sonar13", "sonar13-fine"], **BASE, "grid": {"robot.spin_deg": [15, 30]}})
    assert main(["sweep", str(path), "--out", str(tmp_path / "t")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "grid.robot.spin_deg: refused: robot 'sonar13-fine'" in err[0]
    assert "general sensor model" in err[0]
    msg = _error(write_spec, {"robot": "sonar13-fine", **BASE, "fixed": {"robot.step_m": 0.04}})
    assert "fixed.robot.step_m: refused" in msg
    # a Table 1 robot file keeps its paper body, so robot.* keys apply to it, on top of its file
    _my_sonar(tmp_path)
    spec = load_spec(write_spec({"robot": "my-sonar.yaml", **BASE, "grid": {"robot.spin_deg": [15, 30]}}))
    assert len(spec.settings) == 2
    assert "step_m" in _error(write_spec, {"robot": "my-sonar.yaml", **BASE, "fixed": {"robot.step_m": 0.5}})
