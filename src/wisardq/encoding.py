"""Sensor readings to binary patterns: the paper's 6x5 maps (Tables 1 and 4) and general encoders.

Patterns are 30 bits in row-major order of the 6x5 array: bit ``row * 5 + col``.

Table 1 (13 sonars, threshold t) holds every sonar twice, once as ``S <= t`` and once as
``S > t``, plus four cells fixed at 0; a pattern therefore always has exactly 13 ones. Table 4
(EV3) sets X cells when the ultrasonic reads under 30 cm, Y cells otherwise, L and R cells when
the front-left / front-right touch sensor is pressed.

Sensor faults (docs/reliability.md): a sonar range that is NaN or negative reads as "no echo"
(greater than any threshold) and +inf reads as far; an ultrasonic distance that is NaN, negative or
the 255 cm no-echo value reads as "no obstacle" (Y cells), because a brick must keep going on a
glitch rather than crash, and "far" is what an ultrasonic without an echo means.
"""

from __future__ import annotations

import numpy as np
from numba import njit

ROWS, COLS = 6, 5
PATTERN_BITS = ROWS * COLS

# Table 1 as (sensor, kind) per cell, row-major; kind "le" = S <= t, "gt" = S > t, None = fixed 0.
TABLE1: tuple[tuple[tuple[int, str] | None, ...], ...] = (
    ((5, "le"), (0, "gt"), (6, "le"), (7, "le"), (12, "gt")),
    ((4, "le"), (1, "gt"), None, (8, "le"), (11, "gt")),
    ((3, "le"), (2, "gt"), None, (9, "le"), (10, "gt")),
    ((2, "le"), (3, "gt"), None, (10, "le"), (9, "gt")),
    ((1, "le"), (4, "gt"), None, (11, "le"), (8, "gt")),
    ((0, "le"), (5, "gt"), (6, "gt"), (12, "le"), (7, "gt")),
)

# Table 4, verbatim: L/R touch sensors, X = ultrasonic < 30 cm, Y = not X, 0 = fixed 0.
TABLE4: tuple[str, ...] = (
    "LLL00",
    "L00XX",
    "LX0XR",
    "XX00R",
    "0YRRR",
    "YYYYY",
)

# The paper's EV3 rule (§V): "an obstacle is less than 30 cm".
EV3_OBSTACLE_CM = 30.0


def _table1_arrays() -> tuple[np.ndarray, np.ndarray]:
    sensor = np.full(PATTERN_BITS, -1, dtype=np.int64)
    is_le = np.zeros(PATTERN_BITS, dtype=np.bool_)
    for r, row in enumerate(TABLE1):
        for c, cell in enumerate(row):
            if cell is not None:
                sensor[r * COLS + c] = cell[0]
                is_le[r * COLS + c] = cell[1] == "le"
    return sensor, is_le


TABLE1_SENSOR, TABLE1_IS_LE = _table1_arrays()
TABLE4_CODES = np.array([" LRXY0".index(ch) for row in TABLE4 for ch in row], dtype=np.int64)


@njit(cache=True, inline="always")
def encode_sonar13_kernel(
    ranges: np.ndarray, threshold: float, sensor: np.ndarray, is_le: np.ndarray, out: np.ndarray
) -> None:
    for i in range(out.shape[0]):
        s = sensor[i]
        if s < 0:
            out[i] = 0
            continue
        d = ranges[s]
        near = d <= threshold and d >= 0.0  # NaN and negative compare False: "no echo"
        out[i] = 1 if near == is_le[i] else 0


@njit(cache=True, inline="always")
def ev3_obstacle(distance_cm: float, obstacle_cm: float) -> bool:
    """Ultrasonic says "obstacle" strictly under the threshold; NaN/negative never do."""
    return distance_cm >= 0.0 and distance_cm < obstacle_cm


@njit(cache=True, inline="always")
def encode_ev3_kernel(
    distance_cm: float, touch_left: bool, touch_right: bool, obstacle_cm: float, codes: np.ndarray, out: np.ndarray
) -> None:
    x = ev3_obstacle(distance_cm, obstacle_cm)
    for i in range(out.shape[0]):
        c = codes[i]
        if c == 1:
            v = touch_left
        elif c == 2:
            v = touch_right
        elif c == 3:
            v = x
        elif c == 4:
            v = not x
        else:
            v = False
        out[i] = 1 if v else 0


def encode_sonar13(ranges: np.ndarray, threshold: float) -> np.ndarray:
    """Table 1: 13 ranges (S0..S12) and the threshold t -> 30 bits."""
    r = np.ascontiguousarray(ranges, dtype=np.float64)
    if r.shape != (13,):
        raise ValueError(f"sonar13 needs 13 ranges S0..S12, got shape {r.shape}")
    out = np.zeros(PATTERN_BITS, dtype=np.uint8)
    encode_sonar13_kernel(r, float(threshold), TABLE1_SENSOR, TABLE1_IS_LE, out)
    return out


def encode_ev3(
    distance_cm: float, touch_left: bool, touch_right: bool, obstacle_cm: float = EV3_OBSTACLE_CM
) -> np.ndarray:
    """Table 4: ultrasonic distance (cm), front-left and front-right touch -> 30 bits."""
    out = np.zeros(PATTERN_BITS, dtype=np.uint8)
    encode_ev3_kernel(float(distance_cm), bool(touch_left), bool(touch_right), float(obstacle_cm), TABLE4_CODES, out)
    return out


def as_grid(bits: np.ndarray) -> np.ndarray:
    """A 30-bit pattern as the paper's 6x5 array (Figure 9)."""
    return np.asarray(bits).reshape(ROWS, COLS)


class ThermometerEncoder:
    """Box observations to bits: each dimension as ``resolution`` thermometer bits.

    Bit k of dimension d is 1 when x_d > low_d + (k + 1) * (high_d - low_d) / (resolution + 1), so
    nearby values share most bits (the generalisation a WiSARD needs). Values are clipped to
    [low, high]; infinite bounds must be replaced by finite ones.
    """

    def __init__(self, low: np.ndarray, high: np.ndarray, resolution: int = 8) -> None:
        lo = np.asarray(low, dtype=np.float64).ravel()
        hi = np.asarray(high, dtype=np.float64).ravel()
        if lo.shape != hi.shape:
            raise ValueError(f"low and high must have the same shape, got {lo.shape} and {hi.shape}")
        if not (np.all(np.isfinite(lo)) and np.all(np.isfinite(hi))):
            raise ValueError("thermometer bounds must be finite: give explicit low/high for unbounded spaces")
        if np.any(hi <= lo):
            raise ValueError("every high bound must exceed its low bound")
        if resolution < 1:
            raise ValueError(f"resolution must be >= 1, got {resolution}")
        self.low, self.high, self.resolution = lo, hi, int(resolution)
        steps = np.arange(1, resolution + 1, dtype=np.float64) / (resolution + 1)
        self._cuts = lo[:, None] + steps[None, :] * (hi - lo)[:, None]

    @property
    def bits(self) -> int:
        return int(self.low.size * self.resolution)

    def __call__(self, x: np.ndarray) -> np.ndarray:
        v = np.clip(np.asarray(x, dtype=np.float64).ravel(), self.low, self.high)
        if v.shape != self.low.shape:
            raise ValueError(f"observation must have {self.low.size} values, got {v.size}")
        return (v[:, None] > self._cuts).astype(np.uint8).ravel()


class OneHotEncoder:
    """Discrete observations to bits: value i of n as a one-hot vector, repeated ``copies`` times.

    Copies widen the pattern so that a tuple mapping over it still addresses distinct RAMs.
    """

    def __init__(self, n: int, copies: int = 1) -> None:
        if n < 1 or copies < 1:
            raise ValueError(f"one-hot needs n >= 1 and copies >= 1, got n={n}, copies={copies}")
        self.n, self.copies = int(n), int(copies)

    @property
    def bits(self) -> int:
        return self.n * self.copies

    def __call__(self, x: int) -> np.ndarray:
        i = int(x)
        if not 0 <= i < self.n:
            raise ValueError(f"observation {x} outside [0, {self.n})")
        one = np.zeros(self.n, dtype=np.uint8)
        one[i] = 1
        return np.tile(one, self.copies)
