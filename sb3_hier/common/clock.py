"""The manager's clock: when a manager decision is due, one rule for training and for acting.

Per env, the manager acts at the start of an episode and then every ``manager_period`` (the paper's c) env steps;
with ``replan_on_subgoal_reached`` also as soon as the worker is within the tolerance of its sub-goal, i.e. when the
goal still asked for, g' = s + g − s' (:func:`~sb3_hier.common.goals.goal_transition`), has a norm within it.

Training (``HierarchicalOffPolicyAlgorithm._store_transition``: the segment ends and goes to the manager buffer, a
new goal is drawn at the next step) and acting (``HierarchicalPolicy.predict``: a new goal at this step) both ask
:func:`manager_decision_due`, so the two cannot disagree on when the manager acts.
"""

from __future__ import annotations

import numpy as np


def manager_decision_due(
    steps_since_decision: np.ndarray,
    episode_over: np.ndarray,
    remaining_goal: np.ndarray,
    manager_period: int,
    replan_tolerance: float | None,
) -> np.ndarray:
    """Per env, whether the manager chooses a new sub-goal for the next step.

    :param steps_since_decision: env steps taken under the current goal, ``(n_envs,)``.
    :param episode_over: where the episode ended with the last step (training's ``dones``; ``predict``'s
        ``episode_start``), ``(n_envs,)``.
    :param remaining_goal: the relative goal still asked for after the last step, g' = s + g − s', ``(n_envs, goal_dim)``.
    :param manager_period: the paper's c.
    :param replan_tolerance: re-plan as soon as ‖g'‖ is within this (``None``: only every c steps and at episode ends).
    :return: a boolean array ``(n_envs,)``.
    """
    due = np.asarray(episode_over, dtype=bool) | (np.asarray(steps_since_decision) >= manager_period)
    if replan_tolerance is not None:
        due |= np.linalg.norm(remaining_goal, axis=-1) <= replan_tolerance
    return due
