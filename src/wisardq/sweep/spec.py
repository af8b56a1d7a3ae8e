"""Sweep specs: the YAML file behind ``wisardq sweep``, validated with errors that name file, line and key.

::

    robot: sonar13                 # sonar13, ev3, a built-in robot file (sonar13-fine) or a robot-file path
    # robots: [sonar13, sonar13-fine, my-bot.yaml]   # ... or an axis of robots (not both)
    preset: paper-sim              # optional; each robot's own default preset (wisardq run's) by default
    worlds: [env1, env2]           # built-in names or YAML paths (relative to this file)
    cycles: 500                    # optional; 500 for sonar13 and robot files, 250 for ev3
    seeds: 20                      # 20 -> seeds 0..19; or a list [3, 7]; or {from: 100, count: 20}
    fixed:                         # optional: the same value in every run
      qlearning.alpha: 0.2
    grid:                          # the cartesian product of these values ...
      autowisard.tuple_size: [2, 3]
      autowisard.w_min: {linspace: [0.6, 0.8, 3]}
      robot.spin_deg: {from: 15, to: 45, step: 15}
    # random:                      # ... or a seeded random sample
    #   samples: 50
    #   seed: 1
    #   params:
    #     qlearning.epsilon: {uniform: [0.0, 0.3]}
    #     encoder.threshold: {loguniform: [0.02, 0.2]}
    #     autowisard.tuple_size: {choice: [2, 3, 5]}
    #     autowisard.max_classes: {int: [32, 128]}
    invalid: error                 # or skip: drop settings the agent or robot refuses (e.g. w_min >= w_max)

A setting is one assignment of the swept parameters; a run is one setting in one world with one seed.
The shape of the file (these keys and their types) is checked by pydantic models (:class:`_Document`,
through :mod:`wisardq.files.yaml_schema` like the world files); what a parameter key means and which values
it takes, by the one table of keys in :mod:`wisardq.config.settings` (``lookup``, ``coerce``).
Limits (issue 15): the file is read through :mod:`wisardq.files.safe_read` and :mod:`wisardq.files.safe_yaml`
(at most MAX_SPEC_BYTES, no aliases, bounded depth), and a spec names at most :data:`MAX_WORLDS`
worlds, :data:`MAX_SEEDS` seeds, :data:`MAX_VALUES` values per grid parameter, :data:`MAX_SETTINGS`
settings and :data:`MAX_RUNS` runs, so a spec is checked in seconds and small memory.
Every setting is checked up front by building its agent configuration and robot, so a value the
agent would refuse is an error before any work (or, with ``invalid: skip``, a dropped setting).
"""

from __future__ import annotations

import hashlib
import itertools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Any, Literal

from pydantic import BeforeValidator, Discriminator, Field, Tag, ValidationError, field_validator

from wisardq.config.ignored import ignored_reason
from wisardq.config.presets import DEFAULT_PRESET, FILE_ROBOT, PRESETS, ROBOTS, AgentConfig, for_pattern, robot_mismatch
from wisardq.config.settings import (  # the parameter table (shared with ``run --set``)
    PARAMS,
    SECTIONS,
    Param,
    Setting,
    agent_config,
    check_setting,
    lookup,
    permission_unused,
    robot_params,
)
from wisardq.config.settings import coerce as _coerce
from wisardq.config.settings import is_int as _is_int
from wisardq.config.settings import is_number as _is_number
from wisardq.config.settings import suggest as _suggest
from wisardq.errors import RobotFileError, SpecError, UsageError
from wisardq.files import safe_read
from wisardq.files.yaml_schema import KeyPath, Problem, Problems, StrictModel, read_document, shown
from wisardq.loop.session import DEFAULT_CYCLES, MAX_CYCLES, make_body
from wisardq.sim.robot_file import RobotDef, builtin_robots, load_robot
from wisardq.sim.world import WORLDS_DIR, World, WorldError, builtin_worlds, read_world_bytes, world_from_bytes

DISTRIBUTIONS = ("uniform", "loguniform", "int", "choice")
MAX_RUNS = 10_000_000
MAX_SETTINGS = 100_000  # each is checked up front by building its agent and robot (about 50 us each)
MAX_SEEDS = 100_000
MAX_VALUES = 100_000  # values of one grid parameter
MAX_WORLDS = 100
MAX_ROBOTS = 100
# The parameters (PARAMS, Param, SECTIONS) and agent_config / robot_params / check_setting are in
# wisardq.config.settings: add a key there, with one Param line, and sweeps and ``wisardq run --set`` both take it.
__all__ = [
    "PARAMS",
    "SECTIONS",
    "Param",
    "RunSpec",
    "Setting",
    "Spec",
    "SpecError",
    "SpecRobot",
    "agent_config",
    "check_setting",
    "load_spec",
    "robot_params",
    "run_id",
    "shape_key",
]


@dataclass(frozen=True)
class RunSpec:
    """One run of a sweep: a setting (by index) in a world with a seed; ``run_id`` is stable across restarts."""

    run_id: str
    setting: int
    world: str
    seed: int
    robot: str = ""  # the robot's name (Spec.robots); "" : the spec's one robot


@dataclass(frozen=True)
class SpecRobot:
    """One robot of a sweep: the paper's ``sonar13`` / ``ev3`` (``robot_def`` None, as before robot files), or a
    robot file (a built-in one by name, or a path) run as ``wisardq run --robot`` runs it."""

    name: str  # the table's robot column: sonar13, ev3 or the robot file's name
    kind: str  # the body and encoder the runs build: sonar13, ev3, or FILE_ROBOT (the general sensor model)
    preset: str  # the spec's preset, else this robot's default (wisardq run's)
    cycles: int  # the spec's cycles, else this robot's default
    robot_def: RobotDef | None = None  # None: the paper's built-in robot of ``kind``

    @property
    def key(self) -> str:
        """What the run ids and the fingerprint hold of the robot: its kind for a paper robot (the run ids
        of specs written before robot files), else its name and the digest of its definition."""
        d = self.robot_def
        return self.kind if d is None or d.paper else f"{d.name}:{d.digest}"

    @property
    def base(self) -> AgentConfig:
        """The preset's agent for this robot (a robot file's pattern: :func:`for_pattern`)."""
        if self.kind == FILE_ROBOT:
            assert self.robot_def is not None
            return for_pattern(PRESETS[self.preset], self.robot_def.pattern_bits)
        return PRESETS[self.preset]


@dataclass
class Spec:
    path: Path
    robot: str  # the first robot's name (the only one without a robots axis)
    preset: str  # the first robot's preset
    worlds: dict[str, World]  # world name -> loaded world, in spec order
    world_digests: dict[str, str]
    cycles: int
    seeds: list[int]
    fixed: Setting
    swept: list[str]  # names of the parameters that vary, in spec order
    settings: list[Setting]  # fixed + swept values of each setting
    skipped: list[tuple[Setting, str]]  # with invalid: skip, the settings dropped and why
    robots: dict[str, SpecRobot] = field(default_factory=dict)  # name -> robot, in spec order (empty: sonar13)
    robot_axis: bool = False  # robots: was given (a list, even of one)

    def __post_init__(self) -> None:
        if not self.robots:  # a Spec made by hand, as before robot files: its one paper robot
            self.robots = {self.robot: SpecRobot(self.robot, self.robot, self.preset, self.cycles)}

    def robot_of(self, run: RunSpec) -> SpecRobot:
        return self.robots[run.robot] if run.robot else next(iter(self.robots.values()))

    @property
    def params(self) -> list[str]:
        """Columns of the table: fixed parameters, then swept ones."""
        return [*self.fixed, *[p for p in self.swept if p not in self.fixed]]

    @property
    def fingerprint(self) -> str:
        """Short hash of everything that defines the runs and their results (not of the YAML layout)."""
        one = next(iter(self.robots.values()))
        body: dict[str, Any] = {
            "robot": one.key,
            "preset": self.preset,
            "worlds": self.world_digests,
            "cycles": self.cycles,
            "seeds": self.seeds,
            "settings": self.settings,
        }
        if self.robot_axis:  # one (robot, preset, cycles) per robot; a spec without the axis hashes as before
            body["robot"] = [[r.key, r.preset, r.cycles] for r in self.robots.values()]
        return hashlib.sha256(_canonical(body).encode()).hexdigest()[:16]

    def runs(self) -> list[RunSpec]:
        """Every run, grouped so that runs that can share a batch (same world, same shapes) are adjacent."""
        out = []
        order = sorted(range(len(self.settings)), key=lambda i: shape_key(self.settings[i]))
        for robot in self.robots:
            for world in self.worlds:
                for i in order:
                    for seed in self.seeds:
                        out.append(RunSpec(run_id(self, i, world, seed, robot), i, world, seed, robot))
        return out


def _canonical(obj: Any) -> str:
    return json.dumps(obj, sort_keys=True, separators=(",", ":"), allow_nan=False)


def run_id(spec: Spec, setting: int, world: str, seed: int, robot: str = "") -> str:
    r = spec.robots[robot] if robot else next(iter(spec.robots.values()))
    body = {
        "robot": r.key,
        "preset": r.preset,
        "world": spec.world_digests[world],
        "cycles": r.cycles,
        "seed": seed,
        "setting": spec.settings[setting],
    }
    return hashlib.sha256(_canonical(body).encode()).hexdigest()[:20]


def shape_key(setting: Setting) -> tuple[int, int]:
    """(tuple_size, max_classes): runs with the same key can run in one batched call."""
    return (
        int(setting.get("autowisard.tuple_size", -1) or -1),
        int(setting.get("autowisard.max_classes", -1) or -1),
    )


# -------------------------------------------------------------------------------------------- loading


# The shape of the document (keys and their types) is checked by these models; what a parameter key
# means and which values it takes is wisardq.config.settings' business (lookup, coerce), checked afterwards.


class _SeedRange(StrictModel):
    start: int = Field(alias="from")
    count: int


def _seeds_form(v: Any) -> str | None:
    """Which of the three forms of ``seeds`` this is (None: none of them)."""
    if isinstance(v, list):
        return "list"
    if isinstance(v, dict):
        return "range"
    return "count" if isinstance(v, int) and not isinstance(v, bool) else None


_Seeds = Annotated[
    Annotated[int, Tag("count")]
    | Annotated[list[int], Field(max_length=MAX_SEEDS), Tag("list")]
    | Annotated[_SeedRange, Tag("range")],
    Discriminator(_seeds_form),
]
_Worlds = Annotated[
    list[str],
    BeforeValidator(lambda v: [v] if isinstance(v, str) else v),  # one world may be written without a list
    Field(min_length=1, max_length=MAX_WORLDS),
]
_Robots = Annotated[
    list[str],
    BeforeValidator(lambda v: [v] if isinstance(v, str) else v),  # as worlds: one robot may go without a list
    Field(min_length=1, max_length=MAX_ROBOTS),
]
_Mapping = dict[Any, Any]  # parameter -> values: the keys are checked by wisardq.config.settings.lookup


class _Random(StrictModel):
    samples: int
    seed: int = 0
    params: Annotated[_Mapping, Field(min_length=1)]


class _Document(StrictModel):
    robot: str | None = None  # one of robot and robots is required (checked in _structure)
    preset: str | None = None
    worlds: _Worlds
    cycles: int | None = None
    seeds: _Seeds
    fixed: _Mapping | None = None
    grid: Annotated[_Mapping, Field(min_length=1)] | None = None  # None: not a grid sweep
    random: _Random | None = None  # None: not a random sweep
    invalid: Literal["error", "skip"] = "error"
    robots: _Robots | None = None  # last, so the keys an error lists begin as they did before the axis

    @field_validator("grid", "random", mode="before")
    @classmethod
    def _not_null(cls, v: Any) -> Any:
        if v is None:  # "grid:" with nothing under it is a mistake, not "no grid" (absent keys skip this)
            raise ValueError("null")
        return v


TOP_KEYS = tuple(_Document.model_fields)  # robot, preset, worlds, cycles, seeds, fixed, grid, random, invalid, robots
RANDOM_KEYS = tuple(_Random.model_fields)  # samples, seed, params
_EXPECTED = {
    "robot": f"one of {', '.join(ROBOTS)}, a built-in robot file or a robot-file path",
    "robots": "a non-empty list of robots (names or robot-file paths)",
    "preset": f"one of {', '.join(PRESETS)}",
    "worlds": "a world name or a non-empty list of them",
    "cycles": f"a positive integer (at most {MAX_CYCLES:.0e})",
    "seeds": "a count, a list of seeds or {from: S, count: N}",
    "from": "an integer >= 0",
    "count": f"an integer in [1, {MAX_SEEDS}]",
    "fixed": "a mapping of parameter: value",
    "grid": "a mapping of parameter: values",
    "random": f"a mapping with keys {', '.join(RANDOM_KEYS)}",
    "samples": f"an integer in [1, {MAX_SETTINGS}]",
    "seed": "an integer seed in [0, 2**64)",
    "params": "a mapping of parameter: distribution",
    "invalid": "error or skip",
}


_KEYS: dict[KeyPath, tuple[str, ...]] = {(): TOP_KEYS, ("random",): RANDOM_KEYS, ("seeds",): ("from", "count")}


def _spec_error(message: str, source: str, problems: list[Problem]) -> SpecError:
    return SpecError(message)


def _expected(path: KeyPath) -> str:
    if len(path) == 2 and isinstance(path[1], int):  # an item of a list
        items = {"worlds": "a world name or path", "robots": "a robot name or robot-file path",
                 "seeds": "a seed, an integer in [0, 2**64)"}  # fmt: skip
        return items.get(str(path[0]), "")
    return _EXPECTED.get(str(path[-1]), "") if path else "a mapping with keys " + ", ".join(TOP_KEYS)


def _structure(problems: Problems, data: Any) -> _Document | None:
    """The document checked against :class:`_Document`; None (and problems added) if it does not fit."""
    if not isinstance(data, dict):
        problems.add((), f"expected {_expected(())}, got {type(data).__name__}")
        return None
    if "grid" in data and "random" in data:
        problems.add(("random",), "use either grid or random, not both")
    if "robot" in data and "robots" in data:
        problems.add(("robots",), "use either robot (one robot) or robots (an axis of them), not both")
    elif "robot" not in data and "robots" not in data:
        problems.add((), "missing key 'robot' (or 'robots', a list of them)")
    try:
        doc = _Document.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc: KeyPath = tuple(err["loc"])
            if loc[:1] == ("seeds",) and len(loc) > 1:
                loc = (loc[0], *loc[2:])  # pydantic puts the form's tag after "seeds"; the YAML has none
            kind = err["type"]
            if kind in ("extra_forbidden", "invalid_key"):
                loc = (*loc[:-1], str(loc[-1]))
                keys = _KEYS.get(loc[:-1], TOP_KEYS)
                problems.add(loc, f"unknown key{_suggest(str(loc[-1]), keys)}; expected one of {', '.join(keys)}")
            elif kind == "missing":
                problems.add(loc[:-1], f"missing key {loc[-1]!r}")

            elif kind == "too_long":  # the limits of issue 15, before anything is loaded or expanded
                limit = err.get("ctx", {}).get("max_length")
                problems.add(loc, f"{len(err['input'])} {loc[-1]}: the limit is {limit}")
            else:
                problems.add(loc, f"expected {_expected(loc)}, got {shown(err['input'])}")
        return None
    return None if problems else doc


def _param(r: Problems, path: KeyPath, name: Any, robots: list[SpecRobot]) -> Param | None:
    """The parameter ``name`` if every robot of the sweep takes it (a robot file on the general sensor model
    takes no ``robot.*`` key: its body is its file's, as ``wisardq run --set`` says; no robot takes a permission
    such as ``knowledge.other_robot``)."""
    try:
        for robot in robots:
            p = lookup(name, robot.kind)
            if p.permission:  # a spec's runs start from no knowledge: nothing to permit, and never an axis
                r.add(path, f"refused: {permission_unused({p.name: None})}")
                return None
            if robot.kind == FILE_ROBOT and p.section == "robot":
                d = robot.robot_def
                assert d is not None
                r.add(path, f"refused: robot {d.name!r} ({d.source}) is a robot file on the general sensor model, "
                            "whose body is its file's: change its file instead")  # fmt: skip
                return None
        return lookup(name, robots[0].kind) if robots else None
    except ValueError as e:
        r.add(path, str(e))
        return None


def _values(r: Problems, path: KeyPath, p: Param, raw: Any) -> list[Any]:
    """Grid values: a list, {linspace: [a, b, n]} or {from: a, to: b, step: s} (inclusive)."""
    values: list[Any]
    if isinstance(raw, list):
        values = raw
        if len(values) > MAX_VALUES:
            r.add(path, f"{len(values)} values is too many for one parameter (the limit is {MAX_VALUES})")
            return []
    elif isinstance(raw, dict) and set(raw) == {"linspace"}:
        spec = raw["linspace"]
        if not (isinstance(spec, list) and len(spec) == 3 and all(_is_number(x) for x in spec)):
            r.add((*path, "linspace"), f"expected [start, stop, count], got {spec!r}")
            return []
        a, b, n = spec
        if not (_is_int(n) and 1 <= n <= MAX_VALUES):
            r.add((*path, "linspace"), f"count must be an integer in [1, {MAX_VALUES}], got {n!r}")
            return []
        values = [a + (b - a) * i / (n - 1) if n > 1 else a for i in range(n)]
        values = [round(v, 12) for v in values]
    elif isinstance(raw, dict) and set(raw) == {"from", "to", "step"}:
        a, b, s = raw["from"], raw["to"], raw["step"]
        if not all(_is_number(x) for x in (a, b, s)):
            r.add(path, f"from, to and step must be numbers, got {a!r}, {b!r}, {s!r}")
            return []
        if s <= 0 or b < a:
            r.add(path, f"need step > 0 and to >= from, got from {a}, to {b}, step {s}")
            return []
        n = math.floor((b - a) / s + 1e-9) + 1
        if n > MAX_VALUES:
            r.add(path, f"{n} values is too many for one parameter (the limit is {MAX_VALUES})")
            return []
        values = [round(a + i * s, 12) for i in range(n)]
    else:
        r.add(path, f"expected a list of values, {{linspace: [start, stop, count]}} or {{from, to, step}}, got {raw!r}")
        return []
    if not values:
        r.add(path, "no values")
        return []
    out = []
    for i, v in enumerate(values):
        try:
            out.append(_coerce(p, v))
        except ValueError as e:
            r.add((*path, i) if isinstance(raw, list) else path, str(e))
    if len(set(map(repr, out))) != len(out):
        r.add(path, f"repeated values in {out!r}")
    return out


def _distribution(r: Problems, path: KeyPath, p: Param, raw: Any) -> tuple[str, Any] | None:
    if not (isinstance(raw, dict) and len(raw) == 1 and next(iter(raw)) in DISTRIBUTIONS):
        r.add(path, f"expected one of {{uniform: [lo, hi]}}, {{loguniform: [lo, hi]}}, {{int: [lo, hi]}}, "
                    f"{{choice: [values]}}, got {raw!r}")  # fmt: skip
        return None
    kind, arg = next(iter(raw.items()))
    sub = (*path, kind)
    if kind == "choice":
        if not (isinstance(arg, list) and arg):
            r.add(sub, f"expected a non-empty list of values, got {arg!r}")
            return None
        try:
            return kind, [_coerce(p, v) for v in arg]
        except ValueError as e:
            r.add(sub, str(e))
            return None
    if not (isinstance(arg, list) and len(arg) == 2 and all(_is_number(x) for x in arg)):
        r.add(sub, f"expected [lo, hi] numbers, got {arg!r}")
        return None
    lo, hi = arg
    if not lo <= hi:
        r.add(sub, f"bad range: lo {lo} > hi {hi}")
        return None
    if kind == "int":
        if p.kind is not int or not (_is_int(lo) and _is_int(hi)):
            r.add(sub, f"int needs an integer parameter and integer bounds ({p.name} is {p.kind.__name__})")
            return None
    elif p.kind is not float:
        r.add(sub, f"{kind} needs a number parameter; {p.name} is {p.kind.__name__} (use choice)")
        return None
    if kind == "loguniform" and not lo > 0:
        r.add(sub, f"loguniform needs lo > 0, got {lo}")
        return None
    return kind, (lo, hi)


def _draw(rng: Any, kind: str, arg: Any) -> Any:
    if kind == "choice":
        return arg[rng.below(len(arg))]
    lo, hi = arg
    if kind == "int":
        return lo + rng.below(hi - lo + 1)
    u = rng.random()
    if kind == "uniform":
        return lo + (hi - lo) * u
    return math.exp(math.log(lo) + (math.log(hi) - math.log(lo)) * u)


def _seeds(r: Problems, raw: int | list[int] | _SeedRange) -> list[int]:
    """The seeds of the three forms (their shape is checked by :class:`_Document`), within the limits."""
    path: KeyPath = ("seeds",)
    if isinstance(raw, int):
        if raw < 1:
            r.add(path, f"a seed count must be >= 1, got {raw}")
            return []
        if raw > MAX_SEEDS:
            r.add(path, f"a seed count must be at most {MAX_SEEDS} (the limit), got {raw}")
            return []
        return list(range(raw))
    if isinstance(raw, _SeedRange):
        a, n = raw.start, raw.count
        if not (a >= 0 and 1 <= n <= MAX_SEEDS and a + n <= 2**64):
            r.add(path, f"expected from >= 0 and count in [1, {MAX_SEEDS}] (integers, below 2**64), "
                        f"got from {a!r}, count {n!r}")  # fmt: skip
            return []
        return list(range(a, a + n))
    if not raw:
        r.add(path, f"expected {_EXPECTED['seeds']}, got []")
        return []
    bad = [(i, s) for i, s in enumerate(raw) if not 0 <= s < 2**64]
    for i, s in bad:
        r.add((*path, i), f"a seed is an integer in [0, 2**64), got {s!r}")
    if len(set(raw)) != len(raw):
        r.add(path, "repeated seeds")
    return [] if bad else list(raw)


def _world_file(entry: str, base: Path) -> Path | None:
    if entry in builtin_worlds():
        return WORLDS_DIR / f"{entry}.yaml"
    p = Path(entry)
    p = p if p.is_absolute() else base / p
    return p if os.path.lexists(p) else None  # a FIFO or device is refused by type when loaded


def load_spec(path: str | Path) -> Spec:
    """Read and check a sweep spec; raises :class:`SpecError` naming the file, line and key of each problem.

    The steps, each adding the problems it finds, in this order: the document's shape
    (:func:`_document`, which raises at once), the robots, their presets and cycles (:func:`_robots`), the
    worlds (:func:`_worlds`), the seeds, the fixed values (:func:`_fixed`), the swept ones
    (:func:`_combos`); then, if all of that holds, each setting for each robot (:func:`_checked_settings`).
    """
    p = Path(path)
    doc, r = _document(p)
    robots = _robots(r, doc, p.parent)
    worlds, digests = _worlds(r, doc.worlds, p.parent)
    seeds = _seeds(r, doc.seeds)
    fixed = _fixed(r, doc.fixed or {}, robots)
    combos, swept = _combos(r, doc, robots, fixed, len(seeds), len(worlds) * max(len(robots), 1))
    r.raise_if_any()
    first_world = next(iter(worlds.values()))
    _fit(r, doc, robots, first_world)
    r.raise_if_any()
    settings, skipped = _checked_settings(r, doc, robots, first_world, fixed, combos)
    one = robots[0]
    return Spec(
        path=p,
        robot=one.name,
        preset=one.preset,
        worlds=worlds,
        world_digests=digests,
        cycles=one.cycles,
        seeds=seeds,
        fixed=fixed,
        swept=swept,
        settings=settings,
        skipped=skipped,
        robots={x.name: x for x in robots},
        robot_axis=doc.robots is not None,
    )


def _document(p: Path) -> tuple[_Document, Problems]:
    """The spec file read and checked against :class:`_Document` (keys and their types, duplicate keys
    found while reading), and the :class:`Problems` the later steps add to; raises if it does not fit."""
    data, _, r = read_document(p, limit=safe_read.MAX_SPEC_BYTES, kind="sweep spec", error=_spec_error)
    doc = _structure(r, data)
    r.raise_if_any()
    assert doc is not None
    return doc, r


def _robot_def(r: Problems, path: KeyPath, entry: str, base: Path) -> tuple[str, RobotDef | None] | None:
    """(kind, robot file) of a ``robot`` / ``robots`` entry: the paper's sonar13 and ev3 by name (no file, as
    before robot files), a built-in robot file by name, else a robot-file path (relative: to the spec's folder,
    as worlds are). None, with the problem added, if it does not load."""
    if entry in ROBOTS:
        return entry, None
    if entry in builtin_robots():
        target: str | Path = entry
    else:
        file = Path(entry)
        file = file if file.is_absolute() else base / file
        if not os.path.lexists(file):
            r.add(path, f"unknown robot {entry!r}: not a built-in robot ({', '.join(builtin_robots())}) and no such "
                        "file")  # fmt: skip
            return None
        target = file
    try:
        d = load_robot(target)
    except (RobotFileError, safe_read.FileRefused) as e:
        for line in str(e).splitlines():
            r.add(path, line)
        return None
    if d.paper and d.builtin_kind is not None:
        return d.builtin_kind, None  # the paper's own robot, whatever it was called: its runs are the paper's
    return d.builtin_kind or FILE_ROBOT, d


def _robots(r: Problems, doc: _Document, base: Path) -> list[SpecRobot]:
    """The robots (``robot``, or the ``robots`` axis), each with its preset (the spec's, else its default) and
    cycles (the spec's, else its default); a preset that cannot run a robot is refused naming both."""
    entries = [(("robot",), doc.robot)] if doc.robot is not None else [
        (("robots", i), e) for i, e in enumerate(doc.robots or [])]  # fmt: skip
    if doc.preset is not None and doc.preset not in PRESETS:
        r.add(("preset",), f"unknown preset {shown(doc.preset)}; expected one of {', '.join(PRESETS)}")
    if doc.cycles is not None and not 1 <= doc.cycles <= MAX_CYCLES:
        r.add(("cycles",), f"expected {_EXPECTED['cycles']}, got {doc.cycles!r}")
    out: list[SpecRobot] = []
    for path, entry in entries:
        got = _robot_def(r, path, entry, base)
        if got is None:
            continue
        kind, d = got
        name = d.name if d is not None else kind
        if any(x.name == name for x in out):
            r.add(path, f"two robots named {name!r}")
            continue
        preset = doc.preset if doc.preset is not None else DEFAULT_PRESET[kind]
        cycles = doc.cycles if doc.cycles is not None else DEFAULT_CYCLES.get(kind, 500)
        robot = SpecRobot(name, kind, preset, cycles, d)
        if preset in PRESETS:
            why = robot_mismatch(preset, kind)
            if why is None and kind == FILE_ROBOT:
                assert d is not None
                try:
                    robot.base.with_seed(0)
                except ValueError as e:  # as wisardq run --robot says it
                    why = f"preset {preset!r} cannot run robot {name!r} ({d.pattern_bits} pattern bits): {e}"
            if why is not None:
                r.add(("preset",) if doc.preset is not None else path, why)
                continue
        out.append(robot)
    return out


def _fit(r: Problems, doc: _Document, robots: list[SpecRobot], world: World) -> None:
    """Each robot file on the general sensor model built in the first world, as :func:`check_setting` builds a
    paper robot (its body does not depend on the setting: robot.* keys are refused for it)."""
    for i, robot in enumerate(robots):
        if robot.kind != FILE_ROBOT:
            continue
        try:
            make_body(world, FILE_ROBOT, 0, None, robot.preset, robot.robot_def)
        except (UsageError, ValueError) as e:
            r.add(("robot",) if doc.robot is not None else ("robots", i), f"robot {robot.name!r}: {e}")


def _worlds(r: Problems, entries: list[str], base: Path) -> tuple[dict[str, World], dict[str, str]]:
    """The worlds by name, in spec order, and each one's digest (``name:`` + sha256 of its file, for the
    run ids). Each file is read once: the world is built from the bytes that are digested."""
    worlds: dict[str, World] = {}
    digests: dict[str, str] = {}
    for i, entry in enumerate(entries):
        wpath: KeyPath = ("worlds", i)
        file = _world_file(entry, base)
        if file is None:
            r.add(
                wpath, f"unknown world {entry!r}: not a built-in world ({', '.join(builtin_worlds())}) and no such file"
            )
            continue
        try:
            raw = read_world_bytes(file)
            w = world_from_bytes(raw, file)
        except (WorldError, safe_read.FileRefused) as e:
            r.add(wpath, str(e))
            continue
        if w.name in worlds:
            r.add(wpath, f"two worlds named {w.name!r}")
            continue
        worlds[w.name] = w
        digests[w.name] = w.name + ":" + hashlib.sha256(raw).hexdigest()[:16]
    return worlds, digests


def _fixed(r: Problems, raw: _Mapping, robot: list[SpecRobot]) -> Setting:
    """The ``fixed`` values, each looked up in the parameter table and turned into its type."""
    fixed: Setting = {}
    for name, v in raw.items():
        prm = _param(r, ("fixed", str(name)), name, robot)
        if prm is not None:
            try:
                fixed[prm.name] = _coerce(prm, v)
            except ValueError as e:
                r.add(("fixed", prm.name), str(e))
    return fixed


def _combos(
    r: Problems, doc: _Document, robot: list[SpecRobot], fixed: Setting, n_seeds: int, n_worlds: int
) -> tuple[list[Setting], list[str]]:
    """The swept values of each setting (:func:`_grid` or :func:`_random`; one empty setting when
    nothing is swept) and the names of the swept parameters, in spec order."""
    if doc.grid is not None:
        return _grid(r, doc.grid, robot, fixed, n_seeds, n_worlds)
    if doc.random is not None:
        return _random(r, doc.random, robot, fixed)
    return [{}], []


def _grid(
    r: Problems, grid: _Mapping, robot: list[SpecRobot], fixed: Setting, n_seeds: int, n_worlds: int
) -> tuple[list[Setting], list[str]]:
    """The cartesian product of the grid's values, within :data:`MAX_SETTINGS` settings and
    :data:`MAX_RUNS` runs (x ``n_seeds`` x ``n_worlds``, worlds times robots); none if a parameter or the size
    has a problem."""
    axes: list[tuple[str, list[Any]]] = []
    for name, raw in grid.items():
        gpath: KeyPath = ("grid", str(name))
        prm = _param(r, gpath, name, robot)
        if prm is None:
            continue
        if prm.name in fixed:
            r.add(gpath, "is also in fixed")
            continue
        axes.append((prm.name, _values(r, gpath, prm, raw)))
    swept = [n for n, _ in axes]
    total = math.prod(len(v) for _, v in axes)
    if total > MAX_SETTINGS:
        r.add(("grid",), f"{total} settings is over the limit of {MAX_SETTINGS}")
    elif total * max(n_seeds, 1) * max(n_worlds, 1) > MAX_RUNS:
        r.add(("grid",), f"{total} settings x {n_seeds} seeds x {n_worlds} worlds (x robots) is over {MAX_RUNS} runs")
    elif all(v for _, v in axes):
        return [dict(zip(swept, vals, strict=True)) for vals in itertools.product(*(v for _, v in axes))], swept
    return [], swept


def _checked_settings(
    r: Problems, doc: _Document, robots: list[SpecRobot], world: World, fixed: Setting, combos: list[Setting]
) -> tuple[list[Setting], list[tuple[Setting, str]]]:
    """Each setting (the fixed values and one combination of swept ones) checked by building its agent
    and robot in ``world`` for every robot: kept, dropped with ``invalid: skip`` (for every robot, when one
    refuses it), or else the first refused one is an error. Raises if nothing is left; random samples are
    made distinct (a repeat would be a repeated run)."""
    settings: list[Setting] = []
    skipped: list[tuple[Setting, str]] = []
    checked: dict[str, str | None] = {}
    for c in combos:
        s = {**fixed, **c}
        key = _canonical(s)
        if key not in checked:
            checked[key] = next((p for robot in robots if (p := _check(robot, world, s)) is not None), None)
        problem = checked[key]
        if problem is None:
            settings.append(s)
        elif doc.invalid == "skip":
            skipped.append((s, problem))
        else:
            where = "fixed" if not c else ("grid" if doc.grid is not None else "random")
            vals = ", ".join(f"{k}={v!r}" for k, v in s.items())
            r.add((where,), f"the setting {vals} is refused: {problem} (pass invalid: skip to drop such settings)")
            break
    if not settings and not r:
        r.add((), f"every setting is refused ({len(skipped)} skipped), nothing to run")
    r.raise_if_any()
    if doc.random is not None:
        settings = list({_canonical(s): s for s in settings}.values())
    return settings, skipped


def _check(robot: SpecRobot, world: World, setting: Setting) -> str | None:
    """:func:`check_setting` for one robot of the sweep: a paper robot as before; a robot file's agent on its
    pattern (its body, built by :func:`_fit`, takes no setting); a Table 1 / 4 robot file with its body."""
    if robot.robot_def is None:
        return check_setting(robot.kind, robot.preset, world, setting)
    if robot.kind != FILE_ROBOT:
        return check_setting(robot.kind, robot.preset, world, setting, body=robot.robot_def.body())
    try:
        cfg = agent_config(robot.base, setting)
        cfg.with_seed(0)
    except (ValueError, TypeError) as e:
        return str(e)
    return next((why for name in setting if (why := ignored_reason(name, cfg)) is not None), None)


def _random(r: Problems, raw: _Random, robot: list[SpecRobot], fixed: Setting) -> tuple[list[Setting], list[str]]:
    from wisardq.rng import SplitMix64

    n, seed = raw.samples, raw.seed
    if not 1 <= n <= MAX_SETTINGS:
        r.add(("random", "samples"), f"expected {_EXPECTED['samples']}, got {n!r}")
        n = 0
    if not 0 <= seed < 2**64:
        r.add(("random", "seed"), f"expected {_EXPECTED['seed']}, got {seed!r}")
        seed = 0
    params = raw.params
    dists: list[tuple[str, str, Any]] = []
    for name, d in params.items():
        path: KeyPath = ("random", "params", str(name))
        prm = _param(r, path, name, robot)
        if prm is None:
            continue
        if prm.name in fixed:
            r.add(path, "is also in fixed")
            continue
        got = _distribution(r, path, prm, d)
        if got is not None:
            dists.append((prm.name, *got))
    if r:
        return [], []
    rng = SplitMix64(seed)
    combos = [{name: _draw(rng, kind, arg) for name, kind, arg in dists} for _ in range(n)]
    return combos, [name for name, _, _ in dists]
