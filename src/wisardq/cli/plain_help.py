"""``--help`` in plain text: the commands' descriptions are their module docstrings, written in reST
for the API docs; a terminal should not show ````run````, ``:mod:`…```` or a trailing ``::`` (issue 26)."""

from __future__ import annotations

import re

_LITERAL = re.compile(r"``(.+?)``", re.DOTALL)  # a literal may wrap onto the next line
_ROLE_WITH_TITLE = re.compile(r":[a-z]+:`([^`<]+?)\s*<[^`>]+>`")  # :ref:`the title <target>` -> the title
_ROLE = re.compile(r":[a-z]+:`(~?)([^`]+)`")  # :mod:`~wisardq.files.disk` -> disk; :func:`a.b` -> a.b
_LITERAL_BLOCK = re.compile(r"(\S)\s*::$", re.MULTILINE)  # "Examples::" -> "Examples:"
_BARE_BLOCK_MARK = re.compile(r"^[ \t]*::\n\n?", re.MULTILINE)  # a "::" alone on its line, and the blank after it


def _role(match: re.Match[str]) -> str:
    shortened, target = match.group(1), match.group(2)
    return target.rsplit(".", 1)[-1] if shortened else target


def plain_text(rst: str) -> str:
    """The text a reader sees of ``rst``: literals and roles unwrapped, literal-block marks turned into
    a colon or dropped. Nothing else changes (line breaks and indentation are argparse's or the author's)."""
    text = _ROLE_WITH_TITLE.sub(r"\1", rst)
    text = _ROLE.sub(_role, text)
    text = _LITERAL.sub(r"\1", text)
    text = _BARE_BLOCK_MARK.sub("", text)
    return _LITERAL_BLOCK.sub(r"\1:", text)
