"""The manager's replay buffer: one row per manager transition, with the low-level segment needed to relabel it.

SB3's :class:`~stable_baselines3.common.buffers.ReplayBuffer` writes all envs in one ``add()`` call, one row per env
step. Manager transitions end at different times in different envs (every ``c`` steps, or earlier when an episode
ends), so this buffer keeps the pending segment of each env separately and appends a flat row whenever one completes.

A row holds HIRO's high-level transition (s_t, g_t, R, s_{t+k}, done) plus the recorded segment
s_t … s_{t+k−1} and a_t … a_{t+k−1} (k ≤ c), which the off-policy correction replays under candidate goals.

For ``manager_sliding_windows`` a row also keeps the segment's per-step (scaled) env rewards and a link to the same
env's next segment of the same episode, so that :meth:`ManagerSegmentBuffer.get_windows` can build, at sample time,
the manager transition of a window of the same length that starts at any env step of the segment, not only at the
manager's decision (see its docstring for the equations).

For hindsight on the env's goal (``manager_kwargs["her_kwargs"]``, :mod:`~sb3_hier.common.her`) a row also knows its
episode: the env step at which it starts (counted from the episode's first step), the episode's first row, its env
and, once the episode has ended, its last step. :meth:`ManagerSegmentBuffer.episode_states` reads the state of any
later step of the same episode from them (following ``next_row``), as SB3's ``HerReplayBuffer`` reads a later achieved
goal. The buffer holds the training env (``env``, not pickled) for the env's ``compute_reward``.
"""

from __future__ import annotations

from typing import Any, NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl
from stable_baselines3.common.vec_env import VecEnv

from sb3_hier.common.goals import goal_transition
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
    :param keep_infos: also keep every step's ``info`` dict (without ``terminal_observation``) for the env's
        ``compute_reward`` (``her_kwargs["copy_info_dict"]``, as SB3's ``HerReplayBuffer``); off: no memory for them.
    """

    #: the training env, for ``compute_reward`` (set by the algorithm; not pickled, as in SB3's ``HerReplayBuffer``)
    env: VecEnv | None
    #: per env, the info dicts of its open segment's steps (kept only with ``keep_infos``)
    _pending_infos: list[list[dict[str, Any]]]
    #: per env, (row, serial) of every stored segment of its open episode: they learn its last step when it ends
    _episode_rows: list[list[tuple[int, int]]]

    def __init__(
        self,
        buffer_size: int,
        obs_dim: int,
        goal_dim: int,
        action_dim: int,
        segment_length: int,
        n_envs: int = 1,
        device: th.device | str = "cpu",
        keep_infos: bool = False,
    ) -> None:
        self.buffer_size = check_int("manager_kwargs['buffer_size']", buffer_size)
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
        #: R_i = scale × r_i per step (padded with 0): Σ_{i<k} R_i = ``rewards`` (float32 rounding aside)
        self.segment_rewards = np.zeros((n, c), dtype=np.float32)
        #: the row of the same env's next segment in the same episode (-1: none; valid only while its serial matches)
        self.next_row = np.full(n, -1, dtype=np.int64)
        #: serial of every stored segment (0, 1, 2, … in storage order) and of the linked one: a link is stale once
        #: the ring has overwritten its row (row_serials[next_row] != next_serials)
        self.row_serials = np.full(n, -1, dtype=np.int64)
        self.next_serials = np.full(n, -1, dtype=np.int64)
        self._serial = 0
        self._init_episode_arrays()
        #: per-step info dicts of each segment (None: not kept, see ``keep_infos``)
        self.segment_infos: np.ndarray | None = np.full((n, c), None, dtype=object) if keep_infos else None
        self.env = None
        #: demonstration windows kept apart (:meth:`add_demonstrations`) and their share of each minibatch
        self.demos: ManagerSegmentBuffer | None = None
        self.demo_fraction = 0.0
        self.reset_pending()

    def _init_episode_arrays(self) -> None:
        """The per-row episode bookkeeping (-1: unknown, e.g. rows of a buffer pickled before it existed)."""
        n = self.buffer_size
        #: env steps from the episode's first recorded step to the segment's first step (t of s_t)
        self.episode_steps = np.full(n, -1, dtype=np.int64)
        #: row and serial of the episode's first segment (stale once the ring overwrote it: serial mismatch)
        self.episode_first_rows = np.full(n, -1, dtype=np.int64)
        self.episode_first_serials = np.full(n, -1, dtype=np.int64)
        #: the step of the episode's last state T, written once the episode has ended (or was cut by a reset); -1 while
        #: it runs: then its env's running count is T (:meth:`episode_last_step`). One write per episode, not per segment
        self.episode_last_steps = np.full(n, -1, dtype=np.int64)
        #: the env that stored the row (to find the running count of an episode that has not ended)
        self.episode_envs = np.full(n, -1, dtype=np.int64)

    def __getstate__(self) -> dict[str, Any]:
        state = self.__dict__.copy()
        state["env"] = None  # envs are in general not picklable (SB3's HerReplayBuffer drops its env too)
        return state

    def __setstate__(self, state: dict[str, Any]) -> None:
        self.__dict__.update(state)
        # a buffer pickled by an earlier version lacks the episode bookkeeping: its rows read as "episode unknown"
        # (never relabeled with hindsight goals); rows stored from now on have it
        if "episode_steps" not in state:
            self._init_episode_arrays()
        if "segment_infos" not in state:
            self.segment_infos = None
        if "_episode_rows" not in state and "_pending_length" in state:
            self._reset_pending_episodes()
        if "_pending_infos" not in state and "n_envs" in state:
            self._pending_infos = [[] for _ in range(self.n_envs)]
        self.env = None

    def grow(self, buffer_size: int) -> None:
        """Enlarge the ring in place to ``buffer_size`` rows, keeping every stored row (oldest first) and its links.

        A run resumed with more steps than its checkpoint's capacity (``sb3-hier train --resume``) would otherwise
        overwrite its oldest transitions once the old ring is full, unlike the same run done in one go.

        :param buffer_size: the new capacity; at least the current one.
        :raises ValueError: when ``buffer_size`` is smaller than the current capacity.
        """
        new = check_int("manager_kwargs['buffer_size']", buffer_size)
        if new < self.buffer_size:
            raise ValueError(
                f"manager_kwargs['buffer_size']={new}: the buffer holds up to {self.buffer_size} rows; it only grows"
            )
        if new == self.buffer_size:
            return
        order = _chronological_rows(self.pos, self.full, self.buffer_size)
        # old row -> new row, for the links between segments (rows not stored map to -1)
        moved = np.full(self.buffer_size, -1, dtype=np.int64)
        moved[order] = np.arange(len(order))
        for name in _ROW_ARRAYS:
            setattr(self, name, _grown_rows(getattr(self, name), order, new, _FILL.get(name, 0)))
        for links in (self.next_row, self.episode_first_rows):
            linked = links >= 0
            links[linked] = moved[links[linked]]
        last = self._last_row >= 0
        self._last_row[last] = moved[self._last_row[last]]
        first = self._episode_first_row >= 0
        self._episode_first_row[first] = moved[self._episode_first_row[first]]
        # the open episodes' stored rows at their new places (a row the ring had already overwritten stays out)
        self._episode_rows = [
            [(int(moved[row]), serial) for row, serial in rows if moved[row] >= 0] for rows in self._episode_rows
        ]
        self.buffer_size, self.pos, self.full = new, len(order), False

    def add_demonstrations(self, demos: ManagerSegmentBuffer, demo_fraction: float) -> None:
        """Keep demonstration windows beside the online rows; :meth:`n_demo_rows` of each minibatch come from them.

        :param demos: a buffer holding the demo windows (appended to those already kept).
        :param demo_fraction: share of each minibatch drawn from them, in [0, 1).
        """
        old = getattr(self, "demos", None)
        if old is not None and old.size() > 0:
            merged = ManagerSegmentBuffer(
                old.size() + demos.size(), self.obs_dim, self.goal_dim, self.action_dim, self.segment_length, 1, self.device
            )
            for name in _ROW_ARRAYS:
                if getattr(merged, name) is None or getattr(old, name) is None or getattr(demos, name) is None:
                    continue  # per-step infos, kept by none of them
                getattr(merged, name)[: old.size()] = getattr(old, name)[: old.size()]
                getattr(merged, name)[old.size() :] = getattr(demos, name)[: demos.size()]
            # the appended rows' links and serials continue after the kept ones
            for name in ("next_row", "episode_first_rows"):
                links = getattr(merged, name)[old.size() :]
                links[links >= 0] += old.size()
            for name in ("row_serials", "next_serials", "episode_first_serials"):
                serials = getattr(merged, name)[old.size() :]
                serials[serials >= 0] += old._serial
            merged._serial = old._serial + demos._serial
            merged.pos, merged.full = 0, True
            demos = merged
        self.demos, self.demo_fraction = demos, float(demo_fraction)

    def n_demo_rows(self, batch_size: int) -> int:
        """Rows of a ``batch_size`` minibatch to draw from the demonstration windows (see ``demo_buffers.demo_rows``)."""
        from sb3_hier.common.demo_buffers import demo_rows

        demos = getattr(self, "demos", None)  # buffers pickled before demonstrations existed have none
        return demo_rows(getattr(self, "demo_fraction", 0.0), batch_size, 0 if demos is None else demos.size(), self.size())

    # ------------------------------------------------------------------ pending segments (one per env)
    def reset_pending(self, n_envs: int | None = None) -> None:
        """Forget every env's unfinished segment (after the env was reset outside of an episode end).

        :param n_envs: a new number of envs (stored transitions are kept: rows do not depend on it).
        """
        if hasattr(self, "_episode_rows"):  # the open episodes end here for hindsight goals: their last step is known
            for env_idx in range(len(self._episode_rows)):
                self._finish_episode(env_idx)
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
        self._pending_step_rewards = np.zeros((e, c), dtype=np.float32)
        # per env, the row (and serial) of its last stored segment while its episode goes on (-1: none). Forgetting
        # it here breaks the link chain: after a reset outside an episode end the next segment starts a new episode.
        self._last_row = np.full(e, -1, dtype=np.int64)
        self._last_serial = np.full(e, -1, dtype=np.int64)
        self._pending_infos = [[] for _ in range(e)]
        self._reset_pending_episodes()

    def _reset_pending_episodes(self) -> None:
        """Forget every env's open episode (for hindsight goals): the next segment of each env starts a new one."""
        e = self.n_envs
        #: per env, the steps its open episode has stored (the end of its latest stored segment)
        self._episode_step = np.zeros(e, dtype=np.int64)
        #: per env, the row and serial of its open episode's first stored segment (-1: none stored yet)
        self._episode_first_row = np.full(e, -1, dtype=np.int64)
        self._episode_first_serial = np.full(e, -1, dtype=np.int64)
        self._episode_rows = [[] for _ in range(e)]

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
        if self.segment_infos is not None:
            for i in np.atleast_1d(env_idx):
                self._pending_infos[int(i)] = []

    def record_step(
        self, obs: np.ndarray, actions: np.ndarray, rewards: np.ndarray, infos: list[dict[str, Any]] | None = None
    ) -> np.ndarray:
        """Append one low-level step (s_i, a_i) and the env reward to every env's open segment.

        :param obs: observations the worker acted on, ``(n_envs, obs_dim)``.
        :param actions: the worker's scaled actions, ``(n_envs, action_dim)``.
        :param rewards: environment rewards (already multiplied by the manager reward scale), ``(n_envs,)``.
        :param infos: the step's info dicts (kept only when the buffer keeps infos, without ``terminal_observation``:
            the buffer stores that observation itself, and it is large).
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
        self._pending_step_rewards[rows, steps] = rewards
        if self.segment_infos is not None and infos is not None:
            for env_idx, info in enumerate(infos):
                self._pending_infos[env_idx].append({k: v for k, v in info.items() if k != "terminal_observation"})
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
        self.segment_rewards[p] = 0.0
        self.segment_rewards[p, :k] = self._pending_step_rewards[env_idx, :k]
        serial = self._serial
        self._serial += 1
        self.row_serials[p], self.next_row[p], self.next_serials[p] = serial, -1, -1
        previous = int(self._last_row[env_idx])
        # link the env's previous segment to this one, unless the ring has overwritten it since (this write included)
        if previous >= 0 and self.row_serials[previous] == self._last_serial[env_idx]:
            self.next_row[previous], self.next_serials[previous] = p, serial
        episode_over = terminated or truncated
        if self.segment_infos is not None:
            self.segment_infos[p] = None
            infos = self._pending_infos[env_idx][:k]
            self.segment_infos[p, : len(infos)] = infos
        self._store_episode_steps(env_idx, p, serial, k, episode_over)
        self._last_row[env_idx] = -1 if episode_over else p
        self._last_serial[env_idx] = -1 if episode_over else serial
        self._pending_active[env_idx] = False
        self._pending_length[env_idx] = 0
        self.pos = (self.pos + 1) % self.buffer_size
        self.full = self.full or self.pos == 0

    def _store_episode_steps(self, env_idx: int, row: int, serial: int, k: int, episode_over: bool) -> None:
        """Record row ``row`` (serial ``serial``, ``k`` steps) as env ``env_idx``'s next segment of its open episode."""
        start = int(self._episode_step[env_idx])
        if self._episode_first_row[env_idx] < 0:  # the episode's first stored segment
            self._episode_first_row[env_idx], self._episode_first_serial[env_idx] = row, serial
        self.episode_steps[row] = start
        self.episode_first_rows[row] = self._episode_first_row[env_idx]
        self.episode_first_serials[row] = self._episode_first_serial[env_idx]
        self.episode_last_steps[row] = -1
        self.episode_envs[row] = env_idx
        rows = self._episode_rows[env_idx]
        rows.append((row, serial))
        if len(rows) > 2 * self.buffer_size:  # an episode that never ends: its oldest rows are overwritten anyway
            del rows[: -self.buffer_size]
        self._episode_step[env_idx] = start + k
        if episode_over:
            self._finish_episode(env_idx)

    def _finish_episode(self, env_idx: int) -> None:
        """Env ``env_idx``'s open episode has ended (or was cut): write its last step into its stored rows."""
        rows = [r for r, s in self._episode_rows[env_idx] if self.row_serials[r] == s]  # not those overwritten since
        if rows:
            self.episode_last_steps[np.array(rows, dtype=np.int64)] = self._episode_step[env_idx]
        self._episode_step[env_idx] = 0
        self._episode_first_row[env_idx] = self._episode_first_serial[env_idx] = -1
        self._episode_rows[env_idx] = []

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
        return self.get(self.sample_rows(batch_size))

    def sample_rows(self, batch_size: int) -> np.ndarray:
        """The rows :meth:`sample` draws: ``batch_size`` uniform indices (with replacement) from numpy's global generator.

        :param batch_size: number of rows.
        """
        upper = self.size()
        if upper == 0:
            raise RuntimeError("cannot sample from an empty manager buffer")
        return np.random.randint(0, upper, size=batch_size)

    def get(self, inds: np.ndarray) -> ManagerSamples:
        """The transitions at rows ``inds`` as tensors.

        :param inds: row indices.
        """
        return self.to_tensors(self.get_arrays(inds))

    def get_arrays(self, inds: np.ndarray) -> ManagerArrays:
        """The transitions at rows ``inds`` as numpy arrays (what :meth:`get` turns into tensors).

        :param inds: row indices.
        """
        mask = np.arange(self.segment_length)[None, :] < self.segment_lengths[inds][:, None]
        return ManagerArrays(
            self.observations[inds],
            self.goals[inds],
            self.next_observations[inds],
            self.dones[inds] * (1.0 - self.timeouts[inds]),
            self.rewards[inds],
            self.segment_observations[inds],
            self.segment_actions[inds],
            mask.astype(np.float32),
        )

    def to_tensors(self, arrays: ManagerArrays) -> ManagerSamples:
        """A batch of numpy fields as tensors on the buffer's device (``dones`` and ``rewards`` as columns)."""
        data = arrays._replace(dones=arrays.dones.reshape(-1, 1), rewards=arrays.rewards.reshape(-1, 1))
        return ManagerSamples(*(th.as_tensor(x, device=self.device) for x in data))

    # ------------------------------------------------------------------ episodes (hindsight on the env goal)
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

    # ------------------------------------------------------------------ sliding windows (manager_sliding_windows)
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


#: the per-row arrays that index other rows, serials or episode steps (-1 = none)
_INDEX_ARRAYS = (
    "next_row",
    "row_serials",
    "next_serials",
    "episode_steps",
    "episode_first_rows",
    "episode_first_serials",
    "episode_last_steps",
    "episode_envs",
)
#: the per-row arrays of :class:`ManagerSegmentBuffer` (first dimension: the ring's rows)
_ROW_ARRAYS = (
    "observations",
    "next_observations",
    "goals",
    "rewards",
    "dones",
    "timeouts",
    "segment_observations",
    "segment_actions",
    "segment_lengths",
    "segment_rewards",
    *_INDEX_ARRAYS,
    "segment_infos",
)
#: what the rows of a grown ring hold before they are written (indices: -1 = none; infos: None)
_FILL: dict[str, Any] = {**{name: -1 for name in _INDEX_ARRAYS}, "segment_infos": None}


def _chronological_rows(pos: int, full: bool, size: int) -> np.ndarray:
    """Indices of a ring's stored rows, oldest first."""
    return np.r_[pos:size, 0:pos] if full else np.arange(pos)


def _grown_rows(old: Any, order: np.ndarray, size: int, fill: int = 0) -> Any:
    """``old``'s rows ``order`` (oldest first) at the top of a ``size``-row array padded with ``fill``; dicts (SB3's
    Dict observations) entry by entry, None stays None."""
    if old is None:
        return None
    if isinstance(old, dict):
        return {key: _grown_rows(value, order, size, fill) for key, value in old.items()}
    grown = np.full((size, *old.shape[1:]), fill, dtype=old.dtype)
    grown[: len(order)] = old[order]
    return grown


def save_buffer_pair(path: Any, worker: ReplayBuffer, manager: ManagerSegmentBuffer, verbose: int = 0) -> None:
    """Write both levels' buffers (worker and manager, with its unfinished segments) to one pickle.

    :param path: file or file object (``.pkl`` is added by SB3 when missing).
    :param worker: the worker's SB3 replay buffer.
    :param manager: the manager's segment buffer.
    :param verbose: SB3's verbosity.
    """
    save_to_pkl(path, {"worker": worker, "manager": manager}, verbose)


def load_buffer_pair(path: Any, expected: dict[str, int], verbose: int = 0) -> tuple[ReplayBuffer, ManagerSegmentBuffer]:
    """Read the buffers written by :func:`save_buffer_pair`, checked against the model that loads them.

    :param path: file or file object.
    :param expected: the manager buffer's ``obs_dim``, ``goal_dim``, ``segment_length`` and ``n_envs`` the model needs.
    :param verbose: SB3's verbosity.
    """
    data = load_from_pkl(path, verbose)
    if not isinstance(data, dict) or set(data) != {"worker", "manager"}:
        raise ValueError(f"{path} is not a hierarchical replay buffer file (expected the pair written by save_replay_buffer)")
    worker, manager = data["worker"], data["manager"]
    if not isinstance(worker, ReplayBuffer) or not isinstance(manager, ManagerSegmentBuffer):
        raise TypeError(f"{path}: unexpected buffer types {type(worker).__name__}, {type(manager).__name__}")
    found = {key: getattr(manager, key) for key in expected}
    if found != expected:
        raise ValueError(f"{path}: the buffers were written for {found}; this model needs {expected}")
    return worker, manager
