"""wisardq.files.safe_read: special files refused by type, sizes checked while reading, strict JSON."""

import json
import os
import socket
import stat

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wisardq.errors import UsageError
from wisardq.files import safe_read
from wisardq.files.safe_read import FileRefused, json_depth_exceeds, load_json, parse_json, read_bytes


@pytest.mark.parametrize(("path", "kind"), [("/dev/zero", "character device"), ("/dev/urandom", "character device"),
                                            ("/", "directory")])  # fmt: skip
def test_special_files_are_refused_by_type(path, kind):
    with pytest.raises(FileRefused, match=f"{path}: is a {kind}, expected a regular knowledge file"):
        read_bytes(path, limit=100, kind="knowledge")


def test_a_fifo_is_refused_without_opening_it(tmp_path):
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)  # nobody writes to it: opening it for reading without O_NONBLOCK would hang
    with pytest.raises(FileRefused, match="is a FIFO"):
        read_bytes(fifo, limit=100, kind="world")


def test_a_socket_is_refused(tmp_path):
    path = tmp_path / "s"
    with socket.socket(socket.AF_UNIX) as s:
        s.bind(str(path))
        with pytest.raises(FileRefused, match="is a socket"):
            read_bytes(path, limit=100, kind="world")


def test_size_is_checked_while_reading_not_from_stat(tmp_path):
    # /proc files report st_size 0 but have content: the limit still holds.
    with pytest.raises(FileRefused, match="larger than the 10-byte limit for a knowledge file"):
        read_bytes("/proc/self/status", limit=10, kind="knowledge")
    p = tmp_path / "k.json"
    p.write_bytes(b"x" * 11)
    with pytest.raises(FileRefused, match="larger than the 10-byte limit"):
        read_bytes(p, limit=10, kind="knowledge")
    p.write_bytes(b"x" * 10)
    assert read_bytes(p, limit=10, kind="knowledge") == b"x" * 10


def test_missing_file_and_refusals_are_usage_errors(tmp_path):
    with pytest.raises(UsageError, match="no such sweep spec file"):
        read_bytes(tmp_path / "nope.yaml", limit=10, kind="sweep spec")
    with pytest.raises(FileRefused, match="a part of the path is not a folder"):
        (tmp_path / "f").write_text("x")
        read_bytes(tmp_path / "f" / "g", limit=10, kind="world")


def test_not_utf8(tmp_path):
    p = tmp_path / "w.yaml"
    p.write_bytes(b"name: \xff\n")
    with pytest.raises(FileRefused, match=r"w.yaml: not UTF-8 text \(byte 6\)"):
        safe_read.read_text(p, limit=100, kind="world")


@pytest.mark.parametrize(
    ("text", "message"),
    [
        ('{"a": 1, "a": 2}', "f.json: a: duplicate key"),
        ('{"x": {"y": [0, {"z": 1, "z": 2}]}}', r"f.json: x.y\[1\].z: duplicate key"),
        ("[NaN]", "NaN is not a number JSON allows"),
        ('{"q": -Infinity}', "-Infinity is not a number JSON allows"),
        ("[1e400]", "1e400 is too large for a 64-bit float"),
        ("[" * 65 + "]" * 65, "nested too deeply .more than 64 levels"),
        ("[" * 100_000, "nested too deeply .more than 64 levels"),
        ('{"a": [1, 2}', "not valid JSON"),
    ],
)
def test_hostile_json_is_refused(text, message):
    with pytest.raises(FileRefused, match=message):
        parse_json(text, "f.json")


def test_depth_limit_is_exact_and_ignores_brackets_in_strings():
    assert parse_json("[" * 64 + "]" * 64, "f") is not None
    assert json_depth_exceeds(b"[" * 65 + b"]" * 65, 64)
    assert not json_depth_exceeds(b"[" * 64 + b"]" * 64, 64)
    assert not json_depth_exceeds(json.dumps(["[" * 100, '\\"[[', "\\\\"]).encode(), 2)
    assert json_depth_exceeds(json.dumps([[[["\\\\"]]]]).encode(), 3)


nested = st.recursive(st.integers() | st.text(alphabet='[]{}"\\ab', max_size=5),
                      lambda c: st.lists(c, max_size=3) | st.dictionaries(st.text(max_size=3), c, max_size=3),
                      max_leaves=30)  # fmt: skip


def _depth(v):
    if isinstance(v, list):
        return 1 + max((_depth(x) for x in v), default=0)
    if isinstance(v, dict):
        return 1 + max((_depth(x) for x in v.values()), default=0)
    return 0


@settings(max_examples=300, deadline=None)
@given(nested, st.integers(0, 8))
def test_depth_check_agrees_with_the_parsed_depth(doc, limit):
    raw = json.dumps(doc).encode()
    assert json_depth_exceeds(raw, limit) == (_depth(doc) > limit)
    if _depth(doc) <= safe_read.MAX_DEPTH:
        assert parse_json(raw, "f") == doc


def test_load_json_reads_through_the_limits(tmp_path):
    p = tmp_path / "c.json"
    p.write_text('{"b": [1, 2.5, "x"]}')
    assert load_json(p, limit=100, kind="checkpoint") == {"b": [1, 2.5, "x"]}
    with pytest.raises(FileRefused, match="limit for a checkpoint file"):
        load_json(p, limit=5, kind="checkpoint")


def test_a_fifo_swapped_in_after_the_type_check_cannot_hang_the_reader(tmp_path, monkeypatch):
    # os.stat says "regular file" (as it did a moment before the swap); the open must not block and
    # the check through the descriptor must refuse it.
    fifo = tmp_path / "k.json"
    os.mkfifo(fifo)
    real_stat = os.stat

    def stale_stat(path, *a, **kw):
        if str(path) == str(fifo):
            return os.stat_result((stat.S_IFREG | 0o644, 0, 0, 1, 0, 0, 10, 0, 0, 0))
        return real_stat(path, *a, **kw)

    monkeypatch.setattr(os, "stat", stale_stat)
    with pytest.raises(FileRefused, match="is a FIFO"):
        read_bytes(fifo, limit=100, kind="knowledge")
