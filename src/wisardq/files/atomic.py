"""Atomic file output: readers see the old file or the new one, never half of one.

Data goes to a temporary file (in ``staging`` if given, else beside the target; it must be on the
same filesystem), is flushed and fsynced, and is renamed over the target; then the target's folder
is fsynced so the rename itself survives a power cut. A staging folder keeps even the temporary
files out of the target's folder, so a run folder never holds a partial file, whatever moment a
process is killed at.
"""

from __future__ import annotations

import os
import tempfile
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path

from wisardq.files.disk import is_disk_error


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


@contextmanager
def atomic_output(path: str | Path, staging: Path | None = None) -> Iterator[Path]:
    """Yield a temporary path to write; on success it is fsynced and renamed to ``path``."""
    target = Path(path)
    directory = target.parent if str(target.parent) else Path(".")
    fd, name = tempfile.mkstemp(prefix=f".{target.name}.", suffix=".tmp", dir=staging or directory)
    os.close(fd)
    tmp = Path(name)
    try:
        yield tmp
        # mkstemp creates 0600; give the file the mode an ordinary open() would (0666 less umask).
        os.chmod(tmp, 0o666 & ~_umask())
        with open(tmp, "rb+") as f:
            os.fsync(f.fileno())
        os.replace(tmp, target)
    except OSError as e:
        tmp.unlink(missing_ok=True)
        if is_disk_error(e) and e.filename in (None, str(tmp)):  # a failed write names no file: name the one meant
            raise OSError(e.errno, e.strerror, str(target)) from e
        raise
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
    dir_fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(dir_fd)
    finally:
        os.close(dir_fd)


def write_text(path: str | Path, text: str, staging: Path | None = None) -> None:
    with atomic_output(path, staging) as tmp:
        tmp.write_text(text, encoding="utf-8")


def write_bytes(path: str | Path, data: bytes, staging: Path | None = None) -> None:
    with atomic_output(path, staging) as tmp:
        tmp.write_bytes(data)
