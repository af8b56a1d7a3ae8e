"""wisardq.loop.roomy_stack: the program's calls run below one frame of about a MiB on CPython's data stack."""

import sys

import pytest

from wisardq.loop.roomy_stack import ROOM_BYTES, call_with_room


def test_the_call_returns_its_result_and_raises_its_errors():
    assert call_with_room(lambda: 42) == 42
    with pytest.raises(KeyError, match="gone"):
        call_with_room(lambda: {}["gone"])


@pytest.mark.skipif(sys.implementation.name != "cpython", reason="a CPython frame-stack layout")
def test_the_call_runs_below_a_frame_that_reserves_the_room():
    def frame_sizes() -> tuple[int, int]:
        caller = sys._getframe(1)  # call_with_room's roomy frame
        return sys.getsizeof(caller), caller.f_code.co_stacksize

    size, slots = call_with_room(frame_sizes)
    # CPython's frame size counts its value stack: the frame holds the room, not just its code's needs
    assert size >= ROOM_BYTES - 8 * 1000
    assert slots * 8 >= ROOM_BYTES - 8 * 1000

    def plain(fn):
        return fn()

    assert plain(frame_sizes)[0] < ROOM_BYTES // 100  # an ordinary caller's frame is a few hundred bytes


def test_the_program_entry_uses_it(monkeypatch):
    import wisardq.cli.program as cli
    import wisardq.loop.roomy_stack as roomy

    seen = []

    def spy(fn):
        seen.append(fn)
        return 0

    monkeypatch.setattr(roomy, "call_with_room", spy)
    monkeypatch.setattr(cli.gc, "freeze", lambda: None)  # the test process keeps collecting
    monkeypatch.setattr(sys, "argv", ["wisardq", "--help"])
    assert cli.entry() == 0
    assert seen == [cli.main]
