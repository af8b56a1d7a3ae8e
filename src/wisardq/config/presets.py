"""Agent configurations: the paper's presets (``paper-sim``: Tables 1-3, ``paper-ev3``: Tables 4-6)
and the navigation presets beyond the paper (``nav``, ``nav-ev3``; docs/calibration.md, issue 13).

An :class:`AgentConfig` is everything the Figure 7 loop needs besides a body and a seed: which
encoder turns readings into bits, the AutoWiSARD window, the Q-learning parameters and the reward
table. The window and threshold values are calibrated in ``docs/calibration.md``.
"""

from __future__ import annotations

from dataclasses import asdict, dataclass, field, replace
from typing import Any

from wisardq.encoding import EV3_OBSTACLE_CM
from wisardq.rl.intrinsic import REWARD_MODES, IntrinsicConfig
from wisardq.rl.learners import LearnerOptions, check_learner
from wisardq.rl.qlearning import QConfig
from wisardq.rl.rewards import TABLE2_SIM, TABLE5_EV3, RewardTable
from wisardq.wnn.autowisard import AutoWiSARDConfig, window_count
from wisardq.wnn.mapping import n_rams
from wisardq.wnn.state_makers import StateMakerOptions, check_name

ROBOTS = ("sonar13", "ev3")
# A robot file on the general sensor model (issue 27; wisardq.sim.file_robot): its reading is its pattern.
FILE_ROBOT = "file"
AGENT_ROBOTS = (*ROBOTS, FILE_ROBOT)

# Table 1's distance threshold t for the simulated sonars, in metres (docs/calibration.md).
SONAR_THRESHOLD_M = 0.08
# nav-ev3's ultrasonic threshold in cm (docs/calibration.md): nearer than Table 4's 30 cm, so the
# robot drives closer before it turns and gets through the arena's passages.
NAV_EV3_OBSTACLE_CM = 25.0


@dataclass(frozen=True)
class EncoderConfig:
    """``kind`` is the robot's encoder (Table 1 or 4); ``threshold`` in metres (sonar13) or cm (ev3)."""

    kind: str = "sonar13"
    threshold: float = SONAR_THRESHOLD_M

    def __post_init__(self) -> None:
        if self.kind not in AGENT_ROBOTS:
            raise ValueError(f"encoder kind must be one of {', '.join(AGENT_ROBOTS)}, got {self.kind!r}")
        if isinstance(self.threshold, bool) or not isinstance(self.threshold, int | float) or not self.threshold > 0:
            raise ValueError(f"encoder threshold must be a positive number, got {self.threshold!r}")


@dataclass(frozen=True)
class AgentConfig:
    """The self-learning agent's configuration (robot kind, encoder, AutoWiSARD, Q-learning, rewards).

    ``reward`` is ``"table"`` (the paper: ``rewards``, Tables 2 and 5) or ``"intrinsic"`` (the
    robot's own signals, weighted by ``intrinsic``; :mod:`wisardq.rl.intrinsic`, issue 16).
    ``state_maker`` and ``learner`` pick the pairing (issue 16; the paper's is AutoWiSARD with
    Q-learning): any of :data:`~wisardq.wnn.state_makers.STATE_MAKERS` (sized by ``autowisard``:
    input bits, class cap) with any of :data:`~wisardq.rl.learners.LEARNERS`.
    """

    robot: str = "sonar13"
    encoder: EncoderConfig = field(default_factory=EncoderConfig)
    autowisard: AutoWiSARDConfig = field(default_factory=AutoWiSARDConfig)
    qlearning: QConfig = field(default_factory=QConfig)
    rewards: RewardTable = TABLE2_SIM
    reward: str = "table"
    intrinsic: IntrinsicConfig = field(default_factory=IntrinsicConfig)
    state_maker: str = "autowisard"
    learner: str = "q"
    state_options: StateMakerOptions = field(default_factory=StateMakerOptions)
    learner_options: LearnerOptions = field(default_factory=LearnerOptions)

    def __post_init__(self) -> None:
        if self.robot not in AGENT_ROBOTS:
            raise ValueError(f"robot must be one of {', '.join(AGENT_ROBOTS)}, got {self.robot!r}")
        if self.reward not in REWARD_MODES:
            raise ValueError(f"reward must be one of {', '.join(REWARD_MODES)}, got {self.reward!r}")
        check_name(self.state_maker)
        check_learner(self.learner)
        if self.encoder.kind != self.robot:
            raise ValueError(f"encoder {self.encoder.kind!r} does not fit robot {self.robot!r}")
        if self.qlearning.max_states != self.autowisard.max_classes:
            raise ValueError(
                f"qlearning.max_states ({self.qlearning.max_states}) must equal "
                f"autowisard.max_classes ({self.autowisard.max_classes}): one Q row per state"
            )

    def with_seed(self, seed: int) -> AgentConfig:
        """The same configuration with every learner seeded from ``seed``."""
        return replace(
            self, autowisard=replace(self.autowisard, seed=seed), qlearning=replace(self.qlearning, seed=seed)
        )

    @property
    def seed(self) -> int:
        return self.autowisard.seed

    def to_dict(self) -> dict[str, Any]:
        return {
            "robot": self.robot,
            "encoder": {"kind": self.encoder.kind, "threshold": self.encoder.threshold},
            "autowisard": self.autowisard.to_dict(),
            "qlearning": self.qlearning.to_dict(),
            **({"rewards": self.rewards.to_dict()} if self.reward == "table" else {}),
            **({"reward": self.reward, "intrinsic": self.intrinsic.to_dict()} if self.reward != "table" else {}),
            **({"state_maker": self.state_maker} if self.state_maker != "autowisard" else {}),
            **({"state_options": asdict(self.state_options)} if self.state_maker == "leader" else {}),
            **({"learner": self.learner} if self.learner != "q" else {}),
            **({"learner_options": self.learner_options.to_dict(self.learner)}
               if self.learner_options.to_dict(self.learner) else {}),
        }

    @property
    def pairing(self) -> str:
        """``state_maker + learner``, e.g. ``autowisard + q`` (the paper's)."""
        return f"{self.state_maker} + {self.learner}"


# The intrinsic reward's weights for the EV3 body (docs/rewards.md, "Intrinsic"; chosen on
# NAV_CALIBRATION_SEEDS and the calibration worlds, docs/learning/intrinsic_calibration.md): places
# are smaller than the sonar robot's (the body is 0.17 m wide and moves 3 cm) and recover faster.
EV3_INTRINSIC = IntrinsicConfig(cell_m=0.1, decay=0.99)

PRESETS: dict[str, AgentConfig] = {
    # §IV: 13 sonars, Table 1 encoding, Table 2 rewards, Table 3 parameters.
    "paper-sim": AgentConfig(
        robot="sonar13",
        encoder=EncoderConfig("sonar13", SONAR_THRESHOLD_M),
        autowisard=AutoWiSARDConfig(),
        qlearning=QConfig(alpha=0.1, gamma=0.9, epsilon=0.1),
        rewards=TABLE2_SIM,
    ),
    # §V: EV3 touch + ultrasonic, Table 4 encoding (30 cm), Table 5 rewards, Table 6 parameters.
    "paper-ev3": AgentConfig(
        robot="ev3",
        encoder=EncoderConfig("ev3", EV3_OBSTACLE_CM),
        autowisard=AutoWiSARDConfig(),
        qlearning=QConfig(alpha=0.1, gamma=0.9, epsilon=0.2),
        rewards=TABLE5_EV3,
        intrinsic=EV3_INTRINSIC,
    ),
}

# Beyond the paper: presets that keep improving over 20,000 cycles (docs/calibration.md, "nav").
# Each change was chosen by measurement on calibration seeds (wisardq.experiments.seeds):
# - window W_min = 14, W_max = 15 of 15 RAMs: one changed sonar (two bits of Table 1) makes a new
#   state instead of being recognised as the old one, so "wall ahead" is no longer aliased with
#   "free ahead"; the class cap grows to 512 to hold the finer states;
# - epsilon annealed 0.1 -> 0.005 over 10,000 cycles: explore early, then stop paying for it;
# - a hit costs 5 forward moves and spins cost more (-0.3 / -0.5): forward into a state that hits
#   one time in five no longer pays, and spinning in place forever (-0.3 / (1 - gamma) = -3) is
#   worse than trying forward again, which breaks the spin loops seen with -0.1.
NAV_REWARDS = RewardTable(hit=-5.0, forward=1.0, spin_same=-0.3, spin_opposite=-0.5)
# nav-ev3: Table 5's forward reward, a hit that costs more than three forwards earn, and spins that
# cost instead of paying (Table 5 pays +0.5 for a spin, so a robot that only spins earns well);
# ultrasonic at 25 cm; epsilon 0.2 -> 0.02 (lower ends left robots spinning in the arena).
NAV_EV3_REWARDS = RewardTable(hit=-10.0, forward=3.0, spin_same=-0.3, spin_opposite=-0.9)
PRESETS["nav"] = AgentConfig(
    robot="sonar13",
    encoder=EncoderConfig("sonar13", SONAR_THRESHOLD_M),
    autowisard=AutoWiSARDConfig(w_min=0.9, w_max=1.0, max_classes=512),
    qlearning=QConfig(alpha=0.1, gamma=0.9, epsilon=0.1, epsilon_end=0.005, epsilon_cycles=10_000, max_states=512),
    rewards=NAV_REWARDS,
)
PRESETS["nav-ev3"] = AgentConfig(
    robot="ev3",
    encoder=EncoderConfig("ev3", NAV_EV3_OBSTACLE_CM),
    autowisard=AutoWiSARDConfig(),
    qlearning=QConfig(alpha=0.1, gamma=0.9, epsilon=0.2, epsilon_end=0.02, epsilon_cycles=10_000),
    rewards=NAV_EV3_REWARDS,
    intrinsic=EV3_INTRINSIC,
)

# nav-fine (issue 25): nav's Q-learning and rewards for rich, noisy patterns - robot files whose sensors
# are thermometer-coded, e.g. sonar13-fine's 104 bits (docs/rich-sensors.md). Chosen on NAV_CALIBRATION_SEEDS
# 100-103 and the calibration worlds (env1, env2, generated 900-901), never on a reported seed or world
# (benchmarks/rich_sensors.py --calibrate; docs/rich-sensors.md, "Calibration"):
# - 1-bit tuples and the window 102 / 103 of 104 RAMs: a pattern one bit from a class is that state, two
#   bits make a new one, and nothing trains. Every larger tuple (2, 4, 8 bits) and every window that
#   trains had more hits: on a thermometer code the bits that differ are the levels that differ, and
#   a RAM that reads several bits counts two changed levels as one, or one as none;
# - 4,096 classes, and at the cap the nearest class is recognized, not widened (at_cap="recognize").
#   The edges are fractions of the RAMs: 0.985 and 0.99 keep "one bit off is the same state" at 52 bits
#   (opened to 50 / 51, for_pattern) and give 205 / 206 at 208 bits.
PRESETS["nav-fine"] = AgentConfig(
    robot=FILE_ROBOT,
    encoder=EncoderConfig(FILE_ROBOT, SONAR_THRESHOLD_M),
    autowisard=AutoWiSARDConfig(
        input_bits=104, tuple_size=1, w_min=0.985, w_max=0.99, max_classes=4096, at_cap="recognize"
    ),
    qlearning=replace(PRESETS["nav"].qlearning, max_states=4096),
    rewards=NAV_REWARDS,
)

# The simulated body a preset implies, as SimRobot keywords; ``robot.*`` settings override them.
# nav's sonars are 15° cones (sim/robot.py, sonar13_kernel; sim/cone.py): real sonars have a beam, and
# exact rays leave wedges in which a thin wall's tip reads "free" (issue 13). The paper presets keep
# the paper's exact rays.
PRESET_BODIES: dict[str, dict[str, Any]] = {"nav": {"beam_deg": 15.0}}

# A robot file's default is nav: the preset that keeps improving (the paper's runs are 500 cycles long).
DEFAULT_PRESET = {"sonar13": "paper-sim", "ev3": "paper-ev3", FILE_ROBOT: "nav"}


def for_pattern(base: AgentConfig, bits: int) -> AgentConfig:
    """A preset's agent for a robot file's pattern of ``bits`` bits (issue 27: presets are agent settings).

    The encoder is the file's own (the robot hands over its bits; ``threshold`` is kept only as the
    record of the preset it came from) and AutoWiSARD reads ``bits`` inputs. A pattern too short for
    the preset's learning window, whose edges would round to one RAM count (nav's 0.9 and 1.0 of 4 RAMs
    are both 4), keeps the upper edge and opens the window one RAM below it, so the issue's two-sonar,
    8-bit robot runs under every preset.
    """
    aw = base.autowisard
    rams = n_rams(bits, aw.tuple_size)
    lo, hi = window_count(aw.w_min, rams), window_count(aw.w_max, rams)
    w_min = (hi - 1) / rams if 1 <= hi <= lo else aw.w_min
    return replace(base, robot=FILE_ROBOT, encoder=EncoderConfig(FILE_ROBOT, base.encoder.threshold),
                   autowisard=replace(aw, input_bits=bits, w_min=w_min))  # fmt: skip


def robot_mismatch(name: str, robot_kind: str) -> str | None:
    """Why preset ``name`` cannot run a robot of ``robot_kind`` (None: it can). A paper robot's preset runs any
    robot file too (:func:`for_pattern`); a robot file's preset (nav-fine) runs no paper robot."""
    want = PRESETS[name].robot
    if want == robot_kind or robot_kind == FILE_ROBOT:
        return None
    if want == FILE_ROBOT:
        return (f"preset {name!r} is for robot files on the general sensor model (e.g. --robot sonar13-fine), "
                f"not for the paper's {robot_kind!r}")  # fmt: skip
    return f"preset {name!r} is for robot {want!r}, not {robot_kind!r}"


def preset_body(name: str | None) -> dict[str, Any]:
    """The SimRobot keywords preset ``name`` implies (empty for the paper presets and unknown names)."""
    return dict(PRESET_BODIES.get(name or "", {}))


def preset(name: str) -> AgentConfig:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; expected one of: {', '.join(PRESETS)}") from None
