"""Every error wisardq reports to a user, under one base (as Gymnasium keeps its own in ``error.py``).

The command line (:func:`wisardq.cli.main`) catches :class:`WisardqError` and exits with the
error's ``exit_code`` and its message, no traceback: 2 for bad input (the message names the file,
key or value and what was expected), 74 for a full or read-only disk. The errors that stand for a
bad value also derive from :class:`ValueError`, so code that catches that keeps working.
"""

from __future__ import annotations

EXIT_USAGE = 2
EXIT_DISK = 74  # sysexits.h EX_IOERR


class WisardqError(Exception):
    """The base of every error wisardq reports to a user; ``exit_code`` is the command line's exit code."""

    exit_code = EXIT_USAGE


# -- bad input: exit 2 ----------------------------------------------------------------------------
class UsageError(WisardqError, ValueError):
    """Bad input from the user (a file, key or value); the message says what was expected."""


class FileRefused(UsageError):
    """A file that wisardq will not read: wrong type, too large, not UTF-8, or a hostile document."""


class SpecError(UsageError):
    """A sweep spec that cannot be used; the message names the file, line and key."""


class KnowledgeError(WisardqError, ValueError):
    """A knowledge file that cannot be loaded; the message names the file, key and expectation."""


class WorldError(WisardqError, ValueError):
    """A world that cannot be used. ``problems`` holds (key path, line or None, what is wrong)."""

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        problems: list[tuple[str, int | None, str]] | None = None,
    ) -> None:
        super().__init__(message)
        self.source = source
        self.problems = problems or []


class RobotFileError(WisardqError, ValueError):
    """A robot file (docs/robots.md) that cannot be used. ``problems`` holds (key path, line or None, what is wrong)."""

    def __init__(
        self,
        message: str,
        *,
        source: str | None = None,
        problems: list[tuple[str, int | None, str]] | None = None,
    ) -> None:
        super().__init__(message)
        self.source = source
        self.problems = problems or []


class ManifestDamaged(UsageError):
    """A folder's manifest that cannot be read or does not validate: the folder counts as not wisardq's."""


# -- where output goes ------------------------------------------------------------------------------
class TargetBusy(UsageError):
    """Another process holds the lock of the folder or file this one would write (exit 2, naming its pid)."""


class NotRemovable(UsageError):
    """A path wisardq was to remove is a symbolic link, not a folder, or a mount point: nothing was removed."""


class DiskError(WisardqError):
    """A write failed for want of room (or on a read-only file system); the message says what was kept."""

    exit_code = EXIT_DISK


# -- the robot server (wisardq serve) -------------------------------------------------------------
class ProtocolError(WisardqError, ValueError):
    """A request the server refuses; the message becomes the ``error`` of the reply."""


class BindError(WisardqError, ValueError):
    """A listening address or token the server refuses to start with (``wisardq serve`` exits 2)."""


class LineTimeout(WisardqError):
    """No complete request line reached the server before its deadline (the connection is closed)."""
