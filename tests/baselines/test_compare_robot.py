"""``wisardq compare --robot`` (issue 27): the paper robots select their tasks; a robot file is refused in one line.

The baselines read the paper bodies' ranges and Table 1 / Table 4 patterns, so compare runs sonar13 and
ev3 only and says so (exit 2, no traceback), before any work.
"""

from __future__ import annotations

from pathlib import Path

import pytest
import yaml

from wisardq.cli import main
from wisardq.sim.robot_file import ROBOTS_DIR


def _one_error_line(capsys) -> str:
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert "Traceback" not in err[0]
    return err[0]


@pytest.mark.parametrize("presets", [None, "paper-sim"])
def test_a_robot_file_is_refused_naming_the_robots_compare_runs(tmp_path, capsys, presets):
    out = tmp_path / "C.md"
    extra = ["--presets", presets] if presets else []
    assert main(["compare", "--robot", "sonar13-fine", "--out", str(out), *extra]) == 2
    line = _one_error_line(capsys)
    assert line.startswith("wisardq compare: error: --robot sonar13-fine: wisardq compare runs the paper robots only")
    assert "(sonar13, ev3)" in line and "Table 1 / Table 4" in line and "robots:" in line
    assert not out.exists() and not (tmp_path / "comparison.png").exists()  # refused before any work


def test_a_user_robot_file_of_the_paper_body_but_not_the_paper_robot_is_refused(tmp_path, capsys):
    data = yaml.safe_load((ROBOTS_DIR / "sonar13.yaml").read_text())
    data.update(robot="my-sonar", step_m=0.04)
    mine = tmp_path / "my-sonar.yaml"
    mine.write_text(yaml.safe_dump(data))
    assert main(["compare", "--robot", str(mine), "--out", str(tmp_path / "C.md")]) == 2
    assert "robot 'my-sonar'" in _one_error_line(capsys)


def test_a_missing_robot_and_a_task_less_choice_exit_2(tmp_path, capsys):
    assert main(["compare", "--robot", str(tmp_path / "nope.yaml"), "--out", str(tmp_path / "C.md")]) == 2
    assert "unknown robot" in _one_error_line(capsys)
    assert main(["compare", "--robot", "ev3", "--worlds", "env1", "--out", str(tmp_path / "C.md")]) == 2
    line = _one_error_line(capsys)
    assert "no paper task of robot ev3" in line and "ev3-arena" in line
    assert main(["compare", "--robot", "ev3", "--presets", "paper-sim", "--out", str(tmp_path / "C.md")]) == 2
    assert "'paper-sim' is for robot 'sonar13', not 'ev3'" in _one_error_line(capsys)


def test_robot_keeps_that_paper_robots_tasks(tmp_path: Path):
    out = tmp_path / "C.md"
    copy = tmp_path / "ev3-copy.yaml"  # an unchanged copy of the paper's EV3 file is the EV3
    copy.write_text((ROBOTS_DIR / "ev3.yaml").read_text())
    rc = main(["compare", "--robot", str(copy), "--seeds", "1", "--methods", "autowisard-q,random", "--out", str(out)])
    assert rc == 0
    text = out.read_text()
    assert "## ev3-arena (ev3, 250 cycles)" in text and "## env1" not in text and "## env2" not in text
