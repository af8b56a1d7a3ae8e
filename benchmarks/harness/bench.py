"""Benchmarks behind ``wisardq bench`` (and ``benchmarks/bench_scale.py``): our figures and the peers'.

Our task is the peers' task (``benchmarks/peers/irsim_task.py``): one differential-drive robot of
radius 0.2 m with 13 range beams over ±90° reaching 5 m from its centre, in a 10 x 10 m world with
4 boundary walls, 5 discs and 5 boxes (:data:`PEER_WORLD_YAML`, the same obstacles as
``benchmarks/peers/irsim_world.yaml``), headless. Where the peers only step physics and read the
lidar, every one of our cycles is the whole self-learning loop of the paper: sense, encode
(Table 1), AutoWiSARD learn, Q-learning act and update, move, collide, reward.

Figures (each the median and min-max of ``repeats`` fresh runs, each run after an untimed warm-up):

* ``single_cycles_per_s`` - one robot, fused rollout, every cycle recorded (as ``wisardq run``);
* ``batch_robot_cycles_per_s`` - B robots in the parallel batched rollout (not recorded), and
  ``batch_B_robot_cycles_per_s_1thread`` - the same on one thread (beside irsim-x on one); each
  repeat beside one of irsim-x's (:func:`paired_batches`), the ratios the medians of the pairs';
* ``cycles_per_s_10000_segments`` - one robot in :func:`poly_world` with 10,004 segments;
* ``autowisard_step_us`` - one AutoWiSARD learn step in a compiled loop, on the 30-bit patterns the
  robot sees in the peer world (paper-sim preset);
* ``cold_start_s`` / ``warm_start_s`` - the README's default ``wisardq run`` (env1, paper-sim, 500
  cycles, figures written) as a process of the ``wisardq`` console script (:func:`program`, as
  ``make run`` runs it) with an empty / a filled ``NUMBA_CACHE_DIR``, and
  ``startup_parts``, where a warm one spends its time;
* ``profile`` - each stage of a batch cycle timed alone (:mod:`harness.stages`).

The peers run as subprocesses in their own venvs (``benchmarks/.venv-*``, made by
``benchmarks/peers.sh``); a peer whose venv is missing is reported as skipped.
"""

from __future__ import annotations

import datetime
import json
import math
import os
import platform
import shlex
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from wisardq.agent import SelfLearningAgent
from wisardq.config.presets import preset
from wisardq.encoding import encode_sonar13
from wisardq.loop.rollout import AgentArrays, run_batch
from wisardq.robot import SonarReading
from wisardq.sim.grid import build_grid
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import MAX_POINTS, MAX_POLYGON_POINTS, World, world_from_dict
from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig
from wisardq.wnn.autowisard_kernels import EVENT_NAMES

# The peers' body and lidar: radius 0.2 m, range 5 m from the centre (ours is from the surface).
ROBOT_PARAMS: dict[str, Any] = {"radius_m": 0.2, "max_range_m": 4.8}
PRESET = "paper-sim"

PEER_WORLD_YAML = """\
# The peers' task world (benchmarks/peers/irsim_world.yaml) as a wisardq world: 10 x 10 m
# (the 4 boundary walls are added by the loader), 5 discs and 5 boxes, start (5, 5) facing +x.
name: peer10
size: [10.0, 10.0]
circles:
  - {center: [2.0, 2.0], radius: 0.4}
  - {center: [8.0, 2.0], radius: 0.4}
  - {center: [2.0, 8.5], radius: 0.4}
  - {center: [8.0, 8.5], radius: 0.4}
  - {center: [5.0, 2.0], radius: 0.5}
boxes:
  - {center: [1.5, 5.0], size: [0.8, 0.6]}
  - {center: [8.5, 5.0], size: [0.8, 0.6]}
  - {center: [5.0, 9.2], size: [1.0, 0.4]}
  - {center: [3.0, 3.5], size: [0.6, 0.6]}
  - {center: [7.0, 3.5], size: [0.6, 0.6]}
start: [5.0, 5.0, 0]
"""

# Obstacle centres of the peer world, used by poly_world.
PEER_CENTRES = ((2.0, 2.0), (8.0, 2.0), (2.0, 8.5), (8.0, 8.5), (5.0, 2.0),
                (1.5, 5.0), (8.5, 5.0), (5.0, 9.2), (3.0, 3.5), (7.0, 3.5))  # fmt: skip

GOALS = {
    "single_cycles_per_s": (">=", 250_000.0),
    "batch_robot_cycles_per_s": (">=", 1_000_000.0),
    "cycles_per_s_10000_segments": (">=", 100_000.0),
    "autowisard_step_us": ("<=", 1.0),
    "cold_start_s": ("<=", 6.0),  # issue 17
    "warm_start_s": ("<=", 1.0),  # issue 17
}
# Ours over the peer's: issue 17 asks for twice irsim-x's batch (its physics and lidar alone).
RATIO_GOALS = {
    "batch256_vs_irsimx_batch256": (">=", 2.0),
    "batch1024_vs_irsimx_batch1024": (">=", 2.0),
    "batch256_vs_irsimx_batch256_1thread": (">=", 2.0),
    "batch1024_vs_irsimx_batch1024_1thread": (">=", 2.0),
}


def peer_world() -> World:
    return world_from_dict(yaml.safe_load(PEER_WORLD_YAML), source="<peer world>")


def poly_world(n_segments: int) -> World:
    """The peer world's layout with its obstacles as regular polygons: about ``n_segments`` segments.

    4 boundary walls plus k <= 10 polygons (at the peer obstacles' centres, radius 0.4 m) of v >= 3
    edges each, k and v chosen so that 4 + k * v is close to ``n_segments`` (10 -> 10, 10,000 ->
    10,004). The robot starts at (5, 5) facing +x, as in the peer world.
    """
    k = max(1, min(len(PEER_CENTRES), (n_segments - 4) // 3))
    v = max(3, round((n_segments - 4) / k))
    polys = []
    for i, (cx, cy) in enumerate(PEER_CENTRES[:k]):
        phase = 0.1 * i
        angles = [2 * math.pi * q / v + phase for q in range(v)]
        polys.append([[cx + 0.4 * math.cos(a), cy + 0.4 * math.sin(a)] for a in angles])
    data = {"name": f"poly{4 + k * v}", "size": [10.0, 10.0], "polygons": polys, "start": [5.0, 5.0, 0.0]}
    if v <= MAX_POLYGON_POINTS and k * v <= MAX_POINTS:
        return world_from_dict(data, source=f"<poly world {n_segments}>")
    # Past the world file's limits (issue 15): the same world built the way world_from_dict builds it,
    # boundary walls first, then each polygon's edges in order.
    boundary = world_from_dict({"size": [10.0, 10.0]}, source="<boundary>").segments
    edges = [(p[q][0], p[q][1], p[(q + 1) % v][0], p[(q + 1) % v][1]) for p in polys for q in range(v)]
    segments = np.vstack([boundary, np.array(edges, dtype=np.float64)])
    index = build_grid(segments, np.zeros((0, 3)))
    solid_xy = np.array([pt for p in polys for pt in p], dtype=np.float64)
    return World(name=str(data["name"]), size=(10.0, 10.0), segments=index.segments, circles=index.circles,
                 start=(5.0, 5.0, 0.0), source=None, index=index, solid_xy=solid_xy,
                 solid_start=np.arange(0, k * v + 1, v, dtype=np.int64))  # fmt: skip


@dataclass
class Stat:
    """Median and range of repeated measurements."""

    values: list[float]
    unit: str

    @property
    def median(self) -> float:
        return float(statistics.median(self.values))

    def to_dict(self) -> dict[str, Any]:
        return {"median": self.median, "min": min(self.values), "max": max(self.values),
                "repeats": len(self.values), "unit": self.unit, "values": self.values}  # fmt: skip


def make_arrays(world: World, batch: int, first_seed: int = 0) -> AgentArrays:
    """Fresh paper-sim agents with seeds first_seed.. on peer-sized robots, stacked for the kernels."""
    seeds = range(first_seed, first_seed + batch)
    agents = [SelfLearningAgent(preset(PRESET).with_seed(s)) for s in seeds]
    robots = [SimRobot(world, "sonar13", seed=s, **ROBOT_PARAMS) for s in seeds]
    return AgentArrays.stack(agents, robots)


def rollout_rate(world: World, batch: int, cycles: int, repeats: int, *, record: bool, warmup: int = 1000) -> Stat:
    """Robot-cycles per second of ``batch`` fresh robots: warm-up cycles untimed, then ``cycles`` timed."""
    rates = []
    for r in range(repeats):
        arrays = make_arrays(world, batch, first_seed=r)
        run_batch(world.index, arrays, warmup, record=False)  # compiles on first use; learns a little
        t0 = time.perf_counter()
        run_batch(world.index, arrays, cycles, record=record)
        rates.append(batch * cycles / (time.perf_counter() - t0))
    return Stat(rates, "robot-cycles/s" if batch > 1 else "cycles/s")


def robot_patterns(world: World, cycles: int, seed: int = 0) -> np.ndarray:
    """The 30-bit patterns a paper-sim robot senses over ``cycles`` cycles of a fused run."""
    arrays = make_arrays(world, 1, seed)
    out = run_batch(world.index, arrays, cycles, record=True)
    robot = SimRobot(world, "sonar13", **ROBOT_PARAMS)
    threshold = preset(PRESET).encoder.threshold
    pats = np.empty((cycles + 1, 30), dtype=np.uint8)
    for i, p in enumerate(out.poses[0]):
        robot.pose_array[:] = p
        reading = robot.sense()
        assert isinstance(reading, SonarReading)
        pats[i] = encode_sonar13(reading.ranges, threshold)
    return pats


def autowisard_step(patterns: np.ndarray, repeats: int, cfg: AutoWiSARDConfig | None = None) -> dict[str, Any]:
    """One learn step of an AutoWiSARD (default: paper-sim's) in a compiled loop (learn_many) and
    called from Python."""
    cfg = cfg or preset(PRESET).autowisard
    per_step = []
    for _ in range(repeats):
        aw = AutoWiSARD.from_config(cfg)
        aw.learn_many(patterns[:10])  # compile
        aw = AutoWiSARD.from_config(cfg)
        t0 = time.perf_counter()
        _, events = aw.learn_many(patterns)
        per_step.append((time.perf_counter() - t0) / len(patterns) * 1e6)
    classes = aw.n_classes
    aw = AutoWiSARD.from_config(cfg)
    n = min(len(patterns), 5000)
    lat = np.empty(n)
    for i in range(n):
        x = patterns[i]
        t0 = time.perf_counter_ns()
        aw.learn(x)
        lat[i] = (time.perf_counter_ns() - t0) / 1e3
    lat = lat[min(200, n // 2) :]
    return {
        "compiled": Stat(per_step, "us/step"),
        "python_call_us_median": float(np.median(lat)),
        "python_call_us_p90": float(np.percentile(lat, 90)),
        "patterns": len(patterns),
        "classes": int(classes),
        "events": {name: int((events == code).sum()) for code, name in enumerate(EVENT_NAMES)},
    }


class ProcessFailed(RuntimeError):
    pass


# Where a warm `wisardq run` process spends its time: the program's own steps, timed inside it by
# wrapping them (a few microseconds each), in the order they run. Written as JSON to the file that is
# its first argument (the run's own output stays its own).
STARTUP_PARTS_SCRIPT = """
import json, sys, time
t0 = time.perf_counter()
T = {}
def mark(name, since):
    T[name] = T.get(name, 0.0) + time.perf_counter() - since
t = time.perf_counter(); import numpy; mark("import numpy", t)
t = time.perf_counter(); import numba; mark("import numba", t)
t = time.perf_counter(); import wisardq.cli.commands.run; mark("import wisardq and its run command", t)
import wisardq.output.single_run as R
from wisardq.loop.numba_start import skip_blas_probe
t = time.perf_counter(); skip_blas_probe(); mark("import numba's NumPy implementations (no BLAS probe)", t)
import functools
from numba.core import dispatcher
from wisardq import knowledge
from wisardq.output import figures
def wrap(obj, name, label):
    f = getattr(obj, name)
    @functools.wraps(f)
    def g(*a, **k):
        t = time.perf_counter()
        try:
            return f(*a, **k)
        finally:
            mark(label, t)
    setattr(obj, name, g)
wrap(dispatcher.Dispatcher, "_compile_for_args", "numba: first use of each kernel (cache load)")
wrap(R, "resolve_world", "load and check the world (its kernels included)")
for n in ("trace", "curves", "patterns"):
    wrap(figures, n, "the four figures")
wrap(knowledge, "save", "write knowledge.json")
wrap(R, "write_run_folder", "write the run folder (figures, knowledge, metrics)")
from wisardq.cli import main
t = time.perf_counter()
main(sys.argv[2:])
mark("the run command (world, cycles, run folder)", t)
mark("the whole process after interpreter start", t0)
with open(sys.argv[1], "w") as out:
    json.dump(T, out)
"""


def startup_parts(cmd_args: list[str], env: dict[str, str]) -> dict[str, float]:
    """Seconds of each part of one ``wisardq run`` process (run with a warm cache)."""
    with tempfile.TemporaryDirectory(prefix="wisardq-parts-") as tmp:
        parts = Path(tmp) / "parts.json"
        p = subprocess.run([sys.executable, "-c", STARTUP_PARTS_SCRIPT, str(parts), *cmd_args], env=env,
                           check=False, capture_output=True, text=True)  # fmt: skip
        if p.returncode != 0 or not parts.exists():
            raise ProcessFailed(f"start-up parts probe exited {p.returncode}: {p.stderr.strip()[-400:]}")
        out: dict[str, float] = json.loads(parts.read_text())
    return out


# The README's default run (`make run`): 500 cycles on env1 with the paper's simulation preset, four figures.
DEFAULT_RUN = ("run", "--world", "env1", "--preset", "paper-sim")


def program() -> list[str]:
    """The ``wisardq`` command as a user runs it: the console script beside this interpreter
    (as ``make run`` does), or ``python -m wisardq`` where there is none."""
    script = Path(sys.executable).with_name("wisardq")
    return [str(script)] if script.is_file() else [sys.executable, "-m", "wisardq"]


def run_process_time(repeats: int) -> tuple[Stat, Stat, dict[str, float]]:
    """Wall time of the README's default run (``wisardq run --world env1 --preset paper-sim``, 500
    cycles, four figures) as a process: with an empty numba cache, then with the cache it filled.

    Raises :class:`ProcessFailed` (with the process's stderr) if a run fails.
    """
    cold, warm = [], []
    with tempfile.TemporaryDirectory(prefix="wisardq-bench-") as tmp:

        def args(k: int | str) -> list[str]:
            return [*DEFAULT_RUN, "--out", str(Path(tmp) / f"run{k}"), "--overwrite"]

        def once(cache: Path, k: int) -> float:
            env = {**os.environ, "NUMBA_CACHE_DIR": str(cache)}
            cmd = [*program(), *args(k)]
            t0 = time.perf_counter()
            p = subprocess.run(cmd, env=env, check=False, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
            if p.returncode != 0:
                raise ProcessFailed(f"{shlex.join(cmd)} exited {p.returncode}: {p.stderr.strip()[-400:]}")
            return time.perf_counter() - t0

        parts: dict[str, float] = {}
        for r in range(repeats):
            cache = Path(tmp) / f"cache{r}"
            cold.append(once(cache, r))
            warm.append(once(cache, r))
            if r == repeats - 1:
                parts = startup_parts([*args("parts"), "--quiet"], {**os.environ, "NUMBA_CACHE_DIR": str(cache)})
            shutil.rmtree(cache, ignore_errors=True)
    return Stat(cold, "s"), Stat(warm, "s"), parts


# ----------------------------------------------------------------------------------------- peers

PEERS = {"ir-sim": ".venv-irsim", "irsim-x": ".venv-irsimx", "wisardpkg": ".venv-wisardpkg"}


def find_benchmarks_dir() -> Path | None:
    """The repository's ``benchmarks/`` (with ``peers/``): from the working directory or the source tree."""
    for base in (Path.cwd(), Path(__file__).resolve().parents[2]):
        if (base / "benchmarks" / "peers").is_dir():
            return base / "benchmarks"
    return None


def run_peer(bench_dir: Path, peer: str, args: list[str], timeout: float = 900.0,
             env_extra: dict[str, str] | None = None) -> dict[str, Any]:  # fmt: skip
    """Run a peer task script in the peer's venv; its one JSON line, or {"skipped": why}."""
    py = bench_dir / PEERS[peer] / "bin" / "python"
    if not py.exists():
        return {"skipped": f"no venv {py.parent.parent} (make it with: bash benchmarks/peers.sh)"}
    script = "wisardpkg_task.py" if peer == "wisardpkg" else "irsim_task.py"
    cmd = [str(py), str(bench_dir / "peers" / script), *args]
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")} | (env_extra or {})
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, env=env, timeout=timeout, check=False)
    except subprocess.TimeoutExpired:
        return {"skipped": f"timed out after {timeout:.0f} s: {' '.join(cmd)}"}
    lines = [ln for ln in p.stdout.splitlines() if ln.startswith("{")]
    if p.returncode != 0 or not lines:
        return {"skipped": f"failed (exit {p.returncode}): {p.stderr.strip()[-300:]}"}
    out: dict[str, Any] = json.loads(lines[-1])
    out["command"] = " ".join(cmd)
    return out


# --------------------------------------------------------------------------------------- machine


def machine() -> dict[str, Any]:
    import numba

    model = platform.processor()
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    layer: str
    try:
        layer = numba.threading_layer()
    except ValueError:
        layer = "not initialised"
    return {
        "cpu": model,
        "cores": os.cpu_count(),
        "python": platform.python_version(),
        "numba": numba.__version__,
        "numpy": np.__version__,
        "numba_threads": numba.get_num_threads(),
        "numba_threading_layer": layer,
        "platform": platform.platform(),
        "loadavg_1min": os.getloadavg()[0] if hasattr(os, "getloadavg") else None,
    }


# ------------------------------------------------------------------------------------------ main


@dataclass
class Budget:
    """How much work each figure gets; ``quick`` is for smoke tests."""

    repeats: int = 5
    single_cycles: int = 200_000
    batch: int = 256
    batch_cycles: int = 2_000
    big_batch: int = 1024
    segments_cycles: int = 100_000
    aw_patterns: int = 100_000
    start_repeats: int = 3
    peer_steps: int = 2000
    profile_cycles: int = 1000

    @classmethod
    def quick(cls) -> Budget:
        return cls(repeats=1, single_cycles=2_000, batch=4, batch_cycles=200, big_batch=8, segments_cycles=1_000,
                   aw_patterns=1_000, start_repeats=1, peer_steps=50, profile_cycles=50)  # fmt: skip


# The batch pairs: (figure key, ratio key, batch size, one thread each?)
def _batch_keys(b: Budget) -> list[tuple[str, str, int, bool]]:
    out = []
    for one_thread in (False, True):
        for size in (b.batch, b.big_batch):
            key = f"batch_{size}_robot_cycles_per_s" + ("_1thread" if one_thread else "")
            if size == b.batch and not one_thread:
                key = "batch_robot_cycles_per_s"
            out.append((key, f"batch{size}_vs_irsimx_batch{size}" + ("_1thread" if one_thread else ""), size,
                        one_thread))  # fmt: skip
    return out


def _batch_rate(world: World, size: int, cycles: int, threads: int) -> float:
    """One timed rollout of ``size`` fresh robots on ``threads`` numba threads: robot-cycles/s."""
    import numba

    before = numba.get_num_threads()
    numba.set_num_threads(threads)
    try:
        return rollout_rate(world, size, max(1, cycles), 1, record=False).values[0]
    finally:
        numba.set_num_threads(before)


Pairs = dict[str, list[float]]


def paired_batches(world: World, b: Budget, bench_dir: Path | None,
                   log: Callable[[str], None]) -> tuple[dict[str, Stat], dict[str, Any], Pairs]:  # fmt: skip
    """The batch figures, ours and irsim-x's in pairs: each repeat of ours runs right beside the
    same repeat of the peer (which of the two goes first alternates), so that a pair shares the
    machine's load of that minute, and a ratio is the median of the pairs' ratios.

    Both sides run two threads, then one thread each (numba's, irsim-x's ``OMP_NUM_THREADS=1``): on
    a shared machine, two threads that wait for a busy core lose far more than the work of one,
    so the one-thread pair is the steadier ratio. Without the peer (no ``bench_dir``, no venv, a
    failed run) ours are timed alone. Returns our figures, the peer's entries for ``res["peers"]``
    and the pairs' ratios by ratio key.
    """
    import numba

    threads = numba.get_num_threads()
    batch_steps = max(10, b.batch_cycles // 10)
    ours: dict[str, list[float]] = {}
    theirs: dict[str, list[dict[str, Any]]] = {}
    skipped: dict[str, Any] = {}
    for r in range(b.repeats):
        for key, rkey, size, one_thread in _batch_keys(b):
            n_threads = 1 if one_thread else threads
            for side in ("ours", "peer") if r % 2 == 0 else ("peer", "ours"):
                if side == "ours":
                    log(f"batch {size}, {n_threads} thread(s), repeat {r + 1}")
                    ours.setdefault(key, []).append(_batch_rate(world, size, b.batch_cycles * b.batch // size,
                                                                n_threads))  # fmt: skip
                elif bench_dir is not None and not skipped:
                    out = run_peer(bench_dir, "irsim-x", ["--steps", "10", "--repeats", "1", "--batch-sizes", str(size),
                                                          "--batch-steps", str(batch_steps), "--batch-repeats", "1"],
                                   env_extra={"OMP_NUM_THREADS": "1"} if one_thread else None)  # fmt: skip
                    if "skipped" in out:
                        skipped.update(out)
                    else:
                        theirs.setdefault(rkey, []).append(out)
    figures = {key: Stat(ours[key], "robot-cycles/s") for key, *_ in _batch_keys(b)}
    if skipped or not theirs:
        return figures, ({"irsim-x": {"batch_skipped": skipped["skipped"]}} if skipped else {}), {}
    entries: dict[str, Any] = {}
    pairs: dict[str, list[float]] = {}
    for key, rkey, size, one_thread in _batch_keys(b):
        runs = theirs[rkey]
        rates = [float(o["batch"][str(size)]["batch_robot_steps_per_s"]) for o in runs]
        no_lidar = [float(o["batch"][str(size)]["batch_robot_steps_per_s_no_lidar"]) for o in runs]
        name = "irsim-x-1thread" if one_thread else "irsim-x"
        entry = entries.setdefault(name, {"peer": runs[0]["peer"], "version": runs[0]["version"], "batch": {},
                                          "batch_steps": batch_steps, "omp_num_threads": runs[0]["omp_num_threads"],
                                          "command": runs[0]["command"], "paired": True})  # fmt: skip
        entry["batch"][str(size)] = {"batch_robot_steps_per_s": statistics.median(rates), "repeats": rates,
                                     "batch_robot_steps_per_s_no_lidar": statistics.median(no_lidar)}  # fmt: skip
        pairs[rkey] = [o / p for o, p in zip(ours[key], rates, strict=True)]
    return figures, entries, pairs


def run_all(budget: Budget, *, peers: bool = True, starts: bool = True,
            log: Callable[[str], None] = lambda s: None) -> dict[str, Any]:  # fmt: skip
    """Every figure (ours, then the peers'), as one JSON-able dict."""
    b = budget
    date = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%MZ")
    res: dict[str, Any] = {"date": date, "machine": machine(), "budget": b.__dict__, "figures": {}, "goals": GOALS,
                           "ratio_goals": RATIO_GOALS}  # fmt: skip
    fig = res["figures"]
    world = peer_world()
    log(f"single robot, recorded, {b.single_cycles} cycles x {b.repeats}")
    fig["single_cycles_per_s"] = rollout_rate(world, 1, b.single_cycles, b.repeats, record=True)
    log("single robot, unrecorded")
    fig["single_cycles_per_s_unrecorded"] = rollout_rate(world, 1, b.single_cycles, b.repeats, record=False)
    bench_dir = find_benchmarks_dir() if peers else None
    batch_figs, batch_peers, res["pairs"] = paired_batches(world, b, bench_dir, log)
    fig.update(batch_figs)
    big = poly_world(10_000)
    log(f"{big.segments.shape[0]} segments")
    fig["cycles_per_s_10000_segments"] = rollout_rate(big, 1, b.segments_cycles, b.repeats, record=True)
    log(f"per-stage profile, batch {b.batch}, one thread")
    from harness import stages as benchstages

    res["profile"] = benchstages.profile(world, make_arrays, b.batch, b.profile_cycles, repeats=min(b.repeats, 3))
    log("AutoWiSARD step")
    aw = autowisard_step(robot_patterns(world, b.aw_patterns), b.repeats)
    fig["autowisard_step_us"] = aw.pop("compiled")
    res["autowisard"] = aw
    if starts:
        log("wisardq run process: cold and warm numba cache")
        try:
            fig["cold_start_s"], fig["warm_start_s"], res["startup_parts"] = run_process_time(b.start_repeats)
        except ProcessFailed as e:
            res["start_error"] = str(e)
    res["machine"].update(machine())  # the threading layer is known once a parallel kernel ran
    res["segments_10000_world"] = int(big.segments.shape[0])
    res["machine"]["loadavg_1min_after_ours"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    res["peers"] = {}
    if peers and bench_dir is None:
        res["peers"] = {p: {"skipped": "benchmarks/peers not found (run from the repository)"} for p in PEERS}
    elif peers and bench_dir is not None:
        sim_args = ["--steps", str(b.peer_steps), "--repeats", str(max(1, min(b.repeats, 3)))]
        log("peer ir-sim")
        res["peers"]["ir-sim"] = run_peer(bench_dir, "ir-sim", [*sim_args, "--no-batch"])
        log("peer irsim-x, one robot")
        res["peers"]["irsim-x"] = run_peer(bench_dir, "irsim-x", [*sim_args, "--no-batch"])
        for name, entry in batch_peers.items():  # its batches ran in pairs with ours (paired_batches)
            res["peers"][name] = {**res["peers"]["irsim-x"], **entry} if name == "irsim-x" else entry
        log("peer wisardpkg")
        wp_args = ["--only", "cluswisard_online"] + (["--quick"] if b.repeats == 1 else [])
        res["peers"]["wisardpkg"] = run_peer(bench_dir, "wisardpkg", wp_args)
    res["machine"]["loadavg_1min_end"] = os.getloadavg()[0] if hasattr(os, "getloadavg") else None
    for k, v in list(fig.items()):
        fig[k] = v.to_dict()
    for k in GOALS:
        if k in fig:
            res[k] = fig[k]["median"]
    res["ratios"] = ratios(res)
    return res


def _peer_value(res: dict[str, Any], peer: str, *path: str) -> float | None:
    v: Any = res.get("peers", {}).get(peer, {})
    for p in path:
        if not isinstance(v, dict) or p not in v:
            return None
        v = v[p]
    return float(v) if isinstance(v, int | float) else None


def ratios(res: dict[str, Any]) -> dict[str, float]:
    """Ours over the peer's (throughput) or the peer's over ours (latency): > 1 means we are faster."""
    fig = res["figures"]
    b = res["budget"]
    out: dict[str, float] = {}

    paired = res.get("pairs", {})

    def put(name: str, ours: float | None, peer: float | None, invert: bool = False) -> None:
        if name in paired:  # the median of the pairs' ratios (paired_batches)
            out[name] = float(statistics.median(paired[name]))
        elif ours and peer:
            out[name] = peer / ours if invert else ours / peer

    single = fig["single_cycles_per_s"]["median"]
    put("single_vs_irsim", single, _peer_value(res, "ir-sim", "steps_per_s"))
    put("single_vs_irsimx", single, _peer_value(res, "irsim-x", "steps_per_s"))
    batch = fig["batch_robot_cycles_per_s"]["median"]
    put(f"batch{b['batch']}_vs_irsimx_batch{b['batch']}", batch,
        _peer_value(res, "irsim-x", "batch", str(b["batch"]), "batch_robot_steps_per_s"))  # fmt: skip
    for size in (b["batch"], b["big_batch"]):
        one = fig.get(f"batch_{size}_robot_cycles_per_s_1thread")
        if one:
            put(f"batch{size}_vs_irsimx_batch{size}_1thread", one["median"],
                _peer_value(res, "irsim-x-1thread", "batch", str(size), "batch_robot_steps_per_s"))  # fmt: skip
    bigk = f"batch_{b['big_batch']}_robot_cycles_per_s"
    put(f"batch{b['big_batch']}_vs_irsimx_batch{b['big_batch']}", fig[bigk]["median"],
        _peer_value(res, "irsim-x", "batch", str(b["big_batch"]), "batch_robot_steps_per_s"))  # fmt: skip
    put(
        "autowisard_step_vs_cluswisard_step",
        fig["autowisard_step_us"]["median"],
        _peer_value(res, "wisardpkg", "cluswisard_online", "step_us_median"),
        invert=True,
    )
    put(
        "autowisard_step_vs_cluswisard_train_one",
        fig["autowisard_step_us"]["median"],
        _peer_value(res, "wisardpkg", "cluswisard_online", "train_one_us_median"),
        invert=True,
    )
    return out
