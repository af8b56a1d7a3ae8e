"""Tuple addressing: one seeded input mapping shared by all discriminators.

The L input bits are permuted by the portable generator and cut into N = ceil(L / n) tuples of n
bits; tuple j addresses RAM j. When n does not divide L, the last tuple is completed with
``N * n - L`` extra input positions drawn with ``below(L)`` after the permutation ("complete
addressing", as in wisardpkg), so every RAM has the same size 2**n.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from wisardq.rng import SplitMix64

# AutoWiSARD's RAMs are dense (2**n counters); past this tuple size they are too large for a brick
# (and for a laptop once there are many classes), so we refuse rather than silently hash.
# The supervised WiSARD stores large tuples sparsely and passes its own limit (cell_table.py).
MAX_TUPLE_SIZE = 16


def n_rams(input_bits: int, tuple_size: int) -> int:
    return -(-input_bits // tuple_size)


def check_shape(input_bits: int, tuple_size: int, max_tuple: int = MAX_TUPLE_SIZE) -> None:
    if isinstance(input_bits, bool) or not isinstance(input_bits, int | np.integer) or input_bits < 1:
        raise ValueError(f"input_bits must be a positive integer, got {input_bits!r}")
    if isinstance(tuple_size, bool) or not isinstance(tuple_size, int | np.integer) or not 1 <= tuple_size <= max_tuple:
        raise ValueError(f"tuple_size must be an integer in [1, {max_tuple}], got {tuple_size!r}")


def make_mapping(input_bits: int, tuple_size: int, rng: SplitMix64, max_tuple: int = MAX_TUPLE_SIZE) -> np.ndarray:
    """The (N, n) array of input positions: a permutation of range(L), padded by ``below(L)`` draws."""
    check_shape(input_bits, tuple_size, max_tuple)
    n = n_rams(input_bits, tuple_size)
    flat = np.empty(n * tuple_size, dtype=np.int64)
    flat[:input_bits] = rng.permutation(input_bits)
    for i in range(input_bits, n * tuple_size):
        flat[i] = rng.below(input_bits)
    return flat.reshape(n, tuple_size)


@njit(cache=True, inline="always")
def addresses(mapping: np.ndarray, bits: np.ndarray, out: np.ndarray) -> None:
    """out[j] = sum_k bits[mapping[j, k]] * 2**k: the cell that pattern ``bits`` reads in RAM j."""
    for j in range(mapping.shape[0]):
        a = 0
        for k in range(mapping.shape[1]):
            # no branch: a sensor bit is hard to predict, and a mispredicted branch costs more
            # than the shift and the or (issue 17)
            a |= int(bits[mapping[j, k]] != 0) << k
        out[j] = a


def as_bits(pattern: np.ndarray | list[int], input_bits: int, what: str = "pattern") -> np.ndarray:
    """Validate and convert one binary pattern to a contiguous uint8 array."""
    arr = np.asarray(pattern)
    if arr.ndim != 1 or arr.shape[0] != input_bits:
        raise ValueError(f"{what} must be a 1-D array of {input_bits} bits, got shape {arr.shape}")
    if arr.dtype != np.uint8:
        if not np.all((arr == 0) | (arr == 1)):
            raise ValueError(f"{what} must contain only 0 and 1")
        arr = arr.astype(np.uint8)
    elif arr.max(initial=0) > 1:
        raise ValueError(f"{what} must contain only 0 and 1")
    return np.ascontiguousarray(arr)


def as_bit_matrix(patterns: np.ndarray, input_bits: int) -> np.ndarray:
    """Validate and convert a batch of binary patterns (P, L) to contiguous uint8."""
    arr = np.asarray(patterns)
    if arr.ndim != 2 or arr.shape[1] != input_bits:
        raise ValueError(f"patterns must be a 2-D array with {input_bits} columns, got shape {arr.shape}")
    if arr.dtype != np.uint8 or arr.max(initial=0) > 1:
        if not np.all((arr == 0) | (arr == 1)):
            raise ValueError("patterns must contain only 0 and 1")
        arr = arr.astype(np.uint8)
    return np.ascontiguousarray(arr)
