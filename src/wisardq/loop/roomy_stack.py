"""Run a call with room on CPython's frame stack, so that numba's compiler does not thrash its chunks.

CPython 3.11 to 3.13 keep a thread's Python frames in chunks of 16 KiB. A call that crosses the
end of a chunk maps a new one, and its return unmaps it again, so code that recurses back and
forth across that boundary maps and unmaps a chunk on every crossing (CPython issue gh-142183;
fixed in 2026 by keeping one spare chunk, in 3.14 and a 3.13 backport). numba's compiler recurses
deeply and often: on the README's default run with an empty cache, the program made tens of
thousands of such mmap and munmap calls, how many depending only on how deep the entry point sits
(the ``wisardq`` console script made more than ``python -m wisardq``); ``benchmarks/stack_chunks.py``
counts them and times the run.

:func:`call_with_room` runs a call inside one frame of about :data:`ROOM_BYTES`: CPython puts
that frame at the start of a fresh chunk of twice the size, so every frame the call makes fits in
the half that is left, and crossings happen only past that depth. The room is virtual memory until
a frame uses it. Only the program's entry points use this (:func:`wisardq.cli.entry`, the
compile-ahead child); library code and tests run as they are. ``WISARDQ_ROOMY_STACK=0`` turns it
off (``benchmarks/stack_chunks.py`` measures both).
"""

from __future__ import annotations

import os
import sys
import types
from collections.abc import Callable
from typing import TypeVar

T = TypeVar("T")

ROOM_BYTES = 1 << 20
# CPython sizes a new chunk as the smallest 16 KiB * 2^k holding the frame plus 1,000 words of
# overhead (Python/pystate.c, push_chunk): a frame of this many words asks for just over ROOM_BYTES,
# so it gets a chunk of 2 * ROOM_BYTES and leaves about ROOM_BYTES after it.
ROOM_WORDS = ROOM_BYTES // 8 - 1000 + 1


def _call(fn: Callable[[], T]) -> T:
    return fn()


# _call with a value stack of ROOM_WORDS slots: CPython reserves them in each frame of it (never
# touched, so never paged in); the code itself needs two
_ROOMY_CALL = types.FunctionType(_call.__code__.replace(co_stacksize=ROOM_WORDS), _call.__globals__, "call_with_room")


def call_with_room(fn: Callable[[], T]) -> T:
    """``fn()``, run below one large frame on CPython (see the module's docstring); elsewhere ``fn()``."""
    if sys.implementation.name != "cpython" or os.environ.get("WISARDQ_ROOMY_STACK") == "0":
        return fn()
    result: T = _ROOMY_CALL(fn)
    return result
