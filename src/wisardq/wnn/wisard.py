"""Supervised WiSARD (Aleksander and Stonham 1979; seed paper Figure 4), with optional bleaching.

One discriminator per class, each N RAMs of 2**n counter cells, all sharing one seeded tuple
mapping. The response of a class is the number of RAMs whose addressed cell exceeds the bleaching
threshold b (b = 0 without bleaching). Cells are dense uint32 counters, which suits tuple sizes up
to 16 (2**16 cells per RAM); larger tuples are refused rather than silently hashed, because a
hashed RAM changes what the network can tell apart (docs/autowisard.md, "Large tuples").
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from wisardq.rng import SplitMix64, check_seed, derive_seed
from wisardq.wnn.mapping import addresses, as_bit_matrix, check_shape, make_mapping, n_rams

WISARD_STREAM = 4


@njit(cache=True)
def train_kernel(rams: np.ndarray, mapping: np.ndarray, x: np.ndarray, y: np.ndarray) -> None:
    addr = np.empty(mapping.shape[0], dtype=np.int64)
    for p in range(x.shape[0]):
        addresses(mapping, x[p], addr)
        c = y[p]
        for j in range(addr.shape[0]):
            rams[c, j, addr[j]] += 1


@njit(cache=True, parallel=True)
def response_kernel(rams: np.ndarray, mapping: np.ndarray, x: np.ndarray, threshold: int, out: np.ndarray) -> None:
    """out[p, c] = #{j : rams[c, j, addr_j(x_p)] > threshold}."""
    for p in prange(x.shape[0]):
        addr = np.empty(mapping.shape[0], dtype=np.int64)
        addresses(mapping, x[p], addr)
        for c in range(rams.shape[0]):
            r = 0
            for j in range(addr.shape[0]):
                if rams[c, j, addr[j]] > threshold:
                    r += 1
            out[p, c] = r


@njit(cache=True, parallel=True)
def predict_kernel(rams: np.ndarray, mapping: np.ndarray, x: np.ndarray, bleaching: bool, out: np.ndarray) -> None:
    """Best class per pattern; ties go to the lowest index.

    Bleaching: raise the threshold b = 0, 1, 2, ... while the best response is tied and still
    positive; keep the last threshold that had a positive best response.
    """
    n_cls = rams.shape[0]
    for p in prange(x.shape[0]):
        addr = np.empty(mapping.shape[0], dtype=np.int64)
        addresses(mapping, x[p], addr)
        vals = np.empty((n_cls, addr.shape[0]), dtype=np.uint32)
        for c in range(n_cls):
            for j in range(addr.shape[0]):
                vals[c, j] = rams[c, j, addr[j]]
        b = 0
        winner = 0
        while True:
            best = -1
            best_c = 0
            ties = 0
            for c in range(n_cls):
                r = 0
                for j in range(addr.shape[0]):
                    if vals[c, j] > b:
                        r += 1
                if r > best:
                    best = r
                    best_c = c
                    ties = 1
                elif r == best:
                    ties += 1
            if b == 0 or best > 0:
                winner = best_c
            if not bleaching or ties == 1 or best == 0:
                break
            b += 1
        out[p] = winner


class WiSARD:
    """Supervised WiSARD classifier.

    :param input_bits: pattern length L.
    :param tuple_size: n bits per RAM address (1..16; dense RAMs).
    :param bleaching: resolve ties by raising the cell threshold (Grieco et al. 2010).
    :param seed: seed of the shared input mapping (sub-stream 4).
    """

    def __init__(self, input_bits: int, tuple_size: int, *, bleaching: bool = False, seed: int = 0) -> None:
        check_shape(input_bits, tuple_size)
        self.input_bits = input_bits
        self.tuple_size = tuple_size
        self.bleaching = bleaching
        self.seed = check_seed(seed)
        self.mapping = make_mapping(input_bits, tuple_size, SplitMix64(derive_seed(seed, WISARD_STREAM)))
        self.classes_: np.ndarray = np.empty(0)
        self.rams = np.zeros((0, n_rams(input_bits, tuple_size), 1 << tuple_size), dtype=np.uint32)

    def fit(self, x: np.ndarray, y: np.ndarray) -> WiSARD:
        """Train on patterns (P, L) of 0/1 with labels (P,); may be called again to add data."""
        bits = as_bit_matrix(x, self.input_bits)
        labels = np.asarray(y)
        if labels.shape != (bits.shape[0],):
            raise ValueError(f"y must have shape ({bits.shape[0]},), got {labels.shape}")
        classes = np.union1d(self.classes_, labels) if self.classes_.size else np.unique(labels)
        if classes.size != self.classes_.size:
            grown = np.zeros((classes.size, *self.rams.shape[1:]), dtype=np.uint32)
            for i, c in enumerate(self.classes_):
                grown[np.searchsorted(classes, c)] = self.rams[i]
            self.rams, self.classes_ = grown, classes
        idx = np.searchsorted(self.classes_, labels).astype(np.int64)
        train_kernel(self.rams, self.mapping, bits, idx)
        return self

    def response(self, x: np.ndarray, threshold: int = 0) -> np.ndarray:
        """Responses (P, n_classes): RAMs whose addressed cell exceeds ``threshold``."""
        bits = self._check_fitted(x)
        out = np.empty((bits.shape[0], self.classes_.size), dtype=np.int64)
        response_kernel(self.rams, self.mapping, bits, threshold, out)
        return out

    def predict(self, x: np.ndarray) -> np.ndarray:
        bits = self._check_fitted(x)
        out = np.empty(bits.shape[0], dtype=np.int64)
        predict_kernel(self.rams, self.mapping, bits, self.bleaching, out)
        return self.classes_[out]

    def _check_fitted(self, x: np.ndarray) -> np.ndarray:
        if self.classes_.size == 0:
            raise RuntimeError("WiSARD is not fitted: call fit(X, y) first")
        return as_bit_matrix(x, self.input_bits)
