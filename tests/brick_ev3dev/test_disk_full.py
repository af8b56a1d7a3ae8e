"""A knowledge file the disk refuses (issue 23): exit 74 (EX_IOERR), one line, the old file untouched.

The controller runs as a program in ``--sim`` mode against a robot served from this process, so
only the controller's own writes meet the limits. The limits are real: ``RLIMIT_FSIZE`` set in the
child (the kernel answers a write past it with EFBIG; CPython ignores SIGXFSZ), and, where this
process may mount (root on Linux), a tmpfs that is full (ENOSPC) or mounted read-only (EROFS).
Whatever the cause, the controller says so on one line naming the path and the errno, exits 74,
leaves an old file at that path byte for byte as it was and leaves no temp file behind.
"""

from __future__ import annotations

import errno
import os
import shutil
import signal
import subprocess
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path

import pytest

from wisardq.bridge import RobotServer
from wisardq.robot import EV3Reading, Outcome

from .conftest import BRICK, ROOT

resource = pytest.importorskip("resource")  # POSIX only

EXIT_DISK = 74
SEED = "3"
CYCLES = "12"  # a knowledge file of a few KB: every limit below is smaller


class Wall:
    """A wall 3 forward moves ahead; after ``fail_after`` moves every move fails (the robot fell over)."""

    kind = "ev3"

    def __init__(self, fail_after: int | None = None) -> None:
        self.steps = 0
        self.moves = 0
        self.fail_after = fail_after

    def sense(self) -> EV3Reading:
        d = 90.0 - 30.0 * self.steps
        return EV3Reading(distance_cm=d if d > 0 else float("nan"), touch_left=self.steps >= 3, touch_right=False)

    def act(self, action: int) -> Outcome:
        self.moves += 1
        if self.fail_after is not None and self.moves > self.fail_after:
            raise RuntimeError("robot fell off the table")
        if action == 0 and self.steps < 3:
            self.steps += 1
            return Outcome(hit=False, moved_m=0.03)
        return Outcome(hit=action == 0, moved_m=0.0)


def _limit_file_size(n: int | None) -> Callable[[], None] | None:
    if n is None:
        return None

    def limit() -> None:  # in the child, before it execs the controller
        resource.setrlimit(resource.RLIMIT_FSIZE, (n, n))

    return limit


def _argv(address: tuple[str, int], out: Path, cycles: str = CYCLES) -> list[str]:
    host, port = address
    return [sys.executable, str(BRICK), "--sim", f"{host}:{port}", "--preset", "paper-ev3", "--cycles", cycles,
            "--seed", SEED, "--knowledge-out", str(out), "--quiet"]  # fmt: skip


def run_brick(out: Path, file_size: int | None = None, robot: Wall | None = None) -> tuple[int, str, str]:
    """The controller as a program against a served robot: (exit code, stdout, stderr)."""
    with RobotServer(robot or Wall()) as server:
        p = subprocess.run(_argv(server.address, out), capture_output=True, text=True, timeout=300, cwd=ROOT,
                           preexec_fn=_limit_file_size(file_size))  # fmt: skip
    return p.returncode, p.stdout, p.stderr


@pytest.fixture(scope="module")
def knowledge_size(tmp_path_factory: pytest.TempPathFactory) -> int:
    """The size of the file the runs below write when nothing stops them."""
    out = tmp_path_factory.mktemp("reference") / "k.json"
    code, _out, err = run_brick(out)
    assert code == 0, err
    return out.stat().st_size


@pytest.fixture(scope="module")
def old_knowledge(tmp_path_factory: pytest.TempPathFactory) -> bytes:
    """The knowledge of an earlier (shorter) run: what is at --knowledge-out before the run."""
    out = tmp_path_factory.mktemp("old") / "k.json"
    with RobotServer(Wall()) as server:
        p = subprocess.run(_argv(server.address, out, cycles="2"), capture_output=True, text=True, timeout=300,
                           cwd=ROOT)  # fmt: skip
    assert p.returncode == 0, p.stderr
    return out.read_bytes()


def assert_refused(code: int, err: str, out: Path, err_no: int, old: bytes | None, rest: list[str]) -> None:
    """Exit 74; one stderr line naming the path and the errno; the old file as it was; no temp file."""
    assert code == EXIT_DISK, err
    assert "Traceback" not in err, err
    lines = err.splitlines()
    assert len(lines) == 1, err
    line = lines[0]
    assert line.startswith("wisardq_brick: error: "), line
    assert f"cannot write {out}: [Errno {err_no}] {os.strerror(err_no)}" in line, line
    if old is None:
        assert line.endswith("; nothing was written"), line
        assert not os.path.lexists(out)
    else:
        assert line.endswith(f"; the old {out} is unchanged"), line
        assert out.read_bytes() == old
    assert sorted(os.listdir(out.parent)) == sorted(rest + ([out.name] if old is not None else []))


# -- ulimit -f: EFBIG ------------------------------------------------------------------------------------
@pytest.mark.parametrize("limit", ["0", "1", "1024", "size-1"], ids=["0-bytes", "1-byte", "1-KiB", "one-short"])
@pytest.mark.parametrize("had_old", [True, False], ids=["old-file", "no-old-file"])
def test_a_file_past_the_size_limit_exits_74_and_keeps_the_old_file(tmp_path: Path, knowledge_size: int,
                                                                     old_knowledge: bytes, limit: str,
                                                                     had_old: bool):  # fmt: skip
    n = knowledge_size - 1 if limit == "size-1" else int(limit)
    assert n < knowledge_size
    folder = tmp_path / "robot"
    folder.mkdir()
    out = folder / "learned.json"
    if had_old:
        out.write_bytes(old_knowledge)
    code, stdout, err = run_brick(out, file_size=n)
    assert_refused(code, err, out, errno.EFBIG, old_knowledge if had_old else None, [])
    assert "knowledge ->" not in stdout  # no summary that claims a saved file


def test_a_limit_the_file_fits_under_still_writes_it(tmp_path: Path, knowledge_size: int):
    out = tmp_path / "learned.json"
    code, _stdout, err = run_brick(out, file_size=knowledge_size)
    assert code == 0, err
    assert out.stat().st_size == knowledge_size
    assert sorted(os.listdir(tmp_path)) == ["learned.json"]


def test_a_sigterm_then_a_refused_save_exits_74(tmp_path: Path, old_knowledge: bytes):
    # stopped by a signal, the controller saves what it learned; the disk refusing that is what the code says
    folder = tmp_path / "robot"
    folder.mkdir()
    out = folder / "learned.json"
    out.write_bytes(old_knowledge)
    with RobotServer(Wall()) as server:
        argv = _argv(server.address, out, cycles="100000")
        argv.remove("--quiet")
        proc = subprocess.Popen(argv, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, cwd=ROOT,
                                preexec_fn=_limit_file_size(len(old_knowledge) // 2))  # fmt: skip
        try:
            assert proc.stdout is not None
            for _ in range(5):
                line = proc.stdout.readline()
                assert line.startswith("cycle "), line
            proc.send_signal(signal.SIGTERM)
            _rest, err = proc.communicate(timeout=60)
        finally:
            if proc.poll() is None:
                proc.kill()
                proc.wait()
    assert_refused(proc.returncode, err, out, errno.EFBIG, old_knowledge, [])


def test_a_robot_failure_then_a_refused_save_exits_74_on_one_line(tmp_path: Path, old_knowledge: bytes):
    folder = tmp_path / "robot"
    folder.mkdir()
    out = folder / "learned.json"
    out.write_bytes(old_knowledge)
    code, _stdout, err = run_brick(out, file_size=100, robot=Wall(fail_after=8))
    assert_refused(code, err, out, errno.EFBIG, old_knowledge, [])
    assert "robot fell off the table" in err and "motors stopped" in err


# -- a real full disk (ENOSPC) and a read-only file system (EROFS): a tmpfs of our own -----------------------
def _cannot_mount() -> str | None:
    if not sys.platform.startswith("linux"):
        return "tmpfs mounts are Linux's"
    if os.geteuid() != 0:
        return "mounting a tmpfs needs root"
    if shutil.which("mount") is None or shutil.which("umount") is None:
        return "no mount/umount here"
    return None


@contextmanager
def tmpfs(where: Path, size: int) -> Iterator[Path]:
    """A tmpfs of ``size`` bytes at ``where``, unmounted afterwards; skips the test where mounting is refused."""
    why = _cannot_mount()
    if why:
        pytest.skip(why)
    where.mkdir()
    p = subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={size},mode=0755", "wisardq-test", str(where)],
                       capture_output=True, text=True, timeout=60)  # fmt: skip
    if p.returncode != 0:
        pytest.skip(f"mounting a tmpfs is not permitted here: {p.stderr.strip()}")
    try:
        yield where
    finally:
        if subprocess.run(["umount", str(where)], capture_output=True, timeout=60).returncode != 0:
            subprocess.run(["umount", "-l", str(where)], capture_output=True, timeout=60)


def _fill(folder: Path) -> None:
    """Write a file into ``folder`` until the file system has no room left (ENOSPC)."""
    with open(folder / "filler", "wb", buffering=0) as f:
        chunk = b"\0" * 4096
        while True:
            try:
                f.write(chunk)
            except OSError as e:
                assert e.errno == errno.ENOSPC, e
                break
        while True:  # the last partial page too
            try:
                f.write(b"\0")
            except OSError as e:
                assert e.errno == errno.ENOSPC, e
                break


@pytest.mark.parametrize("had_old", [True, False], ids=["old-file", "no-old-file"])
def test_a_full_disk_exits_74_and_keeps_the_old_file(tmp_path: Path, old_knowledge: bytes, had_old: bool):
    with tmpfs(tmp_path / "disk", 64 * 1024) as disk:
        out = disk / "learned.json"
        if had_old:
            out.write_bytes(old_knowledge)
        _fill(disk)
        code, _stdout, err = run_brick(out)
        assert_refused(code, err, out, errno.ENOSPC, old_knowledge if had_old else None, ["filler"])


@pytest.mark.parametrize("had_old", [True, False], ids=["old-file", "no-old-file"])
def test_a_read_only_file_system_exits_74_and_keeps_the_old_file(tmp_path: Path, old_knowledge: bytes,
                                                                 had_old: bool):  # fmt: skip
    with tmpfs(tmp_path / "sd", 1024 * 1024) as sd:
        out = sd / "learned.json"
        if had_old:
            out.write_bytes(old_knowledge)
        p = subprocess.run(["mount", "-o", "remount,ro", str(sd)], capture_output=True, text=True, timeout=60)
        if p.returncode != 0:
            pytest.skip(f"remounting read-only is not permitted here: {p.stderr.strip()}")
        code, _stdout, err = run_brick(out)
        assert_refused(code, err, out, errno.EROFS, old_knowledge if had_old else None, [])
