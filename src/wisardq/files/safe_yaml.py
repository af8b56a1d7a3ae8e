"""Parsing YAML with bounds (issue 15): no aliases, bounded nesting, a bounded number of nodes.

World files and sweep specs are YAML. PyYAML's ``safe_load`` executes nothing, but it expands
aliases (a "billion laughs" document of a few hundred bytes grows to gigabytes), recurses once per
nesting level (``RecursionError`` at a few thousand levels) and builds as many objects as the text
asks for. :func:`check_events` walks the parser's events before any node is built, and refuses:

- any alias (``*name``): wisardq's documents never need one, so none is expanded;
- nesting deeper than :data:`~wisardq.files.safe_read.MAX_DEPTH` sequences/mappings;
- more than :data:`MAX_NODES` nodes.

The file's size is bounded before parsing (:mod:`wisardq.files.safe_read`). Events come from libyaml's
parser when PyYAML has it (many times faster than the pure-Python scanner), else from PyYAML's own.
Refusals are :class:`~wisardq.files.safe_read.FileRefused` naming the file, the line and the limit.
"""

from __future__ import annotations

from typing import Any

import yaml
from yaml.constructor import SafeConstructor

from wisardq.files.safe_read import MAX_DEPTH, FileRefused

# Nodes (scalars, sequences, mappings) in one document: a world of sim.world.MAX_OBJECTS obstacles
# and MAX_POINTS points needs fewer than 70,000.
MAX_NODES = 100_000

_FAST = yaml.__with_libyaml__
_OPEN = (yaml.SequenceStartEvent, yaml.MappingStartEvent)
_CLOSE = (yaml.SequenceEndEvent, yaml.MappingEndEvent)


def _parser(text: str) -> Any:
    return yaml.CSafeLoader(text) if _FAST else yaml.SafeLoader(text)  # only their parser's events are used


def check_events(text: str, source: str, *, max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES) -> None:
    """Walk the parser's events (no nodes are built) and refuse aliases, deep nesting, too many nodes.

    :raises FileRefused: naming the file, the line and the limit.
    :raises yaml.YAMLError: the text is not YAML.
    """
    parser = _parser(text)
    depth = nodes = 0
    try:
        while parser.check_event():
            event = parser.get_event()
            if isinstance(event, yaml.AliasEvent):
                what = f"alias *{event.anchor}: aliases are not allowed (write the value out)"
            elif isinstance(event, _CLOSE):
                depth -= 1
                continue
            elif not isinstance(event, (yaml.ScalarEvent, *_OPEN)):
                continue
            else:
                nodes += 1
                depth += isinstance(event, _OPEN)
                if nodes > max_nodes:
                    what = f"more than {max_nodes} YAML nodes (the limit for one document)"
                elif depth > max_depth:
                    what = f"nested too deeply (more than {max_depth} levels)"
                else:
                    continue
            raise FileRefused(f"{source}:{event.start_mark.line + 1}: {what}")
    finally:
        parser.dispose()


def compose(text: str, source: str, *, max_depth: int = MAX_DEPTH, max_nodes: int = MAX_NODES) -> yaml.Node | None:
    """The node tree of the single YAML document ``text`` (None if empty), once :func:`check_events` passed.

    :raises FileRefused: a bound is exceeded.
    :raises yaml.YAMLError: the text is not YAML (or holds more than one document).
    """
    check_events(text, source, max_depth=max_depth, max_nodes=max_nodes)
    return yaml.compose(text, Loader=yaml.CSafeLoader if _FAST else yaml.SafeLoader)


def construct(node: yaml.Node | None) -> Any:
    """The Python value of a node tree from :func:`compose` (what ``yaml.safe_load`` would give).

    :raises yaml.YAMLError: e.g. an unknown tag such as ``!!python/object``.
    :raises ValueError: a scalar that cannot be converted, e.g. an integer of more than 4,300 digits.
    """
    if node is None:
        return None
    return SafeConstructor().construct_document(node)


def load(text: str, source: str) -> tuple[yaml.Node | None, Any]:
    """(node tree, value) of ``text``: :func:`compose` then :func:`construct`."""
    node = compose(text, source)
    return node, construct(node)
