"""Where chunks of a sweep run: here (``local``) or as Ray tasks (``ray``).

Both take the same jobs (:mod:`wisardq.sweep.execute`) and yield each job's rows as it finishes, so
the table is the same whichever backend ran it (row order aside).

- ``local``: jobs one after the other in this process; each job is one batched kernel call whose
  robots run in numba's parallel threads, one per core.
- ``ray``: one Ray task per job (1 CPU each; numba in the task uses the CPUs Ray assigned it). With
  ``address=None`` a Ray already initialised in this process is used, else a new local one is started
  for the sweep (``address="local"``: never a stale cluster address that Ray remembers in /tmp/ray);
  ``auto`` joins the cluster this machine belongs to (``ray start``), ``HOST:PORT`` a head node's GCS
  and ``ray://HOST:10001`` goes through Ray Client. Workers need wisardq installed (same version).
"""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

from wisardq.errors import UsageError
from wisardq.sweep.execute import Job, run_job

BACKENDS = ("local", "ray")
Rows = list[dict[str, Any]]


def local_cpus() -> int:
    import numba

    return int(numba.get_num_threads())


def run_local(jobs: list[Job]) -> Iterator[tuple[Job, Rows]]:
    for job in jobs:
        yield job, run_job(job)


def _ray_task(job: Job) -> Rows:
    """Body of the Ray task: limit numba's threads to the CPUs Ray gave this task, then run the job."""
    import numba
    import ray

    cpus = ray.get_runtime_context().get_assigned_resources().get("CPU", 1.0)
    numba.set_num_threads(max(1, min(int(cpus), numba.config.NUMBA_NUM_THREADS)))  # type: ignore[attr-defined]
    return run_job(job)


def import_ray() -> Any:
    try:
        import ray
    except ImportError as e:
        raise UsageError(f"--backend ray needs Ray: pip install 'wisardq[ray]' ({e})") from None
    return ray


class RayBackend:
    """A connection to Ray for the length of one sweep (it shuts down only a Ray it started itself)."""

    def __init__(self, address: str | None) -> None:
        self.ray = import_ray()
        self.started = False
        if not self.ray.is_initialized():
            try:
                self.ray.init(address=address or "local", include_dashboard=False, log_to_driver=False,
                              configure_logging=False)  # fmt: skip
            except (ConnectionError, RuntimeError, ValueError) as e:
                raise UsageError(
                    f"--backend ray: cannot connect to Ray at {address or 'a new local cluster'}: {e}"
                ) from None
            self.started = True

    def cpus(self) -> int:
        return max(1, int(self.ray.cluster_resources().get("CPU", 1)))

    def run(self, jobs: list[Job]) -> Iterator[tuple[Job, Rows]]:
        ray = self.ray
        task = ray.remote(num_cpus=1, max_retries=2)(_ray_task)
        pending = {task.remote(job): job for job in jobs}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            for ref in ready:
                job = pending.pop(ref)
                yield job, ray.get(ref)

    def close(self) -> None:
        if self.started:
            self.ray.shutdown()
            self.started = False
