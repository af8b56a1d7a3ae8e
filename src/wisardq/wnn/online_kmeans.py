"""Sequential k-means as a state maker (MacQueen 1967; mini-batch k-means with a batch of one, Sculley 2010).

The bit patterns are points of R^L (float64 0/1 vectors) and k = ``max_classes``:

* the first k *distinct* patterns each found a centre -> "created";
* every other pattern (a repeat before the cap, anything after it) moves its nearest centre
  (squared Euclidean distance, ties to the lowest index) toward it with rate 1 / n_c, where n_c
  counts the patterns the centre has taken, this one included: c += (x - c) / n_c -> "trained".

So a centre is always the mean of the patterns it has taken. That is MacQueen's update, and
exactly scikit-learn's ``MiniBatchKMeans`` per-centre update for a batch of one
(``_minibatch_update_dense``: c = (c * n + x) / (n + 1)). scikit-learn starts the counts of a given
``init`` at zero, so the first sample a centre gets replaces it; here the founding pattern is the
centre's first sample (n_c = 1 at creation). Both agree when scikit-learn, started from
``init`` = the founding patterns, is fed the whole stream one sample per ``partial_fit``: each
founding pattern then lands on its own centre with count 0 -> 1 (tests/wnn/test_online_kmeans.py
checks centres and labels against scikit-learn on a few hundred patterns).

The state is ``sums`` (max_classes, L) int64 (per centre, the sum of the patterns it has taken),
``counts`` (max_classes,) int64 and ``meta`` = [centres, cap events, last score] (the layout of
AutoWiSARD's, autowisard_kernels.META_*). A centre is ``sums[c] / counts[c]``: one correctly
rounded division per coordinate instead of n_c rounded updates, so a run is exactly reproducible
and the saved state is integers. Before the cap every centre is its founding pattern exactly, so
"distinct" is "at squared distance > 0 from its nearest centre". A count that reaches COUNT_MAX
freezes its centre (as AutoWiSARD's counters saturate).

``last_score`` is L - round(sum_i |x_i - c_i|) with halves rounded up, the bits the pattern
matches its winning centre read as per-bit frequencies, computed exactly in integers
(L - Hamming distance while the centre is still a pattern; -1 before any centre).
``cap_events`` counts the steps whose pattern was at distance > 0 from its nearest centre once
all k centres existed: the creation rule fired but there was no room (as AutoWiSARD's).
No randomness.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np
from numba import njit

from wisardq.wnn.autowisard_kernels import COUNT_MAX, CREATED, META_CLASSES, META_LAST_SCORE, TRAINED
from wisardq.wnn.mapping import as_bits
from wisardq.wnn.pattern_store import add_pattern, count_cap_event
from wisardq.wnn.state_maker_base import SizeConfig, StateMakerBase, open_saved


@dataclass(frozen=True)
class KMeansConfig(SizeConfig):
    """What defines an online k-means (only its sizes; k = max_classes); stored with its state."""


@njit(cache=True, inline="always")
def nearest_centre(sums: np.ndarray, counts: np.ndarray, k: int, bits: np.ndarray) -> tuple[int, float]:
    """(index, squared Euclidean distance) of the centre sums[c] / counts[c] nearest to ``bits``; ties lowest."""
    best = 0
    best_d = np.inf
    for c in range(k):
        n = counts[c]
        d = 0.0
        for i in range(bits.shape[0]):
            diff = bits[i] - sums[c, i] / n
            d += diff * diff
        if d < best_d:
            best_d = d
            best = c
    return best, best_d


@njit(cache=True, inline="always")
def matched_bits(sums: np.ndarray, counts: np.ndarray, c: int, bits: np.ndarray) -> int:
    """L - round(sum_i |x_i - s_i / n|), halves up, in integers.

    With m = sum_i |n x_i - s_i|, the rounded distance m / n is (2 m + n) // (2 n).
    """
    n = counts[c]
    m = 0
    for i in range(bits.shape[0]):
        m += n - sums[c, i] if bits[i] != 0 else sums[c, i]
    return bits.shape[0] - (2 * m + n) // (2 * n)


@njit(cache=True)
def kmeans_learn(sums: np.ndarray, counts: np.ndarray, meta: np.ndarray, bits: np.ndarray) -> tuple[int, int]:
    """One sequential k-means step (module docstring): (state, CREATED or TRAINED)."""
    k = meta[META_CLASSES]
    if k == 0:
        meta[META_LAST_SCORE] = -1
        return add_pattern(sums, counts, meta, bits), CREATED
    b, d = nearest_centre(sums, counts, k, bits)
    meta[META_LAST_SCORE] = matched_bits(sums, counts, b, bits)
    if d > 0.0:
        if k < sums.shape[0]:
            return add_pattern(sums, counts, meta, bits), CREATED
        count_cap_event(meta)
    if counts[b] < COUNT_MAX:  # c += (x - c) / n, kept as the integer sum
        for i in range(bits.shape[0]):
            sums[b, i] += bits[i]
        counts[b] += 1
    return b, TRAINED


@njit(cache=True)
def kmeans_classify(sums: np.ndarray, counts: np.ndarray, meta: np.ndarray, bits: np.ndarray) -> int:
    """The nearest centre, read only (-1 before any centre)."""
    k = meta[META_CLASSES]
    if k == 0:
        return -1
    return nearest_centre(sums, counts, k, bits)[0]


@njit(cache=True)
def kmeans_learn_many(
    sums: np.ndarray, counts: np.ndarray, meta: np.ndarray, rows: np.ndarray, states_out: np.ndarray,
    events_out: np.ndarray,
) -> None:  # fmt: skip
    for p in range(rows.shape[0]):
        states_out[p], events_out[p] = kmeans_learn(sums, counts, meta, rows[p])


class OnlineKMeans(StateMakerBase):
    """Sequential k-means over bit patterns, k = max_classes (module docstring).

    >>> km = OnlineKMeans(max_classes=2)
    >>> km.learn([0] * 30), km.learn([1] * 30), km.learn([1] * 10 + [0] * 20)
    ((0, 'created'), (1, 'created'), (0, 'trained'))
    >>> km.centres()[0, :12].tolist()
    [0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.5, 0.0, 0.0]
    """

    config: KMeansConfig

    def __init__(self, input_bits: int = 30, *, max_classes: int = 128) -> None:
        super().__init__(KMeansConfig(input_bits=input_bits, max_classes=max_classes))
        self.sums = np.zeros((max_classes, input_bits), dtype=np.int64)

    @classmethod
    def from_config(cls, config: KMeansConfig) -> OnlineKMeans:
        return cls(config.input_bits, max_classes=config.max_classes)

    def _learn(self, bits: np.ndarray) -> tuple[int, int]:
        return kmeans_learn(self.sums, self.counts, self.meta, bits)

    def _learn_many(self, patterns: np.ndarray, states: np.ndarray, events: np.ndarray) -> None:
        kmeans_learn_many(self.sums, self.counts, self.meta, patterns, states, events)

    def classify(self, bits: np.ndarray | list[int]) -> int:
        """The nearest centre, read only (-1 before any centre)."""
        return int(kmeans_classify(self.sums, self.counts, self.meta, as_bits(bits, self.config.input_bits)))

    def recall(self, bits: np.ndarray | list[int]) -> tuple[int, bool]:
        """(the nearest centre, would :meth:`learn`'s creation rule fire: is the pattern off every centre?), read only.

        The rule of :func:`kmeans_learn`: a pattern at squared distance > 0 from its nearest centre
        founds one (at the cap: a cap event). (-1, True) before any centre.
        """
        x = as_bits(bits, self.config.input_bits)
        s = int(kmeans_classify(self.sums, self.counts, self.meta, x))
        if s < 0:
            return -1, True
        return s, bool(np.any(x != self.sums[s] / self.counts[s]))  # the kernel's coordinates, compared

    def centres(self) -> np.ndarray:
        """The centres sums / counts, shape (n_classes, L), float64."""
        k = self.n_classes
        return self.sums[:k] / self.counts[:k, None]

    def mental_image(self, state: int) -> np.ndarray:
        """The centre: per bit, the share of the centre's patterns with the bit on."""
        self._check_state(state)
        return self.sums[state] / self.counts[state]

    def memory_bytes(self) -> int:
        """Bytes of the used sums and counts."""
        k = self.n_classes
        return int(self.sums[:k].nbytes + self.counts[:k].nbytes)

    # -- saving ----------------------------------------------------------------------------
    def to_dict(self) -> dict[str, Any]:
        """{config, sums (one list of L integers per centre), counts, cap_events}: JSON-ready integers."""
        return self._saved("sums", self.sums)

    @classmethod
    def from_dict(cls, d: object, config: KMeansConfig, source: str = "<state maker>") -> OnlineKMeans:
        """Rebuild a saved k-means, refusing any dict it could not have written (ValueError naming the key).

        Before the cap a centre has only taken copies of its founding pattern, so each of its sums
        is 0 or its count and the centres are distinct; that is checked too.
        """
        ck, top, k = open_saved(d, "sums", config, source)
        counts = ck.counts(top["counts"], "counts", k)
        sums = ck.int_rows(top["sums"], "sums", k, config.input_bits, 0, counts.tolist())
        if k < config.max_classes:
            seen: dict[bytes, int] = {}
            for c in range(k):
                if not np.all((sums[c] == 0) | (sums[c] == counts[c])):
                    why = f"fewer centres ({k}) than k = {config.max_classes}: a centre moves only after the cap"
                    raise ck.fail(f"sums[{c}]", f"0 or counts[{c}] = {counts[c]} in every bit while there are {why}")
                i = seen.setdefault((sums[c] > 0).tobytes(), c)
                if i != c:
                    raise ck.fail(f"sums[{c}]", f"its own founding pattern before the cap; centre {i} has the same")
        out = cls.from_config(config)
        out.sums[:k] = sums
        out._restore_counts(ck, top, counts)
        return out
