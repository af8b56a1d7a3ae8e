"""Strict reading of a state maker's saved dict (``to_dict`` / ``from_dict``, docs/state-makers.md).

Every key, type, shape, range and count is checked before anything is used, so a restored state
maker continues exactly where the saved one stopped, or is refused with a message naming the key
and what was expected. ``wnn/`` sits below ``knowledge.py`` (data flows one way), so the error is
a plain ``ValueError`` worded like :class:`wisardq.knowledge.KnowledgeError` ("SOURCE: KEY:
expected ..., got ..."), which the loader can pass on unchanged.
"""

from __future__ import annotations

import numpy as np

from wisardq.files.strict import StrictReader
from wisardq.wnn.autowisard_kernels import COUNT_MAX

# The bounds a saved count may take: what the kernels saturate at (autowisard_kernels.COUNT_MAX).
MAX_COUNT = COUNT_MAX
# The largest cap and pattern length a state maker accepts (the knowledge loader's bounds).
MAX_CLASSES = 1 << 16
MAX_INPUT_BITS = 1 << 20


def check_size(input_bits: object, max_classes: object) -> None:
    """The two sizes every state maker has: pattern length L and state cap, positive integers."""
    for name, v, hi in (("input_bits", input_bits, MAX_INPUT_BITS), ("max_classes", max_classes, MAX_CLASSES)):
        if isinstance(v, bool) or not isinstance(v, int) or not 1 <= v <= hi:
            raise ValueError(f"{name} must be an integer in [1, {hi}], got {v!r}")


class SavedState(StrictReader):
    """:class:`~wisardq.files.strict.StrictReader` for one saved dict; ``prefix`` is its key path ("state_maker")."""

    def config(self, v: object, expected: dict[str, int]) -> None:
        """The saved ``config`` must be the one the maker is restored with, key by key."""
        d = self.obj(v, "config", tuple(expected))
        for name, want in expected.items():
            got = d[name]
            if isinstance(got, bool) or not isinstance(got, int) or got != want:
                raise self.fail(f"config.{name}", f"{want} (the configured value)", got)

    def int_rows(self, v: object, key: str, rows: int, width: int, lo: int, hi: list[int]) -> np.ndarray:
        """``rows`` lists of ``width`` integers; row r's values in [lo, hi[r]], as an int64 array."""
        out = np.empty((rows, width), dtype=np.int64)
        for r, row in enumerate(self.list_(v, key, rows)):
            for i, x in enumerate(self.list_(row, f"{key}[{r}]", width)):
                out[r, i] = self.int_(x, f"{key}[{r}][{i}]", lo, hi[r])
        return out

    def counts(self, v: object, key: str, rows: int) -> np.ndarray:
        """``rows`` pattern counts, each in [1, MAX_COUNT] (a state exists because one pattern made it)."""
        return np.array(
            [self.int_(x, f"{key}[{r}]", 1, MAX_COUNT) for r, x in enumerate(self.list_(v, key, rows))], dtype=np.int64
        )

    def cap_events(self, v: object, n_classes: int, max_classes: int) -> int:
        events = self.int_(v, "cap_events", 0, MAX_COUNT)
        if events and n_classes < max_classes:
            raise self.fail("cap_events", f"0 while there are fewer states ({n_classes}) than the cap {max_classes}",
                            events)  # fmt: skip
        return events
