"""Sensor faults on the brick (issue 8, item 4): devices unplugged mid-run and sensor glitches.

Run with the real python-ev3dev2 library over the fake sysfs tree of test_hardware.py. Unplugging
a device on ev3dev removes its folder under /sys/class (and the library's open attribute files
then fail with ENODEV); here the folder is removed (FakeSysfs.unplug) while the controller runs.
On a plain file system the library's cached open files keep reading the old values, so it is the
adapter's own check - does the device folder still exist? - that must notice.
"""

from __future__ import annotations

import json
import math
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from .conftest import BRICK
from .test_hardware import DRIVER, FILEIO_UNCLOSED, FakeSysfs, collect_library_files, ev3dev2  # noqa: F401 (autouse)

pytestmark = FILEIO_UNCLOSED


@pytest.fixture
def fake(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> FakeSysfs:
    tree = FakeSysfs(tmp_path / "class")
    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", str(tree.root))
    return tree


@pytest.fixture
def ev3(brick: ModuleType, fake: FakeSysfs):
    r = brick.EV3Robot(poll_s=0.005)
    yield r
    r.close()


WHAT = {"in1": "port S1: expected the front-left touch sensor (lego-ev3-touch)",
        "in2": "port S2: expected the front-right touch sensor (lego-ev3-touch)",
        "in4": "port S4: expected the ultrasonic sensor (lego-ev3-us)",
        "outA": "port A: expected the left wheel's large motor (lego-ev3-l-motor)",
        "outD": "port D: expected the right wheel's large motor (lego-ev3-l-motor)"}  # fmt: skip


@pytest.mark.parametrize("port", ["in1", "in2", "in4", "outA", "outD"])
def test_unplugged_device_is_a_robot_error_naming_it(brick: ModuleType, ev3, fake: FakeSysfs, port: str):
    ev3.sense()
    fake.unplug(port)
    with pytest.raises(brick.HardwareFault) as e:
        ev3.sense()
    assert str(e.value) == f"{WHAT[port]}, found nothing" and e.value.code == 3
    with pytest.raises(brick.HardwareFault, match="found nothing"):
        ev3.act(0)
    ev3.stop()  # never raises, whatever is gone
    ev3.close()


def test_touch_sensor_unplugged_during_a_move(brick: ModuleType, fake: FakeSysfs):
    # ev3dev's driver fails reads of an unplugged sensor with ENODEV, which python-ev3dev2 reports as
    # DeviceNotFound; a plain file cannot do that, so the read is made to fail the library's way
    r = brick.EV3Robot(poll_s=0.005)
    fake.set_state("outA", "running")  # a long move
    calls = 0
    real = r._pressed

    def pressed() -> bool:  # the adapter polls the bumpers during the move; the cable comes out on the 3rd poll
        nonlocal calls
        calls += 1
        if calls == 3:
            raise ev3dev2.DeviceNotFound("TouchSensor(ev3-ports:in2) is not connected")
        return real()

    r._pressed = pressed
    fake.clear("command")
    try:
        with pytest.raises(brick.HardwareFault, match=r"moving failed: TouchSensor\(ev3-ports:in2\) is not connected"):
            r.act(0)
    finally:
        del r._pressed  # no reference cycle: the library's files are collected inside this test
    assert fake.last_command("outA") == fake.last_command("outD") == "stop"
    r.close()


class ConstantBody:
    """What the fake sysfs reads with value0 fixed: the same reading, never a hit."""

    interrupted = False

    def __init__(self, reading: tuple[float, bool, bool]) -> None:
        self.reading = reading

    def sense(self) -> tuple[float, bool, bool]:
        return self.reading

    def act(self, action: int) -> tuple[bool, float]:
        return False, 0.0

    def stop(self) -> None:
        pass


@pytest.mark.parametrize("name", ["paper-ev3", "nav-ev3"])  # nav-ev3: the schedule's clock is taken back too
@pytest.mark.parametrize("when", ["before-act", "between-act-and-sense"])
def test_loop_failure_leaves_the_agent_as_the_last_whole_cycle(brick: ModuleType, ev3, fake: FakeSysfs,
                                                               when: str, name: str):  # fmt: skip
    fake.set_sensor("in4", "200")
    agent = brick.Agent(brick.preset_config(name, 11))
    if when == "before-act":

        def on_cycle(i: int, *rest: object) -> None:
            if i == 6:
                fake.unplug("in4")  # the 8th cycle's act finds it gone

    else:
        real_act = ev3.act
        acts = 0

        def on_cycle(i: int, *rest: object) -> None:
            pass

        def act(a: int) -> tuple[bool, float]:
            nonlocal acts
            out = real_act(a)
            acts += 1
            if acts == 8:
                fake.unplug("in4")  # the 8th cycle moved, then its reading fails
            return out

        ev3.act = act
    fake.clear("command")
    try:
        with pytest.raises(brick.HardwareFault, match="port S4: expected the ultrasonic sensor"):
            brick.run_loop(agent, ev3, 50, on_cycle)
    finally:
        vars(ev3).pop("act", None)  # no reference cycle (see test_touch_sensor_unplugged_during_a_move)
    assert fake.last_command("outA") == fake.last_command("outD") == "stop"
    # exactly the knowledge of 7 whole cycles on these readings
    ref = brick.Agent(brick.preset_config(name, 11))
    assert brick.run_loop(ref, ConstantBody((20.0, False, False)), 7) == 7
    assert agent.q.steps == ref.q.steps == 7
    assert brick.dumps(brick.to_dict(agent)) == brick.dumps(brick.to_dict(ref))


def _start(fake: FakeSysfs, out: Path, *extra: str) -> subprocess.Popen[str]:
    args = ["--preset", "paper-ev3", "--seed", "5", "--cycles", "100000", "--knowledge-out", str(out), *extra]
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(fake.root), str(BRICK), *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@pytest.mark.parametrize("port", ["in4", "in1", "outD"])
def test_device_removed_mid_run_stops_saves_and_exits_3(fake: FakeSysfs, tmp_path: Path, port: str):
    from wisardq import knowledge

    out = tmp_path / "k.json"
    out.write_text("the old file\n")  # replaced whole, never half
    fake.set_sensor("in4", "500")
    proc = _start(fake, out)
    try:
        assert proc.stdout is not None and proc.stderr is not None
        lines = []
        for _ in range(5):  # it is running cycles on the "hardware"
            lines.append(proc.stdout.readline())
            assert lines[-1].startswith("cycle "), lines[-1] + proc.stderr.read()
        fake.clear("command")
        fake.unplug(port)
        # not communicate(): it reads the pipe beneath the lines readline() has already buffered
        rest = proc.stdout.read()
        err = proc.stderr.read()
        proc.wait(timeout=60)
        proc.stdout.close()
        proc.stderr.close()
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 3, err
    assert "Traceback" not in err
    ours = [ln for ln in err.splitlines() if not ln.startswith("Import warning:")]
    assert len(ours) == 1, err
    cycles = len(lines) + sum(1 for ln in rest.splitlines() if ln.startswith("cycle "))
    assert ours[0] == (f"wisardq_brick: error: {WHAT[port]}, found nothing; motors stopped; "
                       f"knowledge after {cycles} cycles -> {out}")  # fmt: skip
    for p in ("outA", "outD"):
        if p != port:  # the motor still plugged in got the stop, then was let go
            assert fake.last_command(p) == "stop"
            assert fake.motor(p, "stop_action") == "coast"
    agent = knowledge.load(out)  # a valid knowledge file, written atomically: no temp file left
    assert agent.config.robot == "ev3" and agent.n_states >= 1
    assert sorted(x.name for x in tmp_path.iterdir()) == ["class", "k.json"]
    # and it continues: the saved knowledge is the input of the next run
    data = json.loads(out.read_text())
    assert len(data["qlearning"]["table"]) == len(data["autowisard"]["classes"])


def test_sensor_missing_at_the_first_reading_writes_nothing(brick: ModuleType, fake: FakeSysfs, tmp_path: Path,
                                                            capsys: pytest.CaptureFixture[str],
                                                            monkeypatch: pytest.MonkeyPatch):  # fmt: skip
    out = tmp_path / "k.json"
    real = brick.EV3Robot.__init__

    def init(self, *a: object, **kw: object) -> None:
        real(self, *a, **kw)
        fake.unplug("in4")  # found at start, gone before the first reading

    monkeypatch.setattr(brick.EV3Robot, "__init__", init)
    assert brick.main(["--seed", "1", "--knowledge-out", str(out)]) == 3
    err = capsys.readouterr().err
    assert "port S4: expected the ultrasonic sensor" in err and "nothing learned" in err
    assert not out.exists()


# -- glitches: the documented treatment, the same as wisardq's encoder -----------------------------------
GLITCHES = [  # value0 text (1 decimal) -> the distance python-ev3dev2 reports -> an obstacle (X) or not
    ("2550", 255.0, False),  # the EV3 no-echo value
    ("2551", 255.1, False),  # beyond the sensor's range
    ("32767", 3276.7, False),  # s16 maximum
    ("-10", -1.0, False),  # negative
    ("-32768", -3276.8, False),
    ("0", 0.0, True),  # touching: 0 cm is an obstacle
    ("299", 29.9, True),
    ("300", 30.0, False),  # "less than 30 cm" (§V)
]


@pytest.mark.parametrize(("raw", "cm", "obstacle"), GLITCHES, ids=[g[0] for g in GLITCHES])
def test_ultrasonic_glitches_read_through_the_library(brick: ModuleType, ev3, fake: FakeSysfs, raw: str,
                                                      cm: float, obstacle: bool):  # fmt: skip
    from wisardq import encoding

    fake.set_sensor("in4", raw)
    d, left, right = ev3.sense()
    assert d == pytest.approx(cm)
    bits = brick.encode_ev3(d, left, right)
    assert bits == brick.encode_ev3(10.0 if obstacle else 100.0, False, False)
    assert bits == encoding.encode_ev3(d, left, right).tolist()  # the same treatment as wisardq


@pytest.mark.parametrize("d", [math.nan, math.inf, -math.inf, -0.0, -1e-9, 1e308, 255.0, 29.999999])
def test_non_finite_and_odd_distances_encode_as_wisardq_does(brick: ModuleType, d: float):
    from wisardq import encoding

    for left in (False, True):
        assert brick.encode_ev3(d, left, False) == encoding.encode_ev3(d, left, False).tolist()
    if math.isnan(d) or d < 0 or d >= 30:
        assert brick.encode_ev3(d, False, False) == brick.encode_ev3(255.0, False, False)  # no obstacle


def test_a_run_through_glitches_keeps_going(brick: ModuleType, ev3, fake: FakeSysfs):
    agent = brick.Agent(brick.preset_config("paper-ev3", 2))
    values = [g[0] for g in GLITCHES]

    def on_cycle(i: int, *rest: object) -> None:
        fake.set_sensor("in4", values[i % len(values)])

    assert brick.run_loop(agent, ev3, 3 * len(values), on_cycle) == 3 * len(values)
    assert 1 <= agent.n_states <= 128
    assert all(math.isfinite(v) for row in agent.q.table for v in row)


def test_unreadable_value_text_is_a_failure_not_a_reading(brick: ModuleType, ev3, fake: FakeSysfs):
    # the kernel only writes integers; anything else means a broken driver, not a distance
    fake.set_sensor("in4", "nan")
    with pytest.raises(brick.RobotError, match="reading the sensors failed"):
        ev3.sense()
