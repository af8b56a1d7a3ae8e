"""Robot files: a robot's body, actions, sensors, encoding and noise as YAML (issue 27; docs/robots.md).

::

    robot: my-bot                    # the robot's name (recorded in knowledge.json)
    radius_m: 0.12                   # the round body
    step_m: 0.05                     # a forward move; below the diameter
    spin_deg: 30                     # a spin left / right
    sensors:                         # 1 to MAX_SENSORS sensors, angles from the heading (ccw +)
      - {kind: sonar, angle_deg: -90, range_m: 1.2, beam_deg: 10}
      - {kind: sonar, angle_deg: 0, range_m: 1.2, beam_deg: 10}
    encoding: {kind: thermometer, levels: 4}
    noise: {sigma_m: 0.02, dropout: 0.01}   # optional, seeded from the run's seed
    hit: stall                       # optional: stall (a blocked forward move, default) or bumper
    description: free text           # optional

Sensor kinds: ``sonar`` (a ray, or with ``beam_deg`` > 0 the nearest echo in a cone of that width),
``ultrasonic`` (the EV3's: the nearest of three rays at -beam/2, 0, +beam/2, as the EV3 model reads its
cone) and ``touch`` (a bumper: the body arc ``angle_deg`` +- ``beam_deg`` / 2, up to 180° wide, pressed when
an obstacle is less than ``range_m`` ahead, along the heading, of a point of it sampled every 5 degrees).

Encodings: ``table1`` (paper Table 1: exactly sonar13's 13 sonars), ``table4`` (Table 4: exactly the
EV3's ultrasonic and two bumpers) - both 30 bits, thresholded by the preset's ``encoder.threshold`` -
and the general ones, for any sensors: ``thermometer`` (``levels`` evenly spaced cuts over a sensor's
range, cut k = range * (k + 1) / (levels + 1), or explicit ``cuts_m``; bit k is 1 when the range
exceeds cut k) and ``threshold`` (one bit per range sensor, 1 when the range is at most
``threshold_m``). A sensor may carry its own ``levels`` or ``cuts_m``. A touch sensor is one bit
(pressed) in the general encodings; ``table1`` is sonar-only.

Noise, each on its own sub-stream of the run's seed (:data:`NOISE_STREAM`): a range reads plus
Gaussian noise of standard deviation ``sigma_m + sigma_rel * range`` (clipped to [0, range_m]);
with probability ``dropout`` a sensor hears nothing (a range reads ``range_m``, a bumper is not
pressed); with probability ``stale`` it repeats its last reading. ``hit: bumper`` also counts a
forward move after which a bumper is pressed as a hit.

:func:`load_robot` reads a built-in (``src/wisardq/sim/robots/*.yaml``) by name or a file by path; every
problem is a :class:`~wisardq.errors.RobotFileError` naming the file, line and key.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from collections.abc import Mapping
from dataclasses import dataclass
from itertools import pairwise
from pathlib import Path
from typing import Annotated, Any, Literal

import numpy as np
from pydantic import Field, Strict, ValidationError

from wisardq.errors import RobotFileError
from wisardq.files import safe_read
from wisardq.files.yaml_schema import KeyPath, Problem, Problems, StrictModel, parse_document, read_file

ROBOTS_DIR = Path(__file__).resolve().parent / "robots"
MAX_ROBOT_BYTES = 1_000_000
# Bounds of the general sensor model (loop/rollout.py, SENSE_FILE): a lidar of one ray per degree fits.
MAX_SENSORS = 360
MAX_LEVELS = 64  # thermometer cuts per sensor
MAX_PATTERN_BITS = 1024  # the pattern buffer of the fused rollout's general sensor model
TABLE_BITS = 30  # Tables 1 and 4: the paper's 6x5 maps
MAX_BEAM_DEG = 90.0  # as sim.robot: the cone kernels need cones narrower than 180°
MAX_TOUCH_BEAM_DEG = 180.0  # a bumper's arc is sampled, not cast as a cone: up to the whole front half
TOUCH_SAMPLE_DEG = 5.0  # a bumper's arc is sampled every 5° (as the EV3's)
NOISE_STREAM = 5  # sub-stream of the run's seed for sensor noise (wisardq.rng.derive_seed)

SENSOR_KINDS = ("sonar", "ultrasonic", "touch")
ENCODINGS = ("table1", "table4", "thermometer", "threshold")
HIT_RULES = ("stall", "bumper")

# The paper's bodies, as the built-in files describe them (and sim/robot.py lays out).
SONAR13_ANGLES = tuple(90.0 - 15.0 * k for k in range(13))
EV3_US_BEAM_DEG = 20.0  # rays at -10°, 0°, +10° (sim/robot.py, EV3_US_OFFSETS_DEG)
EV3_BUMPER_ANGLE_DEG = 32.5  # the arcs 5°..60° either side of the heading
EV3_BUMPER_BEAM_DEG = 55.0

# ---------------------------------------------------------------------------------------- schema

_Num = Annotated[float, Strict(), Field(allow_inf_nan=False)]
_Count = Annotated[int, Strict()]


class _Sensor(StrictModel):
    kind: Literal["sonar", "ultrasonic", "touch"]
    angle_deg: _Num
    range_m: _Num
    beam_deg: _Num = 0.0
    levels: _Count | None = None
    cuts_m: list[_Num] | None = None


class _Encoding(StrictModel):
    kind: Literal["table1", "table4", "thermometer", "threshold"]
    levels: _Count | None = None
    cuts_m: list[_Num] | None = None
    threshold_m: _Num | None = None


class _Noise(StrictModel):
    sigma_m: _Num = 0.0
    sigma_rel: _Num = 0.0
    dropout: _Num = 0.0
    stale: _Num = 0.0


class _Spec(StrictModel):
    robot: str
    description: str | None = None
    radius_m: _Num
    step_m: _Num
    spin_deg: _Num
    sensors: list[_Sensor]
    encoding: _Encoding
    noise: _Noise = Field(default_factory=_Noise)
    hit: Literal["stall", "bumper"] = "stall"


_EXPECTED = {
    "robot": "the robot's name, a string",
    "description": "a string",
    "radius_m": "the body radius in metres, > 0",
    "step_m": "the forward step in metres, > 0 and below the diameter",
    "spin_deg": "the spin angle in degrees, in (0, 180]",
    "sensors": f"a list of 1 to {MAX_SENSORS} sensors {{kind, angle_deg, range_m, beam_deg}}",
    "kind": "one of " + ", ".join(SENSOR_KINDS) + " (a sensor) or " + ", ".join(ENCODINGS) + " (the encoding)",
    "angle_deg": "degrees from the heading, counter-clockwise",
    "range_m": "metres, > 0 (a bumper's reach for touch)",
    "beam_deg": f"a beam width in degrees, in [0, {MAX_BEAM_DEG:g}] (a bumper's arc: [0, {MAX_TOUCH_BEAM_DEG:g}])",
    "levels": f"an integer number of thermometer levels in [1, {MAX_LEVELS}]",
    "cuts_m": f"a list of 1 to {MAX_LEVELS} increasing distances in metres",
    "threshold_m": "a distance in metres, > 0",
    "encoding": "{kind: " + "|".join(ENCODINGS) + ", levels | cuts_m | threshold_m}",
    "noise": "{sigma_m, sigma_rel, dropout, stale}",
    "sigma_m": "metres, >= 0",
    "sigma_rel": "a fraction of the range, >= 0",
    "dropout": "a probability in [0, 1]",
    "stale": "a probability in [0, 1]",
    "hit": "stall or bumper",
}
_KEYS = {
    "": sorted(_Spec.model_fields),
    "sensors": sorted(_Sensor.model_fields),
    "encoding": sorted(_Encoding.model_fields),
    "noise": sorted(_Noise.model_fields),
}


def _section(path: KeyPath) -> str:
    names = [p for p in path[:-1] if isinstance(p, str)]
    return names[-1] if names else ""


def _expected(path: KeyPath) -> str:
    names = [p for p in path if isinstance(p, str)]
    if not names:
        return "a mapping with keys " + ", ".join(_KEYS[""])
    if names[-1] == "sensors" and isinstance(path[-1], int):
        return "a mapping with keys " + ", ".join(_KEYS["sensors"])
    return _EXPECTED.get(names[-1], "")


def _robot_error(message: str, source: str, problems: list[Problem]) -> RobotFileError:
    return RobotFileError(message, source=source, problems=problems)


# ------------------------------------------------------------------------------------------ robot


@dataclass(frozen=True)
class SensorDef:
    """One sensor: its kind, direction from the heading, range (a bumper's reach), beam width, and the
    cuts its encoding compares a reading with (empty for table1 / table4)."""

    kind: str
    angle_deg: float
    range_m: float
    beam_deg: float
    cuts_m: tuple[float, ...] = ()

    @property
    def bits(self) -> int:
        return len(self.cuts_m)


@dataclass(frozen=True)
class NoiseDef:
    sigma_m: float = 0.0
    sigma_rel: float = 0.0
    dropout: float = 0.0
    stale: float = 0.0

    @property
    def none(self) -> bool:
        return self.sigma_m == 0.0 and self.sigma_rel == 0.0 and self.dropout == 0.0 and self.stale == 0.0


@dataclass(frozen=True)
class RobotDef:
    """A validated robot file. ``builtin_kind`` is ``sonar13`` / ``ev3`` for a Table 1 / Table 4 robot
    (it runs on the paper bodies' own kernels), else None (the general sensor model)."""

    name: str
    radius_m: float
    step_m: float
    spin_deg: float
    sensors: tuple[SensorDef, ...]
    encoding: str
    threshold_m: float | None
    noise: NoiseDef
    hit: str
    description: str | None
    source: str

    @property
    def builtin_kind(self) -> str | None:
        return {"table1": "sonar13", "table4": "ev3"}.get(self.encoding)

    @property
    def pattern_bits(self) -> int:
        if self.builtin_kind is not None:
            return TABLE_BITS
        return sum(s.bits for s in self.sensors)

    @property
    def pattern_shape(self) -> tuple[int, int]:
        """The grid a pattern is drawn in: Tables 1 and 4's 6x5, or a row per sensor of the general encodings."""
        if self.builtin_kind is not None:
            return 6, 5
        return len(self.sensors), max(s.bits for s in self.sensors)

    def pattern_grid(self, values: np.ndarray) -> np.ndarray:
        """A pattern (or a state's mental image) laid out in :attr:`pattern_shape`: sensor k on row k, a sensor
        with fewer bits leaving its row's end blank (0)."""
        rows, cols = self.pattern_shape
        if self.builtin_kind is not None:
            return np.asarray(values, dtype=float).reshape(rows, cols)
        grid = np.zeros((rows, cols))
        at = 0
        for k, sensor in enumerate(self.sensors):
            grid[k, : sensor.bits] = values[at : at + sensor.bits]
            at += sensor.bits
        return grid

    def definition(self) -> dict[str, Any]:
        """Everything that defines the robot's behaviour (not its source or description), as plain data."""
        return {
            "robot": self.name,
            "radius_m": self.radius_m,
            "step_m": self.step_m,
            "spin_deg": self.spin_deg,
            "sensors": [
                {"kind": s.kind, "angle_deg": s.angle_deg, "range_m": s.range_m, "beam_deg": s.beam_deg,
                 **({"cuts_m": list(s.cuts_m)} if s.cuts_m else {})}
                for s in self.sensors
            ],
            "encoding": {"kind": self.encoding, **({"threshold_m": self.threshold_m} if self.threshold_m else {})},
            "noise": {"sigma_m": self.noise.sigma_m, "sigma_rel": self.noise.sigma_rel,
                      "dropout": self.noise.dropout, "stale": self.noise.stale},
            "hit": self.hit,
        }

    @property
    def digest(self) -> str:
        """sha256 of :meth:`definition` as canonical JSON: the same robot whatever its file's layout."""
        text = json.dumps(self.definition(), sort_keys=True, separators=(",", ":"))
        return "sha256:" + hashlib.sha256(text.encode("utf-8")).hexdigest()

    @property
    def paper(self) -> bool:
        """True for the paper's own robots exactly (the built-in ``sonar13`` and ``ev3`` files): their runs
        are today's to the byte, so nothing about the robot file is recorded beyond the robot kind."""
        kind = self.builtin_kind
        return kind is not None and self.name == kind and self.digest == _builtin_digest(kind)

    @property
    def identity(self) -> tuple[str, str] | None:
        """(name, digest) a knowledge file records to tell this robot from others; None for a :attr:`paper` one."""
        return None if self.paper else (self.name, self.digest)

    def body(self) -> dict[str, Any]:
        """The :class:`~wisardq.sim.robot.SimRobot` keywords of a Table 1 / Table 4 robot, its kind left out:
        empty for a :attr:`paper` robot, whose body is the simulator's defaults (sim/params.py)."""
        if self.paper:
            return {}
        return {k: v for k, v in self.sim_params().items() if k != "kind"}

    def sim_params(self) -> dict[str, Any]:
        """The :class:`~wisardq.sim.robot.SimRobot` keywords of a Table 1 / Table 4 robot (its kind included)."""
        kind = self.builtin_kind
        if kind is None:
            raise ValueError(f"robot {self.name!r} has no paper body: its {self.encoding} encoding runs the general "
                             "sensor model")  # fmt: skip
        if kind == "sonar13":
            s = self.sensors[0]
            return {"kind": kind, "step_m": self.step_m, "spin_deg": self.spin_deg, "radius_m": self.radius_m,
                    "max_range_m": s.range_m, "beam_deg": s.beam_deg}  # fmt: skip
        us = next(s for s in self.sensors if s.kind == "ultrasonic")
        touch = next(s for s in self.sensors if s.kind == "touch")
        return {"kind": kind, "step_m": self.step_m, "spin_deg": self.spin_deg, "radius_m": self.radius_m,
                "max_range_m": us.range_m, "touch_reach_m": touch.range_m}  # fmt: skip


def robot_from_dict(data: Any, *, source: str = "<dict>", lines: Mapping[KeyPath, int] | None = None) -> RobotDef:
    """Validate a parsed robot mapping (the YAML format above): the schema, then the bounds and the
    pairing of sensors with the encoding, each reporting every problem it finds."""
    problems = Problems(source, lines or {}, _robot_error)
    spec = _validated(data, problems)
    _check_body(spec, problems)
    problems.raise_if_any()
    sensors, threshold = _encoded(spec, problems)
    problems.raise_if_any()
    n = spec.noise
    return RobotDef(name=spec.robot, radius_m=float(spec.radius_m), step_m=float(spec.step_m),
                    spin_deg=float(spec.spin_deg), sensors=sensors, encoding=spec.encoding.kind, threshold_m=threshold,
                    noise=NoiseDef(float(n.sigma_m), float(n.sigma_rel), float(n.dropout), float(n.stale)),
                    hit=spec.hit, description=spec.description, source=source)  # fmt: skip


def _validated(data: Any, problems: Problems) -> _Spec:
    if not isinstance(data, dict):
        problems.add((), f"expected {_expected(())}, got {type(data).__name__}")
        problems.raise_if_any()
    if isinstance(data.get("sensors"), list) and len(data["sensors"]) > MAX_SENSORS:
        # before the schema: 10,000 sensors are refused by their count, not checked one by one
        problems.add(("sensors",), f"{len(data['sensors'])} sensors: the limit is {MAX_SENSORS}")
        problems.raise_if_any()
    try:
        return _Spec.model_validate(data)
    except ValidationError as exc:
        for err in exc.errors():
            loc: KeyPath = tuple(err["loc"])
            if err["type"] == "extra_forbidden":
                allowed = _KEYS.get(_section(loc), [])
                problems.add(loc, f"unknown key {loc[-1]!r}; expected one of: {', '.join(allowed)}")
                continue
            if err["type"] == "literal_error":
                loc = tuple(p for p in loc if not (isinstance(p, str) and p.startswith("'")))
            what = err["msg"][0].lower() + err["msg"][1:]
            if err["type"] != "missing":
                what += f", got {err['input']!r}"
            hint = _expected(loc)
            problems.add(loc, what + (f" (expected {hint})" if hint and hint not in what else ""))
        problems.raise_if_any()
        raise AssertionError("unreachable: a validation error adds a problem") from None


def _check_body(spec: _Spec, problems: Problems) -> None:
    if not spec.robot.strip():
        problems.add(("robot",), "must not be empty (expected the robot's name)")
    for key in ("radius_m", "step_m"):
        v = getattr(spec, key)
        if not v > 0:
            problems.add((key,), f"must be > 0, got {v}")
    if spec.radius_m > 0 and spec.step_m >= 2 * spec.radius_m:
        problems.add(("step_m",), f"must be smaller than the diameter ({2 * spec.radius_m:g} m): a disc moving "
                     f"less than its diameter cannot pass through a thin wall, got {spec.step_m}")  # fmt: skip
    if not 0 < spec.spin_deg <= 180:
        problems.add(("spin_deg",), f"must be in (0, 180] degrees, got {spec.spin_deg}")
    if not spec.sensors:
        problems.add(("sensors",), f"no sensors: a robot needs at least one (expected {_EXPECTED['sensors']})")
    for i, s in enumerate(spec.sensors):
        if not s.range_m > 0:
            problems.add(("sensors", i, "range_m"), f"must be > 0, got {s.range_m} (expected {_EXPECTED['range_m']})")
        widest = MAX_TOUCH_BEAM_DEG if s.kind == "touch" else MAX_BEAM_DEG
        if not 0 <= s.beam_deg <= widest:
            problems.add(("sensors", i, "beam_deg"), f"must be in [0, {widest:g}] degrees, got {s.beam_deg}")
        if s.kind == "ultrasonic" and s.beam_deg == 0:
            problems.add(("sensors", i, "beam_deg"), "an ultrasonic sensor has a cone: must be > 0 (the EV3's is 20)")
    n = spec.noise
    for key in ("sigma_m", "sigma_rel"):
        if getattr(n, key) < 0:
            problems.add(("noise", key), f"must be >= 0, got {getattr(n, key)}")
    for key in ("dropout", "stale"):
        if not 0 <= getattr(n, key) <= 1:
            problems.add(("noise", key), f"must be a probability in [0, 1], got {getattr(n, key)}")


def _cuts(levels: int | None, cuts: list[float] | None, range_m: float, path: KeyPath,
          problems: Problems) -> tuple[float, ...] | None:  # fmt: skip
    """A range sensor's thermometer cuts from ``levels`` (evenly spaced) or ``cuts_m`` (explicit)."""
    if levels is not None and cuts is not None:
        problems.add(path, "give levels or cuts_m, not both")
        return None
    if levels is not None:
        if not 1 <= levels <= MAX_LEVELS:
            problems.add((*path, "levels"), f"must be in [1, {MAX_LEVELS}], got {levels}")
            return None
        return tuple(range_m * (k + 1) / (levels + 1) for k in range(levels))
    if cuts is not None:
        if not 1 <= len(cuts) <= MAX_LEVELS:
            problems.add((*path, "cuts_m"), f"must hold 1 to {MAX_LEVELS} cuts, got {len(cuts)}")
            return None
        if any(c <= 0 for c in cuts) or any(b <= a for a, b in pairwise(cuts)):
            problems.add((*path, "cuts_m"), f"must be increasing distances > 0, got {cuts}")
            return None
        if cuts[-1] >= range_m:
            problems.add((*path, "cuts_m"), f"cut {cuts[-1]} m is not below the sensor's range {range_m} m "
                         "(its bit would never change)")  # fmt: skip
            return None
        return tuple(float(c) for c in cuts)
    return None


def _encoded(spec: _Spec, problems: Problems) -> tuple[tuple[SensorDef, ...], float | None]:
    """The sensors with their encoding's cuts; a pairing the encoding cannot read is a problem."""
    enc = spec.encoding
    kind = enc.kind
    if kind in ("table1", "table4"):
        for key in ("levels", "cuts_m", "threshold_m"):
            if getattr(enc, key) is not None:
                problems.add(("encoding", key), f"{kind} takes its threshold from the preset (encoder.threshold), "
                             f"not {key}")  # fmt: skip
        for i, s in enumerate(spec.sensors):
            for key in ("levels", "cuts_m"):
                if getattr(s, key) is not None:
                    problems.add(("sensors", i, key), f"{kind} has no per-sensor {key}")
        _check_table(spec, problems)
        sensors = tuple(SensorDef(s.kind, float(s.angle_deg), float(s.range_m), float(s.beam_deg))
                        for s in spec.sensors)  # fmt: skip
        return sensors, None
    if kind == "thermometer" and enc.threshold_m is not None:
        problems.add(("encoding", "threshold_m"), "thermometer takes levels or cuts_m (threshold_m is the "
                     "threshold encoding's)")  # fmt: skip
    if kind == "threshold":
        for key in ("levels", "cuts_m"):
            if getattr(enc, key) is not None:
                problems.add(("encoding", key), f"threshold takes threshold_m, not {key}")
        if enc.threshold_m is None:
            problems.add(("encoding",), "threshold needs threshold_m (the distance at or under which a bit is 1)")
        elif not enc.threshold_m > 0:
            problems.add(("encoding", "threshold_m"), f"must be > 0, got {enc.threshold_m}")
    out: list[SensorDef] = []
    for i, s in enumerate(spec.sensors):
        cuts: tuple[float, ...] | None
        if s.kind == "touch":
            for key in ("levels", "cuts_m"):
                if getattr(s, key) is not None:
                    problems.add(("sensors", i, key), "a touch sensor is one bit (pressed): it has no " + key)
            cuts = (0.5,)  # the reading is 0.0 / 1.0: bit = reading > 0.5 = pressed
        elif kind == "threshold":
            for key in ("levels", "cuts_m"):
                if getattr(s, key) is not None:
                    problems.add(("sensors", i, key), f"the threshold encoding has no per-sensor {key}")
            cuts = (float(enc.threshold_m),) if enc.threshold_m is not None and enc.threshold_m > 0 else None
        elif s.levels is not None or s.cuts_m is not None:
            cuts = _cuts(s.levels, s.cuts_m, float(s.range_m), ("sensors", i), problems)
        elif enc.levels is not None or enc.cuts_m is not None:
            cuts = _cuts(enc.levels, enc.cuts_m, float(s.range_m), ("encoding",), problems)
        else:
            problems.add(("sensors", i), "the thermometer encoding needs levels or cuts_m (in encoding or on the "
                         "sensor)")  # fmt: skip
            cuts = None
        out.append(SensorDef(s.kind, float(s.angle_deg), float(s.range_m), float(s.beam_deg), cuts or ()))
    bits = sum(x.bits for x in out)
    if not problems and bits > MAX_PATTERN_BITS:
        problems.add(("encoding",), f"needs {bits} pattern bits: the fused rollout allows at most {MAX_PATTERN_BITS}")
    threshold = float(enc.threshold_m) if kind == "threshold" and enc.threshold_m is not None else None
    return tuple(out), threshold


def _check_table(spec: _Spec, problems: Problems) -> None:
    """Table 1 reads exactly sonar13's sonars, Table 4 exactly the EV3's ultrasonic and bumpers."""
    kind = spec.encoding.kind
    sensors = spec.sensors
    if spec.hit != "stall":
        problems.add(("hit",), f"{kind} is a paper body's encoding: its hit rule is stall, got {spec.hit!r}")
    if spec.noise != _Noise():
        problems.add(("noise",), f"{kind} robots are the paper's noiseless bodies: give noise with a thermometer or "
                     "threshold encoding")  # fmt: skip
    if kind == "table1":
        others = [(i, s.kind) for i, s in enumerate(sensors) if s.kind != "sonar"]
        for i, other in others:
            problems.add(("sensors", i, "kind"), f"table1 is a sonar-only encoding: it cannot encode a {other} "
                         "sensor (use thermometer or threshold)")  # fmt: skip
        if others:
            return
        angles = tuple(float(s.angle_deg) for s in sensors)
        if angles != SONAR13_ANGLES:
            problems.add(("sensors",), "table1 encodes sonar13's 13 sonars at angle_deg 90, 75, ..., -90 (S0..S12), "
                         f"got {len(sensors)} sonars at {list(angles)}")  # fmt: skip
        elif len({(s.range_m, s.beam_deg) for s in sensors}) != 1:
            problems.add(("sensors",), "table1's 13 sonars share one range_m and one beam_deg")
        return
    pattern = sorted((s.kind, float(s.angle_deg), float(s.beam_deg)) for s in sensors)
    want = sorted([("ultrasonic", 0.0, EV3_US_BEAM_DEG), ("touch", EV3_BUMPER_ANGLE_DEG, EV3_BUMPER_BEAM_DEG),
                   ("touch", -EV3_BUMPER_ANGLE_DEG, EV3_BUMPER_BEAM_DEG)])  # fmt: skip
    if pattern != want:
        problems.add(("sensors",), "table4 encodes the EV3's sensors: an ultrasonic at angle_deg 0 with beam_deg 20 "
                     f"and touch sensors at angle_deg +-{EV3_BUMPER_ANGLE_DEG:g} with beam_deg "
                     f"{EV3_BUMPER_BEAM_DEG:g}")  # fmt: skip
    elif len({s.range_m for s in sensors if s.kind == "touch"}) != 1:
        problems.add(("sensors",), "table4's two bumpers share one range_m (their reach)")


# -------------------------------------------------------------------------------------- loading


@functools.cache
def _builtin_digest(name: str) -> str:
    return load_robot(name).digest


def builtin_robots() -> list[str]:
    """Names of the built-in robot files (``src/wisardq/sim/robots/*.yaml``)."""
    return sorted(p.stem for p in ROBOTS_DIR.glob("*.yaml"))


def robot_path(name_or_path: str | Path) -> Path:
    """The file of a built-in robot name, or the path given.

    :raises RobotFileError: neither a built-in name nor an existing path.
    """
    text = str(name_or_path)
    if not isinstance(name_or_path, Path) and text in builtin_robots():
        return ROBOTS_DIR / f"{text}.yaml"
    path = Path(name_or_path)
    if not os.path.lexists(path):
        raise RobotFileError(f"unknown robot {text!r}: not a built-in robot ({', '.join(builtin_robots())}) and no "
                             "such file", source=text)  # fmt: skip
    return path


def load_robot(name_or_path: str | Path) -> RobotDef:
    """Load a built-in robot by name (:func:`builtin_robots`) or a robot file by path.

    :raises RobotFileError: unknown name, unreadable file, bad YAML, or any invalid key, naming file, line and key.
    """
    path = robot_path(name_or_path)
    raw = read_file(path, limit=MAX_ROBOT_BYTES, kind="robot", error=_robot_error)
    data, lines, problems = parse_document(raw, path, kind="robot", error=_robot_error)
    problems.raise_if_any()  # duplicate keys
    return robot_from_dict(data, source=str(path), lines=lines)


def robot_text(name_or_path: str | Path) -> str:
    """The YAML text of a robot (``wisardq robots show``), once it has loaded."""
    load_robot(name_or_path)
    return safe_read.read_text(robot_path(name_or_path), limit=MAX_ROBOT_BYTES, kind="robot")
