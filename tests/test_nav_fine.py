"""The nav-fine preset (issue 25): robot files with thermometer-coded sensors learn under it, the paper robots
are refused by name, and what it sets reaches the knowledge file."""

from __future__ import annotations

import json

import pytest

from wisardq.cli import main


def windows(metrics: dict, n: int) -> tuple[int, int, int, int]:
    """Hits and forward moves in the first and last ``n`` cycles, from metrics.json's cumulative curves."""
    at = metrics["curve_cycles"] or list(range(1, metrics["cycles"] + 1))
    hits, fwd = dict(zip(at, metrics["hits_curve"], strict=True)), dict(zip(at, metrics["forward_curve"], strict=True))
    end = metrics["cycles"]
    return hits[n], hits[end] - hits[end - n], fwd[n], fwd[end] - fwd[end - n]


def test_sonar13_fine_learns_under_nav_fine_and_its_knowledge_records_the_rule(tmp_path, capsys):
    out = tmp_path / "run"
    assert main(["run", "--robot", "sonar13-fine", "--preset", "nav-fine", "--cycles", "10000", "--seed", "2001",
                 "--out", str(out), "--json"]) == 0  # fmt: skip
    m = json.loads(capsys.readouterr().out)
    hits_first, hits_last, fwd_first, fwd_last = windows(m, 2_000)
    assert hits_last < hits_first / 2 and fwd_last > fwd_first  # it learned: fewer hits, more travel
    aw = json.loads((out / "knowledge.json").read_text())["autowisard"]["config"]
    assert (aw["input_bits"], aw["tuple_size"], aw["w_min_count"], aw["w_max_count"]) == (104, 1, 102, 103)
    assert aw["at_cap"] == "recognize" and aw["max_classes"] == 4096
    assert m["preset"] == "nav-fine" and m["states"] <= 4096


@pytest.mark.parametrize("robot", ["sonar13", "ev3"])
def test_a_paper_robot_under_nav_fine_is_refused_by_name(robot, tmp_path, capsys):
    assert main(["run", "--robot", robot, "--preset", "nav-fine", "--cycles", "10", "--out", str(tmp_path / "r")]) == 2
    err = capsys.readouterr().err
    assert f"preset 'nav-fine' is for robot files on the general sensor model (e.g. --robot sonar13-fine), not for " \
           f"the paper's {robot!r}" in err  # fmt: skip
    assert "Traceback" not in err and not (tmp_path / "r").exists()


def test_nav_fine_sizes_itself_to_a_robot_file_of_another_length(tmp_path, capsys):
    robot = tmp_path / "four-levels.yaml"
    robot.write_text(
        "robot: four-levels\nradius_m: 0.15\nstep_m: 0.05\nspin_deg: 30\nsensors:\n"
        + "".join(f"  - {{kind: sonar, angle_deg: {a}, range_m: 1.5, beam_deg: 0}}\n" for a in range(-90, 91, 15))
        + "encoding: {kind: thermometer, levels: 4}\n"
    )
    out = tmp_path / "run"
    assert main(["run", "--robot", str(robot), "--preset", "nav-fine", "--cycles", "300", "--out", str(out)]) == 0
    aw = json.loads((out / "knowledge.json").read_text())["autowisard"]["config"]
    # 52 bits, 52 RAMs, whose window edges (0.985, 0.99 of 52) both round to 51: opened one RAM below
    assert (aw["input_bits"], aw["rams"], aw["w_min_count"], aw["w_max_count"]) == (52, 52, 50, 51)


def test_bleaching_changes_nothing_under_nav_fine_which_trains_no_class(tmp_path, capsys):
    """nav-fine's window (102/103 of 104) leaves no response to train on: every counter is 1, no tie can be bleached."""
    runs = {}
    for name, extra in (("plain", []), ("bleached", ["--set", "autowisard.bleaching=true"])):
        assert main(["run", "--robot", "sonar13-fine", "--preset", "nav-fine", "--cycles", "3000", "--seed", "2002",
                     "--out", str(tmp_path / name), "--json", *extra]) == 0  # fmt: skip
        capsys.readouterr()
        runs[name] = json.loads((tmp_path / name / "knowledge.json").read_text())
    assert runs["bleached"]["autowisard"]["config"].pop("bleaching") is True
    assert runs["plain"]["autowisard"] == runs["bleached"]["autowisard"]
    assert runs["plain"]["qlearning"] == runs["bleached"]["qlearning"]
