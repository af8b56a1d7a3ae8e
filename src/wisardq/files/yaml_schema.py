"""YAML documents checked against pydantic models, with problems that name file, line and key.

The machinery shared by the world files (:mod:`wisardq.sim.world`) and the sweep specs
(:mod:`wisardq.sweep.spec`): reading a file within the limits of issue 15 (:mod:`wisardq.files.safe_read`,
:mod:`wisardq.files.safe_yaml`), mapping every key path to its YAML line (and catching duplicate keys,
which ``safe_load`` hides), strict pydantic models for the shape of a document, and
:class:`Problems`, which turns pydantic's errors and each loader's own checks into one error of
the loader's type, one ``FILE:LINE: KEY: what is wrong`` line per problem. Each loader words its
problems itself (what a key expects is the loader's business); this module only places them.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import yaml
from pydantic import BaseModel, ConfigDict

from wisardq.files import safe_read, safe_yaml

KeyPath = tuple[str | int, ...]
Problem = tuple[str, int | None, str]  # (formatted key path, line or None, what is wrong)
# Makes the loader's exception from the joined message, the source and the problems.
ErrorFactory = Callable[[str, str, list[Problem]], Exception]
SHOWN_CHARS = 60  # a refused value is shown up to this many characters


class StrictModel(BaseModel):
    """No unknown keys, no type coercion (``"1"`` is not 1, ``true`` is not 1), immutable."""

    model_config = ConfigDict(extra="forbid", strict=True, frozen=True)


def fmt_path(path: KeyPath) -> str:
    """``grid.qlearning.alpha``, ``seeds[2]``; the empty path is ``<top level>``."""
    out = ""
    for part in path:
        out += f"[{part}]" if isinstance(part, int) else (f".{part}" if out else str(part))
    return out or "<top level>"


def shown(value: Any) -> str:
    """A refused value's repr, cut to :data:`SHOWN_CHARS` (a 10 MB string is not echoed back)."""
    text = repr(value)
    return text[: SHOWN_CHARS - 3] + "..." if len(text) > SHOWN_CHARS else text


class Problems:
    """Collects problems with their key paths and YAML lines, then raises one error made by ``error``."""

    def __init__(self, source: str, lines: Mapping[KeyPath, int], error: ErrorFactory) -> None:
        self.source = source
        self.lines = lines
        self.error = error
        self.items: list[Problem] = []

    def __bool__(self) -> bool:
        return bool(self.items)

    def line_of(self, path: KeyPath) -> int | None:
        for n in range(len(path), -1, -1):
            if path[:n] in self.lines:
                return self.lines[path[:n]]
        return None

    def add(self, path: KeyPath, what: str) -> None:
        item = (fmt_path(path), self.line_of(path), what)
        if item not in self.items:  # e.g. a shared key checked for each item that uses it
            self.items.append(item)

    def raise_if_any(self) -> None:
        if not self.items:
            return
        lines = [
            f"{self.source}{f':{line}' if line is not None else ''}: {path}: {what}" for path, line, what in self.items
        ]
        raise self.error("\n".join(lines), self.source, list(self.items))


def node_lines(node: yaml.Node, path: KeyPath, lines: dict[KeyPath, int], problems: Problems) -> None:
    """Map every key path to its 1-based YAML line; report duplicate keys (safe_load hides them)."""
    lines.setdefault(path, node.start_mark.line + 1)
    if isinstance(node, yaml.MappingNode):
        seen: set[Any] = set()
        for key_node, value_node in node.value:
            key = key_node.value if isinstance(key_node, yaml.ScalarNode) else str(key_node.value)
            sub = (*path, key)
            lines[sub] = key_node.start_mark.line + 1
            if key in seen:
                problems.add(sub, "duplicate key")
            seen.add(key)
            node_lines(value_node, sub, lines, problems)
    elif isinstance(node, yaml.SequenceNode):
        for i, item in enumerate(node.value):
            node_lines(item, (*path, i), lines, problems)


def read_document(
    path: Path, *, limit: int, kind: str, error: ErrorFactory
) -> tuple[Any, dict[KeyPath, int], Problems]:
    """Read and parse a YAML file within the limits of issue 15: :func:`read_file`, then :func:`parse_document`.

    :returns: the parsed data, key path -> line, and a :class:`Problems` holding any duplicate keys.
    :raises: ``error(...)`` for a refused file (special file, too large) or text that is not YAML.
    """
    return parse_document(read_file(path, limit=limit, kind=kind, error=error), path, kind=kind, error=error)


def read_file(path: Path, *, limit: int, kind: str, error: ErrorFactory) -> bytes:
    """The bytes of a YAML file, read once within the limits of issue 15 (FIFOs, devices and folders
    refused by type, the size checked while reading: :mod:`wisardq.files.safe_read`).

    :raises: ``error(...)`` for a refused file.
    """
    try:
        return safe_read.read_bytes(path, limit=limit, kind=kind)
    except safe_read.FileRefused as exc:
        raise error(str(exc), str(path), []) from None


def parse_document(
    raw: bytes, path: Path, *, kind: str, error: ErrorFactory
) -> tuple[Any, dict[KeyPath, int], Problems]:
    """Parse the bytes of the YAML file ``path`` (already read, e.g. by :func:`read_file`).

    :returns: the parsed data, key path -> line, and a :class:`Problems` holding any duplicate keys.
    :raises: ``error(...)`` for text that is not UTF-8 or not YAML, or a hostile document.
    """
    source = str(path)
    try:
        text = safe_read.decode_text(raw, path, kind=kind)
        node, data = safe_yaml.load(text, source)  # no aliases, bounded depth and node count
    except safe_read.FileRefused as exc:
        raise error(str(exc), source, []) from None
    except yaml.YAMLError as exc:
        mark = getattr(exc, "problem_mark", None)
        where = f":{mark.line + 1}" if mark is not None else ""
        problem = " ".join((getattr(exc, "problem", None) or str(exc)).split())  # one line (a reader error has two)
        raise error(f"{source}{where}: not valid YAML: {problem}", source, []) from None
    except ValueError as exc:  # a scalar YAML cannot convert, e.g. an integer of 5,000 digits
        raise error(f"{source}: not valid YAML: {str(exc)[:100]}", source, []) from None
    lines: dict[KeyPath, int] = {}
    problems = Problems(source, lines, error)
    if node is not None:
        node_lines(node, (), lines, problems)
    return data, lines, problems
