"""The state makers, chosen by name in one place (issue 16, "Other pairings"; docs/state-makers.md).

A state maker turns each 30-bit pattern into a state number for the learner, with AutoWiSARD's
interface: ``learn(bits) -> (state, event)`` (event one of EVENT_NAMES), ``classify(bits)``
(read only, -1 before any state), ``recall(bits) -> (state, unseen)`` (read only: classify's state
and whether learn would have made a new state for the pattern, its own creation rule, at the cap
too; ``wisardq eval``), ``n_classes``, ``last_score``, ``cap_events``,
``memory_bytes()`` and ``config.max_classes`` (states are 0 .. max_classes - 1, numbered in
creation order). The names:

* ``autowisard`` - the paper's AutoWiSARD (wnn/autowisard.py), the given configuration;
* ``cluswisard`` - AutoWiSARD with ClusWiSARD's relative score and growth interval (wnn/cluswisard.py);
* ``kmeans``     - sequential k-means, k = the cap (wnn/online_kmeans.py);
* ``leader``     - Hartigan's leader clusterer, radius ``StateMakerOptions.radius`` bits (wnn/leader.py);
* ``exact``      - one state per distinct pattern (wnn/exact_states.py).

Every maker takes its size from the AutoWiSARD configuration (``input_bits``, ``max_classes``: the
Q-table is preallocated to the same cap); none of the new ones draws random numbers, so the
seed is used only by the two AutoWiSARDs. The new makers save themselves with ``to_dict()`` and
come back with :func:`restore_state_maker`; the AutoWiSARDs are saved by the knowledge file's
``autowisard`` section as before.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from wisardq.wnn.autowisard import AutoWiSARD, AutoWiSARDConfig
from wisardq.wnn.cluswisard import cluswisard_config
from wisardq.wnn.exact_states import ExactConfig, ExactStates
from wisardq.wnn.leader import DEFAULT_RADIUS, LeaderClusterer, LeaderConfig
from wisardq.wnn.online_kmeans import KMeansConfig, OnlineKMeans

STATE_MAKERS = ("autowisard", "cluswisard", "kmeans", "leader", "exact")
# The makers that are AutoWiSARDs (saved in the knowledge file's autowisard section).
AUTOWISARD_MAKERS = ("autowisard", "cluswisard")
MAX_RADIUS = 1 << 20  # no pattern is longer (saved_state.MAX_INPUT_BITS); LeaderConfig checks it against L


class StateMaker(Protocol):
    """What the agent uses of a state maker (AutoWiSARD and the classes below all have it)."""

    @property
    def n_classes(self) -> int: ...
    @property
    def last_score(self) -> int: ...
    @property
    def cap_events(self) -> int: ...
    def learn(self, bits: np.ndarray | list[int]) -> tuple[int, str]: ...
    def classify(self, bits: np.ndarray | list[int]) -> int: ...
    def recall(self, bits: np.ndarray | list[int]) -> tuple[int, bool]: ...
    def memory_bytes(self) -> int: ...


@dataclass(frozen=True)
class StateMakerOptions:
    """The settings a state maker has beyond the AutoWiSARD configuration it is sized from.

    :param radius: the leader clusterer's radius in bits (default 2: one changed sonar of
        Table 1, wnn/leader.py); only ``leader`` uses it.
    """

    radius: int = DEFAULT_RADIUS

    def __post_init__(self) -> None:
        r = self.radius
        if isinstance(r, bool) or not isinstance(r, int) or not 0 <= r <= MAX_RADIUS:
            raise ValueError(f"radius must be a whole number of bits >= 0, got {r!r}")


PatternMakerConfig = LeaderConfig | KMeansConfig | ExactConfig


def check_name(name: object) -> str:
    if not isinstance(name, str) or name not in STATE_MAKERS:
        raise ValueError(f"state_maker must be one of {', '.join(STATE_MAKERS)}, got {name!r}")
    return name


def maker_config(name: str, aw_config: AutoWiSARDConfig, options: StateMakerOptions) -> PatternMakerConfig:
    """The configuration of a new (non-AutoWiSARD) maker, sized from ``aw_config``."""
    size = {"input_bits": aw_config.input_bits, "max_classes": aw_config.max_classes}
    if check_name(name) == "leader":
        return LeaderConfig(**size, radius=options.radius)
    if name == "kmeans":
        return KMeansConfig(**size)
    if name == "exact":
        return ExactConfig(**size)
    raise ValueError(f"state_maker {name!r} is an AutoWiSARD: its configuration is the AutoWiSARD one")


def effective_autowisard_config(name: str, aw_config: AutoWiSARDConfig) -> AutoWiSARDConfig:
    """The AutoWiSARD configuration ``autowisard`` or ``cluswisard`` runs with (cluswisard_config for the latter)."""
    if check_name(name) == "cluswisard":
        return cluswisard_config(aw_config)
    if name == "autowisard":
        return aw_config
    raise ValueError(f"state_maker {name!r} is not an AutoWiSARD")


def max_score(maker: StateMaker, input_bits: int) -> int:
    """The best score a reading can get: whole RAMs for an AutoWiSARD, matched bits for the others."""
    if isinstance(maker, AutoWiSARD):
        return maker.config.rams
    return int(input_bits)


def make_state_maker(
    name: str, aw_config: AutoWiSARDConfig, options: StateMakerOptions | None = None
) -> AutoWiSARD | LeaderClusterer | OnlineKMeans | ExactStates:
    """A fresh state maker called ``name`` (one of STATE_MAKERS), sized and seeded from ``aw_config``."""
    opts = StateMakerOptions() if options is None else options
    if check_name(name) in AUTOWISARD_MAKERS:
        return AutoWiSARD.from_config(effective_autowisard_config(name, aw_config))
    cfg = maker_config(name, aw_config, opts)
    if isinstance(cfg, LeaderConfig):
        return LeaderClusterer.from_config(cfg)
    if isinstance(cfg, KMeansConfig):
        return OnlineKMeans.from_config(cfg)
    return ExactStates.from_config(cfg)


def restore_state_maker(
    name: str, d: object, aw_config: AutoWiSARDConfig, options: StateMakerOptions, source: str = "<state maker>"
) -> LeaderClusterer | OnlineKMeans | ExactStates:
    """A saved (non-AutoWiSARD) maker back from its ``to_dict()``; ValueError naming the key if ``d`` is wrong."""
    cfg = maker_config(name, aw_config, options)
    if isinstance(cfg, LeaderConfig):
        return LeaderClusterer.from_dict(d, cfg, source)
    if isinstance(cfg, KMeansConfig):
        return OnlineKMeans.from_dict(d, cfg, source)
    return ExactStates.from_dict(d, cfg, source)
