"""Hypothesis profiles: ``make test`` draws the same examples on every run, so a commit passes or fails
the same way everywhere (CI included); ``HYPOTHESIS_PROFILE=explore`` draws fresh random examples on each run
(1,000 where a test sets no count), which is how new counter-examples are found (docs/reliability.md)."""

import os

import pytest
from hypothesis import settings

settings.register_profile("default", derandomize=True, database=None)
settings.register_profile("explore", max_examples=1000, derandomize=False)
settings.load_profile(os.environ.get("HYPOTHESIS_PROFILE", "default"))


@pytest.fixture
def scratch_mount():
    """``with scratch_mount(path, size="1m") as root:`` a real tmpfs at ``path`` (tests/scratch_fs.py)."""
    from scratch_fs import tmpfs

    return tmpfs
