"""Issue 26, item 4: a cold start is not silent. One line says the kernels are compiling; on a terminal a second
line counts the seconds until the run's own progress takes its place; off a terminal (a log, a pipe) there is
only the one line."""

import io
import os
import time

from wisardq.cli.recording import CompileNotice

LINE = "wisardq run: compiling kernels, first run only (numba caches them for the next runs)\n"


def test_off_a_terminal_one_line_and_nothing_else():
    out = io.StringIO()
    notice = CompileNotice("run", out)
    notice.begin()
    time.sleep(1.3)
    notice.end()
    assert out.getvalue() == LINE


def test_on_a_terminal_the_seconds_pass_then_the_line_is_cleared():
    master, slave = os.openpty()
    try:
        with os.fdopen(slave, "w", encoding="utf-8", closefd=False) as tty:
            notice = CompileNotice("run", tty)
            notice.begin()
            time.sleep(2.5)
            notice.end()
        os.set_blocking(master, False)
        got, until = "", time.monotonic() + 5
        while not got.endswith("\x1b[K") and time.monotonic() < until:  # the pty passes it on in its own time
            try:
                got += os.read(master, 65536).decode()
            except BlockingIOError:
                time.sleep(0.05)
    finally:
        os.close(master)
        os.close(slave)
    got = got.replace("\r\n", "\n")  # the terminal's own line ending
    assert got.startswith(LINE)
    ticks = got[len(LINE) :]
    assert "\r  compiling ... 1 s" in ticks and "\r  compiling ... 2 s" in ticks
    assert ticks.endswith("\r\x1b[K")  # cleared for the progress bar
    notice.end()  # a second end does nothing
