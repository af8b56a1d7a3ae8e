"""Which settings a configuration never reads (issue 26, item 3): a ``--set`` key the mode ignores is refused.

``--set intrinsic.block=2`` under the reward table used to be accepted, recorded in metrics.json and
knowledge.json, and change nothing. :func:`ignored_reason` says, for one ``SECTION.FIELD`` key and the
agent configuration the setting produces, why that configuration does not read the key (and what
would make it read it), or None when it does. The rules follow the code that reads each key:

* ``intrinsic.*``: only the intrinsic reward (``reward=intrinsic``; rl/intrinsic.py);
* ``rewards.*``: only the reward table; the intrinsic reward replaces it (agent.feedback, the rollout);
* ``state_options.radius``: only the leader clusterer (wnn/state_makers.maker_config);
* ``learner_options.*``: only the learner :data:`~wisardq.rl.learners.OPTIONS_USED` names;
* ``autowisard.*`` other than the class cap: only the two AutoWiSARDs (the other makers take just
  their size from it), and ``autowisard.score`` not even ClusWiSARD, which always scores relative.
"""

from __future__ import annotations

from wisardq.config.presets import AgentConfig
from wisardq.rl.learners import OPTIONS_USED
from wisardq.wnn.state_makers import AUTOWISARD_MAKERS

# the AutoWiSARD keys every state maker reads: its cap sizes the states (and the Q table) of all of them
SIZE_KEYS = ("autowisard.max_classes",)


def ignored_reason(name: str, cfg: AgentConfig) -> str | None:
    """Why ``cfg`` never reads the key ``name`` (``SECTION.FIELD``), or None if it does."""
    section, _, field = name.partition(".")
    if section == "intrinsic" and cfg.reward != "intrinsic":
        return (f"{name} weighs the intrinsic reward, and this run learns from the reward table (reward=table): "
                f"add --reward intrinsic, or leave {name} out")  # fmt: skip
    if section == "rewards" and cfg.reward == "intrinsic":
        return (f"{name} is a reward-table value, and the intrinsic reward (reward=intrinsic) replaces the table: "
                f"leave {name} out, or learn from the table (--reward table)")  # fmt: skip
    if name == "state_options.radius" and cfg.state_maker != "leader":
        return (f"{name} is the leader clusterer's, and this run's state maker is {cfg.state_maker}: "
                f"add --set state_maker=leader, or leave {name} out")  # fmt: skip
    if section == "learner_options" and field not in OPTIONS_USED[cfg.learner]:
        users = [k for k, used in OPTIONS_USED.items() if field in used]
        return (f"{name} is read by the {' and '.join(users)} learner only, and this run's learner is {cfg.learner}: "
                f"add --set learner={users[0]}, or leave {name} out")  # fmt: skip
    if section == "autowisard" and name not in SIZE_KEYS:
        if cfg.state_maker not in AUTOWISARD_MAKERS:
            return (f"{name} configures AutoWiSARD, and this run's state maker {cfg.state_maker} reads only "
                    f"{', '.join(SIZE_KEYS)} from it: leave {name} out, or choose an AutoWiSARD "
                    f"(--set state_maker={' or '.join(AUTOWISARD_MAKERS)})")  # fmt: skip
        if field == "score" and cfg.state_maker == "cluswisard":
            return (f"{name} is fixed by the cluswisard state maker, which always scores relative (ClusWiSARD's "
                    f"score): leave {name} out, or choose --set state_maker=autowisard")  # fmt: skip
    return None
