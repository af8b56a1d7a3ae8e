"""A dropped ssh session (issue 14): the controller's terminal closes under a run, then SIGHUP.

The controller runs on the real python-ev3dev2 over the fake sysfs of test_hardware.py, with its
stdout (and stderr) on a pseudo-terminal. Closing the pty's master is what sshd does when the
connection drops: every later write to the terminal fails with EIO. Then the kernel's SIGHUP
arrives. Nothing may be lost: the knowledge is saved, the exit code is 129 (128 + SIGHUP), the
motors brake and then coast.
"""

from __future__ import annotations

import os
import pty
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from .conftest import BRICK
from .test_hardware import DRIVER, FILEIO_UNCLOSED, FakeSysfs, collect_library_files, ev3dev2  # noqa: F401 (autouse)

pytestmark = FILEIO_UNCLOSED


@pytest.fixture
def fake(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> FakeSysfs:
    tree = FakeSysfs(tmp_path / "class")
    monkeypatch.setattr(ev3dev2.Device, "DEVICE_ROOT_PATH", str(tree.root))
    return tree


def _read_cycles(fd: int, n: int, timeout: float = 60.0) -> str:
    seen = b""
    end = time.monotonic() + timeout
    while seen.count(b"cycle ") < n:
        assert time.monotonic() < end, seen.decode(errors="replace")
        seen += os.read(fd, 4096)
    return seen.decode(errors="replace")


def _wait_for_a_move(fake: FakeSysfs, timeout: float = 60.0) -> None:
    """Until the controller has sent a wheel its first command: it has learned a state and acted."""
    end = time.monotonic() + timeout
    while not fake.motor("outA", "command"):
        assert time.monotonic() < end, "the controller sent the motors nothing"
        time.sleep(0.02)


@pytest.mark.parametrize("quiet", [False, True], ids=["per-cycle-lines", "quiet"])
@pytest.mark.parametrize("stderr_on_tty", [False, True], ids=["stderr-to-file", "stderr-on-the-tty"])
def test_closed_terminal_then_sighup_saves_and_exits_129(fake: FakeSysfs, tmp_path: Path, quiet: bool,
                                                         stderr_on_tty: bool):  # fmt: skip
    from wisardq import knowledge

    out = tmp_path / "k.json"
    fake.set_sensor("in4", "500")
    master, slave = pty.openpty()
    errfile = tmp_path / "stderr.txt"
    args = ["--preset", "paper-ev3", "--seed", "5", "--cycles", "100000", "--knowledge-out", str(out)]
    with open(errfile, "w") as err:
        proc = subprocess.Popen([sys.executable, "-c", DRIVER, str(fake.root), str(BRICK), *args,
                                 *(["--quiet"] if quiet else [])],
                                stdout=slave, stderr=slave if stderr_on_tty else err, close_fds=True)  # fmt: skip
    os.close(slave)
    try:
        if quiet:
            _wait_for_a_move(fake)  # it runs cycles silently (a loaded machine starts it late)
        else:
            _read_cycles(master, 5)
        os.close(master)  # the ssh connection drops: the terminal is gone
        time.sleep(0.3)  # a few cycles write into the closed terminal
        proc.send_signal(signal.SIGHUP)
        proc.wait(timeout=60)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()
    err_text = errfile.read_text()
    assert proc.returncode == 129, err_text
    assert "Traceback" not in err_text and "Exception ignored" not in err_text, err_text
    agent = knowledge.load(out)  # what was learned up to the hang-up, saved
    assert agent.config.robot == "ev3" and agent.n_states >= 1
    assert fake.motor("outA", "stop_action") == fake.motor("outD", "stop_action") == "coast"


def test_a_broken_pipe_on_stdout_loses_lines_not_the_run(fake: FakeSysfs, tmp_path: Path):
    # `python3 wisardq_brick.py ... | head -3`: the reader goes away, the run goes on to the end
    from wisardq import knowledge

    out = tmp_path / "k.json"
    args = ["--preset", "paper-ev3", "--seed", "5", "--cycles", "40", "--knowledge-out", str(out)]
    proc = subprocess.Popen([sys.executable, "-c", DRIVER, str(fake.root), str(BRICK), *args],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE)  # fmt: skip
    assert proc.stdout is not None and proc.stderr is not None
    proc.stdout.readline()
    proc.stdout.close()  # the reader is gone: the next writes get EPIPE
    err = proc.stderr.read().decode()
    proc.stderr.close()
    proc.wait(timeout=60)
    assert proc.returncode == 0, err
    assert "Traceback" not in err and "Exception ignored" not in err, err
    agent = knowledge.load(out)  # exit 0: all 40 cycles ran, and their knowledge is saved
    assert agent.n_states >= 1 and bool((agent.q.table[: agent.q.n_states] != 0).any())
