"""The sweep table: one row per run, streamed to disk as chunks finish, resumable after a kill.

Two formats:

- **Parquet** (default): a folder ``NAME.parquet/`` of part files, one per finished chunk. Each part
  is written to a hidden temporary file and renamed into place, so a part is either whole or absent;
  any reader of Parquet datasets (``pyarrow.parquet.read_table``, ``pandas.read_parquet``, DuckDB,
  Polars, Spark) reads the folder as one table.
- **CSV** (``--format csv``): one file with a header, appended and flushed (fsync) per chunk. A kill
  mid-write can leave a partial last line; reopening cuts it off.

Every row carries the sweep's fingerprint and a run id. Reopening a table keeps the rows of the same
sweep and reports their run ids as done, so the driver skips them: rows are never duplicated. A table
written by another spec is refused (the error names the table) unless ``--overwrite``.
"""

from __future__ import annotations

import csv
import io
import os
import re
import tempfile
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.csv as pacsv
import pyarrow.parquet as pq

from wisardq.errors import UsageError
from wisardq.files import safe_read
from wisardq.files.disk import is_disk_error
from wisardq.files.manifest import describe_foreign
from wisardq.files.removal import remove_listed
from wisardq.sweep.spec import PARAMS

FORMATS = ("parquet", "csv")
PART_GLOB = "part-*.parquet"
_TABLE_FILE = re.compile(r"part-\d+-\d+\.parquet|\.part-[^/]+\.tmp")  # what TableWriter writes in a Parquet table
ID_TYPES: dict[str, pa.DataType] = {
    "sweep": pa.string(),
    "run_id": pa.string(),
    "setting": pa.int64(),
    "world": pa.string(),
    "seed": pa.uint64(),
}
_CSV_HEAD = ",".join(ID_TYPES).encode() + b","  # a CSV table's header begins with the id columns
_PY_TYPES: dict[type, pa.DataType] = {str: pa.string(), int: pa.int64(), float: pa.float64(), bool: pa.bool_()}


def schema(params: Sequence[str], metric_columns: dict[str, type]) -> pa.Schema:
    fields = [pa.field(k, t) for k, t in ID_TYPES.items()]
    fields += [pa.field(p, _PY_TYPES[PARAMS[p].kind]) for p in params]
    fields += [pa.field(k, _PY_TYPES[t]) for k, t in metric_columns.items()]
    return pa.schema(fields)


def discard(path: Path) -> None:
    """``--overwrite``: remove an old sweep table, and only a sweep table (issue 23).

    A Parquet table is a folder of part files (and the hidden temporaries of parts being written);
    a CSV table is a file whose header starts with the id columns. Anything else is refused with
    exit 2 naming what is there, and nothing is touched. Parts are removed by directory
    descriptor, never through a link (:mod:`wisardq.files.removal`).
    """
    if path.is_symlink():
        raise UsageError(f"{path}: is a symbolic link; --overwrite removes no table through a link")
    if path.is_dir():
        with os.scandir(path) as it:
            entries = sorted(it, key=lambda e: e.name)
        stray = [e.name for e in entries if not (_TABLE_FILE.fullmatch(e.name) and e.is_file(follow_symlinks=False))]
        if stray:
            raise UsageError(f"{path}: --overwrite removes only a sweep table, and this folder holds "
                             f"{describe_foreign(stray)}; nothing was touched")  # fmt: skip
        left = remove_listed(path, [e.name for e in entries])
        if left:
            raise UsageError(f"{path}: could not remove the old table whole ({', '.join(left[:3])} left)")
        return
    safe_read.check_regular(path, kind="sweep table")
    with open(path, "rb") as f:
        head = f.read(len(_CSV_HEAD) + 1)
    if not head.startswith(_CSV_HEAD):
        raise UsageError(f"{path}: --overwrite removes only a sweep table, and this file is not one (its first line "
                         f"does not start with {_CSV_HEAD.decode()}); nothing was touched")  # fmt: skip
    path.unlink()


def _fsync_dir(directory: Path) -> None:
    fd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(fd)
    finally:
        os.close(fd)


class TableWriter:
    """Appends rows of one sweep to a Parquet folder or a CSV file; ``done`` holds the run ids already there."""

    def __init__(self, path: Path, fmt: str, schema: pa.Schema, fingerprint: str, *, overwrite: bool = False) -> None:
        if fmt not in FORMATS:
            raise UsageError(f"unknown table format {fmt!r}; expected one of {', '.join(FORMATS)}")
        self.path = path
        self.fmt = fmt
        self.schema = schema
        self.fingerprint = fingerprint
        self.done: set[str] = set()
        self.rows_written = 0
        if overwrite and os.path.lexists(path):
            discard(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        if fmt == "parquet":
            self._open_parquet()
        else:
            self._open_csv()

    # ---------------------------------------------------------------------------------------- parquet

    def _open_parquet(self) -> None:
        p = self.path
        if p.exists() and not p.is_dir():
            raise UsageError(f"{p}: exists and is not a Parquet table folder; choose another --out or pass --overwrite")
        p.mkdir(exist_ok=True)
        for stale in p.glob(".part-*.tmp"):  # a part being written when the sweep was killed
            stale.unlink()
        others = [f.name for f in p.iterdir() if not f.match(PART_GLOB)]
        if others:
            raise UsageError(f"{p}: not a sweep table (holds {', '.join(sorted(others)[:3])}); choose another --out")
        for part in sorted(p.glob(PART_GLOB)):
            safe_read.check_regular(part, kind="sweep table part")
            try:
                t = pq.read_table(part, columns=["sweep", "run_id"])
                names = pq.read_schema(part).names
            except (pa.ArrowException, OSError) as e:
                raise UsageError(f"{part}: cannot read this part of the sweep table: {e}") from None
            self._check(names, t.column("sweep").to_pylist(), t.column("run_id").to_pylist())

    def _write_parquet(self, rows: list[dict[str, Any]]) -> None:
        table = pa.Table.from_pylist(rows, schema=self.schema)
        name = f"part-{time.time_ns():020d}-{os.getpid()}.parquet"
        fd, tmp = tempfile.mkstemp(prefix=".part-", suffix=".tmp", dir=self.path)
        os.close(fd)
        try:
            pq.write_table(table, tmp)
            with open(tmp, "rb") as f:
                os.fsync(f.fileno())
            os.replace(tmp, self.path / name)
        except BaseException:
            Path(tmp).unlink(missing_ok=True)
            raise
        _fsync_dir(self.path)

    # -------------------------------------------------------------------------------------------- csv

    def _open_csv(self) -> None:
        p = self.path
        if p.is_dir():
            raise UsageError(f"{p}: is a folder, not a CSV table; choose another --out or pass --overwrite")
        header = self.schema.names
        if not p.exists() or p.stat().st_size == 0:
            self._start_csv(header)
            return
        safe_read.check_regular(p, kind="sweep table")  # a FIFO or /dev/zero would never end
        data = p.read_bytes()
        end = data.rfind(b"\n") + 1  # a kill mid-write leaves a partial last line: cut it off
        if end < len(data):
            with open(p, "r+b") as f:
                f.truncate(end)
                os.fsync(f.fileno())
            data = data[:end]
        if not data:
            self._start_csv(header)
            return
        reader = csv.reader(io.StringIO(data.decode("utf-8"), newline=""))
        names = next(reader)
        rows = list(reader)
        if names != header:
            raise UsageError(
                f"{p}: holds a table with other columns (another sweep spec?); choose another --out or pass --overwrite"
            )
        i_sweep, i_id = names.index("sweep"), names.index("run_id")
        self._check(names, [r[i_sweep] for r in rows], [r[i_id] for r in rows])

    def _start_csv(self, header: list[str]) -> None:
        with open(self.path, "w", newline="", encoding="utf-8") as f:
            csv.writer(f).writerow(header)
            f.flush()
            os.fsync(f.fileno())

    def _write_csv(self, rows: list[dict[str, Any]]) -> None:
        buf = io.StringIO()
        w = csv.writer(buf)
        names = self.schema.names
        for r in rows:
            w.writerow(["" if r[k] is None else ("true" if r[k] is True else "false" if r[k] is False else r[k])
                        for k in names])  # fmt: skip
        with open(self.path, "a", newline="", encoding="utf-8") as f:
            f.write(buf.getvalue())
            f.flush()
            os.fsync(f.fileno())

    # ----------------------------------------------------------------------------------------- common

    def _check(self, names: list[str], sweeps: list[Any], run_ids: list[Any]) -> None:
        if names != self.schema.names or any(s != self.fingerprint for s in sweeps):
            other = next((s for s in sweeps if s != self.fingerprint), None)
            raise UsageError(
                f"{self.path}: holds rows of another sweep ({other or 'other columns'}, this spec is "
                f"{self.fingerprint}): the spec changed; choose another --out or pass --overwrite"
            )
        for rid in run_ids:
            if rid in self.done:
                raise UsageError(f"{self.path}: run {rid} appears twice; the table was edited by hand?")
            self.done.add(rid)

    def write(self, rows: list[dict[str, Any]]) -> None:
        fresh = [r for r in rows if r["run_id"] not in self.done]
        if not fresh:
            return
        try:
            if self.fmt == "parquet":
                self._write_parquet(fresh)
            else:
                self._write_csv(fresh)
        except OSError as e:  # a full disk names the table (pyarrow's error names no file)
            if is_disk_error(e) and not e.filename:
                raise OSError(e.errno, e.strerror, str(self.path)) from e
            raise
        self.done.update(r["run_id"] for r in fresh)
        self.rows_written += len(fresh)


def read_table(path: str | Path) -> pa.Table:
    """A sweep table (Parquet folder or file, or CSV) as one Arrow table."""
    p = Path(path)
    if not p.exists():
        raise UsageError(f"{p}: no such sweep table")
    try:
        if p.is_dir() or p.suffix == ".parquet":
            if p.is_dir():
                parts = sorted(p.glob(PART_GLOB))
                if not parts:
                    raise UsageError(f"{p}: holds no table parts (part-*.parquet)")
                for f in parts:
                    safe_read.check_regular(f, kind="sweep table part")
                return pa.concat_tables([pq.read_table(f) for f in parts])
            safe_read.check_regular(p, kind="sweep table")
            return pq.read_table(p)
        safe_read.check_regular(p, kind="sweep table")  # a FIFO or /dev/zero would never end
        opts = pacsv.ConvertOptions(column_types=ID_TYPES, strings_can_be_null=False)
        return pacsv.read_csv(p, convert_options=opts)
    except (pa.ArrowException, OSError) as e:
        raise UsageError(f"{p}: cannot read the sweep table: {e}") from None
