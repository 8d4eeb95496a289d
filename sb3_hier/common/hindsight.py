"""Worker hindsight: goal-conditioned transitions relabeled with goals the worker actually achieved in its segment.

HER's "future" strategy (Andrychowicz et al. 2017) restricted to one manager segment, as in HAC's hindsight
goal transitions (Levy et al. 2019): for a recorded step i of a segment s_t … s_{t+k−1}, a_t … a_{t+k−1}
(k ≤ c, with s_k = the segment's next observation s_{t+k}) pick j uniformly in (i, k] and pretend the manager had
asked for the change that was reached at step j. With HIRO's relative goals (the target s + g stays fixed) that is

* goal            g_i     = s_j[dims] − s_i[dims]
* next goal       g_{i+1} = h(s_i, g_i, s_{i+1}) = s_j[dims] − s_{i+1}[dims]           (:func:`~.goals.goal_transition`)
* reward          r_i     = scale × −‖s_j[dims] − s_{i+1}[dims]‖₂                       (:func:`~.goals.intrinsic_reward`)

so the row with j = i + 1 is paid the best reward there is (0), and every row's goal is one the recorded actions did
reach. Unlike HAC's sparse 0/−1 reward the worker keeps its dense distance reward, so hindsight rows and ordinary
rows are paid by the same equation.

:func:`sample_hindsight_indices` draws (row, i, j); :func:`hindsight_transitions` turns them into transitions. Both
work on the manager buffer's numpy arrays (:class:`~sb3_hier.common.buffers.ManagerSegmentBuffer`).
:func:`hindsight_row_count` says how many rows of a worker minibatch are hindsight ones, and
:func:`append_hindsight_rows` builds them and appends them to the rows sampled from the worker buffer.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import NamedTuple

import numpy as np
import torch as th
from stable_baselines3.common.type_aliases import ReplayBufferSamples

from sb3_hier.common.buffers import ManagerSegmentBuffer
from sb3_hier.common.goals import goal_transition, intrinsic_reward


class HindsightTransitions(NamedTuple):
    """Hindsight worker transitions, one per sampled (row, i, j), as numpy arrays.

    :param observations: s_i, ``(n, obs_dim)``.
    :param goals: g_i = s_j[dims] − s_i[dims], ``(n, goal_dim)``.
    :param actions: the recorded scaled action a_i, ``(n, action_dim)``.
    :param next_observations: s_{i+1} (the segment's next observation when i + 1 = k), ``(n, obs_dim)``.
    :param next_goals: g_{i+1} = s_j[dims] − s_{i+1}[dims], ``(n, goal_dim)``.
    :param rewards: ``reward_scale`` × −‖s_j[dims] − s_{i+1}[dims]‖₂, ``(n,)``.
    :param dones: 1 where the worker's TD target must not bootstrap, ``(n,)``.
    """

    observations: np.ndarray
    goals: np.ndarray
    actions: np.ndarray
    next_observations: np.ndarray
    next_goals: np.ndarray
    rewards: np.ndarray
    dones: np.ndarray


def sample_hindsight_indices(
    segment_lengths: np.ndarray,
    n_stored: int,
    n_samples: int,
    rng: np.random.Generator | None = None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Draw ``n_samples`` (row, i, j): a stored row uniformly, a step i uniformly in [0, k), and j uniformly in (i, k].

    Rows are drawn uniformly and steps uniformly within their row, as HER draws an episode and then a time step.

    :param segment_lengths: the buffer's k per row (only the first ``n_stored`` rows are read).
    :param n_stored: rows holding a segment (``ManagerSegmentBuffer.size()``); rows past it are never drawn.
    :param n_samples: number of transitions.
    :param rng: the generator to draw from; ``None``: numpy's global one, as SB3's buffers sample (seeded by
        ``set_random_seed``).
    :return: ``(rows, steps, achieved)``, int64 arrays of shape ``(n_samples,)``; ``achieved`` = k means the
        segment's next observation.
    """
    if n_stored < 1:
        raise ValueError(f"n_stored={n_stored}: hindsight needs at least one stored segment")
    draw: Callable[..., np.ndarray] = np.random.randint if rng is None else rng.integers
    rows = np.asarray(draw(0, n_stored, size=n_samples), dtype=np.int64)
    lengths = np.asarray(segment_lengths[rows], dtype=np.int64)
    if np.any(lengths < 1):
        raise ValueError("segment_lengths: every stored row must hold a segment of length >= 1")
    steps = np.asarray(draw(0, lengths), dtype=np.int64)  # i < k: padding steps past k are never drawn
    achieved = steps + 1 + np.asarray(draw(0, lengths - steps), dtype=np.int64)  # HER "future": j uniform in (i, k]
    return rows, steps, achieved


def hindsight_transitions(
    segment_observations: np.ndarray,
    segment_actions: np.ndarray,
    next_observations: np.ndarray,
    segment_lengths: np.ndarray,
    dones: np.ndarray,
    timeouts: np.ndarray,
    rows: np.ndarray,
    steps: np.ndarray,
    achieved: np.ndarray,
    dims: np.ndarray,
    reward_scale: float = 1.0,
    cut_at_termination: bool = False,
) -> HindsightTransitions:
    """The worker transitions at steps ``steps`` of segments ``rows``, relabeled with the goals reached at ``achieved``.

    The arrays are the manager buffer's (:class:`~sb3_hier.common.buffers.ManagerSegmentBuffer`), whole or in part:
    only the entries at ``rows`` are read, and of each segment only its first k steps and its next observation.

    :param segment_observations: s_t … s_{t+c−1} per row (padded past k), ``(n_rows, c, obs_dim)``.
    :param segment_actions: the worker's scaled actions a_t … a_{t+c−1} per row, ``(n_rows, c, action_dim)``.
    :param next_observations: s_{t+k} per row, ``(n_rows, obs_dim)``.
    :param segment_lengths: k per row, ``(n_rows,)``.
    :param dones: 1 where the segment ended its episode (terminated or truncated), ``(n_rows,)``.
    :param timeouts: 1 where that end was a time-limit truncation, ``(n_rows,)``.
    :param rows: the rows to read, ``(n,)``.
    :param steps: i per sample, ``0 <= i < k``.
    :param achieved: j per sample, ``i < j <= k`` (j = k: the segment's next observation).
    :param dims: goal dims into the observation.
    :param reward_scale: the algorithm's ``intrinsic_reward_scale``.
    :param cut_at_termination: mark the segment's last step done when its episode terminated (not truncated): the
        algorithm's ``worker_bootstraps_through_termination=False``. Otherwise every row bootstraps (done = 0).
    :return: the transitions, float32.
    :raises ValueError: an index outside the rule above (a padding step, or j <= i).
    """
    rows, steps, achieved = (np.asarray(x, dtype=np.int64) for x in (rows, steps, achieved))
    lengths = segment_lengths[rows]
    if np.any(steps < 0) or np.any(steps >= lengths):
        raise ValueError("steps: every step i must lie in [0, k) of its segment (padding steps hold no transition)")
    if np.any(achieved <= steps) or np.any(achieved > lengths):
        raise ValueError("achieved: every j must lie in (i, k] (a goal reached later in the same segment)")

    def state(step: np.ndarray) -> np.ndarray:
        # s_step of each sampled segment; s_k is not in the segment array but is its next observation
        inside = np.minimum(step, lengths - 1)
        return np.where((step < lengths)[:, None], segment_observations[rows, inside], next_observations[rows])

    obs, next_obs, reached = state(steps), state(steps + 1), state(achieved)
    goals = reached[:, dims] - obs[:, dims]  # the change that was achieved between steps i and j
    next_goals = goal_transition(obs, goals, next_obs, dims)  # = s_j[dims] − s_{i+1}[dims]
    rewards = reward_scale * intrinsic_reward(obs, goals, next_obs, dims)  # = −scale·‖s_j[dims] − s_{i+1}[dims]‖
    if cut_at_termination:
        terminated = dones[rows] * (1.0 - timeouts[rows])  # truncations bootstrap, as SB3's handle_timeout_termination
        done = np.where(steps + 1 == lengths, terminated, 0.0)
    else:
        done = np.zeros(len(rows))  # HIRO: the worker's episode is its goal; env termination does not end it
    return HindsightTransitions(
        obs.astype(np.float32),
        goals.astype(np.float32),
        segment_actions[rows, steps].astype(np.float32),
        next_obs.astype(np.float32),
        next_goals.astype(np.float32),
        rewards.astype(np.float32),
        done.astype(np.float32),
    )


def hindsight_row_count(fraction: float, batch_size: int, n_stored: int) -> int:
    """Hindsight rows in a worker minibatch: none until the manager buffer holds a segment, and never all of it.

    :param fraction: the algorithm's ``worker_hindsight_fraction``.
    :param batch_size: rows in the minibatch.
    :param n_stored: segments in the manager buffer.
    """
    if fraction <= 0 or n_stored == 0:
        return 0
    return min(round(fraction * batch_size), batch_size - 1)


def append_hindsight_rows(
    regular: ReplayBufferSamples,
    buffer: ManagerSegmentBuffer,
    n_rows: int,
    worker_input: Callable[[np.ndarray, np.ndarray], np.ndarray],
    dims: np.ndarray,
    reward_scale: float,
    cut_at_termination: bool,
    gamma: float,
) -> ReplayBufferSamples:
    """The worker minibatch ``regular`` (sampled from the worker buffer) followed by ``n_rows`` hindsight rows drawn
    from ``buffer``'s segments, in the worker buffer's layout.

    :param regular: rows sampled from the worker buffer.
    :param buffer: the manager buffer (at least one stored segment).
    :param n_rows: hindsight rows to draw (:func:`hindsight_row_count`).
    :param worker_input: what the worker sees of (obs, goal), as its buffer stores it (``HierarchicalPolicy.worker_input_np``:
        obs ⊕ goal, goal dims zeroed when hidden from the worker).
    :param dims: goal dims into the observation.
    :param reward_scale: the algorithm's ``intrinsic_reward_scale``.
    :param cut_at_termination: see :func:`hindsight_transitions`.
    :param gamma: the worker's discount: a hindsight row is one step, so with an n-step worker buffer (``discounts``
        set) its discount is γ.
    """
    rows, steps, achieved = sample_hindsight_indices(buffer.segment_lengths, buffer.size(), n_rows)
    data = hindsight_transitions(
        buffer.segment_observations,
        buffer.segment_actions,
        buffer.next_observations,
        buffer.segment_lengths,
        buffer.dones,
        buffer.timeouts,
        rows,
        steps,
        achieved,
        dims,
        reward_scale=reward_scale,
        cut_at_termination=cut_at_termination,
    )
    hindsight = [
        worker_input(data.observations, data.goals),
        data.actions,
        worker_input(data.next_observations, data.next_goals),
        data.dones.reshape(-1, 1),
        data.rewards.reshape(-1, 1),
    ]
    observations, actions, next_observations, dones, rewards = (
        th.cat([tensor, th.as_tensor(array, dtype=tensor.dtype, device=tensor.device)])
        for tensor, array in zip(regular[:5], hindsight)
    )
    discounts = regular.discounts
    if discounts is not None:
        discounts = th.cat([discounts, th.full((n_rows, 1), gamma, dtype=discounts.dtype, device=discounts.device)])
    return ReplayBufferSamples(observations, actions, next_observations, dones, rewards, discounts)
