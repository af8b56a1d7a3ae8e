"""Peer task for IR-SIM 2.12 and irsim-x 1.1.4: one diff-drive robot with a
13-beam 2D lidar in a 10 x 10 m world (4 walls, 10 obstacles), headless,
stepped N times with a fixed velocity command.

Run inside the IR-SIM or the irsim-x venv (both install a package named
``irsim``; which one is loaded is read from the installed distributions):

    benchmarks/.venv-irsim/bin/python  benchmarks/peers/irsim_task.py --steps 2000
    benchmarks/.venv-irsimx/bin/python benchmarks/peers/irsim_task.py --steps 2000

Prints one JSON line: peer, version, steps, steps_per_s (median of --repeats
runs; one step = env.step(action) + reading the lidar scan), and for irsim-x
batch_robot_steps_per_s (BatchEnvBase: batch.step + batch lidar raycast).
"""

from __future__ import annotations

import argparse
import contextlib
import importlib.metadata as md
import inspect
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path

# Headless: no GUI backend is ever chosen (set before matplotlib is imported
# by irsim), and the envs are created with the packages' own no-display flags.
os.environ.setdefault("MPLBACKEND", "Agg")

import numpy as np

HERE = Path(__file__).resolve().parent
WORLD = HERE / "irsim_world.yaml"
ACTION = [0.5, 0.5]  # [linear m/s, angular rad/s]: 1 m circle around (5, 6)


def which_peer() -> tuple[str, str]:
    for dist, name in (("irsim-x", "irsim-x"), ("ir-sim", "ir-sim")):
        try:
            return name, md.version(dist)
        except md.PackageNotFoundError:
            continue
    raise SystemExit("neither ir-sim nor irsim-x is installed in this interpreter")


def make_env(irsim):
    """Create a headless env with whatever no-display flags this version has."""
    params = inspect.signature(irsim.env.EnvBase.__init__).parameters
    kwargs = {"display": False, "log_level": "ERROR"}
    if "headless" in params:  # ir-sim >= 2.12: no figure, window, or input devices
        kwargs["headless"] = True
    if "disable_all_plot" in params:
        kwargs["disable_all_plot"] = True
    if "seed" in params:
        kwargs["seed"] = 0
    return irsim.make(str(WORLD), **kwargs), kwargs


def run_single(irsim, steps: int) -> tuple[float, dict, list[float]]:
    env, kwargs = make_env(irsim)
    action = np.array(ACTION, dtype=float).reshape(2, 1)
    # warm-up (first-call caches, C++ world build)
    for _ in range(20):
        env.step(action)
        env.get_lidar_scan()
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(action)
        scan = env.get_lidar_scan()
    dt = time.perf_counter() - t0
    ranges = [round(float(r), 3) for r in np.asarray(scan["ranges"]).ravel()]
    assert len(ranges) == 13, len(ranges)
    # the command keeps the robot on a free 1 m circle around (5, 6)
    x, y = np.asarray(env.get_robot_state()).ravel()[:2]
    assert abs(np.hypot(x - 5, y - 6) - 1.0) < 0.05, (x, y)
    assert not env.robot.collision, "robot collided: task world is wrong"
    with contextlib.suppress(Exception):
        env.end(0)
    return steps / dt, kwargs, ranges


def batch_world(irsim, batch_size: int):
    """irsim-x BatchEnvBase from the same YAML; it reads only the robot and lidar
    from YAML, so the walls and obstacles are added through add_obstacle."""
    import yaml

    env = irsim.make(str(WORLD), batch_size=batch_size, share_obstacles=True)
    cfg = yaml.safe_load(WORLD.read_text())
    for ob in cfg["obstacle"]:
        shape = ob["shape"]
        x, y, _ = ob.get("state", [0, 0, 0])
        if shape["name"] == "linestring":
            env.add_obstacle(
                {"type": "linestring", "x": 0, "y": 0,
                 "vertices": [[float(a), float(b)] for a, b in shape["vertices"]]}
            )
        elif shape["name"] == "circle":
            env.add_obstacle(
                {"type": "circle", "x": float(x), "y": float(y),
                 "radius": float(shape["radius"])}
            )
        elif shape["name"] == "rectangle":
            hl, hw = shape["length"] / 2, shape["width"] / 2
            env.add_obstacle(
                {"type": "polygon", "x": 0, "y": 0,
                 "vertices": [[x - hl, y - hw], [x + hl, y - hw],
                              [x + hl, y + hw], [x - hl, y + hw]]}
            )
        else:
            raise ValueError(shape["name"])
    return env


def check_batch(env, n_steps: int, scan=None) -> None:
    """Every robot got the same start and command, so every robot must end in
    the same pose, on the 1 m circle, with heading w*dt*n_steps, and (if given)
    the same scan. Catches the AVX-512 build of irsim-x 1.1.4, whose batch
    kernels step by 16 lanes but compute 8, leaving half the robots unmoved."""
    pose = env.get_robot_state()[:, :, 0].astype(np.float64)
    spread = np.ptp(pose, axis=0)
    heading = ACTION[1] * 0.1 * n_steps
    dtheta = np.angle(np.exp(1j * (pose[:, 2] - heading)))
    r = np.hypot(pose[:, 0] - 5, pose[:, 1] - 6)
    ok = (spread.max() < 1e-3 and np.abs(dtheta).max() < 1e-2
          and np.abs(r - 1.0).max() < 0.05)
    if scan is not None:
        ok = ok and float(np.ptp(scan, axis=0).max()) < 1e-3
    if not ok:
        raise AssertionError(
            f"irsim-x batch result is wrong: pose spread {spread}, "
            f"heading error {np.abs(dtheta).max():.3f} rad "
            "(an AVX-512 build? see docs/peers.md; rebuild with bash benchmarks/peers.sh irsimx)"
        )


def run_batch(irsim, batch_size: int, steps: int, lidar: bool = True) -> float:
    env = batch_world(irsim, batch_size)
    # action layout: (batch, 3) = [v, 0, w] per robot: BatchCppSim steps with
    # action_dim 3 as [vx, vy, omega], and diff kinematics reads vx and omega.
    action = np.zeros((batch_size, 3), dtype=np.float32)
    action[:, 0], action[:, 2] = ACTION
    for _ in range(5):
        env.step(action)
        if lidar:
            env.get_lidar_scan()
    t0 = time.perf_counter()
    for _ in range(steps):
        env.step(action)
        if lidar:
            scan = env.get_lidar_scan()
    dt = time.perf_counter() - t0
    if lidar:
        assert scan.shape == (batch_size, 13), scan.shape
    check_batch(env, 5 + steps, scan if lidar else None)
    env.close()
    return batch_size * steps / dt


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--batch-sizes", default="256,1024")
    ap.add_argument("--batch-steps", type=int, default=200)
    ap.add_argument("--batch-repeats", type=int, default=5,
                    help="batch timings are short and OpenMP-noisy: median of 5 by default")
    ap.add_argument("--no-batch", action="store_true")
    ap.add_argument("--check", action="store_true",
                    help="quick correctness check only (used by benchmarks/peers.sh)")
    args = ap.parse_args()

    peer, version = which_peer()
    # irsim's env_base tries TkAgg/Qt5Agg at import and print()s each failure to
    # stdout before falling back to Agg; keep stdout for the JSON line only.
    with contextlib.redirect_stdout(sys.stderr):
        import irsim

    if args.check:
        run_single(irsim, 50)
        if getattr(irsim, "_HAS_BATCH", False):
            for bs in (16, 17, 64):
                run_batch(irsim, bs, 10)
        print(json.dumps({"peer": peer, "version": version, "check": "ok"}))
        return

    rates, ranges = [], None
    for _ in range(args.repeats):
        r, kwargs, ranges = run_single(irsim, args.steps)
        rates.append(r)
    out = {
        "peer": peer,
        "version": version,
        "steps": args.steps,
        "steps_per_s": round(statistics.median(rates), 1),
        "repeats": [round(r, 1) for r in rates],
        "env_kwargs": kwargs,
        "last_scan_ranges": ranges,
        "python": platform.python_version(),
    }

    has_batch = getattr(irsim, "_HAS_BATCH", False)
    if has_batch and not args.no_batch:
        batch = {}
        for bs in [int(s) for s in args.batch_sizes.split(",") if s]:
            with_lidar = [run_batch(irsim, bs, args.batch_steps)
                          for _ in range(args.batch_repeats)]
            no_lidar = [run_batch(irsim, bs, args.batch_steps, lidar=False)
                        for _ in range(args.batch_repeats)]
            batch[str(bs)] = {
                "batch_robot_steps_per_s": round(statistics.median(with_lidar), 1),
                "batch_robot_steps_per_s_no_lidar": round(statistics.median(no_lidar), 1),
                "repeats": [round(r, 1) for r in with_lidar],
            }
        largest = max(batch, key=int)
        out["batch_robot_steps_per_s"] = batch[largest]["batch_robot_steps_per_s"]
        out["batch_size"] = int(largest)
        out["batch_steps"] = args.batch_steps
        out["batch"] = batch
        out["omp_num_threads"] = os.environ.get("OMP_NUM_THREADS", "unset")
    elif peer == "irsim-x":
        out["batch_robot_steps_per_s"] = None
        out["batch_note"] = "irsim._HAS_BATCH is False (no BatchSimWorld in the C++ core)"

    sys.stdout.flush()
    print(json.dumps(out))


if __name__ == "__main__":
    main()
