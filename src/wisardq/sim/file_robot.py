"""FileRobot: a robot file's body on the general sensor model (issue 27; docs/robots.md).

The paper's two robots (Table 1 and Table 4 encodings) run on :class:`~wisardq.sim.robot.SimRobot`'s own
kernels. Every other robot file runs here: its sensors are read, made noisy and encoded into its
pattern by one compiled kernel (:func:`sense_encode_kernel`), whose arrays come from the file, so no
per-robot Python runs per reading. Moves are :func:`~wisardq.sim.robot.move_kernel`'s, as the paper's.

Per sensor (robot_file's docstring has the rules): ``sonar`` casts one ray (``beam_deg`` 0) or reads the
nearest echo in its cone; ``ultrasonic`` the nearest of three rays at -beam/2, 0, +beam/2 (the EV3's);
``touch`` is pressed when an obstacle is within ``range_m`` ahead, along the heading, of a point of its
arc, sampled every 5°. Ranges are from the body surface, clipped to [0, range_m].

Noise draws from its own generator (stream ``NOISE_STREAM`` of the run's seed), in a fixed order:
per sensor, a stale draw (if ``stale`` > 0), a dropout draw (if ``dropout`` > 0), then two draws for a
Box-Muller normal (a range sensor, if ``sigma_m`` or ``sigma_rel`` > 0). The same seed gives the same
readings bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from numba import njit

from wisardq.rng import SplitMix64, next_float, state_from_hex, state_to_hex
from wisardq.robot import FORWARD, SPIN_LEFT, SPIN_RIGHT, Outcome, PatternReading
from wisardq.sim.cone import cast_cones
from wisardq.sim.geometry import cast_ray
from wisardq.sim.grid import GridIndex
from wisardq.sim.robot import NO_FAN, move_kernel
from wisardq.sim.robot_file import TOUCH_SAMPLE_DEG, RobotDef
from wisardq.sim.world import World, load_world, start_pose

KIND = "file"  # the body kind of every robot file that is not a paper robot
SONAR, ULTRASONIC, TOUCH = 0, 1, 2
SENSOR_CODES = {"sonar": SONAR, "ultrasonic": ULTRASONIC, "touch": TOUCH}
DEG = math.pi / 180.0


@dataclass(frozen=True)
class SensorArrays:
    """A robot file's sensors and encoding as the kernel's arrays."""

    kinds: np.ndarray  # (S,) int64: SONAR, ULTRASONIC, TOUCH
    angles_deg: np.ndarray  # (S,)
    ranges_m: np.ndarray  # (S,) a range, or a bumper's reach
    beams_deg: np.ndarray  # (S,)
    bit_sensor: np.ndarray  # (B,) int64: the sensor each pattern bit reads
    bit_cut: np.ndarray  # (B,) the cut it compares with
    noise: np.ndarray  # (4,) sigma_m, sigma_rel, dropout, stale
    at_most: bool  # the threshold encoding: a bit is 1 when the range is at most its cut

    @classmethod
    def of(cls, robot: RobotDef) -> SensorArrays:
        s = robot.sensors
        bit_sensor = np.array([i for i, x in enumerate(s) for _ in x.cuts_m], dtype=np.int64)
        bit_cut = np.array([c for x in s for c in x.cuts_m], dtype=np.float64)
        n = robot.noise
        return cls(np.array([SENSOR_CODES[x.kind] for x in s], dtype=np.int64),
                   np.array([x.angle_deg for x in s]), np.array([x.range_m for x in s]),
                   np.array([x.beam_deg for x in s]), bit_sensor, bit_cut,
                   np.array([n.sigma_m, n.sigma_rel, n.dropout, n.stale]),
                   robot.encoding == "threshold")  # fmt: skip


@njit(cache=True)
def _touch(index: GridIndex, pose: np.ndarray, radius_m: float, angle_deg: float, reach_m: float,
           beam_deg: float) -> float:  # fmt: skip
    """1.0 when an obstacle lies within ``reach_m`` ahead of a point of the bumper's arc (as the EV3's)."""
    samples = int(beam_deg / TOUCH_SAMPLE_DEG + 1e-9) + 1
    first = angle_deg - 0.5 * beam_deg
    for k in range(samples):
        a = (pose[2] + first + TOUCH_SAMPLE_DEG * k) * DEG
        px = pose[0] + radius_m * math.cos(a)
        py = pose[1] + radius_m * math.sin(a)
        if cast_ray(index, px, py, pose[2] * DEG, reach_m) < reach_m:
            return 1.0
    return 0.0


@njit(cache=True)
def _range(index: GridIndex, pose: np.ndarray, radius_m: float, kind: int, angle_deg: float, range_m: float,
           beam_deg: float, edges: np.ndarray, one: np.ndarray) -> float:  # fmt: skip
    """A sonar's or an ultrasonic's range from the body surface, in [0, range_m]."""
    reach = range_m + radius_m
    a = pose[2] + angle_deg
    if kind == ULTRASONIC:
        best = range_m
        for off in (-0.5 * beam_deg, 0.0, 0.5 * beam_deg):
            t = cast_ray(index, pose[0], pose[1], (a + off) * DEG, reach)
            best = min(best, max(t - radius_m, 0.0))
        return best
    if beam_deg > 0.0:
        half = 0.5 * beam_deg
        edges[0, 0] = math.cos((a - half) * DEG)
        edges[0, 1] = math.sin((a - half) * DEG)
        edges[0, 2] = math.cos((a + half) * DEG)
        edges[0, 3] = math.sin((a + half) * DEG)
        cast_cones(index, pose[0], pose[1], edges, reach, one)
        t = one[0]
    else:
        t = cast_ray(index, pose[0], pose[1], a * DEG, reach)
    return min(max(t - radius_m, 0.0), range_m)


@njit(cache=True)
def sense_encode_kernel(
    index: GridIndex, pose: np.ndarray, radius_m: float, kinds: np.ndarray, angles_deg: np.ndarray,
    ranges_m: np.ndarray, beams_deg: np.ndarray, bit_sensor: np.ndarray, bit_cut: np.ndarray, noise: np.ndarray,
    at_most: bool, noise_state: np.ndarray, last: np.ndarray, values: np.ndarray, bits: np.ndarray,
) -> None:  # fmt: skip
    """Read every sensor into ``values``, with noise, and encode them into ``bits`` (uint8).

    ``last`` holds the previous reading (NaN before the first), which a stale sensor repeats.
    """
    sigma_m, sigma_rel, dropout, stale = noise[0], noise[1], noise[2], noise[3]
    edges = np.empty((1, 4))
    one = np.empty(1)
    for i in range(kinds.shape[0]):
        if kinds[i] == TOUCH:
            v = _touch(index, pose, radius_m, angles_deg[i], ranges_m[i], beams_deg[i])
        else:
            v = _range(index, pose, radius_m, kinds[i], angles_deg[i], ranges_m[i], beams_deg[i], edges, one)
        if stale > 0.0 and next_float(noise_state) < stale and not math.isnan(last[i]):
            v = last[i]  # the sensor repeats what it read before
        elif dropout > 0.0 and next_float(noise_state) < dropout:
            v = 0.0 if kinds[i] == TOUCH else ranges_m[i]  # it hears nothing
        elif kinds[i] != TOUCH and (sigma_m > 0.0 or sigma_rel > 0.0):
            u1 = 1.0 - next_float(noise_state)  # in (0, 1]: the logarithm is finite
            u2 = next_float(noise_state)
            z = math.sqrt(-2.0 * math.log(u1)) * math.cos(2.0 * math.pi * u2)  # Box-Muller
            v = min(max(v + (sigma_m + sigma_rel * v) * z, 0.0), ranges_m[i])
        values[i] = v
        last[i] = v
    for k in range(bit_sensor.shape[0]):
        i = bit_sensor[k]
        v = values[i]
        if kinds[i] == TOUCH:
            on = v > 0.5
        elif at_most:
            on = v <= bit_cut[k]
        else:
            on = v > bit_cut[k]  # thermometer: bit k is set while the range exceeds cut k
        bits[k] = 1 if on else 0


@njit(cache=True)
def bumper_pressed(index: GridIndex, pose: np.ndarray, radius_m: float, kinds: np.ndarray, angles_deg: np.ndarray,
                   ranges_m: np.ndarray, beams_deg: np.ndarray) -> bool:  # fmt: skip
    """Whether any touch sensor is pressed, without noise (the ``hit: bumper`` rule)."""
    for i in range(kinds.shape[0]):
        if kinds[i] == TOUCH and _touch(index, pose, radius_m, angles_deg[i], ranges_m[i], beams_deg[i]) > 0.5:
            return True
    return False


class FileRobot:
    """A simulated robot built from a robot file: ``sense()``, ``act(action)``, ``pose`` (the Robot protocol).

    :param world: a :class:`World`, or a built-in world name / YAML path.
    :param robot: the validated robot file (:func:`~wisardq.sim.robot_file.load_robot`).
    :param pose: start (x, y, heading_deg); default the world's start, else a free pose from ``seed``.
    :param seed: seed of the start pose's generator (as :class:`~wisardq.sim.robot.SimRobot`).
    :param noise_seed: seed of the sensor noise's generator.
    """

    kind = KIND

    def __init__(self, world: World | str | Path, robot: RobotDef, *, pose: tuple[float, float, float] | None = None,
                 seed: int = 0, noise_seed: int = 0) -> None:  # fmt: skip
        self.world = world if isinstance(world, World) else load_world(world)
        self.definition = robot
        self.name = robot.name
        self.step_m, self.spin_deg, self.radius_m = robot.step_m, robot.spin_deg, robot.radius_m
        ranges = [s.range_m for s in robot.sensors if s.kind != "touch"]
        self.max_range_m = max(ranges, default=0.0)  # metrics.json's sim section: the longest range
        self.beam_deg = max((s.beam_deg for s in robot.sensors if s.kind != "touch"), default=0.0)
        self.touch_reach_m = max((s.range_m for s in robot.sensors if s.kind == "touch"), default=0.0)
        self.arrays = SensorArrays.of(robot)
        self.rng = SplitMix64(seed)
        self.noise_rng = SplitMix64(noise_seed)
        self._pose = np.zeros(3, dtype=np.float64)
        self.last_reading = np.full(len(robot.sensors), np.nan)  # what a stale sensor repeats (NaN: none yet)
        self._values = np.zeros(len(robot.sensors))
        self._bits = np.zeros(robot.pattern_bits, dtype=np.uint8)
        self.reset(pose)

    def reset(self, pose: tuple[float, float, float] | None = None) -> tuple[float, float, float]:
        """Place the robot at ``pose``, else the world's start, else a fresh random free pose."""
        self._pose[:] = start_pose(self.world, self.radius_m, pose, self.rng)
        return self.pose

    @property
    def pose(self) -> tuple[float, float, float]:
        return float(self._pose[0]), float(self._pose[1]), float(self._pose[2])

    @property
    def pose_array(self) -> np.ndarray:
        return self._pose

    def sense(self) -> PatternReading:
        a = self.arrays
        sense_encode_kernel(self.world.index, self._pose, self.radius_m, a.kinds, a.angles_deg, a.ranges_m,
                            a.beams_deg, a.bit_sensor, a.bit_cut, a.noise, a.at_most, self.noise_rng.state,
                            self.last_reading, self._values, self._bits)  # fmt: skip
        return PatternReading(self._values.copy(), self._bits.copy())

    def sensor_state(self) -> dict[str, object]:
        """What the sensors remember between readings (a checkpoint's): the noise generator and the last reading."""
        return {"noise_rng": state_to_hex(self.noise_rng.get_state()),
                "last": [None if math.isnan(v) else float(v) for v in self.last_reading]}  # fmt: skip

    def load_sensor_state(self, state: dict[str, object], source: str) -> None:
        """Restore :meth:`sensor_state`; ValueError naming ``source`` and the key for anything else."""
        last, n = state.get("last"), self.last_reading.size
        if set(state) != {"noise_rng", "last"} or not isinstance(last, list) or len(last) != n:
            raise ValueError(f"{source}: expected {{noise_rng, last}} with one value per sensor ({n})")
        if not all(v is None or (isinstance(v, float) and math.isfinite(v)) for v in last):
            raise ValueError(f"{source}.last: expected finite numbers or null")
        rng = state["noise_rng"]
        if not isinstance(rng, str):
            raise ValueError(f"{source}.noise_rng: expected \"0x\" and 16 hex digits")
        self.noise_rng.state[0] = np.uint64(state_from_hex(rng))
        self.last_reading[:] = [math.nan if v is None else v for v in last]

    def ray_segments(self) -> np.ndarray:
        """(K, 4) x0, y0, x1, y1 of each range sensor's centre ray, from the body surface to what it hits (drawing)."""
        x, y, heading = self.pose
        rays = [s for s in self.definition.sensors if s.kind != "touch"]
        out = np.zeros((len(rays), 4))
        for k, s in enumerate(rays):
            a = (heading + s.angle_deg) * DEG
            t = cast_ray(self.world.index, x, y, a, s.range_m + self.radius_m)
            c, si = math.cos(a), math.sin(a)
            r0 = min(self.radius_m, t)
            out[k] = (x + r0 * c, y + r0 * si, x + t * c, y + t * si)
        return out

    def act(self, action: int) -> Outcome:
        if isinstance(action, bool) or not isinstance(action, int | np.integer) or int(action) not in (0, 1, 2):
            raise ValueError(f"action must be 0 (forward), 1 (spin left) or 2 (spin right), got {action!r}")
        act = int(action)
        blocked = bool(move_kernel(self.world.index, self._pose, act, self.step_m, self.spin_deg, self.radius_m,
                                   NO_FAN))  # fmt: skip
        hit = blocked
        if act == FORWARD and not blocked and self.definition.hit == "bumper":
            a = self.arrays
            hit = bool(bumper_pressed(self.world.index, self._pose, self.radius_m, a.kinds, a.angles_deg, a.ranges_m,
                                      a.beams_deg))  # fmt: skip
        moved = self.step_m if act == FORWARD and not blocked else 0.0
        turned = self.spin_deg if act == SPIN_LEFT else -self.spin_deg if act == SPIN_RIGHT else 0.0
        return Outcome(hit=hit, moved_m=moved, turned_deg=turned)
