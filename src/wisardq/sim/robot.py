"""SimRobot: a round robot in a :class:`~wisardq.sim.world.World`, implementing the Robot protocol.

The per-cycle rules are compiled kernels over a pose array ``[x, y, heading_deg]`` (float64), so
that the fused rollout (``loop/rollout.py``) runs exactly the same code (DESIGN §3):

- :func:`move_kernel` - forward moves ``step_m`` along the heading; if the disc then overlaps an
  obstacle the move is undone and it is a hit (DESIGN §6, as in the paper's simulator). Spin left
  adds ``spin_deg`` (counter-clockwise), spin right subtracts it; headings are normalised to
  [0, 360) by :func:`~wisardq.sim.geometry.normalize_deg`.
- :func:`sonar13_kernel` - paper §IV, Figure 8: 13 rays over ±90°, 15° apart; ``S_k`` points at
  ``heading + 90 - 15 k`` (S0 left, S6 ahead, S12 right). A range is measured from the body
  surface: the centre-to-obstacle distance minus the radius, clipped to [0, max_range_m].
- :func:`ev3_sense_kernel` - paper §V: the ultrasonic sensor looks ahead with a narrow cone, three
  rays at heading -10°, 0°, +10°, and reports the nearest, from the body surface, in cm;
  :data:`~wisardq.robot.NO_ECHO_CM` (255) when nothing is within 2.55 m. The touch bumpers are the
  body arcs heading +5°..+60° (left) and -5°..-60° (right), sampled every 5°; a bumper is pressed
  when an obstacle lies less than ``touch_reach_m`` straight ahead (along the heading) of a sample
  point - pushed by what is in front of it, not by a wall alongside.

Angles in radians are ``(heading_deg + offset_deg) * (pi / 180)``; a forward move adds
``step_m * cos(a)``, ``step_m * sin(a)``. Defaults live in :mod:`wisardq.sim.params`.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from numba import njit

from wisardq.rng import SplitMix64
from wisardq.robot import FORWARD, NO_ECHO_CM, SPIN_LEFT, SPIN_RIGHT, EV3Reading, Outcome, SonarReading
from wisardq.sim.cone import cast_cones, cast_cones_brute
from wisardq.sim.geometry import (
    FAN_BRUTE_MAX_ITEMS,
    cast_fan_brute,
    cast_ray,
    disc_collides,
    fan_front,
    normalize_deg,
    segments_sides_exact,
    sides_exact,
)
from wisardq.sim.grid import GridIndex
from wisardq.sim.params import (
    EV3_RADIUS_M,
    EV3_SPIN_DEG,
    EV3_STEP_M,
    EV3_TOUCH_REACH_M,
    EV3_US_MAX_RANGE_M,
    SONAR13_BEAM_DEG,
    SONAR13_MAX_RANGE_M,
    SONAR13_RADIUS_M,
    SONAR13_SPIN_DEG,
    SONAR13_STEP_M,
)
from wisardq.sim.world import World, load_world, start_pose

__all__ = [
    "EV3_RADIUS_M",
    "EV3_SPIN_DEG",
    "EV3_STEP_M",
    "EV3_TOUCH_REACH_M",
    "EV3_US_MAX_RANGE_M",
    "KINDS",
    "SONAR13_BEAM_DEG",
    "SONAR13_MAX_RANGE_M",
    "SONAR13_RADIUS_M",
    "SONAR13_SPIN_DEG",
    "SONAR13_STEP_M",
    "SimRobot",
    "ev3_sense_kernel",
    "move_kernel",
    "sonar13_kernel",
]

KINDS = ("sonar13", "ev3")
DEG = math.pi / 180.0

# Sensor layout (constants of this file, so numba's cache sees any change to them).
SONAR13_COUNT = 13
SONAR13_FIRST_DEG = 90.0  # S0, to the left
SONAR13_SPACING_DEG = 15.0  # S_k at FIRST - k * SPACING
SONAR13_AHEAD = 6  # S6 points along the heading (FIRST - 6 * SPACING = 0)
EV3_US_OFFSETS_DEG = (-10.0, 0.0, 10.0)
EV3_BUMPER_FROM_DEG = 5.0
EV3_BUMPER_TO_DEG = 60.0
EV3_BUMPER_SAMPLE_DEG = 5.0
EV3_BUMPER_SAMPLES = 12  # 5°, 10°, ..., 60°
MAX_BEAM_DEG = 90.0  # the cone kernels need cones narrower than 180°; wider beams see behind the robot


def sonar13_offsets_deg() -> np.ndarray:
    """The 13 ray directions relative to the heading: +90, +75, ..., -90."""
    return SONAR13_FIRST_DEG - SONAR13_SPACING_DEG * np.arange(SONAR13_COUNT, dtype=np.float64)


@njit(cache=True, inline="always")
def move_kernel(
    index: GridIndex,
    pose: np.ndarray,
    action: int,
    step_m: float,
    spin_deg: float,
    radius_m: float,
    fan: np.ndarray,
) -> bool:
    """Apply ``action`` to ``pose`` in place; True when a forward move was blocked (and undone).

    ``fan`` is the sonars' direction cache (:func:`new_fan`; :data:`NO_FAN` when there is none):
    S6 looks straight ahead, so a forward move after a reading takes its direction from there.
    """
    if action == FORWARD:
        if fan[0] == pose[2]:  # cos/sin of (heading + 0) * DEG: the same values (the y step of a -0 sine is 0)
            dx = fan[1 + SONAR13_AHEAD]
            dy = fan[1 + SONAR13_COUNT + SONAR13_AHEAD]
        else:
            a = pose[2] * DEG
            dx = math.cos(a)
            dy = math.sin(a)
        x = pose[0] + step_m * dx
        y = pose[1] + step_m * dy
        if disc_collides(index, x, y, radius_m):
            return True  # the pose is left as it was: the move is undone
        pose[0] = x
        pose[1] = y
    elif action == SPIN_LEFT:
        pose[2] = normalize_deg(pose[2] + spin_deg)
    elif action == SPIN_RIGHT:
        pose[2] = normalize_deg(pose[2] - spin_deg)
    return False


@njit(cache=True, inline="always")
def sonar13_kernel(
    index: GridIndex,
    pose: np.ndarray,
    radius_m: float,
    max_range_m: float,
    beam_deg: float,
    out13: np.ndarray,
) -> None:
    """Write the 13 sonar ranges (metres from the body surface) into ``out13``.

    ``beam_deg`` = 0 is the paper's model: one exact ray per sonar. ``beam_deg`` = w > 0 models a
    sonar's beam: each sonar reads the nearest obstacle point inside a cone of width w around its
    direction (:mod:`wisardq.sim.cone`), as a real transducer reports its first echo. At w = 15
    (the sonars' spacing) the 13 cones tile ±97.5° with no gap, so nothing a forward move can hit
    is invisible (issue 13: a thin wall's tip between two exact rays read "free").

    Small worlds test every item against all rays (or cones) at once; large ones walk the grid.
    Both give the same ranges to the last bit (tests/sim/test_grid.py, tests/sim/test_cone.py).
    """
    sonar13_sense(index, pose, radius_m, max_range_m, beam_deg, one_cast_fan(), out13)


@njit(cache=True, inline="always")
def sonar13_sense(
    index: GridIndex, pose: np.ndarray, radius_m: float, max_range_m: float, beam_deg: float, fan: np.ndarray,
    out13: np.ndarray,
) -> None:  # fmt: skip
    """:func:`sonar13_kernel` with the caller's direction cache and scratch (:func:`new_fan`): allocates nothing."""
    if beam_deg > 0.0:
        sonar13_cones(index, pose, radius_m, max_range_m, beam_deg, cone_edges(fan), out13)
    elif index.segments.shape[0] + index.circles.shape[0] <= FAN_BRUTE_MAX_ITEMS:
        sonar13_rays_fan(index.segments, index.circles, pose, radius_m, max_range_m, fan, out13)
    else:
        sonar13_rays_grid(index, pose, radius_m, max_range_m, out13)


# The three sensor models of sonar13_kernel, each on its own so that a fused rollout compiles only
# the one its robots use (loop/rollout.py, SENSE_*; issue 17: a cold start compiles what it runs).


@njit(cache=True, inline="always")
def sonar13_cones(
    index: GridIndex,
    pose: np.ndarray,
    radius_m: float,
    max_range_m: float,
    beam_deg: float,
    edges: np.ndarray,
    out13: np.ndarray,
) -> None:
    """Beam sonars (``beam_deg`` > 0): the nearest obstacle point inside each sonar's cone.

    ``edges`` (13, 4) is scratch for the cones' edge directions (:func:`cone_edges` of a fan), so
    sensing allocates nothing.
    """
    reach = max_range_m + radius_m
    half = 0.5 * beam_deg
    for k in range(SONAR13_COUNT):
        a = pose[2] + (SONAR13_FIRST_DEG - SONAR13_SPACING_DEG * k)
        edges[k, 0] = math.cos((a - half) * DEG)
        edges[k, 1] = math.sin((a - half) * DEG)
        edges[k, 2] = math.cos((a + half) * DEG)
        edges[k, 3] = math.sin((a + half) * DEG)
    if index.segments.shape[0] + index.circles.shape[0] <= FAN_BRUTE_MAX_ITEMS:
        cast_cones_brute(index.segments, index.circles, pose[0], pose[1], edges, reach, out13)
    else:
        cast_cones(index, pose[0], pose[1], edges, reach, out13)
    for k in range(SONAR13_COUNT):
        out13[k] = min(max(out13[k] - radius_m, 0.0), max_range_m)


# The 13 sonar directions of a heading, cached with the heading they belong to: a forward move
# keeps the heading, so the fused rollout computes the 26 sines and cosines only after a spin
# (issue 17: they were a sixth of a batch cycle). Layout of the current entry: [heading_deg,
# cos x 13, sin x 13, the fan's front (geometry.fan_front: hx, hy, 1.0 / 0.0), directions
# sides-exact, world sides-exact] (the last two 1.0 / 0.0: geometry.sides_exact; the world's is
# NaN until the first cast has checked it).
FAN_FRONT = 1 + 2 * SONAR13_COUNT
FAN_DIRS_EXACT = FAN_FRONT + 3
FAN_WORLD_EXACT = FAN_DIRS_EXACT + 1
FAN_SIZE = FAN_WORLD_EXACT + 1
NO_FAN = np.full(FAN_SIZE, math.nan)  # for a move with no sonar reading to take its direction from (only read)
# A spin turns the robot to a heading it has mostly held before: headings are start + k spin
# (mod 360), 12 of them at the paper's 30°. After the current entry the cache keeps FAN_SLOTS
# more, one per 360 / FAN_SLOTS degree sector, so a spin back to a held heading copies its
# directions instead of computing them (issue 17: the sines and cosines after a spin were a
# fifth of the rays). Spins of at least 22.5° never share a sector; smaller ones only recompute
# more often. A slot holds an entry only with its heading, so the values are always those the
# heading gives.
FAN_SLOTS = 16
FAN_SLOT_DEG = 360.0 / FAN_SLOTS
# Last, scratch for the beam cones' edges (cone_edges), so that the sensing kernels allocate
# nothing and can run without numba's reference counting (rollout.body_cycle).
FAN_EDGES = FAN_SIZE * (1 + FAN_SLOTS)
FAN_CACHE_SIZE = FAN_EDGES + 4 * SONAR13_COUNT


@njit(cache=True, inline="always")
def new_fan() -> np.ndarray:
    """An empty direction cache (its NaN headings match none; its world is not checked yet)."""
    fan = np.empty(FAN_CACHE_SIZE)
    for slot in range(1 + FAN_SLOTS):
        fan[FAN_SIZE * slot] = math.nan
    fan[FAN_WORLD_EXACT] = math.nan
    return fan


@njit(cache=True, inline="always")
def one_cast_fan() -> np.ndarray:
    """:func:`new_fan` for a caller that casts once and drops it (a step-by-step reading, a gym step):
    its world counts as unchecked-exact, so the cast divides twice instead of checking the world's
    bounds, which would cost what one division saves."""
    fan = new_fan()
    fan[FAN_WORLD_EXACT] = 0.0
    return fan


@njit(cache=True, inline="always")
def cone_edges(fan: np.ndarray) -> np.ndarray:
    """The fan's scratch for :func:`sonar13_cones`' edges, a (13, 4) view."""
    return fan[FAN_EDGES : FAN_EDGES + 4 * SONAR13_COUNT].reshape((SONAR13_COUNT, 4))


@njit(cache=True, inline="always")
def sonar13_directions(heading_deg: float, fan: np.ndarray) -> None:
    """Fill ``fan`` with the unit directions of the 13 sonars at ``heading_deg``, unless it holds them."""
    if fan[0] == heading_deg:
        return
    # the slot of the heading's sector (none for a heading outside [0, 360): a pose's never is)
    kept = FAN_SIZE * (1 + min(int(heading_deg / FAN_SLOT_DEG), FAN_SLOTS - 1)) if 0.0 <= heading_deg < 360.0 else 0
    if kept > 0 and fan[kept] == heading_deg:
        for i in range(FAN_WORLD_EXACT):  # the world's flag stays
            fan[i] = fan[kept + i]
        return
    exact = True
    for k in range(SONAR13_COUNT):
        a = (heading_deg + (SONAR13_FIRST_DEG - SONAR13_SPACING_DEG * k)) * DEG
        fan[1 + k] = math.cos(a)
        fan[1 + SONAR13_COUNT + k] = math.sin(a)
        exact = exact and sides_exact(fan[1 + k]) and sides_exact(fan[1 + SONAR13_COUNT + k])
    hx, hy, ahead = fan_front(fan[1 : 1 + SONAR13_COUNT], fan[1 + SONAR13_COUNT : 1 + 2 * SONAR13_COUNT])
    fan[FAN_FRONT] = hx
    fan[FAN_FRONT + 1] = hy
    fan[FAN_FRONT + 2] = 1.0 if ahead else 0.0
    fan[FAN_DIRS_EXACT] = 1.0 if exact else 0.0
    fan[0] = heading_deg
    if kept > 0:
        for i in range(FAN_WORLD_EXACT):
            fan[kept + i] = fan[i]


@njit(cache=True, inline="always")
def sonar13_rays_fan(
    segments: np.ndarray, circles: np.ndarray, pose: np.ndarray, radius_m: float, max_range_m: float,
    fan: np.ndarray, out13: np.ndarray,
) -> None:  # fmt: skip
    """The paper's exact rays in a small world: every item against all 13 rays at once.

    ``fan`` is a direction cache (:func:`new_fan`), kept from call to call by the fused rollout;
    it also remembers whether the world's segments allow the division-free side tests.
    """
    reach = max_range_m + radius_m
    sonar13_directions(pose[2], fan)
    if math.isnan(fan[FAN_WORLD_EXACT]):
        fan[FAN_WORLD_EXACT] = 1.0 if segments_sides_exact(segments) else 0.0
    one_division = (fan[FAN_WORLD_EXACT] == 1.0 and fan[FAN_DIRS_EXACT] == 1.0 and sides_exact(pose[0])
                    and sides_exact(pose[1]))  # fmt: skip
    cast_fan_brute(segments, circles, pose[0], pose[1], fan[1 : 1 + SONAR13_COUNT],
                   fan[1 + SONAR13_COUNT : 1 + 2 * SONAR13_COUNT],
                   (fan[FAN_FRONT], fan[FAN_FRONT + 1], fan[FAN_FRONT + 2] == 1.0), reach, out13,
                   one_division)  # fmt: skip
    for k in range(SONAR13_COUNT):
        out13[k] = min(max(out13[k] - radius_m, 0.0), max_range_m)


@njit(cache=True, inline="always")
def sonar13_rays_grid(
    index: GridIndex,
    pose: np.ndarray,
    radius_m: float,
    max_range_m: float,
    out13: np.ndarray,
) -> None:
    """The paper's exact rays in a large world: each ray walks the grid."""
    reach = max_range_m + radius_m
    for k in range(SONAR13_COUNT):
        a = (pose[2] + (SONAR13_FIRST_DEG - SONAR13_SPACING_DEG * k)) * DEG
        t = cast_ray(index, pose[0], pose[1], a, reach)
        out13[k] = min(max(t - radius_m, 0.0), max_range_m)


@njit(cache=True, inline="always")
def ev3_sense_kernel(
    index: GridIndex,
    pose: np.ndarray,
    radius_m: float,
    us_max_m: float,
    touch_reach_m: float,
    out3: np.ndarray,
) -> None:
    """Write [distance_cm, touch_left, touch_right] (touches as 0.0/1.0) into ``out3``."""
    x = pose[0]
    y = pose[1]
    best = us_max_m
    for off in EV3_US_OFFSETS_DEG:
        a = (pose[2] + off) * DEG
        t = cast_ray(index, x, y, a, us_max_m + radius_m)
        best = min(best, max(t - radius_m, 0.0))
    out3[0] = NO_ECHO_CM if best >= us_max_m else best * 100.0
    for side in range(2):
        sign = 1.0 if side == 0 else -1.0
        pressed = 0.0
        for k in range(EV3_BUMPER_SAMPLES):
            a = (pose[2] + sign * (EV3_BUMPER_FROM_DEG + EV3_BUMPER_SAMPLE_DEG * k)) * DEG
            px = x + radius_m * math.cos(a)
            py = y + radius_m * math.sin(a)
            # A bumper is pushed by what lies ahead of it, not beside it: look along the heading.
            t = cast_ray(index, px, py, pose[2] * DEG, touch_reach_m)
            if t < touch_reach_m:
                pressed = 1.0
                break
        out3[1 + side] = pressed


@njit(cache=True)
def sense_poses_kernel(
    index: GridIndex, poses: np.ndarray, sonar: bool, radius_m: float, max_range_m: float, beam_deg: float,
    touch_reach_m: float, out: np.ndarray,
) -> None:  # fmt: skip
    """Row i of ``out``: the reading :meth:`SimRobot.sense` takes at ``poses[i]`` (13 ranges, or the ev3's
    [distance_cm, touch_left, touch_right]); the kernels of the loop itself, so the values are the same."""
    pose = np.empty(3, dtype=np.float64)
    for i in range(poses.shape[0]):
        pose[0] = poses[i, 0]
        pose[1] = poses[i, 1]
        pose[2] = poses[i, 2]
        if sonar:
            sonar13_kernel(index, pose, radius_m, max_range_m, beam_deg, out[i])
        else:
            ev3_sense_kernel(index, pose, radius_m, max_range_m, touch_reach_m, out[i])


class SimRobot:
    """A simulated round robot: ``sense()``, ``act(action)``, ``pose`` (the Robot protocol).

    :param world: a :class:`World`, or a built-in world name / YAML path for :func:`load_world`.
    :param kind: ``"sonar13"`` (13 sonars, paper §IV) or ``"ev3"`` (ultrasonic + 2 touch, §V).
    :param step_m: forward step; must be below the diameter so a move cannot jump a wall.
    :param spin_deg: spin angle per spin action.
    :param radius_m: body radius.
    :param max_range_m: sonar range (sonar13) or ultrasonic range (ev3, 2.55 m on the EV3).
    :param touch_reach_m: ev3 only: how close an obstacle must be to a bumper arc to press it.
    :param beam_deg: sonar13 only: width of each sonar's beam in degrees (0 = the paper's exact
        rays; 15 = cones that tile the fan with no blind wedge, :func:`sonar13_kernel`).
    :param pose: start (x, y, heading_deg); default the world's start, else a free pose drawn
        with :func:`free_pose` from ``SplitMix64(seed)``.
    :param seed: seed of the generator for random start poses (also used by :meth:`reset`).
    Defaults per kind: :mod:`wisardq.sim.params`.
    """

    def __init__(
        self,
        world: World | str | Path,
        kind: str = "sonar13",
        *,
        step_m: float | None = None,
        spin_deg: float | None = None,
        radius_m: float | None = None,
        max_range_m: float | None = None,
        touch_reach_m: float | None = None,
        beam_deg: float = SONAR13_BEAM_DEG,
        pose: tuple[float, float, float] | None = None,
        seed: int = 0,
    ) -> None:
        if kind not in KINDS:
            raise ValueError(f"kind must be one of {', '.join(KINDS)}, got {kind!r}")
        sonar = kind == "sonar13"
        self.world = world if isinstance(world, World) else load_world(world)
        self.kind = kind
        self.step_m = float(step_m if step_m is not None else (SONAR13_STEP_M if sonar else EV3_STEP_M))
        self.spin_deg = float(spin_deg if spin_deg is not None else (SONAR13_SPIN_DEG if sonar else EV3_SPIN_DEG))
        self.radius_m = float(radius_m if radius_m is not None else (SONAR13_RADIUS_M if sonar else EV3_RADIUS_M))
        default_range = SONAR13_MAX_RANGE_M if sonar else EV3_US_MAX_RANGE_M
        self.max_range_m = float(max_range_m if max_range_m is not None else default_range)
        self.touch_reach_m = float(touch_reach_m if touch_reach_m is not None else EV3_TOUCH_REACH_M)
        for name in ("step_m", "radius_m", "max_range_m", "touch_reach_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0):
                raise ValueError(f"{name} must be a finite number > 0, got {value}")
        if isinstance(beam_deg, bool) or not isinstance(beam_deg, int | float) or not 0.0 <= beam_deg <= MAX_BEAM_DEG:
            raise ValueError(f"beam_deg must be a number in [0, {MAX_BEAM_DEG:g}] degrees, got {beam_deg!r}")
        if beam_deg > 0 and not sonar:
            raise ValueError("beam_deg is a sonar13 setting (the ev3 ultrasonic has a cone of its own)")
        self.beam_deg = float(beam_deg)
        if not math.isfinite(self.spin_deg):
            raise ValueError(f"spin_deg must be finite, got {self.spin_deg}")
        if self.step_m >= 2 * self.radius_m:
            # A disc moving less than its diameter cannot pass through a zero-thickness wall.
            raise ValueError(f"step_m ({self.step_m}) must be smaller than the diameter ({2 * self.radius_m})")
        self.rng = SplitMix64(seed)
        self._pose = np.zeros(3, dtype=np.float64)
        self._out = np.zeros(SONAR13_COUNT if sonar else 3, dtype=np.float64)
        self.reset(pose)

    def reset(self, pose: tuple[float, float, float] | None = None) -> tuple[float, float, float]:
        """Place the robot at ``pose``, else the world's start, else a fresh random free pose."""
        self._pose[:] = start_pose(self.world, self.radius_m, pose, self.rng)
        return self.pose

    @property
    def pose(self) -> tuple[float, float, float]:
        """(x, y, heading_deg), heading in [0, 360)."""
        return float(self._pose[0]), float(self._pose[1]), float(self._pose[2])

    @property
    def pose_array(self) -> np.ndarray:
        """The live pose array [x, y, heading_deg] the kernels update (shared, not a copy)."""
        return self._pose

    def sense(self) -> SonarReading | EV3Reading:
        if self.kind == "sonar13":
            sonar13_kernel(self.world.index, self._pose, self.radius_m, self.max_range_m, self.beam_deg, self._out)
            return SonarReading(ranges=self._out.copy())
        ev3_sense_kernel(self.world.index, self._pose, self.radius_m, self.max_range_m, self.touch_reach_m, self._out)
        return EV3Reading(
            distance_cm=float(self._out[0]), touch_left=bool(self._out[1]), touch_right=bool(self._out[2])
        )

    def sense_at(self, poses: np.ndarray) -> np.ndarray:
        """The raw readings :meth:`sense` would take at each of ``poses`` ((N, 3) x, y, heading_deg), as an
        (N, 13) array of ranges in metres or (N, 3) [distance_cm, touch_left, touch_right] for the ev3.

        Sensing depends on the pose alone, so this gives a run's readings from its recorded poses
        (the ``--trace`` files, recordings); the robot's own pose is left as it is.
        """
        p = np.ascontiguousarray(np.asarray(poses, dtype=np.float64).reshape(-1, 3))
        out = np.zeros((p.shape[0], self._out.size), dtype=np.float64)
        sense_poses_kernel(self.world.index, p, self.kind == "sonar13", self.radius_m, self.max_range_m, self.beam_deg,
                           self.touch_reach_m, out)  # fmt: skip
        return out

    def act(self, action: int) -> Outcome:
        if isinstance(action, bool) or not isinstance(action, int | np.integer) or int(action) not in (0, 1, 2):
            raise ValueError(f"action must be 0 (forward), 1 (spin left) or 2 (spin right), got {action!r}")
        a = int(action)
        hit = bool(move_kernel(self.world.index, self._pose, a, self.step_m, self.spin_deg, self.radius_m, NO_FAN))
        turned = self.spin_deg if a == SPIN_LEFT else -self.spin_deg if a == SPIN_RIGHT else 0.0
        return Outcome(hit=hit, moved_m=self.step_m if a == FORWARD and not hit else 0.0, turned_deg=turned)

    def ray_offsets_deg(self) -> np.ndarray:
        """Directions of the range rays relative to the heading (13 sonars or the 3 US rays)."""
        return sonar13_offsets_deg() if self.kind == "sonar13" else np.array(EV3_US_OFFSETS_DEG)

    def ray_segments(self, pose: tuple[float, float, float] | np.ndarray | None = None) -> np.ndarray:
        """(K, 4) x0, y0, x1, y1 of the range rays from the body surface to what they hit (drawing), at the
        robot's pose or at ``pose``."""
        x, y, heading = self.pose if pose is None else (float(pose[0]), float(pose[1]), float(pose[2]))
        limit = self.max_range_m + self.radius_m
        out = np.zeros((self.ray_offsets_deg().size, 4))
        for k, off in enumerate(self.ray_offsets_deg()):
            a = (heading + off) * DEG
            t = cast_ray(self.world.index, x, y, a, limit)
            c, s = math.cos(a), math.sin(a)
            r0 = min(self.radius_m, t)
            out[k] = (x + r0 * c, y + r0 * s, x + t * c, y + t * s)
        return out
