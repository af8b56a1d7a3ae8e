"""One strict reader of parsed JSON, for every file and saved state wisardq loads.

The knowledge file (:mod:`wisardq.knowledge`), a learner's extra state (:mod:`wisardq.rl.learner_checks`),
a state maker's saved dict (:mod:`wisardq.wnn.saved_state`) and the intrinsic reward's place memory
(:mod:`wisardq.rl.intrinsic`) are all read through :class:`StrictReader`: every key, type and range
checked before anything is used, and every refusal worded the same way, ``SOURCE: KEY: expected ...,
got ...``. It depends on nothing in wisardq, so the bottom layers (``wnn/``, ``rl/``) can use it too;
each caller picks the exception it raises (a ``ValueError`` subclass).
"""

from __future__ import annotations

import math
from collections.abc import Collection
from typing import Any

_NOTHING = object()
SHOWN_CHARS = 60  # a refused value is shown up to this many characters


class StrictReader:
    """Typed accessors that raise ``error`` naming ``source`` and the key (``prefix.key`` with a prefix)."""

    error: type[ValueError] = ValueError

    def __init__(self, source: str, prefix: str = "") -> None:
        self.source = source
        self.prefix = prefix

    def key(self, key: str) -> str:
        return f"{self.prefix}.{key}" if self.prefix and key else self.prefix or key

    def fail(self, key: str, expected: str, got: object = _NOTHING) -> ValueError:
        tail = ""
        if got is not _NOTHING:
            shown = repr(got)
            tail = f", got {shown[: SHOWN_CHARS - 3] + '...' if len(shown) > SHOWN_CHARS else shown}"
        return self.error(f"{self.source}: {self.key(key)}: expected {expected}{tail}")

    def obj(self, d: object, key: str, keys: Collection[str], optional: Collection[str] = ()) -> dict[str, Any]:
        """``d`` as a dict with every key of ``keys`` (those in ``optional`` may be absent) and no other."""
        if not isinstance(d, dict):
            raise self.fail(key, "an object", type(d).__name__)
        missing = [k for k in keys if k not in optional and k not in d]
        if missing:
            raise self.fail(key, f"the key(s) {', '.join(sorted(missing))}")
        unknown = sorted(str(k) for k in d if k not in keys)
        if unknown:
            raise self.fail(key, f"only the keys {', '.join(sorted(keys)) or '(none)'}; unknown: {', '.join(unknown)}")
        return d

    def int_(self, v: object, key: str, lo: int, hi: int) -> int:
        if isinstance(v, bool) or not isinstance(v, int) or not lo <= v <= hi:
            raise self.fail(key, f"an integer in [{lo}, {hi}]", v)
        return v

    def num(self, v: object, key: str, lo: float = -math.inf, hi: float = math.inf) -> float:
        if isinstance(v, bool) or not isinstance(v, int | float) or not math.isfinite(v) or not lo <= v <= hi:
            raise self.fail(key, f"a finite number in [{lo}, {hi}]", v)
        if isinstance(v, int) and float(v) != v:  # 2**53 + 1 would load as 2**53: refuse, never round
            raise self.fail(key, "a number a double holds exactly", v)
        return float(v)

    def list_(self, v: object, key: str, length: int | None = None, max_len: int | None = 1 << 24) -> list[Any]:
        if not isinstance(v, list):
            raise self.fail(key, "a list", type(v).__name__)
        if length is not None and len(v) != length:
            raise self.fail(key, f"a list of {length} items", f"{len(v)} items")
        if max_len is not None and len(v) > max_len:
            raise self.fail(key, f"at most {max_len} items", f"{len(v)} items")
        return v

    def str_(self, v: object, key: str, choices: tuple[str, ...]) -> str:
        if not isinstance(v, str) or v not in choices:
            raise self.fail(key, f"one of {', '.join(choices)}", v)
        return v

    def hex64(self, v: object, key: str, what: str = "a 64-bit value") -> int:
        """A 64-bit value written as ``0x`` and 16 lower-case hex digits (generator states, cell keys)."""
        digits = v[2:] if isinstance(v, str) and v.startswith("0x") else ""
        if len(digits) != 16 or not all(c in "0123456789abcdef" for c in digits):
            raise self.fail(key, f"{what} like '0x0123456789abcdef' (0x and 16 lower-case hex digits)", v)
        return int(digits, 16)
