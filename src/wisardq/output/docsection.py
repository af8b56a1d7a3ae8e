"""Generated sections of Markdown documents: figures a command writes into README and docs.

A section is the text between two HTML comments that Markdown does not show::

    <!-- generated:NAME by `COMMAND`; do not edit -->
    ...
    <!-- /generated:NAME -->

The command that measures a figure rewrites the section's body (``--into FILE``), so no figure in
the docs is ever typed by hand, and a test can compare a section with the raw output it came from.
"""

from __future__ import annotations

import re
from pathlib import Path

from wisardq.errors import UsageError

_ANY = re.compile(r"<!-- generated:(?P<name>[a-z0-9-]+)(?:\s[^>]*)?-->\n(?P<body>.*?)<!-- /generated:(?P=name) -->",
                  re.S)  # fmt: skip


def _pattern(name: str) -> re.Pattern[str]:
    n = re.escape(name)  # the name ends at a space or the mark's end: "bench" is not "bench-speed"
    return re.compile(rf"<!-- generated:{n}(?:\s[^>]*)?-->\n(?P<body>.*?)<!-- /generated:{n} -->", re.S)


def sections(text: str) -> dict[str, str]:
    """Every generated section of ``text``: name -> body."""
    return {m.group("name"): m.group("body") for m in _ANY.finditer(text)}


def body_of(text: str, name: str) -> str | None:
    """The body of section ``name`` in ``text``, or None when it has none."""
    m = _pattern(name).search(text)
    return None if m is None else m.group("body")


def block(name: str, body: str, command: str) -> str:
    """Section ``name`` with its marks: the opening one names ``command``."""
    body = body if body.endswith("\n") else body + "\n"
    return f"<!-- generated:{name} by `{command}`; do not edit -->\n{body}<!-- /generated:{name} -->\n"


def block_of(text: str, name: str) -> str | None:
    """Section ``name`` of ``text`` with its marks, or None."""
    m = _pattern(name).search(text)
    return None if m is None else m.group(0) + "\n"


def replace(text: str, name: str, body: str, command: str, source: str = "<text>") -> str:
    """``text`` with section ``name``'s body replaced by ``body`` (its opening mark names ``command``)."""
    if _pattern(name).search(text) is None:
        raise UsageError(f"{source}: no generated section {name!r} (expected '<!-- generated:{name} ... -->' "
                         f"... '<!-- /generated:{name} -->')")  # fmt: skip
    new = block(name, body, command).rstrip("\n")
    return _pattern(name).sub(lambda _m: new, text, count=1)


def upsert(text: str, name: str, body: str, command: str) -> str:
    """``text`` with section ``name`` replaced, or appended after a blank line when it has none."""
    if _pattern(name).search(text) is not None:
        return replace(text, name, body, command)
    if not text.strip():
        return block(name, body, command)
    return text.rstrip("\n") + "\n\n" + block(name, body, command)


def write_into(files: list[Path], name: str, body: str, command: str) -> None:
    """Rewrite section ``name`` in every file of ``files`` (each must already have the section)."""
    for f in files:
        f.write_text(replace(f.read_text(), name, body, command, source=str(f)))
