"""The sweep driver: spec -> pending runs -> chunks -> backend -> table, with a progress bar."""

from __future__ import annotations

import math
import sys
import time
from dataclasses import dataclass
from pathlib import Path

from tqdm import tqdm

from wisardq.errors import UsageError
from wisardq.files import target_lock
from wisardq.files.disk import cannot_write
from wisardq.sweep import backends
from wisardq.sweep.execute import METRIC_COLUMNS, make_jobs
from wisardq.sweep.spec import Spec
from wisardq.sweep.table import TableWriter, schema

MAX_CHUNK = 256


@dataclass
class SweepResult:
    table: Path
    total: int  # runs in the spec
    already: int  # runs found in the table when the sweep started
    ran: int  # runs done by this invocation
    chunks: int
    wall_s: float
    backend: str


def auto_chunk(pending: int, cpus: int) -> int:
    """Runs per chunk: at least ~4 chunks per CPU when there is work enough, 8..256 runs each.

    Big chunks fill the batched kernel's threads; many chunks give a live progress bar, keep every
    Ray worker busy and bound the work a kill throws away.
    """
    return max(8, min(MAX_CHUNK, math.ceil(pending / (4 * max(cpus, 1)))))


def default_table(spec: Spec, fmt: str) -> Path:
    return Path("runs") / "sweeps" / f"{spec.path.stem}.{fmt}"


def run_sweep(
    spec: Spec,
    *,
    out: Path | None = None,
    fmt: str = "parquet",
    backend: str = "local",
    address: str | None = None,
    chunk: int | None = None,
    overwrite: bool = False,
    progress: bool = True,
) -> SweepResult:
    if backend not in backends.BACKENDS:
        raise UsageError(f"unknown backend {backend!r}; expected one of {', '.join(backends.BACKENDS)}")
    if address is not None and backend != "ray":
        raise UsageError("--address is for --backend ray")
    table = out or default_table(spec, fmt)
    target_lock.refuse_link(table, str(table))
    try:
        table.absolute().parent.mkdir(parents=True, exist_ok=True)
    except OSError as e:
        raise cannot_write(e, str(table)) from None
    with target_lock.exclusive(table):  # one sweep writes a table at a time; the next one resumes it
        return _sweep_into(spec, table, fmt, backend, address, chunk, overwrite, progress)


def _sweep_into(spec: Spec, table: Path, fmt: str, backend: str, address: str | None, chunk: int | None,
                overwrite: bool, progress: bool) -> SweepResult:  # fmt: skip
    writer = TableWriter(table, fmt, schema(spec.params, METRIC_COLUMNS), spec.fingerprint, overwrite=overwrite)
    runs = spec.runs()
    pending = [r for r in runs if r.run_id not in writer.done]
    already = len(runs) - len(pending)
    ray_backend = backends.RayBackend(address) if backend == "ray" and pending else None
    start = time.perf_counter()
    try:
        cpus = ray_backend.cpus() if ray_backend else backends.local_cpus()
        jobs = make_jobs(spec, pending, chunk or auto_chunk(len(pending), cpus))
        stream = ray_backend.run(jobs) if ray_backend else backends.run_local(jobs)
        with tqdm(total=len(runs), initial=already, unit="run", desc="sweep", disable=not progress,
                  file=sys.stderr, dynamic_ncols=True, smoothing=0.1) as bar:  # fmt: skip
            for _, rows in stream:
                writer.write(rows)
                bar.update(len(rows))
    finally:
        if ray_backend is not None:
            ray_backend.close()
    return SweepResult(table, len(runs), already, writer.rows_written, len(jobs), time.perf_counter() - start, backend)
