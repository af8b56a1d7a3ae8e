"""User-facing errors: bad input that the command line reports with exit code 2 and no traceback."""

from __future__ import annotations


class WisardqError(Exception):
    """The base of every error wisardq reports to a user; ``exit_code`` is the command line's exit code."""

    exit_code = 2


class UsageError(WisardqError, ValueError):
    """Bad input from the user (a file, key or value); the message says what was expected."""
