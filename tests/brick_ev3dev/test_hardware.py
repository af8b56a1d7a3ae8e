"""The EV3 adapter with the real python-ev3dev2 library over a fake sysfs tree (issue 6).

ev3dev exposes every sensor and motor as a folder of text attribute files under /sys/class
(``lego-sensor/sensorN``, ``tacho-motor/motorN``); python-ev3dev2 finds a device by its
``address`` and ``driver_name`` files and then reads ``value0`` / writes ``speed_sp``,
``command``... We build that tree in tmp_path and point ``ev3dev2.Device.DEVICE_ROOT_PATH`` at it,
so the library code that runs on the brick runs here unchanged.

Real sysfs attributes are replaced whole on every write; the library opens them ``r+`` and
writes at offset 0 without truncating, so on a plain file a shorter value leaves the tail of a
longer one ("stop" over "run-timed" reads "stoptimed"). The tests either empty an attribute
(:meth:`FakeSysfs.clear`) right before the step whose write they check, or read the command
written last by its prefix (:meth:`FakeSysfs.last_command`; no other command starts with "stop").

Warnings: python-ev3dev2 keeps every attribute file it opens for the life of the device
object and never closes it (a deliberate cache: reopening sysfs files is slow on the brick), so
CPython reports ``ResourceWarning: unclosed file <_io.FileIO name='.../lego-sensor/...'>`` when
those objects are collected. That is the library's design, not a leak in our adapter; the tests
below ignore exactly that warning for files inside the fake tree (``FILEIO_UNCLOSED``) and still
turn every other warning into an error.
"""

from __future__ import annotations

import os
import signal
import subprocess
import sys
from pathlib import Path
from types import ModuleType

import pytest

from .conftest import BRICK

ev3dev2 = pytest.importorskip("ev3dev2")

# See the module docstring: ev3dev2's cached attribute files, and only those, may be collected unclosed.
FILEIO_UNCLOSED = pytest.mark.filterwarnings(
    r"ignore:unclosed file <_io\.FileIO name='[^']*/class/(lego-sensor|tacho-motor)/[^/']+/[^/']+':ResourceWarning"
)
pytestmark = FILEIO_UNCLOSED

MAX_SPEED = 1050  # lego-ev3-l-motor
MOTOR_COMMANDS = ("run-forever", "run-to-abs-pos", "run-to-rel-pos", "run-timed", "run-direct", "stop", "reset")


class FakeSysfs:
    """A /sys/class tree with touch sensors on in1/in2, an ultrasonic on in4 and large motors on outA/outD."""

    def __init__(self, root: Path) -> None:
        self.root = root
        self.sensor_dir: dict[str, Path] = {}
        self.motor_dir: dict[str, Path] = {}
        # folder numbers deliberately not in port order: the library must match on the address file
        self._sensor("sensor3", "in1", "lego-ev3-touch", "TOUCH", "TOUCH", "0", "s8")
        self._sensor("sensor0", "in2", "lego-ev3-touch", "TOUCH", "TOUCH", "0", "s8")
        us_modes = "US-DIST-CM US-DIST-IN US-LISTEN US-SI-CM US-SI-IN"
        self._sensor("sensor7", "in4", "lego-ev3-us", "US-SI-CM", us_modes, "1", "s16", value0="2550")
        self._motor("motor5", "outA")
        self._motor("motor2", "outD")

    def _write_all(self, d: Path, attrs: dict[str, str]) -> None:
        d.mkdir(parents=True)
        for name, value in attrs.items():
            p = d / name
            p.write_text(value + "\n")
            os.chmod(p, 0o664)  # group read+write: the library opens such files r+

    def _sensor(self, name: str, port: str, driver: str, mode: str, modes: str, decimals: str, fmt: str,
                value0: str = "0") -> None:  # fmt: skip
        d = self.root / "lego-sensor" / name
        self._write_all(d, {
            "address": f"ev3-ports:{port}", "driver_name": driver, "mode": mode, "modes": modes,
            "value0": value0, "decimals": decimals, "num_values": "1", "bin_data_format": fmt,
            "units": "cm" if driver == "lego-ev3-us" else "", "command": "", "commands": "", "poll_ms": "50",
        })  # fmt: skip
        self.sensor_dir[port] = d

    def _motor(self, name: str, port: str) -> None:
        d = self.root / "tacho-motor" / name
        self._write_all(d, {
            "address": f"ev3-ports:{port}", "driver_name": "lego-ev3-l-motor", "command": "",
            "commands": " ".join(MOTOR_COMMANDS),
            "count_per_rot": "360", "max_speed": str(MAX_SPEED), "speed_sp": "0", "speed": "0",
            "position": "0", "position_sp": "0", "time_sp": "0", "duty_cycle_sp": "0", "polarity": "normal",
            "ramp_up_sp": "0", "ramp_down_sp": "0", "state": "", "stop_action": "coast",
            "stop_actions": "coast brake hold",
        })  # fmt: skip
        self.motor_dir[port] = d

    def set_sensor(self, port: str, value0: str) -> None:
        (self.sensor_dir[port] / "value0").write_text(value0 + "\n")  # same inode: the library's handle sees it

    def sensor(self, port: str, attr: str) -> str:
        return (self.sensor_dir[port] / attr).read_text().strip()

    def motor(self, port: str, attr: str) -> str:
        return (self.motor_dir[port] / attr).read_text().strip()

    def last_command(self, port: str) -> str:
        """The command written last, even over a longer one (see the module docstring)."""
        text = self.motor(port, "command")
        known = [c for c in MOTOR_COMMANDS if text.startswith(c)]
        assert known, f"{port}/command holds {text!r}"
        return max(known, key=len)

    def clear(self, attr: str) -> None:
        for d in self.motor_dir.values():
            (d / attr).write_text("")


@pytest.fixture
def sysfs(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> FakeSysfs:
    fake = FakeSysfs(tmp_path / "class")
    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", str(fake.root))
    return fake


@pytest.fixture
def robot(brick: ModuleType, sysfs: FakeSysfs):
    r = brick.EV3Robot(speed=50, forward_s=0.05, spin_s=0.04, poll_s=0.005)
    yield r
    r.stop()


def test_finds_the_devices_on_the_paper_ports(robot, sysfs: FakeSysfs):
    assert robot.touch_left.address.endswith("in1")
    assert robot.touch_right.address.endswith("in2")
    assert robot.sonar.address.endswith("in4")
    assert robot.tank.left_motor.address.endswith("outA")
    assert robot.tank.right_motor.address.endswith("outD")
    # MoveTank resets both motors when it takes them
    assert sysfs.motor("outA", "command") == sysfs.motor("outD", "command") == "reset"


def test_reads_distance_and_touch(robot, sysfs: FakeSysfs):
    assert robot.sense() == (255.0, False, False)  # 2550 with 1 decimal: no echo
    assert sysfs.sensor("in4", "mode") == "US-DIST-CM"  # the adapter put the sensor in continuous cm mode
    sysfs.set_sensor("in4", "423")
    sysfs.set_sensor("in1", "1")
    d, left, right = robot.sense()
    assert d == pytest.approx(42.3) and left is True and right is False
    sysfs.set_sensor("in1", "0")
    sysfs.set_sensor("in2", "1")
    sysfs.set_sensor("in4", "120")
    d, left, right = robot.sense()
    assert d == pytest.approx(12.0) and left is False and right is True


def test_readings_encode_as_table_4(brick: ModuleType, robot, sysfs: FakeSysfs):
    sysfs.set_sensor("in4", "150")  # 15 cm: an obstacle
    sysfs.set_sensor("in2", "1")
    d, left, right = robot.sense()
    assert brick.encode_ev3(d, left, right) == brick.encode_ev3(15.0, False, True)


@pytest.mark.parametrize(
    ("action", "left_sp", "right_sp", "ms"),
    [(0, 525, 525, 50), (1, -525, 525, 40), (2, 525, -525, 40)],
    ids=["forward", "spin-left", "spin-right"],
)
def test_moves_write_speed_and_command(robot, sysfs: FakeSysfs, action: int, left_sp: int, right_sp: int, ms: int):
    for attr in ("speed_sp", "command", "time_sp", "stop_action"):
        sysfs.clear(attr)
    hit, _ = robot.act(action)
    assert hit is False
    assert int(sysfs.motor("outA", "speed_sp")) == left_sp  # 50 % of max_speed 1050, signed
    assert int(sysfs.motor("outD", "speed_sp")) == right_sp
    for port in ("outA", "outD"):
        assert sysfs.motor(port, "command") == "run-timed"  # the motor stops itself after time_sp
        assert sysfs.motor(port, "time_sp") == str(ms)
        assert sysfs.motor(port, "stop_action") == "hold"


def test_forward_into_a_pressed_bumper_is_a_hit_and_stops(robot, sysfs: FakeSysfs):
    sysfs.set_sensor("in2", "1")
    sysfs.clear("command")
    hit, _ = robot.act(0)
    assert hit is True
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
    assert sysfs.motor("outA", "stop_action") == "brake"


def test_a_spin_is_never_a_hit(robot, sysfs: FakeSysfs):
    sysfs.set_sensor("in1", "1")
    assert robot.act(1)[0] is False
    assert robot.act(2)[0] is False


def test_bad_action_refused(brick: ModuleType, robot):
    with pytest.raises(ValueError):
        robot.act(3)


def test_missing_sensor_is_a_clear_error(brick: ModuleType, sysfs: FakeSysfs):
    (sysfs.sensor_dir["in4"] / "driver_name").write_text("lego-ev3-color\n")  # the wrong sensor on S4
    with pytest.raises(brick.RobotError, match=r"UltrasonicSensor.*wiring"):
        brick.EV3Robot()


def test_loop_stops_the_motors_on_normal_exit(brick: ModuleType, robot, sysfs: FakeSysfs):
    agent = brick.Agent(brick.preset_config("paper-ev3", 3))
    sysfs.set_sensor("in4", "200")
    sysfs.clear("command")
    assert brick.run_loop(agent, robot, 6) == 6
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
    assert agent.n_states >= 1


def test_loop_stops_the_motors_on_an_exception(brick: ModuleType, robot, sysfs: FakeSysfs):
    agent = brick.Agent(brick.preset_config("paper-ev3", 3))

    def boom(i: int, *rest: object) -> None:
        if i == 2:
            sysfs.clear("command")
            raise RuntimeError("boom")

    with pytest.raises(RuntimeError, match="boom"):
        brick.run_loop(agent, robot, 10, on_cycle=boom)
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"


def test_sensor_failure_becomes_robot_error_and_stops(brick: ModuleType, robot, sysfs: FakeSysfs):
    agent = brick.Agent(brick.preset_config("paper-ev3", 3))
    robot.sense()
    sysfs.set_sensor("in4", "garbage")
    sysfs.clear("command")
    with pytest.raises(brick.RobotError, match="reading the sensors failed"):
        brick.run_loop(agent, robot, 3)
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"


DRIVER = """
import importlib.util, sys
import ev3dev2
ev3dev2.Device.DEVICE_ROOT_PATH = sys.argv[1]
spec = importlib.util.spec_from_file_location("wisardq_brick", sys.argv[2])
m = importlib.util.module_from_spec(spec); spec.loader.exec_module(m)
sys.exit(m.main(sys.argv[3:]))
"""


def _start_brick_on(sysfs: FakeSysfs, out: Path) -> subprocess.Popen[str]:
    args = ["--preset", "paper-ev3", "--seed", "5", "--cycles", "100000", "--forward-s", "0.02",
            "--spin-s", "0.02", "--knowledge-out", str(out)]  # fmt: skip
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(sysfs.root), str(BRICK), *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@pytest.mark.parametrize("sig", [signal.SIGINT, signal.SIGTERM], ids=["ctrl-c", "sigterm"])
def test_signal_stops_the_motors_and_keeps_the_knowledge(brick: ModuleType, sysfs: FakeSysfs, tmp_path: Path,
                                                          sig: signal.Signals):  # fmt: skip
    from wisardq import knowledge

    out = tmp_path / "k.json"
    sysfs.set_sensor("in4", "500")
    proc = _start_brick_on(sysfs, out)
    try:
        assert proc.stdout is not None
        for _ in range(5):  # it is running cycles on the "hardware"
            line = proc.stdout.readline()
            assert line.startswith("cycle "), line + proc.stderr.read() if proc.stderr else ""
        sysfs.clear("command")
        proc.send_signal(sig)
        rest, err = proc.communicate(timeout=30)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    assert proc.returncode == 130, err
    assert "Traceback" not in err
    assert "interrupted after" in rest
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
    agent = knowledge.load(out)  # what was learned up to the signal is a valid knowledge file
    assert agent.config.robot == "ev3" and agent.n_states >= 1


def test_cli_without_hardware_is_a_clear_error(tmp_path: Path):
    # no /sys/class/lego-sensor here: the device lookup fails, exit 1, one line, motors untouched
    p = subprocess.run([sys.executable, str(BRICK), "--seed", "1", "--knowledge-out", str(tmp_path / "k.json")],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 1
    assert "Traceback" not in p.stderr
    assert "not connected" in p.stderr and "wiring" in p.stderr
    # one line of ours; python-ev3dev2 may log its own "Import warning: ... evdev" line on a PC
    ours = [ln for ln in p.stderr.splitlines() if not ln.startswith("Import warning:")]
    assert len(ours) == 1 and ours[0].startswith("wisardq_brick: error: ")
    assert not (tmp_path / "k.json").exists()
