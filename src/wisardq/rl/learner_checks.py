"""The checks the learners share: a transition's indices, and a strict reader of their extra state.

A learner's extra state is what a knowledge file holds beyond the Q-table, ``steps`` and the
epsilon-greedy generator (``docs/learners.md``): a pending action, eligibility traces, a Dyna model.
Every refusal is a ``ValueError`` naming the source, the key (relative to the extra-state object) and
what was expected, like the knowledge file's own loader.
"""

from __future__ import annotations

from wisardq.files.strict import StrictReader
from wisardq.rl.qlearning import QLearner
from wisardq.rng import state_from_hex


def check_transition(q: QLearner, s: int, a: int, s_next: int) -> None:
    """The checks ``QLearner.update`` makes before its kernel runs."""
    q._check(s)
    q._check(s_next)
    if not 0 <= a < q.config.n_actions:
        raise ValueError(f"action must be in [0, {q.config.n_actions}), got {a}")


class ExtraStateReader(StrictReader):
    """:class:`~wisardq.files.strict.StrictReader` with a learner's own values: generator states, a pending action."""

    def generator(self, v: object, key: str) -> int:
        # stricter than int(): no sign, no underscores, lower-case digits (conformance/README.md)
        return state_from_hex(f"0x{self.hex64(v, key, 'a generator state'):016x}")

    def pending(self, v: object, key: str, n_states: int, n_actions: int) -> tuple[int, int]:
        """``null`` -> (-1, -1); ``{"state": s, "action": a}`` with s a used state, a an action."""
        if v is None:
            return -1, -1
        d = self.obj(v, key, frozenset({"state", "action"}))
        if n_states == 0:
            raise self.fail(key, "null (the table has no state yet)", v)
        return (self.int_(d["state"], f"{key}.state", 0, n_states - 1),
                self.int_(d["action"], f"{key}.action", 0, n_actions - 1))  # fmt: skip
