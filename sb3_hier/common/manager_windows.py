"""Sliding windows over the manager's stored segments (``manager_sliding_windows``).

For ``manager_sliding_windows`` a row of :class:`~sb3_hier.common.buffers.ManagerSegmentBuffer` also keeps the
segment's per-step (scaled) env rewards and a link to the same env's next segment of the same episode, so that
:meth:`SlidingWindowsMixin.get_windows` can build, at sample time, the manager transition of a window of the same
length that starts at any env step of the segment, not only at the manager's decision (see its docstring for the
equations). The mixin reads the buffer's arrays; it stores nothing itself.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

from sb3_hier.common.goals import goal_transition
from sb3_hier.common.manager_samples import ManagerArrays, ManagerSamples


class SlidingWindowsMixin:
    """The window reads of :class:`~sb3_hier.common.buffers.ManagerSegmentBuffer` (the arrays below are its own)."""

    segment_length: int
    segment_lengths: np.ndarray
    segment_observations: np.ndarray
    segment_actions: np.ndarray
    segment_rewards: np.ndarray
    segment_infos: np.ndarray | None
    observations: np.ndarray
    next_observations: np.ndarray
    goals: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray
    timeouts: np.ndarray
    next_row: np.ndarray
    row_serials: np.ndarray
    next_serials: np.ndarray
    sample_rows: Callable[[int], np.ndarray]
    to_tensors: Callable[[ManagerArrays], ManagerSamples]

    def next_rows(self, rows: np.ndarray) -> np.ndarray:
        """The row of the same env's next segment in the same episode, for each of ``rows``.

        :param rows: row indices.
        :return: int64 rows, -1 where there is none: the episode ended at the row's end, the env was reset
            (:meth:`reset_pending`), the next segment is not stored yet, or the ring has overwritten it.
        """
        rows = np.asarray(rows, dtype=np.int64)
        q = self.next_row[rows]
        # a link holds only while its row still holds the segment it was made for (FIFO overwrites the older row p
        # first, so this only guards against a change of that order)
        valid = (q >= 0) & (self.row_serials[np.maximum(q, 0)] == self.next_serials[rows])
        return np.where(valid, q, -1)

    def sample_windows(self, batch_size: int, goal_dims: np.ndarray) -> ManagerSamples:
        """Sample ``batch_size`` manager transitions of windows that start at any env step (:meth:`get_windows`).

        A row p is drawn uniformly (as :meth:`sample` does) and an offset j uniformly in [0, k_p), both from numpy's
        global generator (seeded by SB3's ``set_random_seed``). Rows of a buffer saved before per-step rewards were
        stored get j = 0.

        :param batch_size: number of transitions.
        :param goal_dims: goal dims into the observation.
        """
        rows, offsets = self.sample_window_starts(batch_size)
        return self.get_windows(rows, offsets, goal_dims)

    def sample_window_starts(self, batch_size: int) -> tuple[np.ndarray, np.ndarray]:
        """The rows and offsets :meth:`sample_windows` draws.

        :param batch_size: number of windows.
        :return: rows and offsets, ``(batch_size,)`` each.
        """
        rows = self.sample_rows(batch_size)
        offsets = np.random.randint(0, self.segment_lengths[rows])
        return rows, np.where(self.row_serials[rows] >= 0, offsets, 0)

    def get_windows(self, rows: np.ndarray, offsets: np.ndarray, goal_dims: np.ndarray) -> ManagerSamples:
        """The manager transitions of the windows that start ``offsets`` steps into the segments at ``rows``, as
        tensors (:meth:`get_window_arrays`).

        :param rows: row indices p, ``(n,)``.
        :param offsets: offsets j, ``0 <= j < k_p``, ``(n,)``.
        :param goal_dims: goal dims into the observation.
        """
        return self.to_tensors(self.get_window_arrays(rows, offsets, goal_dims))

    def _window_steps(self, rows: np.ndarray, j: np.ndarray) -> tuple[np.ndarray, ...]:
        """Where each step of the windows at (``rows``, offsets ``j``) is stored.

        :return: ``(q, k_q, mask, src_row, src_step)``: the linked next rows (``rows`` where there is none) and their
            lengths (0 where there is none), the mask of the window's steps ``(n, c)``, and the row and step each of
            them is read from ``(n, c)``.
        """
        k, c = self.segment_lengths[rows], self.segment_length
        q = self.next_rows(rows)
        linked = q >= 0
        q = np.where(linked, q, rows)  # any valid index where there is no q: its steps are never read then
        k_q = np.where(linked, self.segment_lengths[q], 0)
        m = np.minimum(j, k_q)  # steps the window takes from q
        tail = k - j  # steps it takes from p
        steps = np.arange(c)[None, :]
        in_p = steps < tail[:, None]
        mask = steps < (tail + m)[:, None]
        src_row = np.where(in_p, rows[:, None], q[:, None])
        src_step = np.where(mask, np.where(in_p, j[:, None] + steps, steps - tail[:, None]), 0)
        return q, k_q, mask, src_row, src_step

    def window_infos(self, rows: np.ndarray, offsets: np.ndarray) -> np.ndarray:
        """The info dict of every step of the windows at (``rows``, ``offsets``), ``{}`` where none was kept.

        :param rows: row indices p, ``(n,)``.
        :param offsets: offsets j (0: the stored segment), ``(n,)``.
        :return: ``(n, c)`` object array (``{}`` past each window's length too).
        """
        rows, j = np.asarray(rows, dtype=np.int64), np.asarray(offsets, dtype=np.int64)
        out = np.empty((len(rows), self.segment_length), dtype=object)
        _, _, mask, src_row, src_step = self._window_steps(rows, j)
        stored = None if self.segment_infos is None else self.segment_infos[src_row, src_step]
        for (i, s), inside in np.ndenumerate(mask):
            info = stored[i, s] if stored is not None and inside else None
            out[i, s] = {} if info is None else info
        return out

    def get_window_arrays(self, rows: np.ndarray, offsets: np.ndarray, goal_dims: np.ndarray) -> ManagerArrays:
        """The manager transitions of the windows that start ``offsets`` steps into the segments at ``rows``.

        Row p holds s_t … s_{t+k−1} (k = k_p); the window at offset j covers the k steps t+j … t+j+k−1: steps
        j … k−1 of p, then the first m = min(j, k_q) steps of the same env's next segment q in the same episode
        (m = 0 when there is none: the episode ended at p's end, the env was reset, or the ring overwrote q; the
        window is then cut at p's end, as a segment is cut at an episode end). With L = k − j + m steps:

        * s = s_{t+j}; next observation = the one after the window's last step: s_{t+k} (m = 0), q's next
          observation (m = k_q: the window reaches q's end) or q's step m;
        * R = Σ of the window's per-step rewards (each already × ``manager_reward_scale``, as the stored sums);
        * done / timeout = those of the row whose end the window reaches (p when m = 0, q when m = k_q), else 0;
        * g = g_p + s_t[dims] − s_{t+j}[dims]: HIRO's goal transition applied j times from p's decision (it
          telescopes), i.e. the goal the worker was pursuing at the window's first step. A re-plan always opens a
          new segment, so within p nothing else changed the worker's goal;
        * segment observations / actions / mask = the window's L steps, zero-padded to c.

        j = 0 returns row p exactly as :meth:`get` does. For j > 0 the steps taken from q were acted under q's goal,
        not under g's continuation: the off-policy correction, which relabels every sampled manager transition, picks
        the goal that best explains the whole window under the current worker.

        :param rows: row indices p, ``(n,)``.
        :param offsets: offsets j, ``0 <= j < k_p``, ``(n,)``.
        :param goal_dims: goal dims into the observation.
        :raises ValueError: an offset outside [0, k_p), or j > 0 on a row loaded without per-step rewards.
        """
        rows, j = np.asarray(rows, dtype=np.int64), np.asarray(offsets, dtype=np.int64)
        dims = np.asarray(goal_dims, dtype=np.int64)
        k = self.segment_lengths[rows]
        if np.any(j < 0) or np.any(j >= k):
            raise ValueError("offsets: every offset j must lie in [0, k) of its segment")
        if np.any((j > 0) & (self.row_serials[rows] < 0)):
            raise ValueError("offsets: rows loaded from a buffer saved without per-step rewards only allow j = 0")
        q, k_q, mask, src_row, src_step = self._window_steps(rows, j)
        m = np.minimum(j, k_q)  # steps the window takes from q

        def window(array: np.ndarray) -> np.ndarray:
            # the window's steps gathered from p and q, zero past its length L
            gathered = array[src_row, src_step]
            keep = mask.reshape(mask.shape + (1,) * (gathered.ndim - 2))
            return np.where(keep, gathered, 0.0).astype(np.float32)

        start = j == 0  # the stored transition itself, bit for bit (no float round trip through sums and goals)
        seg_obs = window(self.segment_observations)
        obs = np.where(start[:, None], self.observations[rows], seg_obs[:, 0])
        goals = self.goals[rows]
        goals = np.where(start[:, None], goals, goal_transition(self.observations[rows], goals, seg_obs[:, 0], dims))
        rewards = np.where(start, self.rewards[rows], window(self.segment_rewards).sum(axis=1))
        reaches_q_end = (m > 0) & (m == k_q)
        inside_q = (m > 0) & (m < k_q)
        end = np.where(reaches_q_end, q, rows)  # the row whose end the window reaches (unless inside_q)
        next_obs = np.where(inside_q[:, None], self.segment_observations[q, m], self.next_observations[end])
        ended = np.where(inside_q, 0.0, self.dones[end] * (1.0 - self.timeouts[end]))
        return ManagerArrays(
            obs.astype(np.float32),
            goals.astype(np.float32),
            next_obs.astype(np.float32),
            ended.astype(np.float32),
            rewards.astype(np.float32),
            seg_obs,
            window(self.segment_actions),
            mask.astype(np.float32),
        )
