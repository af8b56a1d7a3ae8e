"""Encoders from a Gymnasium observation to a bit pattern, chosen from the observation space
(:func:`make_encoder`):

- ``Box`` -> :class:`~wisardq.encoding.ThermometerEncoder` per dimension (``resolution`` bits each,
  0 drops a dimension) over the space's bounds, or over user-given ``bounds`` where they are infinite;
- ``Discrete`` -> :class:`~wisardq.encoding.OneHotEncoder` (``copies`` times);
- ``MultiBinary`` -> the bits as they are; ``Tuple`` / ``Dict`` -> their parts, concatenated.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import numpy as np

from wisardq.encoding import OneHotEncoder, ThermometerEncoder


class BoxEncoder:
    """A Box observation as thermometer bits, one :class:`ThermometerEncoder` per kept dimension."""

    def __init__(
        self,
        low: np.ndarray,
        high: np.ndarray,
        resolution: int | Sequence[int] = 8,
        bounds: Sequence[tuple[float, float] | None] | None = None,
    ) -> None:
        lo = np.asarray(low, dtype=np.float64).ravel()
        hi = np.asarray(high, dtype=np.float64).ravel()
        d = lo.size
        res = [int(resolution)] * d if isinstance(resolution, int | np.integer) else [int(r) for r in resolution]
        if len(res) != d:
            raise ValueError(f"resolution needs one value per dimension ({d}), got {len(res)}")
        if any(r < 0 for r in res):
            raise ValueError(f"resolution values must be >= 0, got {res}")
        if bounds is not None and len(bounds) != d:
            raise ValueError(f"bounds needs one (low, high) or None per dimension ({d}), got {len(bounds)}")
        self.dims: list[int] = []
        self.parts: list[ThermometerEncoder] = []
        for i in range(d):
            if res[i] == 0:
                continue
            b = bounds[i] if bounds is not None else None
            a, z = (float(b[0]), float(b[1])) if b is not None else (float(lo[i]), float(hi[i]))
            if not (math.isfinite(a) and math.isfinite(z)):
                raise ValueError(
                    f"dimension {i} of the Box is unbounded ({a}, {z}): give bounds for it, e.g. --bounds"
                )
            self.dims.append(i)
            self.parts.append(ThermometerEncoder(np.array([a]), np.array([z]), res[i]))
        if not self.parts:
            raise ValueError("every dimension has resolution 0: nothing to encode")
        self.size = d

    @property
    def bits(self) -> int:
        return sum(p.bits for p in self.parts)

    def __call__(self, x: Any) -> np.ndarray:
        v = np.asarray(x, dtype=np.float64).ravel()
        if v.size != self.size:
            raise ValueError(f"observation must have {self.size} values, got {v.size}")
        return np.concatenate([p(v[i : i + 1]) for i, p in zip(self.dims, self.parts, strict=True)])


class DiscreteEncoder:
    """A Discrete observation (with its ``start``) as a one-hot vector, ``copies`` times."""

    def __init__(self, n: int, start: int = 0, copies: int = 1) -> None:
        self.start = int(start)
        self.onehot = OneHotEncoder(int(n), copies)

    @property
    def bits(self) -> int:
        return self.onehot.bits

    def __call__(self, x: Any) -> np.ndarray:
        return self.onehot(int(x) - self.start)


class MultiBinaryEncoder:
    """MultiBinary observations are bit patterns already (flattened)."""

    def __init__(self, shape: tuple[int, ...]) -> None:
        self.shape = tuple(shape)

    @property
    def bits(self) -> int:
        return int(np.prod(self.shape))

    def __call__(self, x: Any) -> np.ndarray:
        return np.asarray(x).astype(np.uint8).ravel()


class ConcatEncoder:
    """Tuple and Dict spaces: the parts' bits back to back (Dict in key order)."""

    def __init__(self, parts: list[tuple[Any, Any]]) -> None:
        self.parts = parts  # (key or index, encoder)

    @property
    def bits(self) -> int:
        return sum(e.bits for _, e in self.parts)

    def __call__(self, x: Any) -> np.ndarray:
        return np.concatenate([e(x[k]) for k, e in self.parts])


Encoder = BoxEncoder | DiscreteEncoder | MultiBinaryEncoder | ConcatEncoder


def make_encoder(
    space: Any,
    resolution: int | Sequence[int] = 8,
    bounds: Sequence[tuple[float, float] | None] | None = None,
    copies: int = 1,
) -> Encoder:
    """The encoder for a Gymnasium observation space (see the module docstring)."""
    from gymnasium import spaces

    if isinstance(space, spaces.Box):
        return BoxEncoder(space.low, space.high, resolution, bounds)
    if isinstance(space, spaces.Discrete):
        return DiscreteEncoder(int(space.n), int(space.start), copies)
    if isinstance(space, spaces.MultiBinary):
        return MultiBinaryEncoder(tuple(space.shape))
    if isinstance(space, spaces.Tuple):
        return ConcatEncoder([(i, make_encoder(s, resolution, None, copies)) for i, s in enumerate(space.spaces)])
    if isinstance(space, spaces.Dict):
        return ConcatEncoder([(k, make_encoder(s, resolution, None, copies)) for k, s in space.spaces.items()])
    raise ValueError(f"no encoder for observation space {space}: expected Box, Discrete, MultiBinary, Tuple or Dict")
