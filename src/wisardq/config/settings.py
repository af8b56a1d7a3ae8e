"""Settings: ``SECTION.FIELD = value`` changes to a preset, shared by sweep specs and ``--set``.

One table (:data:`PARAMS`) names every key a sweep spec (``fixed``, ``grid``, ``random``) and
``wisardq run --set KEY=VALUE`` accept, with its type; both read keys with :func:`lookup`, turn
values into the key's type with :func:`coerce` and apply a setting with :func:`agent_config` (the
agent's sections) and :func:`robot_params` (``robot.*``), so the keys, the coercion and the error
messages are the same everywhere. To add a key, add one :class:`Param` line to the table: the
field must exist on the section's config (``AutoWiSARDConfig``, ``QConfig``, ``EncoderConfig``,
``RewardTable``, ``IntrinsicConfig``, ``StateMakerOptions``, ``LearnerOptions``), be a field of
``AgentConfig`` itself for a key without a section (``reward``, ``state_maker``, ``learner``), or be
a keyword of :class:`~wisardq.sim.robot.SimRobot` for ``robot.*``.

A key of a :data:`PERMISSIONS` section (``knowledge.other_robot``) is no parameter: it permits how a
knowledge file loads (``wisardq run --knowledge``, ``wisardq eval``, ``wisardq view --knowledge``), so it
never reaches an agent or a body (:func:`split`, :func:`agent_config` and :func:`robot_params` leave it
out; :func:`permissions` takes it apart), a stored setting never holds it (:func:`check_mapping`) and a
sweep never sweeps it (a spec's runs load no knowledge).
"""

from __future__ import annotations

import dataclasses
import difflib
import math
from dataclasses import dataclass
from typing import Any

from wisardq.config.ignored import ignored_reason
from wisardq.config.presets import PRESETS, ROBOTS, AgentConfig, preset_body
from wisardq.knowledge import OTHER_ROBOT
from wisardq.rl.intrinsic import REWARD_MODES
from wisardq.rl.learners import LEARNERS
from wisardq.sim.robot import SimRobot
from wisardq.sim.world import World
from wisardq.wnn.autowisard import AT_CAP_RULES, SCORES
from wisardq.wnn.state_makers import STATE_MAKERS


@dataclass(frozen=True)
class Param:
    """A settable parameter: ``section.field`` with its value type (float, int, bool, or str from
    ``choices``; theta may be null)."""

    name: str
    kind: type
    nullable: bool = False
    robots: tuple[str, ...] = ROBOTS
    choices: tuple[str, ...] = ()

    @property
    def section(self) -> str:
        """The AgentConfig section (``autowisard``, ...), ``robot``, or ``agent`` for a top-level key (``reward``)."""
        return self.name.split(".", 1)[0] if "." in self.name else "agent"

    @property
    def field(self) -> str:
        return self.name.split(".", 1)[1] if "." in self.name else self.name

    @property
    def permission(self) -> bool:
        """True for a permission of how knowledge loads (:data:`PERMISSIONS`), not a parameter of the run."""
        return self.section in PERMISSIONS

    @property
    def shape(self) -> bool:
        """True when the value changes array shapes or the compiled loop (runs of different values cannot
        share a batch)."""
        return self.name in ("autowisard.tuple_size", "autowisard.max_classes", "qlearning.max_states", "reward",
                             "intrinsic.slots", "state_maker", "learner")


PARAMS: dict[str, Param] = {
    p.name: p
    for p in (
        Param("autowisard.tuple_size", int),
        Param("autowisard.w_min", float),
        Param("autowisard.w_max", float),
        Param("autowisard.theta", float, nullable=True),
        Param("autowisard.partial", bool),
        Param("autowisard.score", str, choices=SCORES),
        Param("autowisard.at_cap", str, choices=AT_CAP_RULES),
        Param("autowisard.bleaching", bool),
        Param("autowisard.max_classes", int),  # qlearning.max_states follows it
        Param("qlearning.alpha", float),
        Param("qlearning.gamma", float),
        Param("qlearning.epsilon", float),
        Param("qlearning.epsilon_end", float, nullable=True),
        Param("qlearning.epsilon_cycles", int),
        Param("qlearning.max_states", int),  # the same cap, from the Q table's side: max_classes follows it
        Param("encoder.threshold", float),
        Param("rewards.hit", float),
        Param("rewards.forward", float),
        Param("rewards.spin_same", float),
        Param("rewards.spin_opposite", float),
        Param("reward", str, choices=REWARD_MODES),  # the paper's table or the intrinsic reward (issue 16)
        Param("intrinsic.block", float),
        Param("intrinsic.place", float),
        Param("intrinsic.cell_m", float),
        Param("intrinsic.novelty", float),
        Param("intrinsic.decay", float),
        Param("intrinsic.slots", int),
        Param("state_maker", str, choices=STATE_MAKERS),  # the pairing (issue 16; docs/pairings.md)
        Param("learner", str, choices=LEARNERS),
        Param("state_options.radius", int),
        Param("learner_options.lambda_", float),
        Param("learner_options.planning_steps", int),
        Param("robot.step_m", float),
        Param("robot.spin_deg", float),
        Param("robot.radius_m", float),
        Param("robot.max_range_m", float),
        Param("robot.touch_reach_m", float, robots=("ev3",)),
        Param("robot.beam_deg", float, robots=("sonar13",)),
        Param(OTHER_ROBOT, bool),  # knowledge of another robot it can read (docs/robots.md; issue 27)
    )
}
PERMISSIONS = ("knowledge",)  # sections of permissions to load knowledge, not parameters (the module docstring)
SECTIONS = ("autowisard", "qlearning", "encoder", "rewards", "intrinsic", "state_options", "learner_options", "robot",
            *PERMISSIONS)  # fmt: skip
AGENT_SECTIONS = ("autowisard", "qlearning", "encoder", "rewards", "intrinsic", "state_options", "learner_options")
TOP_LEVEL = tuple(name for name in PARAMS if "." not in name)  # AgentConfig's own fields, e.g. reward

Setting = dict[str, Any]  # parameter name -> value (already of the parameter's type)


def suggest(word: str, choices: list[str] | tuple[str, ...]) -> str:
    """`` (did you mean 'x'?)`` for the closest choice, or an empty string."""
    close = difflib.get_close_matches(word, list(choices), n=1, cutoff=0.6)
    return f" (did you mean {close[0]!r}?)" if close else ""


def is_int(v: Any) -> bool:
    return isinstance(v, int) and not isinstance(v, bool)


def is_number(v: Any) -> bool:
    return (isinstance(v, int | float) and not isinstance(v, bool)) and math.isfinite(v)


def lookup(name: Any, robot: str) -> Param:
    """The parameter called ``name`` for this robot, or raise ValueError saying what exists."""
    if not isinstance(name, str) or name not in PARAMS:
        text = str(name)
        section = text.split(".", 1)[0]
        if section not in SECTIONS:
            raise ValueError(
                f"unknown parameter {text!r}{suggest(text, list(PARAMS))}: expected SECTION.FIELD with SECTION "
                f"one of {', '.join(SECTIONS)}, or one of {', '.join(TOP_LEVEL)}"
            )
        fields = [n for n in PARAMS if n.startswith(section + ".")]
        raise ValueError(f"unknown parameter {text!r}{suggest(text, fields)}; {section} has: {', '.join(fields)}")
    p = PARAMS[name]
    if robot in ROBOTS and robot not in p.robots:
        raise ValueError(f"{name} applies to the {'/'.join(p.robots)} robot only, not {robot}")
    return p


def coerce(p: Param, v: Any) -> Any:
    """The value as the parameter's type, or raise ValueError saying what was expected."""
    if v is None and p.nullable:
        return None
    if p.kind is bool:
        if isinstance(v, bool):
            return v
        raise ValueError(f"expected true or false, got {v!r}")
    if p.kind is str:
        if v in p.choices:
            return v
        raise ValueError(f"expected one of {', '.join(p.choices)}, got {v!r}")
    if p.kind is int:
        if is_int(v) or (isinstance(v, float) and v.is_integer()):
            return int(v)
        raise ValueError(f"expected an integer, got {v!r}")
    if is_number(v):
        return float(v)
    raise ValueError(f"expected a finite number{' or null' if p.nullable else ''}, got {v!r}")


def scalar(text: str) -> Any:
    """A command-line value as the scalar YAML would read: null, true/false, an integer, a number or a string."""
    t = text.strip()
    low = t.lower()
    if low in ("null", "none", "~"):
        return None
    if low in ("true", "false"):
        return low == "true"
    try:
        return int(t)
    except ValueError:
        pass
    try:
        return float(t)
    except ValueError:
        return t


def parse_assignments(items: list[str] | None, robot: str, option: str = "--set") -> Setting:
    """``["KEY=VALUE", ...]`` as a setting for ``robot``; raise ValueError naming the item and what was expected.

    Every problem is reported, one per line; a key given twice is an error.
    """
    setting: Setting = {}
    problems: list[str] = []
    for item in items or []:
        key, eq, raw = item.partition("=")
        key = key.strip()
        if not eq or not key:
            problems.append(f"{option} {item!r}: expected KEY=VALUE, e.g. qlearning.alpha=0.2")
            continue
        try:
            p = lookup(key, robot)
            value = coerce(p, scalar(raw))
        except ValueError as e:
            problems.append(f"{option} {item}: {e}")
            continue
        if p.name in setting:
            problems.append(f"{option} {item}: {p.name} is set twice")
            continue
        setting[p.name] = value
    if problems:
        raise ValueError("\n".join(problems))
    return setting


def with_reward(items: list[str] | None, reward: str | None) -> list[str]:
    """``--set`` items with ``--reward MODE`` in front, as ``reward=MODE`` (one key, one way to check it)."""
    return ([f"reward={reward}"] if reward is not None else []) + list(items or [])


def check_mapping(raw: Any, robot: str) -> Setting:
    """A stored setting (a JSON/YAML mapping of key -> value) checked against the table; ValueError if wrong."""
    if not isinstance(raw, dict):
        raise ValueError(f"expected a mapping of parameter: value, got {type(raw).__name__}")
    out: Setting = {}
    for name, v in raw.items():
        p = lookup(name, robot)
        if p.permission:  # given to load knowledge, never recorded with what was learned
            raise ValueError(f"{name}: a permission of wisardq run --set, never recorded in a file")
        try:
            out[p.name] = coerce(p, v)
        except ValueError as e:
            raise ValueError(f"{name}: {e}") from None
    return out


def split(setting: Setting) -> tuple[Setting, Setting]:
    """(the agent's keys, the ``robot.*`` keys); permissions (:func:`permissions`) are neither."""
    agent = {n: v for n, v in setting.items() if PARAMS[n].section != "robot" and not PARAMS[n].permission}
    return agent, {n: v for n, v in setting.items() if PARAMS[n].section == "robot"}


def permissions(setting: Setting) -> tuple[Setting, Setting]:
    """(the setting without its permissions, the permissions: ``knowledge.other_robot``)."""
    return ({n: v for n, v in setting.items() if not PARAMS[n].permission},
            {n: v for n, v in setting.items() if PARAMS[n].permission})  # fmt: skip


def parse_permissions(items: list[str] | None, command: str) -> Setting:
    """The ``--set`` items of a command that takes no parameters, only permissions (``wisardq eval``,
    ``wisardq view``); any other key is refused naming it (ValueError)."""
    setting = parse_assignments(items, "")  # no robot yet: a permission fits every robot
    others = permissions(setting)[0]
    if others:
        allowed = ", ".join(n for n, p in PARAMS.items() if p.permission)
        raise ValueError(f"--set {describe(others)}: refused: {command} takes only {allowed}, a permission to load "
                         "knowledge; the agent's and the body's keys are wisardq run's")  # fmt: skip
    return setting


def permission_unused(setting: Setting) -> str | None:
    """Why runs that load no knowledge file refuse the setting's permissions; None when it has none."""
    names = [n for n in setting if PARAMS[n].permission]
    if not names:
        return None
    return (f"{', '.join(names)} permits how a knowledge file loads (wisardq run --knowledge FILE, wisardq eval), "
            "and these runs load none: leave it out")


def current(config: AgentConfig, name: str) -> Any:
    """The value an agent configuration has for an agent key (not ``robot.*``)."""
    p = PARAMS[name]
    return getattr(config, p.field) if p.section == "agent" else getattr(getattr(config, p.section), p.field)


def agent_config(base: AgentConfig, setting: Setting) -> AgentConfig:
    """``base`` with the agent parameters of ``setting`` (``robot.*`` are left out, see :func:`robot_params`, and
    so are permissions)."""
    by_section: dict[str, dict[str, Any]] = {}
    for name, value in setting.items():
        p = PARAMS[name]
        if p.section != "robot":
            by_section.setdefault(p.section, {})[p.field] = value
    parts: dict[str, Any] = dict(by_section.get("agent", {}))
    for section in AGENT_SECTIONS:
        if section in by_section:
            parts[section] = dataclasses.replace(getattr(base, section), **by_section[section])
    # one Q row per state: whichever side of the cap is given, the other follows (both given: AgentConfig checks)
    aw_cap = by_section.get("autowisard", {}).get("max_classes")
    q_cap = by_section.get("qlearning", {}).get("max_states")
    if aw_cap is not None and q_cap is None:
        parts["qlearning"] = dataclasses.replace(parts.get("qlearning", base.qlearning), max_states=aw_cap)
    if q_cap is not None and aw_cap is None:
        parts["autowisard"] = dataclasses.replace(parts.get("autowisard", base.autowisard), max_classes=q_cap)
    return dataclasses.replace(base, **parts) if parts else base


def robot_params(setting: Setting, preset: str | None = None) -> dict[str, Any]:
    """The ``robot.*`` keys of a setting as :class:`~wisardq.sim.robot.SimRobot` keywords, on top of
    the body the preset implies (:func:`~wisardq.config.presets.preset_body`) when ``preset`` is given."""
    own = {PARAMS[n].field: v for n, v in setting.items() if PARAMS[n].section == "robot"}
    return {**preset_body(preset), **own}


def check_setting(robot: str, preset: str, world: World, setting: Setting,
                  body: dict[str, Any] | None = None) -> str | None:  # fmt: skip
    """None if the agent and robot accept the setting, else what they said; a key the resulting agent never
    reads (:func:`~wisardq.config.ignored.ignored_reason`, e.g. intrinsic.block under the reward table) is
    refused too, and so is a permission (:func:`permission_unused`: these runs load no knowledge). ``body``: a
    Table 1 / Table 4 robot file's body (RobotDef.body), under the preset's and the setting's, as
    :func:`wisardq.loop.session.make_robot` builds it."""
    try:
        cfg = agent_config(PRESETS[preset], setting)
        cfg.with_seed(0)
        SimRobot(world, robot, seed=0, **{**(body or {}), **robot_params(setting, preset)})
    except (ValueError, TypeError) as e:
        return str(e)
    if why := permission_unused(setting):
        return why
    for name in setting:
        reason = ignored_reason(name, cfg)
        if reason is not None:
            return reason
    return None


def describe(setting: Setting) -> str:
    """``key=value, ...`` as on the command line."""
    return ", ".join(f"{k}={_text(v)}" for k, v in setting.items())


def _text(v: Any) -> str:
    if v is None:
        return "null"
    if isinstance(v, bool):
        return "true" if v else "false"
    return str(v)
