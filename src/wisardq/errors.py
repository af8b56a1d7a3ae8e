"""User-facing errors: bad input that the command line reports with exit code 2 and no traceback."""

from __future__ import annotations


class UsageError(ValueError):
    """Bad input from the user (a file, key or value); the message says what was expected."""
