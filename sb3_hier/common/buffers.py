"""The manager's replay buffer: one row per manager transition, with the low-level segment needed to relabel it.

SB3's :class:`~stable_baselines3.common.buffers.ReplayBuffer` writes all envs in one ``add()`` call, one row per env
step. Manager transitions end at different times in different envs (every ``c`` steps, or earlier when an episode
ends), so this buffer keeps the pending segment of each env separately and appends a flat row whenever one completes.

A row holds HIRO's high-level transition (s_t, g_t, R, s_{t+k}, done) plus the recorded segment
s_t … s_{t+k−1} and a_t … a_{t+k−1} (k ≤ c), which the off-policy correction replays under candidate goals.

Reading the stored segments lives beside the storage: sliding windows that start at any env step
(:mod:`~sb3_hier.common.manager_windows`) and episode reads for hindsight on the env's goal
(:mod:`~sb3_hier.common.episode_lookup`). The batch types are in :mod:`~sb3_hier.common.manager_samples`.
"""

from __future__ import annotations

from typing import Any

import numpy as np
import torch as th
from stable_baselines3.common.buffers import ReplayBuffer
from stable_baselines3.common.save_util import load_from_pkl, save_to_pkl
from stable_baselines3.common.vec_env import VecEnv

from sb3_hier.common.episode_lookup import EpisodeLookupMixin
from sb3_hier.common.manager_samples import ManagerArrays, ManagerSamples
from sb3_hier.common.manager_windows import SlidingWindowsMixin
from sb3_hier.common.validation import check_int

__all__ = ["ManagerArrays", "ManagerSamples", "ManagerSegmentBuffer", "load_buffer_pair", "save_buffer_pair"]


class ManagerSegmentBuffer(EpisodeLookupMixin, SlidingWindowsMixin):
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
