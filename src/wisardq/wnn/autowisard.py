"""AutoWiSARD: the unsupervised, online WiSARD that invents the robot's states (seed paper §III.B).

Wickert and França (IWANN 2001) turn an unmodified WiSARD into a clusterer by mapping the best
discriminator's response onto a learning window (Figure 5) and applying a policy (Figure 6). The
decisions the literature leaves open (create-or-train rule, partial learning, units of the window,
ties, class cap, padding) are fixed and documented in ``docs/autowisard.md``; all are configurable.
"""

from __future__ import annotations

import math
from dataclasses import asdict, dataclass

import numpy as np

from wisardq.rng import SplitMix64, check_seed, derive_seed
from wisardq.wnn import autowisard_kernels as K
from wisardq.wnn.mapping import addresses, as_bit_matrix, as_bits, check_shape, make_mapping, n_rams

# Sub-stream of the user's seed used by an AutoWiSARD (wisardq.rng.derive_seed).
AUTOWISARD_STREAM = 1
# How a class answers a pattern (AutoWiSARDConfig.score).
SCORES = ("fired", "relative")
# What "create" becomes once the class cap is reached (AutoWiSARDConfig.at_cap; docs/autowisard.md #5).
AT_CAP_RULES = ("train", "recognize")


def window_count(fraction: float, rams: int) -> int:
    """A window edge given as a fraction of N, as an integer RAM count: floor(f * N + 0.5)."""
    return math.floor(fraction * rams + 0.5)


@dataclass(frozen=True)
class AutoWiSARDConfig:
    """Everything that defines an AutoWiSARD; stored in the knowledge file.

    :param input_bits: pattern length L (30 for the paper's 6x5 maps, Tables 1 and 4).
    :param tuple_size: n bits per RAM address; N = ceil(L / n) RAMs.
    :param w_min: lower window edge as a fraction of N (Figure 5): at or below it, always create.
    :param w_max: upper window edge as a fraction of N: at or above it the pattern is known.
    :param theta: learning-control constant; None means "always train inside the window".
    :param partial: partial learning (lift the response to W_max) instead of full training.
    :param max_classes: K_max, preallocated classes; past it "create" becomes "train the best".
    :param seed: seed of the mapping and partial-training choices.
    :param score: how a class answers a pattern: ``"fired"`` (the paper: RAMs whose addressed cell
        is set) or ``"relative"`` (ClusWiSARD's normalised score sum(v) / max(v) of the addressed
        counters, in RAM units; docs/autowisard.md #7). Used for the best class, the window and classify.
    :param at_cap: what a "create" becomes once ``max_classes`` classes exist: ``"train"`` the best class
        (the default, as every preset before nav-fine) or ``"recognize"`` it, writing nothing, so a full
        network keeps its classes as they are instead of widening the nearest (docs/autowisard.md #5).
    :param bleaching: break ties of the best response by bleaching (raise the level a cell must reach to
        count until one tied class answers most; Carvalho et al. 2013) instead of taking the lowest index
        (docs/autowisard.md #4). With the paper's score and full training only.
    """

    input_bits: int = 30
    tuple_size: int = 2
    w_min: float = 0.7
    w_max: float = 0.87
    theta: float | None = None
    partial: bool = False
    max_classes: int = 128
    seed: int = 0
    score: str = "fired"
    at_cap: str = "train"
    bleaching: bool = False

    def __post_init__(self) -> None:
        check_shape(self.input_bits, self.tuple_size)
        check_seed(self.seed)
        for name in ("w_min", "w_max"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int | float) or not 0.0 <= v <= 1.0:
                raise ValueError(f"{name} must be a fraction of the RAM count in [0, 1], got {v!r}")
        lo, hi = self.w_min_count, self.w_max_count
        if not lo < hi:
            raise ValueError(
                f"the learning window needs W_min < W_max as RAM counts; w_min={self.w_min} -> {lo}, "
                f"w_max={self.w_max} -> {hi} of N={self.rams} RAMs"
            )
        if hi < 1:
            raise ValueError(f"w_max={self.w_max} gives W_max=0 of N={self.rams} RAMs: nothing could be learned")
        if self.theta is not None and (
            isinstance(self.theta, bool) or not isinstance(self.theta, int | float) or not self.theta > 0
        ):
            raise ValueError(f"theta must be a positive number or None (always train), got {self.theta!r}")
        if isinstance(self.max_classes, bool) or not isinstance(self.max_classes, int) or self.max_classes < 1:
            raise ValueError(f"max_classes must be a positive integer, got {self.max_classes!r}")
        if self.score not in SCORES:
            raise ValueError(f"score must be one of {', '.join(map(repr, SCORES))}, got {self.score!r}")
        if self.at_cap not in AT_CAP_RULES:
            raise ValueError(f"at_cap must be one of {', '.join(map(repr, AT_CAP_RULES))}, got {self.at_cap!r}")
        if not isinstance(self.bleaching, bool):
            raise ValueError(f"bleaching must be true or false, got {self.bleaching!r}")
        if self.bleaching and self.score != "fired":
            raise ValueError('bleaching breaks ties of the response: it needs score "fired", got score "relative"')
        if self.bleaching and self.partial:
            raise ValueError("bleaching needs full training (partial: false): partial training never raises a "
                             "cell above 1, so there is nothing to bleach")  # fmt: skip

    @property
    def rams(self) -> int:
        return n_rams(self.input_bits, self.tuple_size)

    @property
    def w_min_count(self) -> int:
        return window_count(self.w_min, self.rams)

    @property
    def w_max_count(self) -> int:
        return window_count(self.w_max, self.rams)

    @property
    def theta_value(self) -> float:
        return math.inf if self.theta is None else float(self.theta)

    def to_dict(self) -> dict[str, object]:
        d: dict[str, object] = asdict(self)
        if self.score == "fired":
            del d["score"]  # the paper's rule: knowledge files stay readable by the brick controllers
        if self.at_cap == "train":
            del d["at_cap"]  # likewise
        if not self.bleaching:
            del d["bleaching"]  # likewise
        d["rams"] = self.rams
        d["w_min_count"] = self.w_min_count
        d["w_max_count"] = self.w_max_count
        return d


class AutoWiSARD:
    """Unsupervised online WiSARD (seed paper, Figures 5 and 6).

    >>> aw = AutoWiSARD(30, 3, seed=7)
    >>> aw.learn([1, 0] * 15)
    (0, 'created')
    >>> aw.learn([1, 0] * 15)
    (0, 'recognized')

    :param input_bits: pattern length L (default the paper's 30).
    :param tuple_size: bits per RAM address (default 2: N = 15 RAMs for 30 bits).
    :param w_min, w_max: the learning window as fractions of N (calibrated in docs/calibration.md).
    :param theta: learning-control constant (None = always train inside the window).
    :param partial: partial learning, or full training (default; docs/calibration.md says why).
    :param max_classes: class cap K_max (memory is preallocated for it).
    :param seed: seed for the mapping and partial-training choices (sub-stream 1 of it).
    :param score: ``"fired"`` (the paper) or ``"relative"`` (ClusWiSARD's normalised score).
    :param at_cap: ``"train"`` (default) or ``"recognize"``: what "create" becomes at the class cap.
    :param bleaching: ties of the best response broken by bleaching, not by the lowest index.
    """

    def __init__(
        self,
        input_bits: int = 30,
        tuple_size: int = AutoWiSARDConfig.tuple_size,
        *,
        w_min: float = AutoWiSARDConfig.w_min,
        w_max: float = AutoWiSARDConfig.w_max,
        theta: float | None = None,
        partial: bool = AutoWiSARDConfig.partial,
        max_classes: int = AutoWiSARDConfig.max_classes,
        seed: int = 0,
        score: str = AutoWiSARDConfig.score,
        at_cap: str = AutoWiSARDConfig.at_cap,
        bleaching: bool = AutoWiSARDConfig.bleaching,
    ) -> None:
        self.config = AutoWiSARDConfig(
            input_bits=input_bits,
            tuple_size=tuple_size,
            w_min=w_min,
            w_max=w_max,
            theta=theta,
            partial=partial,
            max_classes=max_classes,
            seed=seed,
            score=score,
            at_cap=at_cap,
            bleaching=bleaching,
        )
        self.rng = SplitMix64(derive_seed(seed, AUTOWISARD_STREAM))
        self.mapping = make_mapping(input_bits, tuple_size, self.rng)
        n = self.config.rams
        self.rams = np.zeros((n, 1 << tuple_size, max_classes), dtype=np.uint32)  # class-last: kernels docstring
        self.counts = np.zeros(max_classes, dtype=np.int64)
        self.meta = np.zeros(K.META_SIZE, dtype=np.int64)
        self._addr = np.empty(n, dtype=np.int64)
        self._scratch = K.new_scratch.py_func(self.rams)  # plain Python: no compile for one allocation
        self._relative = score == "relative"
        c = self.config  # frozen: the policy the kernels apply (Figure 6, in whole RAMs) is fixed with it
        self.rule = K.Rule(c.w_min_count, c.w_max_count, c.theta_value, c.partial, self._relative,
                           c.at_cap == "recognize", c.bleaching)  # fmt: skip

    @classmethod
    def from_config(cls, config: AutoWiSARDConfig) -> AutoWiSARD:
        return cls(
            config.input_bits,
            config.tuple_size,
            w_min=config.w_min,
            w_max=config.w_max,
            theta=config.theta,
            partial=config.partial,
            max_classes=config.max_classes,
            seed=config.seed,
            score=config.score,
            at_cap=config.at_cap,
            bleaching=config.bleaching,
        )

    @property
    def n_classes(self) -> int:
        return int(self.meta[K.META_CLASSES])

    @property
    def last_score(self) -> int:
        """The winning score of the last learn step in whole RAMs (-1: there was no class to score)."""
        return int(self.meta[K.META_LAST_SCORE])

    @property
    def cap_events(self) -> int:
        """How often the class cap turned a "create" into a "train" (or, with ``at_cap="recognize"``, a "recognize")."""
        return int(self.meta[K.META_CAP_EVENTS])


    def learn(self, bits: np.ndarray | list[int]) -> tuple[int, str]:
        """Classify a pattern and learn from it: (state, "created" | "trained" | "recognized")."""
        x = as_bits(bits, self.config.input_bits)
        s, e = K.learn(self.rams, self.counts, self.meta, self.mapping, self.rule, x, self.rng.state, self._addr,
                       self._scratch)  # fmt: skip
        return int(s), K.EVENT_NAMES[e]

    def learn_many(self, patterns: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """learn() over rows in order; returns (states, event codes 0/1/2 = created/trained/recognized)."""
        x = as_bit_matrix(patterns, self.config.input_bits)
        states = np.empty(x.shape[0], dtype=np.int64)
        events = np.empty(x.shape[0], dtype=np.int64)
        K.learn_many(self.rams, self.counts, self.meta, self.mapping, self.rule, x, self.rng.state, states, events)
        return states, events

    def classify(self, bits: np.ndarray | list[int]) -> int:
        """The best class without learning (read only); -1 before any class exists."""
        x = as_bits(bits, self.config.input_bits)
        return int(K.classify(self.rams, self.meta, self.mapping, self.rule, x, self._addr, self._scratch))

    def recall(self, bits: np.ndarray | list[int]) -> tuple[int, bool]:
        """(:meth:`classify`'s class, whether :meth:`learn` would create a class for the pattern), read only.

        ``True`` means the pattern is new to every class by the Figure 6 rule (at the class cap: the
        rule would create one, a cap event); (-1, True) before any class exists.

        >>> aw = AutoWiSARD(30, 3, seed=7)
        >>> aw.recall([1, 0] * 15)
        (-1, True)
        >>> _ = aw.learn([1, 0] * 15)
        >>> aw.recall([1, 0] * 15), aw.recall([0, 1] * 15)
        ((0, False), (0, True))
        """
        x = as_bits(bits, self.config.input_bits)
        s, unseen = K.recall(self.rams, self.counts, self.meta, self.mapping, self.rule, x, self._addr, self._scratch)
        return int(s), bool(unseen)

    def classify_many(self, patterns: np.ndarray) -> np.ndarray:
        x = as_bit_matrix(patterns, self.config.input_bits)
        out = np.empty(x.shape[0], dtype=np.int64)
        K.classify_many(self.rams, self.meta, self.mapping, self.rule, x, out)
        return out

    def response(self, bits: np.ndarray | list[int]) -> np.ndarray:
        """The response (RAMs firing) of every class to a pattern, shape (n_classes,)."""
        addresses(self.mapping, as_bits(bits, self.config.input_bits), self._addr)
        out = np.zeros(self.n_classes, dtype=np.int64)
        K.responses(self.rams, self.n_classes, self._addr, out)
        return out

    def scores(self, bits: np.ndarray | list[int]) -> np.ndarray:
        """What the create/train/recognize decision compares, per class: the response (``score="fired"``)
        or sum(v) / max(v) of the addressed counters v (``score="relative"``), shape (n_classes,)."""
        if not self._relative:
            return self.response(bits).astype(np.float64)
        addresses(self.mapping, as_bits(bits, self.config.input_bits), self._addr)
        k = self.n_classes
        total, peak = np.empty(k, dtype=np.int64), np.empty(k, dtype=np.int64)
        K.relative_sums(self.rams, k, self._addr, total, peak)
        return np.divide(total, peak, out=np.zeros(k), where=peak > 0)

    def class_count(self, state: int) -> int:
        """How many patterns class ``state`` has absorbed."""
        self._check_state(state)
        return int(self.counts[state])

    def mental_image(self, state: int) -> np.ndarray:
        """What class ``state`` has seen, per input bit, in [0, 1] (for the Figure 9 style plots).

        Per input bit, the share of the weight written in its RAMs that sits on cells whose address
        has the bit set: 1.0 = the class only saw the bit on, 0.0 = only off, between = it
        generalised over it. Plain numpy (drawing figures needs no compiled kernel); integer sums,
        so the values are exact.
        """
        self._check_state(state)
        weights = self.rams[:, :, state].astype(np.int64)  # (N, 2**n): RAM j, cell a
        n = self.mapping.shape[1]
        bit_set = (np.arange(weights.shape[1])[None, :] >> np.arange(n)[:, None]) & 1  # (n, 2**n)
        on = np.zeros(self.config.input_bits, dtype=np.int64)
        total = np.zeros(self.config.input_bits, dtype=np.int64)
        np.add.at(on, self.mapping, weights @ bit_set.T)  # padded tuples repeat inputs: add.at sums them
        np.add.at(total, self.mapping, np.broadcast_to(weights.sum(axis=1)[:, None], self.mapping.shape))
        return np.divide(on, total, out=np.zeros(self.config.input_bits), where=total > 0)

    def memory_bytes(self) -> int:
        """Bytes held by the used part of the model (RAMs, counts, mapping)."""
        used = self.n_classes
        return int(self.rams[:, :, :used].nbytes + self.counts[:used].nbytes + self.mapping.nbytes)

    def _check_state(self, state: int) -> None:
        if not 0 <= state < self.n_classes:
            raise ValueError(f"state must be in [0, {self.n_classes}), got {state}")
