"""Episode reads over the manager's stored segments, for hindsight on the env's goal.

For hindsight on the env's goal (``manager_kwargs["her_kwargs"]``, :mod:`~sb3_hier.common.her`) a row of
:class:`~sb3_hier.common.buffers.ManagerSegmentBuffer` also knows its episode: the env step at which it starts
(counted from the episode's first step), the episode's first row, its env and, once the episode has ended, its last
step. :meth:`EpisodeLookupMixin.episode_states` reads the state of any later step of the same episode from them
(following ``next_row``), as SB3's ``HerReplayBuffer`` reads a later achieved goal. The buffer holds the training env
(``env``, not pickled) for the env's ``compute_reward``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np
from stable_baselines3.common.vec_env import VecEnv


class EpisodeLookupMixin:
    """The episode reads of :class:`~sb3_hier.common.buffers.ManagerSegmentBuffer` (the arrays below are its own)."""

    env: VecEnv | None
    segment_length: int
    segment_lengths: np.ndarray
    segment_observations: np.ndarray
    next_observations: np.ndarray
    row_serials: np.ndarray
    episode_steps: np.ndarray
    episode_first_rows: np.ndarray
    episode_first_serials: np.ndarray
    episode_last_steps: np.ndarray
    episode_envs: np.ndarray
    _episode_step: np.ndarray
    next_rows: Callable[[np.ndarray], np.ndarray]

    def episode_known(self, rows: np.ndarray) -> np.ndarray:
        """Whether each row knows its episode (False for rows of a buffer pickled before the bookkeeping existed).

        :param rows: row indices.
        """
        return self.episode_first_serials[np.asarray(rows, dtype=np.int64)] >= 0

    def episode_last_step(self, rows: np.ndarray) -> np.ndarray:
        """The step T of the latest stored state of each row's episode: its last one once it has ended, else the end of
        its latest stored segment (an episode still running).

        :param rows: row indices (of rows that know their episode).
        """
        rows = np.asarray(rows, dtype=np.int64)
        last = self.episode_last_steps[rows].copy()
        running = last < 0
        last[running] = self._episode_step[self.episode_envs[rows[running]]]
        return last

    def episode_start_intact(self, rows: np.ndarray) -> np.ndarray:
        """Whether each row's episode still has its first segment stored (the ring overwrites oldest rows first, so
        then it has every segment up to its latest one).

        :param rows: row indices (of rows that know their episode).
        """
        rows = np.asarray(rows, dtype=np.int64)
        first = self.episode_first_rows[rows]
        return (first >= 0) & (self.row_serials[np.maximum(first, 0)] == self.episode_first_serials[rows])

    def episode_states(self, start_rows: np.ndarray, steps: np.ndarray) -> np.ndarray:
        """The flat state of each episode at env step ``steps``, found from ``start_rows`` along ``next_row``.

        A segment at row r starting at episode step t_r holds the states s_{t_r} … s_{t_r+k_r−1} and, as its next
        observation, s_{t_r+k_r}; the state of step τ (the one reached after τ env steps) lies in the row with
        t_r < τ ≤ t_r + k_r. Rows later in an episode are newer, so the ring has not overwritten them while
        ``start_rows`` are stored.

        :param start_rows: rows to start from (each step must lie after its start: t_r < τ).
        :param steps: episode steps τ, at most the episode's latest stored step (:meth:`episode_last_step`).
        :return: ``(n, obs_dim)`` states.
        :raises ValueError: a step outside (t_r, T] of its start row.
        """
        rows = np.asarray(start_rows, dtype=np.int64).copy()
        steps = np.asarray(steps, dtype=np.int64)
        if np.any(steps <= self.episode_steps[rows]) or np.any(steps > self.episode_last_step(rows)):
            raise ValueError("steps: every step τ must lie in (t, T] of its row's episode (after its start, stored)")
        # walk forward one segment at a time where τ lies past the row's end (at most the episode's segment count)
        beyond = steps > self.episode_steps[rows] + self.segment_lengths[rows]
        while beyond.any():
            nxt = self.next_rows(rows[beyond])
            if np.any(nxt < 0):  # cannot happen while the bookkeeping holds; refuse rather than read another episode
                raise RuntimeError("episode_states: a later segment of a stored episode is missing from the buffer")
            rows[beyond] = nxt
            beyond = steps > self.episode_steps[rows] + self.segment_lengths[rows]
        offset = steps - self.episode_steps[rows]  # in [1, k_r]: k_r is the row's next observation
        inside = offset < self.segment_lengths[rows]
        within = self.segment_observations[rows, np.minimum(offset, self.segment_length - 1)]
        return np.where(inside[:, None], within, self.next_observations[rows])

    def compute_reward(self, achieved_goal: np.ndarray, desired_goal: np.ndarray, infos: Any) -> np.ndarray:
        """The env's own ``compute_reward(achieved_goal, desired_goal, infos)``, vectorised, in its first sub-env (as
        SB3's ``HerReplayBuffer`` computes it).

        :param achieved_goal: ``(n, goal_size)``.
        :param desired_goal: ``(n, goal_size)``.
        :param infos: ``n`` info dicts.
        :return: ``(n,)`` float32 rewards.
        :raises RuntimeError: when no env is set (a buffer unpickled and not yet given to a model).
        """
        if self.env is None:
            raise RuntimeError(
                "the manager buffer has no env to compute hindsight rewards with: load it into a model with "
                "model.load_replay_buffer(...) (the model gives it its env), or set buffer.env = vec_env"
            )
        rewards = self.env.env_method("compute_reward", achieved_goal, desired_goal, infos, indices=[0])[0]
        return np.asarray(rewards, dtype=np.float32).reshape(len(achieved_goal))
