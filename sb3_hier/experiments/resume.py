"""A resumed run's SB3 replay buffer, rebuilt larger through SB3's public buffer API.

SB3 sizes a replay buffer once, from the model's ``buffer_size``, and a checkpoint keeps that size. ``sb3-hier train``
caps the buffer at the run's steps, so a run resumed with a larger budget would overwrite its oldest transitions once
the old ring is full, where the same run done in one go keeps them. :func:`enlarged_replay_buffer` builds a new buffer
of the same class, spaces, device and options with the larger size, and ``add()``\\ s the stored transitions to it,
oldest first: SB3's own code writes every array, position and flag of the new buffer.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

from sb3_hier.common.demo_buffers import DemoReplayBuffer

#: the buffer classes :func:`enlarged_replay_buffer` rebuilds (exactly these: a subclass may keep state of its own;
#: a DemoReplayBuffer's own state, its demonstrations and their share, is carried over as is)
REBUILDABLE = (ReplayBuffer, DictReplayBuffer, DemoReplayBuffer)


def _stored_rows(buffer: ReplayBuffer) -> np.ndarray:
    """Row indices of the transitions ``buffer`` holds, oldest first.

    With ``optimize_memory_usage`` a transition's next observation is the following row's observation, so once the
    ring has wrapped, the row at ``pos`` (whose observation the newest next observation overwrote) holds no valid
    transition; SB3's ``sample`` skips it too.
    """
    pos, size = buffer.pos, buffer.buffer_size
    if not buffer.full:
        return np.arange(pos)
    if buffer.optimize_memory_usage:
        return np.r_[pos + 1 : size, 0:pos]
    return np.r_[pos:size, 0:pos]


def _observations(buffer: ReplayBuffer, row: int) -> tuple[Any, Any]:
    """Observations and next observations of ``row`` (all envs): views into ``buffer``, dicts for Dict spaces."""
    if isinstance(buffer.observations, dict):
        obs = {key: value[row] for key, value in buffer.observations.items()}
        next_obs = {key: value[row] for key, value in buffer.next_observations.items()}
        return obs, next_obs
    if buffer.optimize_memory_usage:
        return buffer.observations[row], buffer.observations[(row + 1) % buffer.buffer_size]
    return buffer.observations[row], buffer.next_observations[row]


def enlarged_replay_buffer(buffer: ReplayBuffer, buffer_size: int) -> ReplayBuffer | None:
    """A copy of ``buffer`` with capacity ``buffer_size`` (over all envs) holding every transition it stores.

    The new buffer is ``type(buffer)(buffer_size, observation_space, action_space, device=, n_envs=,
    optimize_memory_usage=, handle_timeout_termination=)``, filled by one ``add()`` per stored row (the transitions of
    all envs at once), oldest first, with ``infos`` carrying ``TimeLimit.truncated`` from the stored ``timeouts``: the
    stored transitions end up in rows ``0 … n-1`` and the next ``add()`` goes to row ``n``. ``buffer`` is not changed.

    :param buffer: an SB3 :class:`~stable_baselines3.common.buffers.ReplayBuffer` or
        :class:`~stable_baselines3.common.buffers.DictReplayBuffer` (Box or Dict observations).
    :param buffer_size: the new capacity, counted as SB3 counts ``buffer_size`` (divided by ``n_envs`` per env).
    :return: the new buffer; ``buffer`` itself when it is already at least that large; None when it cannot be rebuilt
        (a buffer class other than :data:`REBUILDABLE`, whose own state ``add()`` would not carry over).
    """
    n_envs = buffer.n_envs
    if max(int(buffer_size) // n_envs, 1) <= buffer.buffer_size:
        return buffer
    if type(buffer) not in REBUILDABLE:
        return None
    grown = type(buffer)(
        int(buffer_size),
        buffer.observation_space,
        buffer.action_space,
        device=buffer.device,
        n_envs=n_envs,
        optimize_memory_usage=buffer.optimize_memory_usage,
        handle_timeout_termination=buffer.handle_timeout_termination,
    )
    for row in _stored_rows(buffer):  # views of one row at a time: add() copies them, no second copy of the buffer
        obs, next_obs = _observations(buffer, row)
        infos = [{"TimeLimit.truncated": bool(t)} for t in buffer.timeouts[row]]
        grown.add(obs, next_obs, buffer.actions[row], buffer.rewards[row], buffer.dones[row], infos)
    if isinstance(buffer, DemoReplayBuffer) and isinstance(grown, DemoReplayBuffer):
        grown.demo_fraction, grown.demos = buffer.demo_fraction, buffer.demos
    return grown
