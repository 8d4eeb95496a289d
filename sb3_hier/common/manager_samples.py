"""The batches the manager's replay buffer (:class:`~sb3_hier.common.buffers.ManagerSegmentBuffer`) returns."""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch as th


class ManagerSamples(NamedTuple):
    """A batch of manager transitions (torch tensors on the buffer's device).

    :param observations: s_t, ``(batch, obs_dim)``.
    :param goals: the goals the manager emitted, in goal units, ``(batch, goal_dim)``.
    :param next_observations: s_{t+k}, ``(batch, obs_dim)``.
    :param dones: 1 where the episode terminated inside the segment (not on a time-limit truncation), ``(batch, 1)``.
    :param rewards: manager rewards (scaled sums of env rewards), ``(batch, 1)``.
    :param segment_observations: s_t … s_{t+c−1} (zero-padded past the segment's length), ``(batch, c, obs_dim)``.
    :param segment_actions: the worker's scaled actions a_t … a_{t+c−1}, ``(batch, c, action_dim)``.
    :param segment_mask: 1 for the steps that belong to the segment, ``(batch, c)``.
    """

    observations: th.Tensor
    goals: th.Tensor
    next_observations: th.Tensor
    dones: th.Tensor
    rewards: th.Tensor
    segment_observations: th.Tensor
    segment_actions: th.Tensor
    segment_mask: th.Tensor


class ManagerArrays(NamedTuple):
    """The fields of :class:`ManagerSamples` as numpy arrays, before they become tensors (hindsight on the env goal
    edits observations and rewards here, on the host). ``dones`` are already without time-limit truncations."""

    observations: np.ndarray
    goals: np.ndarray
    next_observations: np.ndarray
    dones: np.ndarray
    rewards: np.ndarray
    segment_observations: np.ndarray
    segment_actions: np.ndarray
    segment_mask: np.ndarray
