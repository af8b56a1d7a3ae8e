"""The command line: the main job writes a whole run folder; bad input is exit 2 without a traceback."""

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

from wisardq.cli import main
from wisardq.files.manifest import NAME as MANIFEST

PNGS = ("trace.png", "states.png", "hits.png", "patterns.png")
METRIC_KEYS = {
    "world", "robot", "preset", "seed", "cycles", "hits", "hit_rate", "forward_moves", "distance_m", "coverage",
    "states", "new_states", "states_curve", "hits_curve", "forward_curve", "events", "config", "version",
}  # fmt: skip


def wisardq(*args: str, cwd: Path | None = None) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy", "PYGAME_HIDE_SUPPORT_PROMPT": "1"}
    return subprocess.run([sys.executable, "-m", "wisardq", *args], capture_output=True, text=True, env=env,
                          cwd=cwd, timeout=300)  # fmt: skip


def test_run_writes_the_whole_folder(tmp_path):
    out = tmp_path / "run"
    assert main(["run", "--out", str(out), "--cycles", "300", "--seed", "4", "--quiet"]) == 0
    assert sorted(p.name for p in out.iterdir()) == sorted([MANIFEST, "metrics.json", "knowledge.json", *PNGS])
    m = json.loads((out / "metrics.json").read_text())
    assert m.keys() >= METRIC_KEYS
    assert m["cycles"] == 300 and len(m["states_curve"]) == len(m["hits_curve"]) == len(m["forward_curve"]) == 300
    assert m["states_curve"][-1] == m["states"] == m["events"]["created"]
    assert m["hits_curve"][-1] == m["hits"] and m["forward_curve"][-1] == m["forward_moves"]
    assert 0 < m["coverage"] <= 1 and m["distance_m"] == pytest.approx(m["forward_moves"] * 0.05)
    for png in PNGS:
        assert (out / png).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_same_seed_same_files_byte_for_byte(tmp_path):
    for name in ("a", "b"):
        assert main(["run", "--robot", "ev3", "--world", "ev3-arena", "--seed", "11", "--out", str(tmp_path / name),
                     "--quiet"]) == 0  # fmt: skip
    for f in ("knowledge.json",):
        assert (tmp_path / "a" / f).read_bytes() == (tmp_path / "b" / f).read_bytes()
    ma, mb = (json.loads((tmp_path / n / "metrics.json").read_text()) for n in "ab")
    ma.pop("timing"), mb.pop("timing")
    assert ma == mb


def test_knowledge_carries_to_a_new_world(tmp_path):
    assert main(["run", "--out", str(tmp_path / "e1"), "--quiet"]) == 0
    k = tmp_path / "e1" / "knowledge.json"
    assert main(["run", "--world", "env2", "--knowledge", str(k), "--out", str(tmp_path / "e2"), "--quiet"]) == 0
    m1 = json.loads((tmp_path / "e1" / "metrics.json").read_text())
    m2 = json.loads((tmp_path / "e2" / "metrics.json").read_text())
    assert m2["states"] == m1["states"] + m2["new_states"]
    assert m2["states_curve"][0] >= m1["states"]


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["run", "--cycles", "-5"], "expected a positive integer, got -5"),
        (["run", "--world", "atlantis"], "atlantis"),
        (["run", "--seed", "x"], "integer seed"),
        (["run", "--robot", "hexapod"], "unknown robot 'hexapod': not a built-in robot"),
        (["run", "--preset", "paper-ev3"], "preset 'paper-ev3' is for robot 'ev3'"),
        (["run", "--knowledge", "missing.json"], "no such knowledge file"),
    ],
)
def test_bad_input_is_exit_2_with_a_clear_message(tmp_path, args, message):
    p = wisardq(*args, "--out", str(tmp_path / "out"), cwd=tmp_path)
    assert p.returncode == 2, p.stderr
    assert message in p.stderr
    assert "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()
    assert [f.name for f in tmp_path.iterdir()] == []  # nothing half-written anywhere


def test_malformed_world_and_wrong_robot_knowledge(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nsize: [4, 4]\nboxes:\n  - {center: [1, 1], size: [-1, 1], angle: 0}\n")
    p = wisardq("run", "--world", str(bad), "--out", str(tmp_path / "o1"))
    assert p.returncode == 2 and "boxes[0].size" in p.stderr and str(bad) in p.stderr
    assert main(["run", "--robot", "ev3", "--world", "ev3-arena", "--out", str(tmp_path / "ev3"), "--quiet"]) == 0
    p = wisardq("run", "--knowledge", str(tmp_path / "ev3" / "knowledge.json"), "--out", str(tmp_path / "o2"))
    assert p.returncode == 2 and "robot: expected 'sonar13'" in p.stderr
    assert not (tmp_path / "o1").exists() and not (tmp_path / "o2").exists()


def test_existing_folder_is_never_overwritten_without_asking(tmp_path):
    out = tmp_path / "run"
    out.mkdir()
    (out / "precious.txt").write_text("keep me")
    p = wisardq("run", "--out", str(out))
    assert p.returncode == 2 and "--overwrite" in p.stderr
    assert (out / "precious.txt").read_text() == "keep me"
    # nor with --overwrite: the folder holds a file wisardq did not write (issue 23)
    assert main(["run", "--out", str(out), "--overwrite", "--quiet", "--cycles", "50"]) == 2
    assert (out / "precious.txt").read_text() == "keep me" and not (out / "metrics.json").exists()
    (out / "precious.txt").unlink()
    assert main(["run", "--out", str(out), "--quiet", "--cycles", "50"]) == 0  # an empty folder is fine
    assert (out / "metrics.json").exists()


def test_json_output_is_the_metrics(tmp_path, capsys):
    assert main(["run", "--out", str(tmp_path / "r"), "--json", "--cycles", "100"]) == 0
    printed = json.loads(capsys.readouterr().out)
    assert printed["cycles"] == 100 and printed == json.loads((tmp_path / "r" / "metrics.json").read_text())


def test_the_program_exits_quickly_with_everything_written(tmp_path):
    # The program freezes the collector before shutdown (cli.entry); nothing may be lost by that.
    out = tmp_path / "r"
    p = wisardq("run", "--out", str(out), "--json", "--cycles", "120")
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)  # the whole of stdout arrived, and it parses
    assert printed == json.loads((out / "metrics.json").read_text())
    assert sorted(f.name for f in out.iterdir()) == sorted([MANIFEST, "metrics.json", "knowledge.json", *PNGS])
    assert wisardq("run", "--cycles", "0").returncode == 2  # argparse's errors keep their exit code


def test_worlds_lists_the_builtins(capsys):
    assert main(["worlds", "--json"]) == 0
    names = [w["name"] for w in json.loads(capsys.readouterr().out)]
    assert names == ["env1", "env2", "ev3-arena"]


def test_view_renders_headless(tmp_path):
    png = tmp_path / "frame.png"
    p = wisardq("view", "--cycles", "120", "--screenshot", str(png))
    assert p.returncode == 0, p.stderr
    assert png.read_bytes()[:4] == b"\x89PNG" and "states" in p.stdout


def test_reproduce_writes_a_report(tmp_path):
    out = tmp_path / "rep"
    assert main(["reproduce", "--seeds", "3", "--learning-seeds", "2", "--out", str(out), "--quiet"]) == 0
    report = (out / "REPORT.md").read_text()
    assert "| env1, 500 cycles (Fig. 11) | states discovered | 17 |" in report
    for line in report.splitlines():
        if line.startswith("!["):
            assert (out / line[line.index("(") + 1 : -1]).exists()
    assert len(list((out / "knowledge").glob("env1-seed*.json"))) == 3
    rows = json.loads((out / "report.json").read_text())["rows"]
    assert rows[0]["experiment"] == "env1, 500 cycles (Fig. 11)"


def test_reproduce_into_writes_the_readme_section_and_refuses_a_file_without_it(tmp_path, capsys):
    doc = tmp_path / "doc.md"
    doc.write_text("# x\n")
    assert main(["reproduce", "--seeds", "2", "--learning-seeds", "0", "--out", str(tmp_path / "a"),
                 "--quiet", "--into", str(doc)]) == 2  # fmt: skip
    assert "no generated section 'paper-summary'" in capsys.readouterr().err
    assert not (tmp_path / "a").exists()  # refused before the work
    doc.write_text("<!-- generated:paper-summary by `x`; do not edit -->\n<!-- /generated:paper-summary -->\n")
    assert main(["reproduce", "--seeds", "2", "--learning-seeds", "0", "--out", str(tmp_path / "b"),
                 "--quiet", "--into", str(doc)]) == 0  # fmt: skip
    assert "| env1, 500 cycles (Fig. 11): states discovered | 17 |" in doc.read_text()


def test_a_world_the_robot_cannot_fit_in(tmp_path):
    tiny = tmp_path / "tiny.yaml"
    tiny.write_text("name: tiny\nsize: [0.25, 0.25]\n")  # no start: a free pose must be drawn
    p = wisardq("run", "--world", str(tiny), "--out", str(tmp_path / "out"))
    assert p.returncode == 2 and "cannot fit" in p.stderr and "Traceback" not in p.stderr
    assert not (tmp_path / "out").exists()
