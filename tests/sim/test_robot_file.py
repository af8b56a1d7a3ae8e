"""Robot files (issue 27, item 1): the schema, its refusals (file, line and key), and the built-ins."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

from robot_files import MINIMAL_ROBOT
from wisardq.cli import main
from wisardq.errors import RobotFileError
from wisardq.sim import params
from wisardq.sim.robot import SimRobot, sonar13_offsets_deg
from wisardq.sim.robot_file import (
    MAX_PATTERN_BITS,
    MAX_SENSORS,
    builtin_robots,
    load_robot,
)

MINIMAL = MINIMAL_ROBOT


def write(tmp_path: Path, text: str, name: str = "bot.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text), encoding="utf-8")
    return path


def refusal(tmp_path: Path, text: str) -> str:
    path = write(tmp_path, text)
    with pytest.raises(RobotFileError) as info:
        load_robot(path)
    message = str(info.value)
    assert message.startswith(f"{path}:"), message  # names the file
    return message


def test_the_issue_minimal_file_loads_with_no_other_key(tmp_path):
    r = load_robot(write(tmp_path, MINIMAL))
    assert r.name == "my-bot" and r.radius_m == 0.12 and r.step_m == 0.05 and r.spin_deg == 30.0
    assert [s.angle_deg for s in r.sensors] == [-90.0, 0.0]
    assert r.sensors[0].cuts_m == pytest.approx([0.24, 0.48, 0.72, 0.96])  # 1.2 m * k / 5
    assert r.pattern_bits == 8 and r.builtin_kind is None and r.hit == "stall"
    assert r.noise.sigma_m == 0.02 and r.noise.dropout == 0.01 and r.noise.stale == 0.0


def test_the_digest_follows_the_definition_not_the_layout(tmp_path):
    a = load_robot(write(tmp_path, MINIMAL, "a.yaml"))
    b = load_robot(write(tmp_path, "# a comment\n" + MINIMAL.replace("step_m: 0.05", "step_m: 5.0e-2"), "b.yaml"))
    c = load_robot(write(tmp_path, MINIMAL.replace("spin_deg: 30", "spin_deg: 45"), "c.yaml"))
    assert a.digest == b.digest != c.digest


@pytest.mark.parametrize(
    ("old", "new", "line", "key", "says"),
    [
        ("spin_deg: 30", "spin_deg: 30\ncolour: red", 5, "colour", "unknown key 'colour'"),
        ("range_m: 1.2, beam_deg: 10}\n  - {kind: sonar, angle_deg: 0", "range_m: 1.2, beam_deg: 10, port: 3}\n"
         "  - {kind: sonar, angle_deg: 0", 6, "sensors[0].port", "unknown key 'port'"),
        ("angle_deg: 0, range_m: 1.2", "angle_deg: 0, range_m: -1.2", 7, "sensors[1].range_m", "must be > 0"),
        ("levels: 4", "levels: 0", 8, "encoding.levels", "must be in [1, 64]"),
        ("kind: thermometer", "kind: fourier", 8, "encoding.kind", "'table1', 'table4', 'thermometer'"),
        ("dropout: 0.01", "dropout: 1.5", 9, "noise.dropout", "probability"),
        ("step_m: 0.05", "step_m: 0.3", 3, "step_m", "smaller than the diameter"),
    ],
)
def test_a_bad_key_is_refused_by_file_line_and_key(tmp_path, old, new, line, key, says):
    assert old in MINIMAL
    message = refusal(tmp_path, MINIMAL.replace(old, new))
    assert f"bot.yaml:{line}: {key}: " in message and says in message, message


def test_no_sensors_is_refused(tmp_path):
    text = MINIMAL.split("sensors:")[0] + "sensors: []\nencoding: {kind: thermometer, levels: 4}\n"
    assert "sensors: no sensors" in refusal(tmp_path, text)


def test_ten_thousand_sensors_are_refused_with_the_bound(tmp_path):
    many = "".join(f"  - {{kind: sonar, angle_deg: {k % 180}, range_m: 1.0}}\n" for k in range(10_000))
    text = MINIMAL.split("sensors:")[0] + "sensors:\n" + many + "encoding: {kind: thermometer, levels: 4}\n"
    message = refusal(tmp_path, text)
    assert f"bot.yaml:5: sensors: 10000 sensors: the limit is {MAX_SENSORS}" in message


def test_an_encoding_needing_more_bits_than_the_kernel_allows_is_refused(tmp_path):
    many = "".join(f"  - {{kind: sonar, angle_deg: {k}, range_m: 1.0}}\n" for k in range(20))
    text = MINIMAL.split("sensors:")[0] + "sensors:\n" + many + "encoding: {kind: thermometer, levels: 64}\n"
    message = refusal(tmp_path, text)
    assert f"encoding: needs 1280 pattern bits: the fused rollout allows at most {MAX_PATTERN_BITS}" in message


def test_a_touch_sensor_on_a_sonar_encoding_is_refused(tmp_path):
    text = load_text("sonar13").replace("  - {kind: sonar, angle_deg: 0,", "  - {kind: touch, angle_deg: 0,")
    message = refusal(tmp_path, text)
    assert "sensors[6].kind: table1 is a sonar-only encoding: it cannot encode a touch sensor" in message


def test_table1_needs_sonar13s_sonars(tmp_path):
    message = refusal(tmp_path, MINIMAL.replace("kind: thermometer, levels: 4", "kind: table1"))
    assert "table1 encodes sonar13's 13 sonars" in message


def test_the_general_encodings_read_touch_as_one_bit(tmp_path):
    text = MINIMAL.replace("sensors:\n", "sensors:\n  - {kind: touch, angle_deg: 30, range_m: 0.03, beam_deg: 40}\n")
    r = load_robot(write(tmp_path, text.replace("kind: thermometer, levels: 4", "kind: threshold, threshold_m: 0.3")))
    assert [s.cuts_m for s in r.sensors] == [(0.5,), (0.3,), (0.3,)] and r.pattern_bits == 3


def test_explicit_cuts_per_sensor(tmp_path):
    text = MINIMAL.replace("beam_deg: 10}\n  - {kind: sonar, angle_deg: 0", "beam_deg: 10, cuts_m: [0.1, 0.5]}\n"
                           "  - {kind: sonar, angle_deg: 0")  # fmt: skip
    r = load_robot(write(tmp_path, text))
    assert r.sensors[0].cuts_m == (0.1, 0.5) and r.pattern_bits == 2 + 4
    assert "cut 1.5 m is not below" in refusal(tmp_path, text.replace("[0.1, 0.5]", "[0.1, 1.5]"))


def load_text(name: str) -> str:
    from wisardq.sim.robot_file import ROBOTS_DIR

    return (ROBOTS_DIR / f"{name}.yaml").read_text(encoding="utf-8")


def test_the_builtins():
    assert builtin_robots() == ["ev3", "sonar13", "sonar13-fine"]


@pytest.mark.parametrize("kind", ["sonar13", "ev3"])
def test_a_builtin_paper_robot_is_todays_simrobot(kind):
    r = load_robot(kind)
    sim = SimRobot("env1" if kind == "sonar13" else "ev3-arena", kind)
    p = r.sim_params()
    assert r.name == kind and r.builtin_kind == kind and r.pattern_bits == 30 and r.noise.none
    for key in ("step_m", "spin_deg", "radius_m", "max_range_m", "beam_deg", "touch_reach_m"):
        if key in p:
            assert p[key] == getattr(sim, key), key
    assert SimRobot("env1" if kind == "sonar13" else "ev3-arena", **p).__dict__.keys() == sim.__dict__.keys()


def test_the_sonar13_file_lays_out_the_papers_sonars():
    r = load_robot("sonar13")
    assert [s.angle_deg for s in r.sensors] == sonar13_offsets_deg().tolist()
    assert {(s.range_m, s.beam_deg) for s in r.sensors} == {(params.SONAR13_MAX_RANGE_M, params.SONAR13_BEAM_DEG)}


def test_sonar13_fine():
    r = load_robot("sonar13-fine")
    assert r.pattern_bits == 104 and r.noise.sigma_rel == 0.03 and r.encoding == "thermometer"
    assert [s.angle_deg for s in r.sensors] == sonar13_offsets_deg().tolist()


def test_robots_command_lists_and_shows(capsys):
    assert main(["robots"]) == 0
    out = capsys.readouterr().out
    assert "sonar13-fine" in out and "104 bits" in out
    assert main(["robots", "show", "ev3"]) == 0
    assert "encoding: {kind: table4}" in capsys.readouterr().out


def test_robots_show_a_bad_file_exits_2(tmp_path, capsys):
    path = write(tmp_path, MINIMAL.replace("levels: 4", "levels: 0"))
    assert main(["robots", "show", str(path)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and f"{path}:8: encoding.levels" in err and "Traceback" not in err
    assert main(["robots", "show", "no-such-bot"]) == 2
