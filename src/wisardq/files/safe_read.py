"""Reading a file for parsing, with limits (issue 15): the one way wisardq reads its input files.

- Special files are refused by type before they are opened for reading: a FIFO would hang, a
  device such as /dev/zero never ends, a directory is not a document. The file is opened with
  ``O_NONBLOCK`` and checked again through its descriptor, so a FIFO swapped in meanwhile cannot
  hang the reader either.
- The size is checked while reading: at most ``limit + 1`` bytes are read, whatever ``stat``
  says (it says 0 for /dev/zero and /proc files).
- JSON is parsed with duplicate keys refused, NaN/Infinity (and numbers that overflow to them,
  such as ``1e400``) refused, and the nesting depth bounded before the parser recurses.

Every refusal is a :class:`FileRefused` (a :class:`~wisardq.errors.UsageError`: exit code 2 at
the command line) whose message names the file, the key where there is one, and the limit.

This module is a leaf: it imports only the standard library and :mod:`wisardq.errors`.
"""

from __future__ import annotations

import json
import math
import os
import stat
from pathlib import Path
from typing import Any

from wisardq.errors import FileRefused

# Largest file of each kind, in bytes. A 1,000-class knowledge file is well under 1 MiB; a world
# of sim.world.MAX_OBJECTS objects is under 1 MiB of YAML.
MAX_KNOWLEDGE_BYTES = 64 * 1024 * 1024
MAX_CHECKPOINT_BYTES = MAX_KNOWLEDGE_BYTES + 1024 * 1024  # a checkpoint carries one knowledge dict
MAX_WORLD_BYTES = 2 * 1024 * 1024
MAX_SPEC_BYTES = 1024 * 1024

# Deepest nesting of arrays/objects (JSON) or sequences/mappings (YAML). wisardq's documents are at
# most 6 levels deep; a few thousand levels would exhaust the parsers' recursion.
MAX_DEPTH = 64

_CHUNK = 1 << 20
_STRUCTURE = b'"[]{}'
_NOT_STRUCTURE = bytes(b for b in range(256) if b not in _STRUCTURE)
_BRACES_AS_BRACKETS = bytes.maketrans(b"{}", b"[]")


_KINDS = (
    (stat.S_ISDIR, "a directory"),
    (stat.S_ISFIFO, "a FIFO (named pipe)"),
    (stat.S_ISCHR, "a character device"),
    (stat.S_ISBLK, "a block device"),
    (stat.S_ISSOCK, "a socket"),
)


def _file_type(mode: int) -> str:
    return next((name for test, name in _KINDS if test(mode)), "not a regular file")


def check_regular(path: str | Path, *, kind: str) -> None:
    """Refuse ``path`` unless it is a regular file, for readers that must open it themselves (pyarrow).

    A regular file's size is real, so such readers are bounded by it; a FIFO or device is not.
    """
    try:
        mode = os.stat(path).st_mode
    except FileNotFoundError:
        raise FileRefused(f"{path}: no such {kind} file") from None
    except OSError as e:
        raise FileRefused(f"{path}: cannot read the {kind} file ({e.strerror or e})") from None
    if not stat.S_ISREG(mode):
        raise FileRefused(f"{path}: is {_file_type(mode)}, expected a regular {kind} file")


def read_bytes(path: str | Path, *, limit: int, kind: str) -> bytes:
    """The bytes of the regular file ``path``; refuses special files and files over ``limit`` bytes.

    :param kind: what the file should be, for messages ("knowledge", "world", ...).
    """
    shown = str(path)
    try:
        mode = os.stat(path).st_mode
        if not stat.S_ISREG(mode):
            raise FileRefused(f"{shown}: is {_file_type(mode)}, expected a regular {kind} file")
        fd = os.open(path, os.O_RDONLY | getattr(os, "O_NONBLOCK", 0) | getattr(os, "O_CLOEXEC", 0))
    except FileNotFoundError:
        raise FileRefused(f"{shown}: no such {kind} file") from None
    except NotADirectoryError:
        raise FileRefused(f"{shown}: no such {kind} file (a part of the path is not a folder)") from None
    except PermissionError:
        raise FileRefused(f"{shown}: permission denied (reading the {kind} file)") from None
    except OSError as e:
        raise FileRefused(f"{shown}: cannot read the {kind} file ({e.strerror or e})") from None
    try:
        mode = os.fstat(fd).st_mode  # the file actually opened, in case it was swapped
        if not stat.S_ISREG(mode):
            raise FileRefused(f"{shown}: is {_file_type(mode)}, expected a regular {kind} file")
        chunks: list[bytes] = []
        total = 0
        while total <= limit:
            chunk = os.read(fd, min(_CHUNK, limit + 1 - total))
            if not chunk:
                break
            chunks.append(chunk)
            total += len(chunk)
    except OSError as e:
        raise FileRefused(f"{shown}: cannot read the {kind} file ({e.strerror or e})") from None
    finally:
        os.close(fd)
    if total > limit:
        raise FileRefused(f"{shown}: larger than the {limit}-byte limit for a {kind} file")
    return b"".join(chunks)


def read_text(path: str | Path, *, limit: int, kind: str) -> str:
    """:func:`read_bytes`, decoded as UTF-8 (a leading byte-order mark is dropped)."""
    return decode_text(read_bytes(path, limit=limit, kind=kind), path, kind=kind)


def decode_text(raw: bytes, path: str | Path, *, kind: str) -> str:
    """The bytes of the ``kind`` file ``path``, already read, as UTF-8 text (a leading byte-order mark is dropped)."""
    try:
        return raw.decode("utf-8-sig")
    except UnicodeDecodeError as e:
        raise FileRefused(f"{path}: not UTF-8 text (byte {e.start}); a {kind} file is UTF-8") from None


def json_depth_exceeds(raw: bytes, max_depth: int) -> bool:
    """True if the JSON text ``raw`` nests arrays/objects more than ``max_depth`` levels deep.

    Runs at C speed and without recursion: escapes and then strings are removed, leaving only the
    brackets (objects' braces counted as brackets), and each pass removes exactly the innermost
    level. Text whose brackets do not match is left for the JSON parser to report.
    """
    s = raw.replace(b"\\\\", b"").replace(b'\\"', b"").translate(_BRACES_AS_BRACKETS, _NOT_STRUCTURE)
    s = b"".join(s.split(b'"')[0::2])  # the parts outside strings (an unterminated string's tail is dropped)
    for _ in range(max_depth):
        if not s:
            return False
        shorter = s.replace(b"[]", b"")
        if shorter == s:
            return False  # unmatched brackets: a syntax error the parser names
        s = shorter
    return bool(s) and s.replace(b"[]", b"") != s


def _path_str(keys: list[str | int]) -> str:
    out = ""
    for k in keys:
        out += f"[{k}]" if isinstance(k, int) else (f".{k}" if out else k)
    return out or "(top level)"


def _find_path(root: object, target: int) -> str:
    """The JSON path of the object with ``id`` ``target`` inside ``root`` (iterative: no recursion)."""
    stack: list[tuple[object, list[str | int]]] = [(root, [])]
    while stack:
        node, keys = stack.pop()
        if id(node) == target:
            return _path_str(keys)
        items = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else ()
        for k, v in items:
            if isinstance(v, dict | list):
                stack.append((v, [*keys, k]))
    return "(top level)"


def parse_json(text: str | bytes, source: str, *, max_depth: int = MAX_DEPTH) -> Any:
    """Parse a JSON document strictly: bounded depth, no duplicate keys, only finite numbers.

    :param source: the file name for messages.
    """
    raw = text.encode("utf-8") if isinstance(text, str) else text
    if json_depth_exceeds(raw, max_depth):
        raise FileRefused(f"{source}: nested too deeply (more than {max_depth} levels, the limit for a JSON document)")
    duplicates: list[tuple[dict[str, Any], str]] = []  # holding the dict keeps its id unique

    def pairs(items: list[tuple[str, Any]]) -> dict[str, Any]:
        d = dict(items)
        if len(d) != len(items):
            seen: set[str] = set()
            for k, _ in items:
                if k in seen:
                    duplicates.append((d, k))
                    break
                seen.add(k)
        return d

    def constant(name: str) -> float:
        raise ValueError(f"{name} is not a number JSON allows")

    def finite(literal: str) -> float:
        v = float(literal)
        if not math.isfinite(v):
            raise ValueError(f"the number {literal[:40]} is too large for a 64-bit float")
        return v

    try:
        data = json.loads(raw, object_pairs_hook=pairs, parse_constant=constant, parse_float=finite)
    except RecursionError:
        raise FileRefused(
            f"{source}: nested too deeply (more than {max_depth} levels, the limit for a JSON document)"
        ) from None
    except UnicodeDecodeError as e:
        raise FileRefused(f"{source}: not UTF-8 text (byte {e.start})") from None
    except ValueError as e:
        raise FileRefused(f"{source}: not valid JSON ({e})") from None
    if duplicates:
        where, key = duplicates[0]
        parent = _find_path(data, id(where))
        shown = key if parent == "(top level)" else f"{parent}.{key}"
        raise FileRefused(f"{source}: {shown}: duplicate key (each key may appear once per object)")
    return data


def load_json(path: str | Path, *, limit: int, kind: str, max_depth: int = MAX_DEPTH) -> Any:
    """:func:`read_bytes` then :func:`parse_json`."""
    return parse_json(read_bytes(path, limit=limit, kind=kind), str(path), max_depth=max_depth)
