"""A resumed run's SB3 replay buffer is rebuilt larger through SB3's own ``add()`` (sb3_hier.experiments.resume)."""

from __future__ import annotations

import numpy as np
import pytest
import torch as th
from gymnasium import spaces
from stable_baselines3.common.buffers import DictReplayBuffer, ReplayBuffer

from sb3_hier.experiments.resume import enlarged_replay_buffer

BOX = spaces.Box(-100, 100, (2,))
ACT = spaces.Box(-1, 1, (1,))


def _fill(buf: ReplayBuffer, n: int, obs=None) -> None:
    """``n`` adds; transition k of env e: obs k + 10e, next obs k + 10e + 0.5, action 0.01 k, reward k, done every
    3rd step of env 0, truncated every 4th of env 1."""
    e = np.arange(buf.n_envs)
    for k in range(n):
        o = obs(k + 10.0 * e) if obs else np.repeat((k + 10.0 * e)[:, None], 2, axis=1)
        o2 = obs(k + 10.0 * e + 0.5) if obs else o + 0.5
        infos = [{"TimeLimit.truncated": i == 1 and k % 4 == 0} for i in e]
        buf.add(o, o2, np.full((buf.n_envs, 1), 0.01 * k), k + 10.0 * e, (e == 0) & (k % 3 == 0), infos)


def _transitions(buf: ReplayBuffer) -> list[tuple]:
    """Every transition ``buf`` can hand to ``sample()``, oldest first, read as SB3's ``_get_samples`` reads a row:
    (obs, next obs, action, reward, done and timeout) per env; the next observation is the following row's observation
    with ``optimize_memory_usage``, whose row at ``pos`` holds no valid transition once the ring has wrapped."""
    size, pos = buf.buffer_size, buf.pos
    if not buf.full:
        rows = np.arange(pos)
    else:
        rows = np.r_[pos + 1 : size, 0:pos] if buf.optimize_memory_usage else np.r_[pos:size, 0:pos]

    def at(array, row, env):
        if isinstance(array, dict):
            return tuple(array[key][row, env].tolist() for key in sorted(array))
        return array[row, env].tolist()

    out = []
    for row in rows:
        for env in range(buf.n_envs):
            nxt = (
                at(buf.observations, (row + 1) % size, env)
                if buf.optimize_memory_usage
                else at(buf.next_observations, row, env)
            )
            out.append(
                (
                    at(buf.observations, row, env),
                    nxt,
                    *(at(getattr(buf, a), row, env) for a in ("actions", "rewards", "dones", "timeouts")),
                )
            )
    return out


@pytest.mark.parametrize("n_envs", [1, 2])
def test_a_wrapped_box_buffer_is_rebuilt_larger_oldest_first(n_envs: int) -> None:
    buf = ReplayBuffer(4 * n_envs, BOX, ACT, n_envs=n_envs)
    _fill(buf, 6)  # wraps: transitions 2..5 remain
    before = _transitions(buf)
    grown = enlarged_replay_buffer(buf, 10 * n_envs)
    assert grown is not buf and type(grown) is ReplayBuffer
    assert (grown.buffer_size, grown.pos, grown.full, grown.size()) == (10, 4, False, 4)
    assert (grown.n_envs, grown.device, grown.optimize_memory_usage, grown.handle_timeout_termination) == (
        n_envs,
        buf.device,
        False,
        True,
    )
    assert grown.observation_space == buf.observation_space and grown.action_space == buf.action_space
    np.testing.assert_array_equal(grown.observations[:4, 0, 0], [2, 3, 4, 5])
    np.testing.assert_array_equal(grown.next_observations[:4, 0, 0], [2.5, 3.5, 4.5, 5.5])
    np.testing.assert_allclose(grown.actions[:4, 0, 0], [0.02, 0.03, 0.04, 0.05])
    np.testing.assert_array_equal(grown.rewards[:4, 0], [2, 3, 4, 5])
    np.testing.assert_array_equal(grown.dones[:4, 0], [0, 1, 0, 0])  # k = 3 ended env 0's episode
    if n_envs == 2:
        np.testing.assert_array_equal(grown.observations[:4, 1, 0], [12, 13, 14, 15])
        np.testing.assert_array_equal(grown.timeouts[:4, 1], [0, 0, 1, 0])  # k = 4 was a truncation of env 1
        np.testing.assert_array_equal(grown.dones[:4, 1], [0, 0, 0, 0])
    assert not grown.timeouts[:, 0].any()
    assert _transitions(grown) == before  # what sample() can draw: the same transitions
    assert (buf.buffer_size, buf.pos, buf.full) == (4, 2, True)  # the old buffer is not changed
    # the next transition goes after the stored ones, and nothing is overwritten until the new size is reached
    grown.add(np.full((n_envs, 2), 6.0), np.full((n_envs, 2), 6.5), np.zeros((n_envs, 1)), np.full(n_envs, 6.0),
              np.zeros(n_envs), [{}] * n_envs)  # fmt: skip
    assert grown.observations[4, 0, 0] == 6 and grown.size() == 5
    batch = grown.sample(64)
    assert set(batch.observations[:, 0].tolist()) <= {2, 3, 4, 5, 6, 12, 13, 14, 15, 16}


def test_a_buffer_that_has_not_wrapped_keeps_its_rows() -> None:
    buf = ReplayBuffer(8, BOX, ACT, n_envs=1)
    _fill(buf, 3)
    grown = enlarged_replay_buffer(buf, 20)
    assert (grown.buffer_size, grown.pos, grown.full) == (20, 3, False)
    for name in ("observations", "next_observations", "actions", "rewards", "dones", "timeouts"):
        np.testing.assert_array_equal(getattr(grown, name)[:3], getattr(buf, name)[:3])
        assert not getattr(grown, name)[3:].any()


def test_a_dict_buffer_grows_every_observation_key() -> None:
    obs_space = spaces.Dict({"a": spaces.Box(-100, 100, (2,)), "b": spaces.Box(-100, 100, (1,))})
    buf = DictReplayBuffer(3, obs_space, ACT, n_envs=1)

    def obs(k):
        return {"a": np.repeat(k[:, None], 2, axis=1), "b": -k[:, None]}

    _fill(buf, 5, obs=obs)  # wraps: transitions 2..4 remain
    before = _transitions(buf)
    grown = enlarged_replay_buffer(buf, 8)
    assert type(grown) is DictReplayBuffer and (grown.buffer_size, grown.pos, grown.full) == (8, 3, False)
    for key, sign in (("a", 1), ("b", -1)):
        assert grown.observations[key].shape[0] == grown.next_observations[key].shape[0] == 8
        np.testing.assert_array_equal(grown.observations[key][:3, 0, 0], sign * np.array([2, 3, 4]))
        np.testing.assert_array_equal(grown.next_observations[key][:3, 0, 0], sign * np.array([2.5, 3.5, 4.5]))
    np.testing.assert_array_equal(grown.rewards[:3, 0], [2, 3, 4])
    assert _transitions(grown) == before


@pytest.mark.parametrize("n_adds", [3, 6, 8])
def test_optimize_memory_usage_keeps_every_valid_transition(n_adds: int) -> None:
    # next observations live in the following row; once wrapped, the row at pos holds no valid transition
    buf = ReplayBuffer(4, BOX, ACT, n_envs=1, optimize_memory_usage=True, handle_timeout_termination=False)
    for k in range(n_adds):  # consecutive: each next observation is the following observation
        buf.add(np.full((1, 2), k), np.full((1, 2), k + 1), np.full((1, 1), 0.01 * k), np.array([k]), np.array([False]),
                [{}])  # fmt: skip
    before = _transitions(buf)
    assert len(before) == (3 if n_adds >= 4 else n_adds)
    grown = enlarged_replay_buffer(buf, 10)
    assert grown.optimize_memory_usage and not grown.handle_timeout_termination and grown.buffer_size == 10
    assert grown.pos == len(before) and not grown.full
    assert _transitions(grown) == before
    first = n_adds - len(before)
    np.testing.assert_array_equal(grown.observations[: len(before) + 1, 0, 0], np.arange(first, n_adds + 1))


def test_no_growth_needed_returns_the_buffer_and_other_classes_are_refused() -> None:
    buf = ReplayBuffer(8, BOX, ACT, n_envs=2)
    assert enlarged_replay_buffer(buf, 8) is buf and enlarged_replay_buffer(buf, 9) is buf  # 9 // 2 envs = 4 rows

    class Custom(ReplayBuffer):
        pass

    custom = Custom(4, BOX, ACT)
    assert enlarged_replay_buffer(custom, 10) is None and custom.buffer_size == 4


def test_grow_resumed_buffers_swaps_in_the_larger_buffer(tiny_kwargs) -> None:
    from sb3_hier import HierarchicalSAC
    from sb3_hier.experiments.train import grow_resumed_buffers

    model = HierarchicalSAC("MlpPolicy", "sb3_hier/PointMass-v0", **{**tiny_kwargs, "buffer_size": 60, "learning_starts": 40})
    model.learn(80)
    old = model.replay_buffer
    assert old.full
    before = _transitions(old)
    grow_resumed_buffers(model, {"buffer_size": 500})
    assert model.replay_buffer is not old and model.buffer_size == 500 and model.replay_buffer.buffer_size == 500
    assert _transitions(model.replay_buffer) == before
    assert model.replay_buffer.device == th.device(model.device)
    model.learn(40, reset_num_timesteps=False)  # trains on, adding after the kept transitions
    assert model.replay_buffer.size() == 60 + 40
