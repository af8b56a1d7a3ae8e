"""The paper's simulated robots as Gymnasium environments (``wisardq/SonarRobot-v0``, ``wisardq/EV3Robot-v0``).

The class docstrings are the specification. Both environments run the simulator of
:mod:`wisardq.sim` through the compiled step of :mod:`wisardq.envs.kernels`; the vector versions
(:mod:`wisardq.envs.vector`) run the same step for many robots in parallel.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import gymnasium as gym
import numpy as np
from gymnasium import spaces

from wisardq.config.presets import SONAR_THRESHOLD_M, preset, preset_body
from wisardq.encoding import EV3_OBSTACLE_CM, PATTERN_BITS
from wisardq.loop.rollout import body_row, robot_rows
from wisardq.rl.rewards import NO_SPIN, TABLE2_SIM, TABLE5_EV3, RewardTable
from wisardq.robot import ACTIONS, NO_ECHO_CM
from wisardq.sim.robot import SimRobot
from wisardq.sim.robot_file import RobotDef, load_robot
from wisardq.sim.world import FREE_POSE_TRIES, World, WorldError, load_world

from .kernels import sense_one, step_one

OBSERVATIONS = ("ranges", "bits")
TRAIL_POINTS = 2_000  # poses kept for drawing the path


def draw_free_pose(world: World, radius: float, rng: np.random.Generator) -> tuple[float, float, float]:
    """A free pose drawn from a Gymnasium ``np_random``: x, y, heading from three uniform draws per try.

    Rejection sampling like :func:`wisardq.sim.world.free_pose`, but from numpy's generator so that
    ``reset(seed=...)`` follows Gymnasium's seeding contract.
    """
    w, h = world.size
    for _ in range(FREE_POSE_TRIES):
        x = float(rng.uniform(0.0, w))
        y = float(rng.uniform(0.0, h))
        heading = float(rng.uniform(0.0, 360.0))
        if world.is_free(x, y, radius):
            return x, y, heading
    raise WorldError(f"{world.name}: no free pose for a robot of radius {radius} m after {FREE_POSE_TRIES} tries")


def body_params(
    kind: str,
    step_m: float | None,
    spin_deg: float | None,
    radius_m: float | None,
    max_range_m: float | None,
    touch_reach_m: float | None,
    beam_deg: float | None = None,
) -> dict[str, Any]:
    """The SimRobot keyword arguments of an environment's body options (None: the default, or the preset's)."""
    params: dict[str, Any] = {"step_m": step_m, "spin_deg": spin_deg, "radius_m": radius_m, "max_range_m": max_range_m}
    if kind == "ev3":
        params["touch_reach_m"] = touch_reach_m
    elif touch_reach_m is not None:
        raise ValueError("touch_reach_m is an EV3 option")
    if beam_deg is not None:
        params["beam_deg"] = beam_deg
    return params


def preset_task(kind: str, name: str) -> tuple[dict[str, Any], RewardTable, float]:
    """The body keywords, reward table and encoder threshold that preset ``name`` gives ``wisardq run``'s
    robot, so that ``gymnasium.make(..., preset="nav")`` steps as ``wisardq run --preset nav`` does (issue 27)."""
    cfg = preset(name)  # ValueError naming the presets for an unknown name
    if cfg.robot != kind:
        raise ValueError(f"preset {name!r} is for the {cfg.robot} robot, not {kind}")
    return preset_body(name), cfg.rewards, float(cfg.encoder.threshold)


def paper_file_body(kind: str, robot: str | Path | RobotDef) -> dict[str, Any]:
    """The SimRobot keywords of a robot file (a path, a built-in's name, or one loaded) with this env's paper body
    and encoder (Table 1 or 4); a file of the other kind, or on the general sensor model, is refused naming the
    env that runs it (issue 27)."""
    robot_def = robot if isinstance(robot, RobotDef) else load_robot(robot)
    other = robot_def.builtin_kind
    if other != kind:
        where = (f"wisardq/{'EV3Robot' if other == 'ev3' else 'SonarRobot'}-v0" if other is not None
                 else "gymnasium.make('wisardq/RobotFile-v0', robot=...)")  # fmt: skip
        raise ValueError(f"robot {robot_def.name!r} ({robot_def.source}) is not a {kind} body with its encoder: "
                         f"run it with {where}")  # fmt: skip
    return robot_def.body()


class RobotConfig:
    """What an environment and its vector version share: world, body, encoder, reward table.

    Built once from the constructor arguments (see the environment docstrings); validates them.
    """

    def __init__(
        self,
        kind: str,
        world: World | str | Path,
        observation: str,
        threshold: float | None,
        rewards: RewardTable | Mapping[str, float] | None,
        random_start: bool,
        robot_params: dict[str, Any],
        preset_name: str | None = None,
        robot: str | Path | RobotDef | None = None,
    ) -> None:
        if observation not in OBSERVATIONS:
            raise ValueError(f"observation must be one of {', '.join(OBSERVATIONS)}, got {observation!r}")
        if rewards is not None and not isinstance(rewards, RewardTable):
            rewards = RewardTable.from_mapping(rewards)
        explicit = {k: v for k, v in robot_params.items() if v is not None}
        file_body = paper_file_body(kind, robot) if robot is not None else {}
        robot_params = {**file_body, **explicit}  # wisardq run's order: the file's body, the preset's, the arguments
        if preset_name is not None:  # the preset's body, rewards and threshold; explicit arguments win
            body, preset_rewards, preset_threshold = preset_task(kind, preset_name)
            robot_params = {**file_body, **body, **explicit}
            rewards = rewards if rewards is not None else preset_rewards
            threshold = threshold if threshold is not None else preset_threshold
        self.kind = kind
        self.preset = preset_name
        self.world = world if isinstance(world, World) else load_world(world)
        # SimRobot validates the body (finite, step < diameter) and gives the defaults of sim.params.
        self.robot = SimRobot(self.world, kind, **robot_params)
        self.observation = observation
        sonar = kind == "sonar13"
        default_threshold = SONAR_THRESHOLD_M if sonar else EV3_OBSTACLE_CM
        self.threshold = float(threshold if threshold is not None else default_threshold)
        if not (math.isfinite(self.threshold) and self.threshold > 0):
            raise ValueError(f"threshold must be a finite number > 0, got {threshold}")
        self.reward_table = rewards if rewards is not None else (TABLE2_SIM if sonar else TABLE5_EV3)
        self.rewards = self.reward_table.as_array()
        self.random_start = bool(random_start)
        self.rows = robot_rows(1)  # the body and encoder the kernels read (one ROBOT_ROW record)
        body_row(self.rows[0], self.robot, self.threshold)
        self.n_sensors = 13 if sonar else 3

    def observation_space(self) -> spaces.Space[Any]:
        if self.observation == "bits":
            return spaces.MultiBinary(PATTERN_BITS)
        if self.kind == "sonar13":
            return spaces.Box(0.0, np.float32(self.robot.max_range_m), shape=(13,), dtype=np.float32)
        return spaces.Box(np.zeros(3, np.float32), np.array([NO_ECHO_CM, 1.0, 1.0], np.float32), dtype=np.float32)

    def start_pose(self, rng: np.random.Generator, options: dict[str, Any] | None) -> tuple[float, float, float]:
        opts = options or {}
        unknown = set(opts) - {"pose", "random_start"}
        if unknown:
            raise ValueError(f"unknown reset options {sorted(unknown)}; expected 'pose' and/or 'random_start'")
        if opts.get("pose") is not None:
            x, y, h = (float(v) for v in opts["pose"])
            if not self.world.is_free(x, y, self.robot.radius_m):
                raise ValueError(f"pose {(x, y, h)} is not free for a robot of radius {self.robot.radius_m} m")
            return x, y, h
        random_start = bool(opts.get("random_start", self.random_start))
        if self.world.start is not None and not random_start:
            return self.world.start
        return draw_free_pose(self.world, self.robot.radius_m, rng)

    def obs(self, sensors: np.ndarray, bits: np.ndarray) -> np.ndarray:
        if self.observation == "bits":
            return bits.astype(np.int8)
        return sensors.astype(np.float32)


class _RobotEnv(gym.Env[np.ndarray, np.int64]):
    metadata = {"render_modes": ["human", "rgb_array"], "render_fps": 30}  # noqa: RUF012
    KIND = "sonar13"
    DEFAULT_WORLD = "env1"

    def __init__(
        self,
        world: World | str | Path | None = None,
        *,
        observation: str = "ranges",
        threshold: float | None = None,
        rewards: RewardTable | Mapping[str, float] | None = None,
        random_start: bool = False,
        render_mode: str | None = None,
        preset: str | None = None,
        robot: str | Path | RobotDef | None = None,
        step_m: float | None = None,
        spin_deg: float | None = None,
        radius_m: float | None = None,
        max_range_m: float | None = None,
        touch_reach_m: float | None = None,
        beam_deg: float | None = None,
    ) -> None:
        if render_mode is not None and render_mode not in self.metadata["render_modes"]:
            raise ValueError(f"render_mode must be one of {self.metadata['render_modes']} or None, got {render_mode!r}")
        params = body_params(self.KIND, step_m, spin_deg, radius_m, max_range_m, touch_reach_m, beam_deg)
        self.cfg = RobotConfig(
            self.KIND, world if world is not None else self.DEFAULT_WORLD, observation, threshold, rewards,
            random_start, params, preset, robot,
        )  # fmt: skip
        self.world = self.cfg.world
        self.render_mode = render_mode
        self.observation_space = self.cfg.observation_space()
        self.action_space = spaces.Discrete(len(ACTIONS))
        self._pose = self.cfg.robot.pose_array  # the kernels move this array in place
        self._last_spin = np.array([NO_SPIN], dtype=np.int64)
        self._sensors = np.zeros(self.cfg.n_sensors, dtype=np.float64)
        self._bits = np.zeros(PATTERN_BITS, dtype=np.uint8)
        self._trail: list[tuple[float, float]] = []
        self._hits: list[tuple[float, float]] = []
        self._screen: Any = None
        self._clock: Any = None

    # -- Gymnasium API ------------------------------------------------------------------------
    def reset(
        self, *, seed: int | None = None, options: dict[str, Any] | None = None
    ) -> tuple[np.ndarray, dict[str, Any]]:
        super().reset(seed=seed)
        x, y, h = self.cfg.start_pose(self.np_random, options)
        self.cfg.robot.reset((x, y, h))
        self._last_spin[0] = NO_SPIN
        sense_one(self.world.index, self._pose, self.cfg.rows[0], self._sensors, self._bits)
        self._trail = [(float(self._pose[0]), float(self._pose[1]))]
        self._hits = []
        if self.render_mode == "human":
            self.render()
        return self.cfg.obs(self._sensors, self._bits), self._info(False)

    def step(self, action: Any) -> tuple[np.ndarray, float, bool, bool, dict[str, Any]]:
        if not self.action_space.contains(action):
            raise ValueError(f"action must be 0 (forward), 1 (spin left) or 2 (spin right), got {action!r}")
        r, hit = step_one(
            self.world.index, self._pose, int(action), self.cfg.rows[0], self.cfg.rewards,
            self._last_spin, self._sensors, self._bits,
        )  # fmt: skip
        if hit:
            self._hits.append((float(self._pose[0]), float(self._pose[1])))
        self._trail.append((float(self._pose[0]), float(self._pose[1])))
        del self._trail[:-TRAIL_POINTS]
        if self.render_mode == "human":
            self.render()
        # A continuing task (§IV): never terminated; the TimeLimit wrapper truncates.
        return self.cfg.obs(self._sensors, self._bits), float(r), False, False, self._info(bool(hit))

    def _info(self, hit: bool) -> dict[str, Any]:
        return {"hit": hit, "pose": self._pose.copy(), "bits": self._bits.copy()}

    @property
    def pose(self) -> tuple[float, float, float]:
        return float(self._pose[0]), float(self._pose[1]), float(self._pose[2])

    def render(self) -> np.ndarray | None:
        if self.render_mode is None:
            gym.logger.warn("render() called without a render_mode; pass render_mode='rgb_array' or 'human'")
            return None
        from wisardq.sim.render import render_rgb  # pygame is imported only when drawing

        frame = render_rgb(
            self.world, self.pose, radius=self.cfg.robot.radius_m, rays=self.cfg.robot.ray_segments(),
            trail=np.array(self._trail), hits=np.array(self._hits).reshape(-1, 2), pattern_bits=self._bits,
            size_px=600,
        )  # fmt: skip
        if self.render_mode == "rgb_array":
            return frame
        import pygame

        if self._screen is None:
            pygame.display.init()
            self._screen = pygame.display.set_mode((frame.shape[1], frame.shape[0]))
            pygame.display.set_caption(f"wisardq {self.KIND} in {self.world.name}")
            self._clock = pygame.time.Clock()
        pygame.event.pump()
        self._screen.blit(pygame.surfarray.make_surface(frame.transpose(1, 0, 2)), (0, 0))
        pygame.display.flip()
        self._clock.tick(self.metadata["render_fps"])
        return None

    def close(self) -> None:
        if self._screen is not None:
            import pygame

            pygame.display.quit()
            self._screen = None


class SonarRobotEnv(_RobotEnv):
    """The paper's simulated robot (§IV, Figure 8): a round robot with 13 sonars in a 2-D world.

    **Actions** ``Discrete(3)``: 0 forward (``step_m``, default 5 cm), 1 spin left, 2 spin right
    (``spin_deg``, default 30°, :data:`wisardq.sim.params.SONAR13_SPIN_DEG`). A forward move that would
    overlap an obstacle is undone: a *hit*.

    **Observation** (``observation=``):

    - ``"ranges"`` (default): ``Box(0, max_range_m, (13,), float32)``, the sonar ranges S0..S12 in
      metres from the body surface, S0 at +90° (left), S6 ahead, S12 at -90° (right); 1.5 m by default.
    - ``"bits"``: ``MultiBinary(30)``, the paper's Table 1 pattern (each sonar as ``S <= t`` and
      ``S > t`` with threshold ``threshold``, default 0.08 m), row-major 6x5, as the agent sees it.

    **Reward** Table 2 (``rewards=``, default :data:`wisardq.rl.rewards.TABLE2_SIM`): forward and hit
    -0.7, forward 1, spin in the same direction as the last spin -0.1 (the first spin of an episode
    counts as "same"), spin in the opposite direction -0.3.

    **Presets** ``preset="nav"`` (or ``"paper-sim"``) gives the body, rewards and threshold
    ``wisardq run --preset NAME`` gives its robot (nav: 15° sonar beams, its reward table), so the
    environment steps as that run does, cycle for cycle. Explicit arguments win over the preset's.

    **Episodes** A continuing task: ``terminated`` is always False; the registered id truncates after
    ``max_episode_steps`` = 500 cycles, the paper's run length (§IV-B).

    **Start** ``reset(seed=...)`` places the robot at the world's ``start`` pose when it has one (the
    built-in env1 and env2 do, as in the paper's runs, so every seed starts there); otherwise, or with
    ``random_start=True`` / ``options={"random_start": True}``, at a free pose drawn from
    ``self.np_random`` (x, y, heading uniform, rejection sampling). ``options={"pose": (x, y, deg)}``
    places it explicitly.

    **Info** ``hit`` (the last forward move was blocked), ``pose`` (x, y, heading_deg), ``bits`` (the
    Table 1 pattern, also in ``"ranges"`` mode).

    **Rendering** ``render_mode="rgb_array"`` returns (H, W, 3) frames drawn off screen;
    ``"human"`` opens a pygame window (both via :mod:`wisardq.sim.render`).

    :param world: built-in world name or YAML path (default ``"env1"``), or a :class:`World`.
    :param observation: ``"ranges"`` or ``"bits"``.
    :param threshold: Table 1 distance threshold t in metres (default 0.08, docs/calibration.md).
    :param rewards: a :class:`~wisardq.rl.rewards.RewardTable` or a mapping with its four keys
        (``hit``, ``forward``, ``spin_same``, ``spin_opposite``; default Table 2).
    :param random_start: draw the start pose even when the world has one.
    :param render_mode: None, ``"human"`` or ``"rgb_array"``.
    :param preset: a sonar13 preset of :data:`wisardq.config.presets.PRESETS` whose task to take.
    :param step_m, spin_deg, radius_m, max_range_m: the body, defaults in :mod:`wisardq.sim.params`.
    :param beam_deg: each sonar's beam width in degrees (default 0: the paper's exact rays; nav: 15).
    """

    KIND = "sonar13"
    DEFAULT_WORLD = "env1"


class EV3RobotEnv(_RobotEnv):
    """The paper's LEGO EV3 robot (§V, Figures 14-16): an ultrasonic sensor and two front touch bumpers.

    **Actions** ``Discrete(3)``: 0 forward (``step_m``, default 3 cm), 1 spin left, 2 spin right
    (``spin_deg``, default 45°). A blocked forward move is undone: a *hit*.

    **Observation** (``observation=``):

    - ``"ranges"`` (default): ``Box([0, 0, 0], [255, 1, 1], float32)`` = ``[distance_cm, touch_left,
      touch_right]``: the ultrasonic distance from the body surface in cm (255 = no echo within 2.55 m,
      as the EV3's US-DIST-CM) and the bumpers as 0/1.
    - ``"bits"``: ``MultiBinary(30)``, the paper's Table 4 pattern (ultrasonic under ``threshold`` cm,
      default 30, and the L/R touch cells), row-major 6x5.

    **Reward** Table 5 (``rewards=``, default :data:`wisardq.rl.rewards.TABLE5_EV3`, read in Table 2's
    row order, docs/rewards.md): forward and hit -3, forward 3, spin same 0.5, spin opposite 0.05.

    **Episodes** Continuing: never terminated; the registered id truncates after ``max_episode_steps``
    = 250 cycles, the paper's EV3 run length (§VI).

    **Start, info, rendering** as :class:`SonarRobotEnv` (default world ``"ev3-arena"``, which has a
    start pose). Info ``bits`` is the Table 4 pattern.

    :param world: built-in world name or YAML path (default ``"ev3-arena"``), or a :class:`World`.
    :param observation: ``"ranges"`` or ``"bits"``.
    :param threshold: Table 4 obstacle distance in cm (default 30, §V).
    :param rewards: a :class:`~wisardq.rl.rewards.RewardTable` or a mapping with its four keys (default Table 5).
    :param random_start: draw the start pose even when the world has one.
    :param render_mode: None, ``"human"`` or ``"rgb_array"``.
    :param preset: an ev3 preset (``"paper-ev3"``, ``"nav-ev3"``) whose rewards and threshold to take.
    :param step_m, spin_deg, radius_m, max_range_m, touch_reach_m: the body (:mod:`wisardq.sim.params`).
    """

    KIND = "ev3"
    DEFAULT_WORLD = "ev3-arena"
