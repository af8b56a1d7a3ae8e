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

import gc
import os
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path
from types import ModuleType

import pytest

from .conftest import BRICK

ev3dev2 = pytest.importorskip("ev3dev2")

# See the module docstring: ev3dev2's cached attribute files, and only those, may be collected unclosed.
FILEIO_UNCLOSED = pytest.mark.filterwarnings(
    r"ignore:unclosed file <_io\.FileIO name='[^']*/class/(lego-sensor|tacho-motor|power_supply)/[^/']+/[^/']+'"
    r":ResourceWarning"
)
pytestmark = FILEIO_UNCLOSED


@pytest.fixture(autouse=True)
def collect_library_files() -> Iterator[None]:
    """Collect the library's cached files inside the test that made them, where FILEIO_UNCLOSED applies.

    A device held in a reference cycle (e.g. by the traceback of a ``pytest.raises(...) as e``) would
    otherwise be collected during some later test, whose warnings filter does not allow the warning.
    """
    yield
    gc.collect()

MAX_SPEED = 1050  # lego-ev3-l-motor
MOTOR_COMMANDS = ("run-forever", "run-to-abs-pos", "run-to-rel-pos", "run-timed", "run-direct", "stop", "reset")


class FakeSysfs:
    """A /sys/class tree with touch sensors on in1/in2, an ultrasonic on in4, large motors on outA/outD
    and the brick's battery (power_supply/lego-ev3-battery, 7.8 V).

    Motors: a motor's ``state`` is empty unless a test sets it, so a ``run-to-rel-pos`` move is
    over as soon as it starts; ``set_state("outA", "running")`` keeps it running (blocked: the move
    times out), ``"running stalled"`` is the driver's own stall flag.
    """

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
        self.battery_dir = self.root / "power_supply" / "lego-ev3-battery"
        self._write_all(self.battery_dir, {"voltage_now": "7800000", "current_now": "150000", "type": "Battery",
                                           "technology": "Li-ion", "voltage_max_design": "8400000",
                                           "voltage_min_design": "6000000"})  # fmt: skip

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

    def set_battery(self, volts: float) -> None:
        (self.battery_dir / "voltage_now").write_text(f"{round(volts * 1e6)}\n")

    def set_state(self, port: str, state: str) -> None:
        (self.motor_dir[port] / "state").write_text(state + "\n")

    def unplug(self, port: str) -> None:
        """Remove the port's device folder in one step, as the kernel drops a sysfs device.

        A bare rmtree deletes file by file, so a controller scanning at that moment can see the
        folder with its driver_name already gone ("found a device"); a rename out of the class
        folder is atomic, and the rmtree afterwards is out of the controller's sight.
        """
        d = self.sensor_dir.get(port) or self.motor_dir[port]
        gone = self.root / f".unplugged-{d.name}"
        d.rename(gone)
        shutil.rmtree(gone)

    def set_driver(self, port: str, driver: str) -> None:
        d = self.sensor_dir.get(port) or self.motor_dir[port]
        (d / "driver_name").write_text(driver + "\n")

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
    r = brick.EV3Robot(poll_s=0.005)
    yield r
    r.close()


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
    ("action", "left_deg", "right_deg"),
    [(0, 61, 61), (1, -96, 96), (2, 96, -96)],  # conformance/ev3-body.json: 3 cm, 45 degrees
    ids=["forward", "spin-left", "spin-right"],
)
def test_moves_turn_the_wheels_by_angle(robot, sysfs: FakeSysfs, action: int, left_deg: int, right_deg: int):
    for attr in ("speed_sp", "command", "position_sp", "stop_action"):
        sysfs.clear(attr)
    hit, _ = robot.act(action)
    assert hit is False
    assert int(sysfs.motor("outA", "position_sp")) == left_deg  # count_per_rot 360: counts are degrees
    assert int(sysfs.motor("outD", "position_sp")) == right_deg
    for port in ("outA", "outD"):
        assert int(sysfs.motor(port, "speed_sp")) == 360  # the body file's 360 degrees per second
        assert sysfs.motor(port, "command") == "run-to-rel-pos"  # the motor stops itself at the angle
        assert sysfs.motor(port, "stop_action") == "hold"


def test_a_wheel_that_does_not_reach_its_angle_is_a_stall_hit(brick: ModuleType, sysfs: FakeSysfs):
    r = brick.EV3Robot(poll_s=0.005)
    try:
        sysfs.set_state("outD", "running")  # never gets there: the move times out
        t0 = time.monotonic()
        assert r.act(0)[0] is True
        assert time.monotonic() - t0 >= brick.stall_timeout_s(61, 360) - 0.01
        assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
        sysfs.set_state("outD", "running stalled")  # the driver's own flag: at once
        assert r.act(0)[0] is True
        assert r.act(1)[0] is False  # a stalled spin is no hit (the simulator's spins never are)
        assert r.stalls == 3
        sysfs.set_state("outD", "")
        assert r.act(0)[0] is False and r.stalls == 0  # free again: the count starts over
    finally:
        r.close()


def test_a_stall_that_persists_is_a_hardware_fault(brick: ModuleType, sysfs: FakeSysfs):
    r = brick.EV3Robot(poll_s=0.005)
    try:
        sysfs.set_state("outA", "running stalled")
        for _ in range(brick.EV3_BODY["persistent_stall_moves"] - 1):
            r.act(2)
        with pytest.raises(brick.HardwareFault, match="stalled in 10 moves in a row") as e:
            r.act(0)
        assert e.value.code == brick.EXIT_HARDWARE == 3
    finally:
        r.close()


def test_a_low_battery_is_a_fault_after_readings_in_a_row(brick: ModuleType, sysfs: FakeSysfs):
    r = brick.EV3Robot(poll_s=0.005)
    try:
        sysfs.set_battery(6.3)  # under 6.5 V
        r.act(1)
        r.act(2)
        sysfs.set_battery(7.0)  # a dip under load, then recovered: no fault
        r.act(1)
        sysfs.set_battery(6.2)
        r.act(1)
        r.act(2)
        with pytest.raises(brick.HardwareFault, match=r"battery is low: 6\.20 V") as e:
            r.act(1)
        assert e.value.code == brick.EXIT_LOW_BATTERY == 4
    finally:
        r.close()


def test_a_low_battery_at_start_is_refused_with_exit_4(brick: ModuleType, sysfs: FakeSysfs, tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]):  # fmt: skip
    sysfs.set_battery(6.1)
    out = tmp_path / "k.json"
    assert brick.main(["--seed", "1", "--knowledge-out", str(out)]) == 4
    err = capsys.readouterr().err
    assert "the battery is low: 6.10 V at start, under 6.50 V; charge it" in err
    assert not out.exists()
    assert brick.main(["--seed", "1", "--knowledge-out", str(out), "--min-battery-v", "6", "--cycles", "2"]) == 0


def test_close_brakes_then_coasts(robot, sysfs: FakeSysfs):
    robot.act(0)
    sysfs.clear("stop_action")
    robot.close()
    for port in ("outA", "outD"):
        assert sysfs.motor(port, "stop_action") == "coast"  # not left holding, energised
        assert sysfs.last_command(port) == "stop"


def test_forward_against_a_pressed_bumper_is_a_hit_without_moving(robot, sysfs: FakeSysfs):
    sysfs.set_sensor("in2", "1")
    sysfs.clear("command")
    hit, _ = robot.act(0)
    assert hit is True
    assert sysfs.motor("outA", "command") == sysfs.motor("outD", "command") == ""  # the move never started


def test_a_bumper_pressed_during_a_move_is_a_hit_and_brakes(robot, sysfs: FakeSysfs, monkeypatch: pytest.MonkeyPatch):
    sysfs.set_state("outA", "running")
    sysfs.set_state("outD", "running")  # a long move
    polls = 0

    def press_on_the_third_poll() -> None:
        nonlocal polls
        polls += 1
        if polls == 3:
            sysfs.set_sensor("in1", "1")

    real = time.sleep

    def sleep(s: float) -> None:  # the adapter sleeps between polls of a move
        press_on_the_third_poll()
        real(s)

    monkeypatch.setattr(time, "sleep", sleep)
    sysfs.clear("command")
    hit, _ = robot.act(0)
    monkeypatch.undo()
    assert hit is True and polls == 3
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
    assert sysfs.motor("outA", "stop_action") == "brake"


def test_a_spin_is_never_a_hit(robot, sysfs: FakeSysfs):
    sysfs.set_sensor("in1", "1")
    assert robot.act(1)[0] is False
    assert robot.act(2)[0] is False


def test_bad_action_refused(brick: ModuleType, robot):
    with pytest.raises(ValueError):
        robot.act(3)


@pytest.mark.parametrize(("port", "said"), [
    ("in1", "port S1: expected the front-left touch sensor (lego-ev3-touch), found a lego-ev3-color"),
    ("in2", "port S2: expected the front-right touch sensor (lego-ev3-touch), found a lego-ev3-color"),
    ("in4", "port S4: expected the ultrasonic sensor (lego-ev3-us), found a lego-ev3-color"),
    ("outA", "port A: expected the left wheel's large motor (lego-ev3-l-motor), found a lego-ev3-color"),
    ("outD", "port D: expected the right wheel's large motor (lego-ev3-l-motor), found a lego-ev3-color"),
])  # fmt: skip
def test_a_wrong_device_on_a_port_is_refused_naming_the_port(brick: ModuleType, sysfs: FakeSysfs, port: str,
                                                             said: str):  # fmt: skip
    sysfs.set_driver(port, "lego-ev3-color")
    with pytest.raises(brick.HardwareFault) as e:
        brick.EV3Robot()
    assert str(e.value) == said


def test_a_missing_device_is_refused_naming_the_port(brick: ModuleType, sysfs: FakeSysfs):
    sysfs.unplug("outD")
    with pytest.raises(brick.HardwareFault) as e:
        brick.EV3Robot()
    assert str(e.value) == "port D: expected the right wheel's large motor (lego-ev3-l-motor), found nothing"


def test_the_adapter_uses_no_private_ev3dev2_api():
    # device discovery and reads through the library's public names only (issue 14: no device._path)
    text = BRICK.read_text()
    assert "._path" not in text and "_path\"" not in text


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
    args = ["--preset", "paper-ev3", "--seed", "5", "--cycles", "100000", "--knowledge-out", str(out)]
    return subprocess.Popen(
        [sys.executable, "-c", DRIVER, str(sysfs.root), str(BRICK), *args],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
    )  # fmt: skip


@pytest.mark.parametrize(("sig", "code"), [(signal.SIGINT, 130), (signal.SIGTERM, 143), (signal.SIGHUP, 129)],
                         ids=["ctrl-c", "sigterm", "sighup"])  # fmt: skip
def test_signal_stops_the_motors_and_keeps_the_knowledge(brick: ModuleType, sysfs: FakeSysfs, tmp_path: Path,
                                                          sig: signal.Signals, code: int):  # fmt: skip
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
    assert proc.returncode == code, err
    assert "Traceback" not in err
    assert f"stopped by {sig.name} after " in rest
    assert sysfs.last_command("outA") == sysfs.last_command("outD") == "stop"
    assert sysfs.motor("outA", "stop_action") == sysfs.motor("outD", "stop_action") == "coast"
    agent = knowledge.load(out)  # what was learned up to the signal is a valid knowledge file
    assert agent.config.robot == "ev3" and agent.n_states >= 1


def test_cli_without_hardware_is_a_clear_error(tmp_path: Path):
    # no /sys/class/lego-sensor here: the device lookup fails, exit 3, one line, motors untouched
    p = subprocess.run([sys.executable, str(BRICK), "--seed", "1", "--knowledge-out", str(tmp_path / "k.json")],
                       capture_output=True, text=True, timeout=120)  # fmt: skip
    assert p.returncode == 3
    assert "Traceback" not in p.stderr
    assert "port S1: expected the front-left touch sensor (lego-ev3-touch), found nothing" in p.stderr
    # one line of ours; python-ev3dev2 may log its own "Import warning: ... evdev" line on a PC
    ours = [ln for ln in p.stderr.splitlines() if not ln.startswith("Import warning:")]
    assert len(ours) == 1 and ours[0].startswith("wisardq_brick: error: ")
    assert not (tmp_path / "k.json").exists()
