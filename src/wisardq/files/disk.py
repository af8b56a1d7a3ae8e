"""A full disk is not a bug: one line naming the path and the error, exit code 74, no traceback.

``ENOSPC`` (no space), ``EFBIG`` (over ``ulimit -f``; CPython ignores SIGXFSZ, so the write fails
instead of the process dying), ``EDQUOT`` (over a quota) and ``EROFS`` (a read-only file system)
are faults of the place a user chose, not of the input, so they are not exit 2; 74 is
``EX_IOERR`` of sysexits.h. The brick controllers use the same code for their ``--knowledge-out``.
"""

from __future__ import annotations

import errno

from wisardq.errors import DiskError, UsageError, WisardqError

DISK_ERRNOS = frozenset({errno.ENOSPC, errno.EFBIG, errno.EDQUOT, errno.EROFS})


def is_disk_error(e: BaseException) -> bool:
    """Whether ``e`` says the disk is full, a file is too large, a quota is used up or the file system is read-only."""
    return isinstance(e, OSError) and e.errno in DISK_ERRNOS


def describe(e: OSError) -> str:
    """``cannot write PATH: [Errno 28] No space left on device`` (the path the system named, if any)."""
    where = f" {e.filename}" if e.filename else ""
    return f"cannot write{where}: [Errno {e.errno}] {e.strerror or errno.errorcode.get(e.errno or 0, '')}"


def cannot_write(e: OSError, what: str) -> WisardqError:
    """The error to raise when ``what`` cannot be written: a :class:`DiskError` for a full (or read-only)
    disk, else a :class:`~wisardq.errors.UsageError` (a place the user chose that cannot be written)."""
    if is_disk_error(e):
        told = describe(e) if e.filename else f"[Errno {e.errno}] {e.strerror}"
        return DiskError(f"{what}: {told}; nothing was written")
    return UsageError(f"{what}: cannot write there ({e.strerror or e})")
