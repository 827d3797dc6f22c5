"""The method section's content: the settings every run used, read from the configs, the
equations and the architecture paragraph.
"""

from __future__ import annotations

import json
from collections.abc import Sequence

import pandas as pd

from rlstudy.report.claims import Claim, timed_alone
from rlstudy.report.original import EQUATIONS
from rlstudy.report.plan import plan_text
from rlstudy.report.store import RunStore, study_runs
from rlstudy.report.text import fmt_count
from rlstudy.stats import is_number

__all__ = ["verdict_rule", "method_settings", "equations", "method_text"]


_DQN_SETTINGS = [("gamma", "discount factor γ"), ("max_steps", "steps per episode (cap)"),
                 ("shared_hidden", "shared layer width (ReLU)"),
                 ("value_hidden", "value stream width (ReLU)"),
                 ("advantage_hidden", "advantage stream width (ReLU)"),
                 ("buffer_size", "replay buffer size"), ("batch_size", "batch size"),
                 ("target_update", "target network update"),
                 ("target_update_every", "gradient steps between target copies"),
                 ("polyak_tau", "Polyak rate (if polyak)"),
                 ("aggregation_scope", "aggregation over"),
                 ("target_sync", "target sync counted in"),
                 ("epsilon_decay", "ε factor per episode (ε-greedy)"),
                 ("epsilon_min", "ε floor (ε-greedy)")]


_REINFORCE_SETTINGS = [("gamma", "discount factor γ"), ("max_steps", "steps per episode (cap)"),
                       ("policy_hidden", "policy hidden width (ReLU)"),
                       ("critic_hidden", "critic hidden width (ReLU, with baseline)"),
                       ("critic_target", "critic target"), ("critic_trained", "critic trained"),
                       ("normalize", "weights standardised per episode")]


def _value(v: object) -> str:
    """A setting as a reader writes it: 50,000; 0.99; yes / no; text as it is."""
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return f"{v:,}"
    if isinstance(v, float):
        return f"{v:g}"
    return str(v) if isinstance(v, str) else json.dumps(v)


def _setting_values(store: RunStore, algorithm: str) -> list[tuple[str, str, pd.Series]]:
    """(field, description, value -> number of runs) of every setting of ``algorithm``'s runs
    (but the ablations), as read from their configs; the critic's only from runs with one."""
    fields = _DQN_SETTINGS if algorithm == "dqn" else _REINFORCE_SETTINGS
    cfgs = [store.config(i) for i in study_runs(store) if store.config(i).get("algorithm") ==
            algorithm]
    with_b = [c for c in cfgs if c.get("baseline")]
    out = []
    for key, desc in fields:
        pool = with_b if algorithm == "reinforce" and key in ("critic_hidden", "critic_target",
                                                               "critic_trained") else cfgs
        vals = pd.Series([_value(c.get(key)) for c in pool if key in c], dtype=object)
        if not vals.empty:
            out.append((key, desc, vals.value_counts()))
    return out


def method_settings(store: RunStore, algorithm: str) -> pd.DataFrame:
    """The settings of every run of ``algorithm`` (but the ablations), as read from the
    configs: one row per setting with its value(s) over runs (several values are listed,
    with run counts)."""
    rows = [{"setting": desc, "field": key,
             "value": ", ".join(v if len(counts) == 1 else f"{v} ({fmt_count(n, 'run')})"
                                for v, n in counts.items())}
            for key, desc, counts in _setting_values(store, algorithm)]
    return pd.DataFrame(rows, columns=["setting", "field", "value"])


def equations(store: RunStore, algorithm: str) -> list[tuple[str, str]]:
    """(name, mathtext) of the update/aggregation equation of every variant present in the
    runs of ``algorithm`` (aggregation for DQN, baseline for REINFORCE), in the original's order."""
    key = "aggregation" if algorithm == "dqn" else "baseline"
    present = {store.config(i).get(key) for i in study_runs(store)
               if store.config(i).get("algorithm") == algorithm}
    order = ["mean", "max"] if algorithm == "dqn" else [False, True]
    return [EQUATIONS[(algorithm, v)] for v in order if v in present]


def method_text(store: RunStore, algorithm: str) -> str:
    """One paragraph describing the architecture and the training, every number read from the
    configs (a setting with several values lists them: 'widths 24, 32 or 64')."""
    st = {key: sorted(counts.index, key=lambda v: (len(v), v))
          for key, _, counts in _setting_values(store, algorithm)}
    if not st:
        return f"No finished {algorithm} runs yet: the architecture is read from their configs."

    def g(key: str, default: str = "?") -> str:
        """A setting's values: '64', or '24, 32 or 64' when the runs differ."""
        vals = st.get(key)
        if not vals:
            return default
        return vals[0] if len(vals) == 1 else f"{', '.join(vals[:-1])} or {vals[-1]}"

    if algorithm == "dqn":
        return (f"A shared layer of {g('shared_hidden', '?')} ReLU units feeds a value stream of "
                f"{g('value_hidden', '?')} and an advantage stream of {g('advantage_hidden', '?')}"
                f" ReLU units; the mean or max of the advantages is taken per state, over its "
                f"actions. TD(0) targets come from a target network copied every "
                f"{g('target_update_every', '?')} gradient steps; the replay buffer holds "
                f"{g('buffer_size', '?')} transitions, a batch has {g('batch_size', '?')}, "
                f"γ = {g('gamma', '?')}, an episode lasts at most {g('max_steps', '?')} steps and "
                f"the last step of an episode cut by that limit still adds the target network's "
                f"estimate of what would follow. Adam minimises the mean squared "
                f"TD error, one gradient step per environment step once the buffer holds more "
                f"than one batch; on the ε-greedy rows ε is multiplied by "
                f"{g('epsilon_decay', '?')} after every episode, down to {g('epsilon_min', '?')}.")
    return (f"A policy network with one hidden ReLU layer (widths {g('policy_hidden', '?')}) "
            f"gives action probabilities; the with-baseline variant adds a critic of "
            f"{g('critic_hidden', '?')} hidden ReLU units that learns by TD(0) and is detached "
            f"in the actor's loss. γ = {g('gamma', '?')}, at most {g('max_steps', '?')} steps "
            f"per episode, and the weights G − V are standardised within each episode. Adam "
            f"updates the policy (and the critic) once per episode, on the whole episode.")


def verdict_rule(claims: Sequence[Claim]) -> str:
    """The report's analysis plan (:func:`rlstudy.report.plan.plan_text`), with the number
    of checks and of those decided by a test (a p-value)."""
    return plan_text(len(claims), sum(is_number(c.p_value) for c in claims),
                     timed_alone(claims))
