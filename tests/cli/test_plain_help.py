"""``--help`` is plain text (issue 26): no reST markup reaches the terminal, and nothing else changes."""

from __future__ import annotations

import re

import pytest

from wisardq.cli.plain_help import plain_text
from wisardq.cli.program import COMMANDS, main

MARKUP = re.compile(r"``|:(mod|func|class|meth|data|attr|ref):`|::$", re.MULTILINE)


@pytest.mark.parametrize("command", [None, *COMMANDS])
def test_every_commands_help_has_no_rest_markup(command, capsys):
    with pytest.raises(SystemExit) as done:
        main([command, "--help"] if command else ["--help"])
    assert done.value.code == 0
    out = capsys.readouterr().out
    assert out.startswith("usage: wisardq")
    assert not MARKUP.search(out), MARKUP.search(out)


def test_literals_roles_and_block_marks_become_plain_text():
    rst = ("Writes ``metrics.json``; see :mod:`~wisardq.files.disk` and :func:`wisardq.loop.simulate`,\n"
           "or :ref:`the bridge <bridge-doc>`. A literal ``pip install\n'wisardq[x]'`` may wrap.\n"
           "Examples::\n\n    wisardq run\n\n::\n\n    wisardq view\n")  # fmt: skip
    assert plain_text(rst) == (
        "Writes metrics.json; see disk and wisardq.loop.simulate,\n"
        "or the bridge. A literal pip install\n'wisardq[x]' may wrap.\n"
        "Examples:\n\n    wisardq run\n\n    wisardq view\n"
    )


def test_plain_text_leaves_plain_text_alone():
    text = "usage: wisardq run [-h] [--set KEY=VALUE]\n  --world WORLD  a name: or a path (default: env1)\n"
    assert plain_text(text) == text
