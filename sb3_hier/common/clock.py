"""The manager's clock: when a manager decision is due, one rule for training and for acting.

Per env, the manager acts at the start of an episode and then every ``manager_period`` (the paper's c) env steps.
Training (``HierarchicalOffPolicyAlgorithm._store_transition``: the segment ends and goes to the manager buffer, a
new goal is drawn at the next step) and acting (``HierarchicalPolicy.predict``: a new goal at this step) both ask
:func:`manager_decision_due`, so the two cannot disagree on when the manager acts.
"""

from __future__ import annotations

import numpy as np


def manager_decision_due(steps_since_decision: np.ndarray, episode_over: np.ndarray, manager_period: int) -> np.ndarray:
    """Per env, whether the manager chooses a new sub-goal for the next step.

    :param steps_since_decision: env steps taken under the current goal, ``(n_envs,)``.
    :param episode_over: where the episode ended with the last step (training's ``dones``; ``predict``'s
        ``episode_start``), ``(n_envs,)``.
    :param manager_period: the paper's c.
    :return: a boolean array ``(n_envs,)``.
    """
    return np.asarray(episode_over, dtype=bool) | (np.asarray(steps_since_decision) >= manager_period)
