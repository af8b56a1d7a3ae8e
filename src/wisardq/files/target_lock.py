"""One writer per target: an exclusive ``flock`` on ``.NAME.lock`` beside the folder or file it guards.

A command that writes a run folder, a report, a sweep table, an export or a world file holds the
lock from its check of the target to its final rename. A second process aiming at the same target
finds the lock taken and stops at once with exit 2, naming the holder's pid; it never waits, and it
never replaces a result. The lock file holds the holder's pid and is removed on release. A process
killed with the lock leaves the file behind, but no lock: the system drops a dead process's locks,
and the next run takes the file over and removes it.

Removing a lock file races with a process that has just opened it; so a process that gets the lock
checks that the path still names the file it locked, and opens it anew if not.
"""

from __future__ import annotations

import fcntl
import os
from collections.abc import Iterator
from contextlib import contextmanager, suppress
from pathlib import Path

from wisardq.errors import TargetBusy, UsageError
from wisardq.files.disk import cannot_write

_OPEN = os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC


def refuse_link(target: Path, what: str) -> None:
    """wisardq writes through no symbolic link: a target that is one is exit 2 (``what``: ``--out x``).

    The link's target is some other folder or file, not one the user named; the parents of a target
    may be links (``runs -> /big/disk``), as the user chose them.
    """
    if target.is_symlink():
        raise UsageError(f"{what}: is a symbolic link (to {os.readlink(target)}); wisardq does not write through a "
                         "link: give the folder or file itself, or a new name")  # fmt: skip


def lock_path(target: Path) -> Path:
    """``DIR/.NAME.lock`` for the target ``DIR/NAME``."""
    return target.with_name(f".{target.name}.lock")


def _holder(fd: int) -> str:
    try:
        text = os.pread(fd, 32, 0).decode("ascii", "replace").strip()
    except OSError:
        return "unknown"
    return text if text.isdigit() else "unknown"


def _acquire(path: Path, shown: Path) -> int:
    while True:
        try:
            fd = os.open(path, _OPEN, 0o644)
        except OSError as e:
            raise cannot_write(e, f"{shown}: its lock {path}") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            pid = _holder(fd)
            os.close(fd)
            raise TargetBusy(
                f"{shown}: another wisardq process (pid {pid}) is writing it; wait for it to finish or choose "
                "another target"
            ) from None
        try:
            same = os.path.samestat(os.stat(path, follow_symlinks=False), os.fstat(fd))
        except FileNotFoundError:
            same = False
        if same:
            return fd
        os.close(fd)  # the holder removed the file as we opened it: open the new one


@contextmanager
def exclusive(target: Path) -> Iterator[None]:
    """Hold ``target``'s lock for the body; raises :class:`TargetBusy` if another process holds it.

    ``target``'s folder must exist.
    """
    path = lock_path(target)
    fd = _acquire(path, target)
    try:
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"{os.getpid()}\n".encode("ascii"), 0)
    except OSError:
        pass  # a full disk: the lock holds all the same, only the pid in the message is lost
    try:
        yield
    finally:
        with suppress(OSError):
            os.unlink(path)  # before the lock goes: a process that opened it meanwhile sees it gone and retries
        os.close(fd)
