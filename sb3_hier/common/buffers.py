"""The manager's replay buffer: one row per manager transition, with the low-level segment needed to relabel it.

SB3's :class:`~stable_baselines3.common.buffers.ReplayBuffer` writes all envs in one ``add()`` call, one row per env
step. Manager transitions end at different times in different envs (every ``c`` steps, or earlier when an episode
ends), so this buffer keeps the pending segment of each env separately and appends a flat row whenever one completes.

A row holds HIRO's high-level transition (s_t, g_t, R, s_{t+k}, done) plus the recorded segment
s_t … s_{t+k−1} and a_t … a_{t+k−1} (k ≤ c), which the off-policy correction replays under candidate goals.
"""

from __future__ import annotations

from typing import NamedTuple

import numpy as np
import torch as th

from sb3_hier.common.validation import check_int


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


class ManagerSegmentBuffer:
    """Ring buffer of manager transitions, with per-env pending segments.

    Use: :meth:`start_segment` when the manager of env ``i`` emits a goal, :meth:`record_step` after each env step
    (all envs at once), :meth:`end_segment` when env ``i``'s segment is complete (``c`` steps or episode end).

    :param buffer_size: maximum number of manager transitions kept (oldest overwritten first).
    :param obs_dim: size of the (flat) environment observation.
    :param goal_dim: number of goal dims.
    :param action_dim: size of the worker's action.
    :param segment_length: the manager period ``c``: maximum steps per segment.
    :param n_envs: number of parallel environments feeding the buffer.
    :param device: device of the sampled tensors.
    """

    def __init__(
        self,
        buffer_size: int,
        obs_dim: int,
        goal_dim: int,
        action_dim: int,
        segment_length: int,
        n_envs: int = 1,
        device: th.device | str = "cpu",
    ) -> None:
        self.buffer_size = check_int("manager_buffer_size", buffer_size)
        self.obs_dim, self.goal_dim, self.action_dim = int(obs_dim), int(goal_dim), int(action_dim)
        self.segment_length = int(segment_length)
        self.n_envs = int(n_envs)
        self.device = th.device(device)
        self.pos = 0
        self.full = False

        n, c = self.buffer_size, self.segment_length
        # np.zeros maps pages lazily, so a large, mostly empty buffer costs no memory until it fills
        self.observations = np.zeros((n, obs_dim), dtype=np.float32)
        self.next_observations = np.zeros((n, obs_dim), dtype=np.float32)
        self.goals = np.zeros((n, goal_dim), dtype=np.float32)
        self.rewards = np.zeros(n, dtype=np.float32)
        self.dones = np.zeros(n, dtype=np.float32)
        self.timeouts = np.zeros(n, dtype=np.float32)
        self.segment_observations = np.zeros((n, c, obs_dim), dtype=np.float32)
        self.segment_actions = np.zeros((n, c, action_dim), dtype=np.float32)
        self.segment_lengths = np.zeros(n, dtype=np.int64)
        self.reset_pending()

    # ------------------------------------------------------------------ pending segments (one per env)
    def reset_pending(self, n_envs: int | None = None) -> None:
        """Forget every env's unfinished segment (after the env was reset outside of an episode end).

        :param n_envs: a new number of envs (stored transitions are kept: rows do not depend on it).
        """
        if n_envs is not None:
            self.n_envs = int(n_envs)
        e, c = self.n_envs, self.segment_length
        self._pending_start_obs = np.zeros((e, self.obs_dim), dtype=np.float32)
        self._pending_goal = np.zeros((e, self.goal_dim), dtype=np.float32)
        self._pending_reward = np.zeros(e, dtype=np.float64)
        self._pending_obs = np.zeros((e, c, self.obs_dim), dtype=np.float32)
        self._pending_actions = np.zeros((e, c, self.action_dim), dtype=np.float32)
        self._pending_length = np.zeros(e, dtype=np.int64)
        self._pending_active = np.zeros(e, dtype=bool)

    def start_segment(self, env_idx: np.ndarray, obs: np.ndarray, goal: np.ndarray) -> None:
        """Open a segment for each env in ``env_idx`` at observation s_t with the manager's goal g_t.

        :param env_idx: indices of the envs whose manager just acted.
        :param obs: their observations, ``(len(env_idx), obs_dim)``.
        :param goal: the emitted goals in goal units, ``(len(env_idx), goal_dim)``.
        """
        self._pending_start_obs[env_idx] = obs
        self._pending_goal[env_idx] = goal
        self._pending_reward[env_idx] = 0.0
        self._pending_length[env_idx] = 0
        self._pending_active[env_idx] = True

    def record_step(self, obs: np.ndarray, actions: np.ndarray, rewards: np.ndarray) -> np.ndarray:
        """Append one low-level step (s_i, a_i) and the env reward to every env's open segment.

        :param obs: observations the worker acted on, ``(n_envs, obs_dim)``.
        :param actions: the worker's scaled actions, ``(n_envs, action_dim)``.
        :param rewards: environment rewards (already multiplied by the manager reward scale), ``(n_envs,)``.
        :return: the segment length of every env after this step.
        """
        if not self._pending_active.all():
            raise RuntimeError("record_step() called for an env without an open segment; call start_segment() first")
        rows = np.arange(self.n_envs)
        steps = self._pending_length
        if np.any(steps >= self.segment_length):
            raise RuntimeError("a segment grew past the manager period c; end_segment() was not called")
        self._pending_obs[rows, steps] = obs
        self._pending_actions[rows, steps] = actions
        self._pending_reward += rewards
        self._pending_length += 1
        return self._pending_length.copy()

    def end_segment(self, env_idx: int, next_obs: np.ndarray, terminated: bool, truncated: bool) -> None:
        """Close env ``env_idx``'s segment at s_{t+k} and store it as one manager transition.

        :param env_idx: the env whose segment is complete.
        :param next_obs: s_{t+k} (the terminal observation when the episode ended).
        :param terminated: the episode reached a terminal state (no bootstrapping past it).
        :param truncated: the episode was cut by a time limit (bootstrapping still applies).
        """
        k = int(self._pending_length[env_idx])
        if k == 0:
            raise RuntimeError(f"end_segment({env_idx}) on an empty segment")
        p = self.pos
        self.observations[p] = self._pending_start_obs[env_idx]
        self.next_observations[p] = next_obs
        self.goals[p] = self._pending_goal[env_idx]
        self.rewards[p] = self._pending_reward[env_idx]
        self.dones[p] = float(terminated or truncated)
        self.timeouts[p] = float(truncated and not terminated)
        self.segment_observations[p] = 0.0
        self.segment_actions[p] = 0.0
        self.segment_observations[p, :k] = self._pending_obs[env_idx, :k]
        self.segment_actions[p, :k] = self._pending_actions[env_idx, :k]
        self.segment_lengths[p] = k
        self._pending_active[env_idx] = False
        self._pending_length[env_idx] = 0
        self.pos = (self.pos + 1) % self.buffer_size
        self.full = self.full or self.pos == 0

    def pending_goal(self, env_idx: int) -> np.ndarray:
        """The goal the manager emitted at the start of env ``env_idx``'s open segment.

        :param env_idx: the env.
        """
        return self._pending_goal[env_idx].copy()

    def pending_lengths(self) -> np.ndarray:
        """Steps recorded so far in each env's open segment (0 where none is open)."""
        return self._pending_length.copy()

    # ------------------------------------------------------------------ stored transitions
    def size(self) -> int:
        """Number of stored manager transitions."""
        return self.buffer_size if self.full else self.pos

    def segment_changes(self, dims: np.ndarray) -> np.ndarray:
        """How far the goal dims moved over each stored segment, s_{t+k}[dims] − s_t[dims], for the segments that ran
        the full c steps (all of them when none did: episodes shorter than c).

        :param dims: goal dims into the observation.
        :return: ``(n_segments, len(dims))``.
        """
        rows = np.arange(self.size())
        full = rows[self.segment_lengths[rows] == self.segment_length]
        rows = full if len(full) > 0 else rows
        return self.next_observations[rows][:, dims] - self.observations[rows][:, dims]

    def sample(self, batch_size: int) -> ManagerSamples:
        """Sample ``batch_size`` manager transitions uniformly (with replacement), as one index gather per array.

        :param batch_size: number of transitions.
        """
        upper = self.size()
        if upper == 0:
            raise RuntimeError("cannot sample from an empty manager buffer")
        inds = np.random.randint(0, upper, size=batch_size)
        return self.get(inds)

    def get(self, inds: np.ndarray) -> ManagerSamples:
        """The transitions at rows ``inds`` as tensors.

        :param inds: row indices.
        """
        mask = np.arange(self.segment_length)[None, :] < self.segment_lengths[inds][:, None]
        data = (
            self.observations[inds],
            self.goals[inds],
            self.next_observations[inds],
            (self.dones[inds] * (1.0 - self.timeouts[inds])).reshape(-1, 1),
            self.rewards[inds].reshape(-1, 1),
            self.segment_observations[inds],
            self.segment_actions[inds],
            mask.astype(np.float32),
        )
        return ManagerSamples(*(th.as_tensor(x, device=self.device) for x in data))
