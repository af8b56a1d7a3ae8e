"""Running chunks of a sweep: many runs, different settings, one batched kernel call per chunk.

:func:`wisardq.loop.session.simulate_batch` advances B robots that share one configuration. A sweep's chunk
mixes settings (any values that keep the array shapes: same tuple size and class cap), so
:func:`simulate_mixed` does the same steps with one configuration and one robot body per run. Each
robot's run depends only on its own setting and seed, not on the rest of its batch, so a run gives
the same row whichever chunk or backend it ran in (``tests/sweep`` checks this against
``simulate_batch``).

A :class:`Job` is what a backend ships to a worker: plain data plus the loaded world (picklable).
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

from wisardq.config.presets import AgentConfig
from wisardq.loop.session import RobotRun, Run, Session, Trace, begin_run, make_agent, make_body
from wisardq.output import metrics
from wisardq.sim.robot_file import RobotDef
from wisardq.sim.world import World
from wisardq.sweep.spec import RunSpec, Setting, Spec, SpecRobot, agent_config, robot_params, shape_key

# Metric columns of the table, from metrics.compute without the curves and the config (the parameter
# columns say what varied). Order is the table's column order.
METRIC_COLUMNS: dict[str, type] = {
    "robot": str,
    "preset": str,
    "cycles": int,
    "hits": int,
    "hit_rate": float,
    "forward_moves": int,
    "forward_share": float,
    "distance_m": float,
    "coverage": float,
    "states": int,
    "new_states": int,
    "cap_events": int,
    "model_bytes": int,
    "events_created": int,
    "events_trained": int,
    "events_recognized": int,
    # the learning window as the kernel uses it: RAM counts (settings with equal counts run identically)
    "rams": int,
    "w_min_count": int,
    "w_max_count": int,
    # wall-clock: the job's robot-cycles over its wall time (one value per job, the only column a rerun changes)
    "robot_cycles_per_s": float,
}
WINDOW_COLUMNS = ("rams", "w_min_count", "w_max_count")
TIMING_COLUMNS = ("robot_cycles_per_s",)
ID_COLUMNS: dict[str, type] = {"sweep": str, "run_id": str, "setting": int, "world": str, "seed": int}


@dataclass(frozen=True)
class Job:
    """A chunk of runs of one robot in one world that can share a batch; everything a worker needs."""

    sweep: str
    robot: str  # the robot's kind: sonar13, ev3, or file (a robot file on the general sensor model)
    preset: str
    cycles: int
    world_name: str
    world: World
    runs: tuple[RunSpec, ...]
    settings: tuple[Setting, ...]  # settings[i] belongs to runs[i]
    params: tuple[str, ...]  # the parameter columns, in table order
    robot_name: str = ""  # the table's robot column ("": the robot's kind, the paper robots' name)
    robot_def: RobotDef | None = None  # the robot file (None: the paper's built-in robot of its kind)


def make_jobs(spec: Spec, pending: list[RunSpec], chunk: int) -> list[Job]:
    """Cut pending runs (in :meth:`Spec.runs` order) into chunks of at most ``chunk`` that share world and shapes.

    A chunk also holds one pairing (state maker, learner): the paper's runs in the fused rollout only
    when every robot of its batch does (loop.session.Session), and a job's cycles per second is one pairing's.
    """
    jobs: list[Job] = []
    group: list[RunSpec] = []

    def flush() -> None:
        if group:
            w = group[0].world
            robot: SpecRobot = spec.robot_of(group[0])
            jobs.append(
                Job(
                    spec.fingerprint,
                    robot.kind,
                    robot.preset,
                    robot.cycles,
                    w,
                    spec.worlds[w],
                    tuple(group),
                    tuple(spec.settings[r.setting] for r in group),
                    tuple(spec.params),
                    robot.name,
                    robot.robot_def,
                )
            )
            group.clear()

    key = None
    for r in pending:
        st = spec.settings[r.setting]
        k = (r.robot, r.world, shape_key(st), st.get("state_maker"), st.get("learner"))
        if k != key or len(group) >= chunk:
            flush()
            key = k
        group.append(r)
    flush()
    return jobs


def base_config(robot_kind: str, preset_name: str, robot_def: RobotDef | None) -> AgentConfig:
    """The preset's agent for the robot: a robot file on the general sensor model gets it on its pattern."""
    return SpecRobot("", robot_kind, preset_name, 1, robot_def).base


def simulate_mixed(
    world: World,
    robot_kind: str,
    preset_name: str,
    cycles: int,
    items: list[tuple[Setting, int]],
    robot_def: RobotDef | None = None,
) -> list[Run]:
    """One run per (setting, seed), all advanced together by the batched kernel (shapes must agree).

    Agents and bodies are made as :meth:`Session.start` makes them for ``wisardq run --robot``
    (``robot_def``: the robot file, None for the paper's built-in robot), one configuration per run.
    """
    base = base_config(robot_kind, preset_name, robot_def)
    agents, robots, names = [], [], []
    for setting, seed in items:
        agent, name = make_agent(robot_kind, preset_name, seed, None, agent_config(base, setting), robot_def)
        agents.append(agent)
        names.append(name)
        robots.append(make_body(world, robot_kind, seed, robot_params(setting), name, robot_def))
    before = [a.n_states for a in agents]
    for a in agents:
        begin_run(a)
    seeds = [seed for _, seed in items]
    runs = [RobotRun(r, a, n, s, b, Trace.empty(cycles))
            for r, a, n, s, b in zip(robots, agents, names, seeds, before, strict=True)]  # fmt: skip
    session = Session(world, runs, cycles, robot_def=robot_def)
    while not session.finished:  # the fused rollout, or cycle by cycle for the other pairings (Session.advance)
        session.advance(5_000)
    return session.finish()


def row_of(m: dict[str, Any]) -> dict[str, Any]:
    """The table's metric columns from a ``metrics.json`` dict."""
    row = {k: m[k] for k in METRIC_COLUMNS
           if not k.startswith("events_") and k not in WINDOW_COLUMNS and k not in TIMING_COLUMNS}  # fmt: skip
    for name, count in m["events"].items():
        row[f"events_{name}"] = count
    for k in WINDOW_COLUMNS:
        row[k] = m["config"]["autowisard"][k]
    return row


def run_job(job: Job) -> list[dict[str, Any]]:
    """Run a chunk; one row per run: ids, parameter values, metrics, and the job's robot-cycles per second."""
    start = time.perf_counter()
    items = [(s, r.seed) for s, r in zip(job.settings, job.runs, strict=True)]
    runs = simulate_mixed(job.world, job.robot, job.preset, job.cycles, items, job.robot_def)
    wall = time.perf_counter() - start
    rate = len(runs) * job.cycles / wall if wall > 0 else 0.0
    rows = []
    for r, setting, run in zip(job.runs, job.settings, runs, strict=True):
        m = metrics.compute(run, world_name=job.world_name)
        row: dict[str, Any] = {"sweep": job.sweep, "run_id": r.run_id, "setting": r.setting, "world": r.world,
                               "seed": r.seed}  # fmt: skip
        row.update({p: setting.get(p) for p in job.params})
        row.update(row_of(m))
        row["robot"] = job.robot_name or job.robot  # a robot file's name, as metrics.json of wisardq run has it
        row["robot_cycles_per_s"] = rate
        rows.append(row)
    return rows
