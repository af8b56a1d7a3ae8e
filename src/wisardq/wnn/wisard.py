"""Supervised WiSARD (Aleksander and Stonham 1979; seed paper Figure 4), with optional bleaching.

One discriminator per class, each N RAMs of 2**n counter cells, all sharing one seeded tuple
mapping. The response of a class is the number of RAMs whose addressed cell exceeds the bleaching
threshold b (b = 0 without bleaching). Cells are uint32 counters in a ``CellTable``: dense for
small tuples, sorted sparse rows for large ones (up to 62 bits), never hashed
(docs/autowisard.md, "Large tuples").
"""

from __future__ import annotations

import numpy as np
from numba import njit, prange

from wisardq.rng import SplitMix64, check_seed, derive_seed
from wisardq.wnn.cell_table import DENSE_MAX_TUPLE, SPARSE_MAX_TUPLE, CellTable, gather
from wisardq.wnn.mapping import MAX_TUPLE_SIZE, addresses, as_bit_matrix, make_mapping, n_rams

WISARD_STREAM = 4


@njit(cache=True, parallel=True)
def response_kernel(cells: np.ndarray, dense: bool, tuple_size: int, keys: np.ndarray, offsets: np.ndarray,
                    mapping: np.ndarray, x: np.ndarray, threshold: int, out: np.ndarray) -> None:  # fmt: skip
    """out[p, c] = #{j : counter of class c in RAM j at addr_j(x_p) > threshold}."""
    n_cls = cells.shape[1]
    for p in prange(x.shape[0]):
        addr = np.empty(mapping.shape[0], dtype=np.int64)
        addresses(mapping, x[p], addr)
        vals = np.empty((n_cls, addr.shape[0]), dtype=np.uint32)
        gather(cells, dense, tuple_size, keys, offsets, addr, vals)
        for c in range(n_cls):
            r = 0
            for j in range(addr.shape[0]):
                if vals[c, j] > threshold:
                    r += 1
            out[p, c] = r


@njit(cache=True, parallel=True)
def predict_kernel(cells: np.ndarray, dense: bool, tuple_size: int, keys: np.ndarray, offsets: np.ndarray,
                   mapping: np.ndarray, x: np.ndarray, bleaching: bool, out: np.ndarray) -> None:  # fmt: skip
    """Best class per pattern; ties go to the lowest index.

    Bleaching: raise the threshold b = 0, 1, 2, ... while the best response is tied and still
    positive; keep the last threshold that had a positive best response.
    """
    n_cls = cells.shape[1]
    for p in prange(x.shape[0]):
        addr = np.empty(mapping.shape[0], dtype=np.int64)
        addresses(mapping, x[p], addr)
        vals = np.empty((n_cls, addr.shape[0]), dtype=np.uint32)
        gather(cells, dense, tuple_size, keys, offsets, addr, vals)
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
    :param tuple_size: n bits per RAM address (1..62).
    :param bleaching: resolve ties by raising the cell threshold (Grieco et al. 2010).
    :param storage: ``"dense"`` (2**n cells per RAM), ``"sparse"`` (only written cells) or
        ``"auto"`` (dense up to n = 12). Results are identical; only speed and memory differ.
    :param seed: seed of the shared input mapping (sub-stream 4).
    """

    def __init__(
        self, input_bits: int, tuple_size: int, *, bleaching: bool = False, storage: str = "auto", seed: int = 0
    ) -> None:
        if storage not in ("auto", "dense", "sparse"):
            raise ValueError(f"storage must be 'auto', 'dense' or 'sparse', got {storage!r}")
        self.seed = check_seed(seed)
        self.mapping = make_mapping(
            input_bits, tuple_size, SplitMix64(derive_seed(self.seed, WISARD_STREAM)),
            max_tuple=MAX_TUPLE_SIZE if storage == "dense" else SPARSE_MAX_TUPLE,
        )  # fmt: skip
        dense = tuple_size <= DENSE_MAX_TUPLE if storage == "auto" else storage == "dense"
        self.input_bits = input_bits
        self.tuple_size = tuple_size
        self.bleaching = bleaching
        self.classes_: np.ndarray = np.empty(0)
        self.table = CellTable(n_rams(input_bits, tuple_size), tuple_size, dense=dense)

    def fit(self, x: np.ndarray, y: np.ndarray) -> WiSARD:
        """Train on patterns (P, L) of 0/1 with labels (P,); may be called again to add data."""
        bits = as_bit_matrix(x, self.input_bits)
        labels = np.asarray(y)
        if labels.shape != (bits.shape[0],):
            raise ValueError(f"y must have shape ({bits.shape[0]},), got {labels.shape}")
        classes = np.union1d(self.classes_, labels) if self.classes_.size else np.unique(labels)
        if classes.size != self.classes_.size:
            self.table.widen(classes.size, np.searchsorted(classes, self.classes_))
            self.classes_ = classes
        self.table.add(self.mapping, bits, np.searchsorted(self.classes_, labels).astype(np.int64))
        return self

    def response(self, x: np.ndarray, threshold: int = 0) -> np.ndarray:
        """Responses (P, n_classes): RAMs whose addressed cell exceeds ``threshold``."""
        bits = self._check_fitted(x)
        out = np.empty((bits.shape[0], self.classes_.size), dtype=np.int64)
        response_kernel(*self.table.lookup, self.mapping, bits, threshold, out)
        return out

    def predict(self, x: np.ndarray) -> np.ndarray:
        bits = self._check_fitted(x)
        out = np.empty(bits.shape[0], dtype=np.int64)
        predict_kernel(*self.table.lookup, self.mapping, bits, self.bleaching, out)
        return self.classes_[out]

    def _check_fitted(self, x: np.ndarray) -> np.ndarray:
        if self.classes_.size == 0:
            raise RuntimeError("WiSARD is not fitted: call fit(X, y) first")
        return as_bit_matrix(x, self.input_bits)
